"""Files planexec writes for users: whole or not at all, named temporaries, one lock.

- :func:`write_atomic`: the new content goes to a temporary file beside the target
  (a unique name, so two processes never share one), is fsynced, then renamed over
  the target; the temporary is removed on any exception, and a process killed
  mid-write leaves the old target intact. Files are created with mode 0666 minus
  the umask (0644 under the usual 022), like any file a program opens.
- :func:`clean_stale`: temporaries of the same target left by killed processes are
  removed by the next write once they are older than :data:`STALE_AFTER`.
- :func:`locked`: an advisory (fcntl) lock on a target, for read-modify-write by
  processes that may run at the same time; a bounded wait, then a one-line error.
"""

from __future__ import annotations

import contextlib
import errno
import logging
import os
import re
import secrets
import shutil
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

from planexec.errors import InputError

log = logging.getLogger(__name__)

STALE_AFTER = 600.0
"""Seconds after which a temporary of a target is a killed process's leftover (a live
write holds its temporary for milliseconds)."""
LOCK_WAIT = 30.0
"""Seconds :func:`locked` waits for another process by default."""
_POLL = 0.02
"""Seconds between two tries of a held lock."""


def temp_path(target: str | Path) -> Path:
    """A fresh temporary name beside ``target``: ``.NAME.PID-RANDOM.tmp``."""
    t = Path(target)
    return t.with_name(f".{t.name}.{os.getpid()}-{secrets.token_hex(4)}.tmp")


def _stale_pattern(name: str) -> re.Pattern[str]:
    """Temporaries of the target ``name``: ours (``.NAME.X.tmp``, files and folders) and
    the older names (``.NAME.tmp``; ``.NAME.XXXXXXXX`` of ``mkstemp`` without a suffix)."""
    n = re.escape(name)
    return re.compile(rf"\.{n}\.(?:[A-Za-z0-9_-]+\.)?tmp|\.{n}\.[a-z0-9_]{{8}}")


def clean_stale(target: str | Path, older_than: float = STALE_AFTER) -> list[Path]:
    """Remove temporaries of ``target`` last modified more than ``older_than`` seconds
    ago (left by killed runs); returns what was removed. Never raises for a file that
    vanished or cannot be removed (another process may be cleaning too)."""
    t = Path(target)
    pattern = _stale_pattern(t.name)
    now = time.time()
    removed: list[Path] = []
    try:
        entries = list(os.scandir(t.parent if str(t.parent) else "."))
    except OSError:
        return removed
    for entry in entries:
        if not pattern.fullmatch(entry.name):
            continue
        try:
            if now - entry.stat(follow_symlinks=False).st_mtime <= older_than:
                continue
            if entry.is_dir(follow_symlinks=False):
                shutil.rmtree(entry.path)
            else:
                os.unlink(entry.path)
        except OSError:
            continue
        removed.append(Path(entry.path))
        log.info("removed %s, a temporary file a killed run left", entry.path)
    return removed


def _write_all(fd: int, data: bytes) -> None:
    """``data`` to ``fd`` whatever the size of each write."""
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def _create(path: Path) -> int:
    """Open a new file for writing (mode 0666 minus the umask); never an existing one."""
    return os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0),
                   0o666)


def fsync_folder(folder: str | Path) -> None:
    """Make a rename in ``folder`` durable (where the system allows it)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def write_atomic(path: str | Path, data: str | bytes) -> None:
    """Replace ``path`` by ``data`` (str as UTF-8) all at once: a unique temporary in
    the same folder, fsync, rename. Readers see the old file or the new one, never a
    part; the temporary is gone whatever happens except a kill (then the next write
    of ``path`` removes it once stale)."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    clean_stale(target)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    while True:
        tmp = temp_path(target)
        try:
            fd = _create(tmp)
        except FileExistsError:  # pragma: no cover - 32 random bits and our pid
            continue
        break
    try:
        try:
            _write_all(fd, raw)
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    fsync_folder(target.parent)


def temp_folder(target: str | Path) -> Path:
    """A new private folder beside ``target`` (``.NAME.RANDOM.tmp``) to build it in;
    stale ones of the same target are removed first. The caller removes it."""
    t = Path(target).resolve()
    t.parent.mkdir(parents=True, exist_ok=True)
    clean_stale(t)
    return Path(tempfile.mkdtemp(prefix=f".{t.name}.", suffix=".tmp", dir=t.parent))


def lock_path(target: str | Path) -> Path:
    """The lock file of ``target``: ``.NAME.lock`` beside it."""
    t = Path(target)
    return t.with_name(f".{t.name}.lock")


def try_lock(fd: int) -> bool:
    """Take an exclusive advisory lock on ``fd`` if free (False when another holds it)."""
    import fcntl

    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as exc:
        if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
            return False
        raise
    return True


def _holder(path: Path) -> str:
    try:
        pid = path.read_text(encoding="ascii", errors="replace").strip()
    except OSError:
        pid = ""
    return f"pid {pid}" if pid.isdigit() else "another process"


@contextlib.contextmanager
def locked(target: str | Path, *, wait: float = LOCK_WAIT,
           error: type[InputError] = InputError, what: str = "file",
           required: bool = True) -> Iterator[None]:
    """Hold the advisory lock of ``target`` for the block; wait up to ``wait`` seconds
    for another process that holds it, then raise ``error`` naming the holder.

    The lock lives in :func:`lock_path`; the holder writes its pid there and removes
    the file when done (each taker checks, once it holds the lock, that the file is
    still the one at that path, so removing it never lets two processes in). A killed
    holder's lock is released by the system at once. When the lock file cannot be
    created (a read-only folder) the block runs unlocked if not ``required`` (a reader:
    every write is a rename, so each file it reads is whole), else ``error``."""
    path = lock_path(target)
    deadline = time.monotonic() + max(wait, 0.0)
    while True:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            fd = os.open(path, os.O_RDWR | os.O_CREAT | getattr(os, "O_CLOEXEC", 0), 0o666)
        except OSError as exc:
            if required:
                raise error(f"cannot create the lock file {path.name} beside this {what}: "
                            f"{exc.strerror}", file=str(target)) from None
            log.debug("reading %s unlocked: %s", target, exc)
            yield
            return
        try:
            while not try_lock(fd):
                if time.monotonic() >= deadline:
                    raise error(f"another run ({_holder(path)}) has held the lock on this "
                                f"{what} for {wait:g} s; try again when it has finished",
                                file=str(target))
                time.sleep(_POLL)
            try:
                same = os.fstat(fd).st_ino == os.stat(path).st_ino
            except FileNotFoundError:
                same = False
        except BaseException:
            os.close(fd)
            raise
        if same:
            break
        os.close(fd)  # the previous holder removed that file: lock the new one
    try:
        os.ftruncate(fd, 0)
        os.pwrite(fd, str(os.getpid()).encode(), 0)
        yield
    finally:
        with contextlib.suppress(OSError):
            os.unlink(path)
        os.close(fd)


__all__ = ["LOCK_WAIT", "STALE_AFTER", "clean_stale", "fsync_folder", "lock_path", "locked",
           "temp_folder", "temp_path", "try_lock", "write_atomic"]
