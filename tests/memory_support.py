"""Runs sharing a ``--world-state`` file for tests/test_memory.py: the runs of
planexec.harness.memory_runs, and one through the command line itself."""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

from planexec.cli import main
from planexec.harness.memory_runs import GRASP_RELEASE, RunStats, read_stats, stack_runs
from planexec.harness.scenes import memory_scene

__all__ = ["GRASP_RELEASE", "RunStats", "memory_scene", "run_once", "stack_runs"]


def run_once(plan: Path, scene: Path, seed: int, world_state: Path, trace: Path,
             extra: tuple[str, ...] = ()) -> RunStats:
    """``planexec run PLAN --scene SCENE --seed SEED --world-state FILE --trace TRACE``."""
    trace.unlink(missing_ok=True)
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out):
        code = main(["run", str(plan), "--scene", str(scene), "--seed", str(seed),
                     "--world-state", str(world_state), "--trace", str(trace), *extra])
    if not trace.exists():
        raise RuntimeError(f"planexec run exited {code} without a trace:\n{out.getvalue()}")
    return read_stats(trace, code)
