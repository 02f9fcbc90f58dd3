"""Where trials run: a local pool of worker processes, or a Ray cluster.

Both take trial jobs and yield ``(job, result)`` as trials finish, in whatever order
they finish; the caller (the process that owns the store) commits each at once. A
trial that runs past its timeout is stopped and comes back as a ``timeout`` row, a
worker that dies as a ``crash`` row: the campaign goes on.

The local pool keeps one worker process per slot (imports paid once per worker), each
started fresh (``spawn``: no state of the parent, no threads of a progress bar);
a worker dies with its parent (Linux: PR_SET_PDEATHSIG), so a killed campaign leaves
no orphan running trials.
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import time
from collections import deque
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from typing import Any, Protocol

from planexec.campaign.spec import TrialJob
from planexec.campaign.worker import Result, failed_row
from planexec.errors import MissingComponentError

log = logging.getLogger(__name__)


class Engine(Protocol):
    def run(self, jobs: Iterable[TrialJob]) -> Iterator[tuple[TrialJob, Result]]: ...

    def close(self) -> None: ...


def default_workers() -> int:
    """The cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


# ------------------------------------------------------------------ local pool


def _die_with_parent() -> None:
    """Ask Linux to SIGKILL this process when its parent dies (no orphan trials)."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


READY = "ready"
"""What a worker sends once its imports are done (its trials' clocks start after)."""
START_FAILURES = 3
"""Worker processes that die while starting, one after another, before a campaign stops."""


def _worker_main(conn: Any, parent: int) -> None:
    """A worker process: run the jobs the parent sends until it sends None."""
    _die_with_parent()
    if os.getppid() != parent:  # the parent died before the line above took effect
        os._exit(0)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    from planexec.campaign.worker import execute, warm_up

    warm_up()
    try:
        conn.send(READY)
        while True:
            job = conn.recv()
            if job is None:
                return
            conn.send(execute(job))
    except (EOFError, OSError):  # the parent is gone
        return


@dataclass
class _Slot:
    proc: Any
    conn: Any
    ready: bool = False
    job: TrialJob | None = None
    started: float = 0.0


class LocalPool:
    """``workers`` processes on this machine."""

    def __init__(self, workers: int | None = None) -> None:
        import multiprocessing as mp

        self.workers = workers or default_workers()
        self._ctx = mp.get_context("spawn")
        self._slots: list[_Slot] = []
        self._start_failures = 0

    def _start(self) -> _Slot:
        parent_end, child_end = self._ctx.Pipe(duplex=True)
        proc = self._ctx.Process(target=_worker_main, args=(child_end, os.getpid()),
                                 daemon=True, name="planexec-trial")
        proc.start()
        child_end.close()
        return _Slot(proc, parent_end)

    def _stop(self, slot: _Slot) -> None:
        if slot.proc.is_alive():
            slot.proc.kill()
        slot.proc.join(5.0)
        slot.conn.close()

    def _replace(self, i: int) -> None:
        self._stop(self._slots[i])
        self._slots[i] = self._start()

    def _death(self, slot: _Slot) -> str:
        slot.proc.join(1.0)
        code = slot.proc.exitcode
        return (f"the worker process was killed by signal {-code}" if code and code < 0
                else f"the worker process exited ({code})")

    def run(self, jobs: Iterable[TrialJob]) -> Iterator[tuple[TrialJob, Result]]:
        from multiprocessing.connection import wait

        pending = deque(jobs)
        while len(self._slots) < min(self.workers, len(pending)):
            self._slots.append(self._start())
        while pending or any(s.job is not None for s in self._slots):
            for i, slot in enumerate(self._slots):
                if slot.ready and slot.job is None and pending:
                    if not slot.proc.is_alive():  # died idle: a fresh one takes the job
                        self._replace(i)
                        continue
                    slot.job, slot.started = pending.popleft(), time.monotonic()
                    slot.conn.send(slot.job)
            watched = [s for s in self._slots if s.job is not None or not s.ready]
            deadlines = [s.started + s.job.timeout for s in watched if s.job is not None]
            timeout = max(0.0, min(deadlines) - time.monotonic()) if deadlines else None
            ready = wait([s.conn for s in watched] + [s.proc.sentinel for s in watched],
                         timeout=timeout)
            for i, slot in enumerate(self._slots):
                if not slot.ready:
                    self._starting(i, slot, ready)
                    continue
                job = slot.job
                if job is None:
                    continue
                wall = time.monotonic() - slot.started
                if slot.conn in ready:
                    try:
                        result = slot.conn.recv()
                    except (EOFError, OSError):
                        result = None
                    if result is not None:
                        slot.job = None
                        yield job, result
                        continue
                if slot.conn in ready or slot.proc.sentinel in ready:
                    why = self._death(slot)
                    self._replace(i)
                    yield job, {"row": failed_row(job, "crash", why, wall), "files": {}}
                elif wall >= job.timeout:
                    log.warning("trial %s ran past its timeout (%.0f s): stopped", job.key,
                                job.timeout)
                    self._replace(i)
                    yield job, {"row": failed_row(job, "timeout", f"no result after "
                                                  f"{job.timeout:g} s (stopped)", wall),
                                "files": {}}

    def _starting(self, i: int, slot: _Slot, ready: list[Any]) -> None:
        """A worker still importing: ready now, or dead (started again, a few times)."""
        if slot.conn in ready:
            try:
                slot.ready = slot.conn.recv() == READY
            except (EOFError, OSError):
                slot.ready = False
            if slot.ready:
                self._start_failures = 0
                return
        elif slot.proc.sentinel not in ready:
            return
        why = self._death(slot)
        self._start_failures += 1
        if self._start_failures >= START_FAILURES:
            raise RuntimeError(f"worker processes die while starting ({why}); "
                               "planexec run of one trial shows why")
        self._replace(i)

    def close(self) -> None:
        for slot in self._slots:
            if slot.job is None and slot.ready and slot.proc.is_alive():
                with contextlib.suppress(OSError):
                    slot.conn.send(None)
        for slot in self._slots:
            slot.proc.join(0.5 if slot.job is None and slot.ready else 0.0)
            self._stop(slot)
        self._slots = []


# ------------------------------------------------------------------ Ray


def _ray() -> Any:
    try:
        import ray
    except ImportError:
        raise MissingComponentError("--engine ray needs Ray: pip install 'planexec[ray]'"
                                    ) from None
    return ray


_warm = False


def _ray_execute(job: TrialJob) -> Result:
    """A trial in a Ray worker (which warms up at its first, as a local worker would)."""
    global _warm
    from planexec.campaign.worker import execute, warm_up

    if not _warm:
        warm_up()
        _warm = True
    return execute(job)


class RayEngine:
    """Trials as Ray tasks (one CPU each) on the cluster at ``address`` (default: a
    local Ray started here, or the one ``ray.init`` already connected to); at most
    ``workers`` (default: the cluster's CPUs) in flight, results as they finish."""

    def __init__(self, workers: int | None = None, address: str | None = None) -> None:
        self._ray = ray = _ray()
        self._started = False
        if not ray.is_initialized():
            from pathlib import Path

            import planexec

            # a local Ray's workers import this planexec, even from a checkout
            here = str(Path(planexec.__file__).resolve().parents[1])
            path = os.pathsep.join(p for p in (here, os.environ.get("PYTHONPATH")) if p)
            ray.init(address=address, include_dashboard=False, log_to_driver=False,
                     logging_level=logging.WARNING,
                     runtime_env={"env_vars": {"PYTHONPATH": path}} if address is None
                     else None)
            self._started = True
        cpus = int(ray.cluster_resources().get("CPU", 1))
        self.workers = workers or max(1, cpus)
        self._task = ray.remote(num_cpus=1, max_retries=0)(_ray_execute)

    def run(self, jobs: Iterable[TrialJob]) -> Iterator[tuple[TrialJob, Result]]:
        ray = self._ray
        pending = deque(jobs)
        flying: dict[Any, tuple[TrialJob, float]] = {}
        while pending or flying:
            while pending and len(flying) < self.workers:
                job = pending.popleft()
                flying[self._task.remote(job)] = (job, time.monotonic())
            now = time.monotonic()
            nearest = min(t + j.timeout for j, t in flying.values())
            done, _ = ray.wait(list(flying), num_returns=1, timeout=max(0.0, nearest - now))
            for ref in done:
                job, started = flying.pop(ref)
                try:
                    yield job, ray.get(ref)
                except Exception as exc:  # the task's worker died, or Ray failed it
                    why = f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"
                    yield job, {"row": failed_row(job, "crash", why,
                                                  time.monotonic() - started), "files": {}}
            now = time.monotonic()
            for ref, (job, started) in list(flying.items()):
                if now - started >= job.timeout:
                    ray.cancel(ref, force=True)
                    flying.pop(ref)
                    yield job, {"row": failed_row(job, "timeout", f"no result after "
                                                  f"{job.timeout:g} s (cancelled)",
                                                  now - started), "files": {}}

    def close(self) -> None:
        if self._started:
            self._ray.shutdown()


def check_engine(kind: str, address: str | None = None) -> None:
    """Refuse, before anything runs, an engine that cannot be had."""
    if kind == "ray":
        _ray()
    elif address is not None:
        raise MissingComponentError("--address is for --engine ray")


def make_engine(kind: str, *, workers: int | None = None, address: str | None = None
                ) -> Engine:
    """The engine ``--engine`` names."""
    check_engine(kind, address)
    if kind == "ray":
        return RayEngine(workers, address)
    return LocalPool(workers)


__all__ = ["Engine", "LocalPool", "RayEngine", "check_engine", "default_workers", "make_engine"]
