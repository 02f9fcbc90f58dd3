"""The run trace: JSON lines, one record per event, in the order things happened.

Every record has ``seq`` (0, 1, ...), ``t`` (simulated seconds) and ``kind``;
there is no wall-clock time in a record, so the same plan, world and seed give
the same trace byte for byte. Kinds: run_start, step_start, phase, world,
hardware, saved, failure, decision, guard, halt, step_end, run_end (plus
whatever a skill records with ``ctx.record``).

A trace file (:class:`JsonlSink`) grows record by record in ``FILE.partial`` and
becomes ``FILE`` when the run ends; :func:`load_trace` reads either, and a run that
was killed mid-record is read up to its last whole record.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import orjson

from planexec.errors import InputError
from planexec.fileio import try_lock
from planexec.yamlio import read_text


class TraceSink(Protocol):
    """Where trace records go."""

    def write(self, record: dict[str, Any]) -> None: ...

    def close(self) -> None: ...


def _default(value: Any) -> Any:
    """JSON for the odd values skills record: models, dataclasses, numpy, tuples."""
    dump = getattr(value, "model_dump", None)
    if dump is not None:
        return dump(mode="json")
    if hasattr(value, "__dataclass_fields__"):
        return {f: getattr(value, f) for f in value.__dataclass_fields__}
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, set | frozenset):
        return sorted(value, key=str)
    return str(value)


_encode_std = json.JSONEncoder(default=_default, separators=(",", ":"),
                               ensure_ascii=False).encode

_ORJSON = orjson.OPT_NON_STR_KEYS | orjson.OPT_SERIALIZE_NUMPY
_LINE = _ORJSON | orjson.OPT_APPEND_NEWLINE


def encode_line(record: Any) -> bytes:
    """A record as one line of compact UTF-8 JSON, newline included.

    orjson writes it (a trace record in a sixth of the stdlib's time; the trace is
    most of an executor step's cost). Its JSON is standard: a non-finite float is
    ``null`` (the stdlib wrote ``NaN``, which the viewer's ``JSON.parse`` refuses),
    and a float below 1e-4 may be written without an exponent (``0.00001``); every
    reader gets the same numbers. What orjson refuses (an integer past 64 bits) is
    written by the stdlib instead.
    """
    try:
        return orjson.dumps(record, default=_default, option=_LINE)
    except TypeError:
        return (_encode_std(record) + "\n").encode()


def _encode(record: Any) -> str:
    """A record as one line of JSON text, without the newline (see :func:`encode_line`)."""
    return encode_line(record)[:-1].decode()


def partial_path(path: str | Path) -> Path:
    """Where a trace is written while its run goes on: ``FILE.partial``."""
    p = Path(path)
    return p.with_name(p.name + ".partial")


class JsonlSink:
    """Writes one JSON object per line, each the moment it is recorded (one ``write``
    call on an unbuffered file: ``tail -f`` follows the run, and a killed run leaves
    every whole record it made), into ``FILE.partial``.

    :meth:`close` renames it to ``FILE`` once the trace holds its ``run_end`` (the run
    ended: succeeded, failed or aborted), so ``FILE`` is always a whole trace and the
    previous one survives until the new one is complete; a run that died first
    (killed, interrupted, crashed) leaves its prefix in ``FILE.partial``. Two runs
    cannot write one trace: the second is refused (an advisory lock on the file).
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.partial = partial_path(self.path)
        self.complete = False
        """Whether the ``run_end`` record was written."""
        self.records = 0
        self._fd: int | None = self._open(self.partial)

    @staticmethod
    def _open(partial: Path) -> int:
        try:
            partial.parent.mkdir(parents=True, exist_ok=True)
            fd = os.open(partial, os.O_WRONLY | os.O_CREAT | getattr(os, "O_CLOEXEC", 0),
                         0o666)
        except OSError as exc:
            raise InputError(f"cannot write the trace: {exc.strerror}",
                             file=str(partial)) from None
        if not try_lock(fd):
            os.close(fd)
            raise InputError("another run is writing this trace now; give this run "
                             "another --trace", file=str(partial))
        os.ftruncate(fd, 0)  # truncate only once it is ours
        return fd

    def write(self, record: dict[str, Any]) -> None:
        fd = self._fd
        if fd is None:
            raise ValueError(f"the trace {self.path} is closed")
        try:
            data = orjson.dumps(record, default=_default, option=_LINE)
        except TypeError:
            data = encode_line(record)
        n = os.write(fd, data)
        while n < len(data):  # pragma: no cover - a regular file takes it whole
            data = data[n:]
            n = os.write(fd, data)
        self.records += 1
        if record.get("kind") == "run_end":
            self.complete = True

    def close(self) -> None:
        """Finish the file: ``FILE`` if the run ended, else ``FILE.partial`` stays (or
        is removed when not one record was written)."""
        fd, self._fd = self._fd, None
        if fd is None:
            return
        try:
            if self.complete:
                os.fsync(fd)
                os.replace(self.partial, self.path)
            elif not self.records:
                self.partial.unlink(missing_ok=True)
        finally:
            os.close(fd)


class MemorySink:
    """Keeps records as JSON round-tripped dicts (what a file reader would see)."""

    def __init__(self) -> None:
        self.lines: list[str] = []

    def write(self, record: dict[str, Any]) -> None:
        self.lines.append(_encode(record))

    def close(self) -> None:
        pass

    @property
    def records(self) -> list[dict[str, Any]]:
        return [json.loads(line) for line in self.lines]


class NullSink:
    """Drops everything."""

    def write(self, record: dict[str, Any]) -> None:
        pass

    def close(self) -> None:
        pass


class Trace:
    """Numbers and time-stamps records (simulated time) and hands them to sinks."""

    def __init__(self, sinks: list[TraceSink] | None = None,
                 now: Callable[[], float] = lambda: 0.0) -> None:
        self.sinks: list[TraceSink] = list(sinks or [])
        self.now = now
        self.seq = 0

    def emit(self, kind: str, **data: Any) -> None:
        seq = self.seq
        record = {"seq": seq, "t": round(self.now(), 9), "kind": kind, **data}
        self.seq = seq + 1
        for sink in self.sinks:
            sink.write(record)

    def close(self) -> None:
        for sink in self.sinks:
            sink.close()


@dataclass(frozen=True)
class TraceFile:
    """A trace file as read: its whole records, and how it ended."""

    path: Path
    """The file read (``FILE``, or ``FILE.partial`` when only that exists)."""
    records: list[dict[str, Any]]
    cut: bool = False
    """The last line was cut in the middle of a record (left out)."""
    notes: tuple[str, ...] = ()
    """What a reader should know about which file this is."""


def _which(path: Path) -> tuple[Path, tuple[str, ...]]:
    """The file to read for ``path``: itself, or ``path.partial`` when only that exists."""
    partial = partial_path(path)
    if path.name.endswith(".partial") or not partial.exists():
        return path, ()
    if not path.exists():
        return partial, (f"{path} does not exist; reading {partial}, the trace of a run "
                         "that has not finished",)
    try:
        newer = partial.stat().st_mtime > path.stat().st_mtime
    except OSError:
        newer = False
    if not newer:
        return path, ()
    return path, (f"{partial} beside it is newer: a later run with this --trace has not "
                  f"finished (planexec explain {partial})",)


def load_trace(path: str | Path) -> TraceFile:
    """A JSONL trace (or ``FILE.partial`` when only that exists). A last line cut mid-record
    (a killed run) is left out and flagged; any other bad line is an InputError at that
    line."""
    file, notes = _which(Path(path))
    text = read_text(file, InputError, "trace")
    lines = text.split("\n")
    tail = lines.pop()  # "" when the text ends with a newline
    records: list[dict[str, Any]] = []
    cut = False
    for n, line in enumerate([*lines, tail], 1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except json.JSONDecodeError as exc:
            if n == len(lines) + 1:  # no newline after it: the write was cut
                cut = True
                break
            raise InputError(f"not a JSON trace line: {exc.msg}", file=str(file), line=n,
                             column=exc.colno) from None
        except RecursionError:  # nested past Python's limit: no trace record is
            raise InputError("not a planexec trace record (nested too deep)",
                             file=str(file), line=n, column=1) from None
        if not isinstance(record, dict) or "kind" not in record:
            raise InputError("not a planexec trace record (no 'kind')", file=str(file),
                             line=n, column=1)
        records.append(record)
    return TraceFile(file, records, cut, notes)


def read_trace(path: str | Path) -> Iterator[dict[str, Any]]:
    """The whole records of a JSONL trace file (see :func:`load_trace`)."""
    yield from load_trace(path).records
