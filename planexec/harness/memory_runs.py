"""Runs that share a ``--world-state`` file (thesis 5.1.5): a plan on a fresh simulator,
then again on another fresh one of the same scene from what the first saved, each read
back from its trace (tests/test_memory.py, bench/memory.py). A run here is what
``planexec run PLAN --scene S --seed N --world-state FILE --trace T`` does
(planexec.session.run_trial, then planexec.memory.save)."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from planexec.bundled import DATA
from planexec.harness.scenes import memory_scene
from planexec.units import INCH

GRASP_RELEASE = """\
plan: GRASP_RELEASE
doc: Grasp a cube with visual feedback (5.2), release it where it is, move away.
params:
  cube: {type: object, default: A}
steps:
  - plan: grasp
    args: {cube: "${cube}"}
  - {id: release, skill: UNGRASP, args: {opening: "2.4 in"}}   # WM8 := h.t.c. (5.1.5 a)
  - {id: away, skill: MOVETO, args: {x: "0 in", y: "10 in", z: "6 in"}}
"""
"""The memory plan: after a grasp and a release the h.t.c. is stored with the cube."""


@dataclass(frozen=True)
class RunStats:
    """What one ``planexec run`` did, read from its trace."""

    exit_code: int
    loops_by: dict[str, int]
    """Iterations of each feedback loop, by the loop step's path (as ``--report`` counts)."""
    errors_by: dict[str, tuple[float, ...]]
    """Measured errors (max |dx|, |dy|, |dz|, inches) in order, by the measuring step."""
    corrections: int
    """Correcting moves made from a measured error (CORRECT with a horizontal part): each
    one is a measure-and-correct cycle of the visual feedback, in a loop or not."""
    skill_calls: int
    recoveries: int
    """Recovery plans run (e.g. FIND_CORRECTIONS for rule III)."""
    approach: tuple[float, float]
    """Table x, y of the first MOVETO (over the cube: its h.t.c. if known, else c.t.c.)."""

    @property
    def loops(self) -> int:
        """Feedback-loop iterations, all loops together."""
        return sum(self.loops_by.values())

    def loops_of(self, suffix: str) -> int:
        """Iterations of the loops whose path ends with ``suffix`` (e.g. "STACK/feedback")."""
        return sum(n for k, n in self.loops_by.items() if k.endswith(suffix))

    def first_error(self, suffix: str = "") -> float:
        """The first error measured by a step whose path ends with ``suffix``, inches."""
        for k, errs in self.errors_by.items():
            if k.endswith(suffix) and errs:
                return errs[0]
        return float("nan")

    @property
    def first_error_in(self) -> float:
        """The run's first measured error, inches."""
        return self.first_error()


def read_stats(trace: Path, exit_code: int) -> RunStats:
    records = [json.loads(line) for line in trace.read_text(encoding="utf-8").splitlines()]
    loops: dict[str, int] = {}
    errors: dict[str, list[float]] = {}
    for r in records:
        if r["kind"] == "loop":
            loops[r["step"]] = max(loops.get(r["step"], 0), r["iteration"])
        elif (r["kind"] == "saved" and isinstance(r.get("value"), dict)
              and "max_abs" in r["value"]):
            errors.setdefault(r["step"], []).append(r["value"]["max_abs"] / INCH)
    moves = [r for r in records if r["kind"] == "moveto"]
    corrections = sum(1 for r in records if r["kind"] == "step_start"
                      and r.get("skill") == "CORRECT"
                      and any(abs(r["args"].get(k) or 0.0) > 0 for k in ("dx", "dy")))
    end = next(r for r in records if r["kind"] == "run_end")
    return RunStats(exit_code, loops, {k: tuple(v) for k, v in errors.items()}, corrections,
                    end["steps"], sum(r["kind"] == "recover" for r in records),
                    (moves[0]["x"], moves[0]["y"]) if moves else (math.nan, math.nan))


def run_once(plan: Path, scene: Path, seed: int, world_state: Path, trace: Path,
             params: dict[str, Any] | None = None) -> RunStats:
    """One run of ``plan`` on ``scene`` from ``world_state`` (saved again at its end),
    its trace written to ``trace``."""
    from planexec import memory
    from planexec.exec import JsonlSink
    from planexec.session import run_trial

    trace.unlink(missing_ok=True)
    trial = run_trial(plan, scene=scene, seed=seed, params=params, world_state=world_state,
                      sinks=[JsonlSink(trace)])
    learned = trial.judged.run_state
    memory.save(world_state, trial.rig.world, learned.camera,
                height_shift=learned.height_shift)
    return read_stats(trace, trial.judged.report.exit_code)


def two_runs(folder: Path, field_seed: int, seed: int, plan_text: str = GRASP_RELEASE,
             world_state: Path | None = None) -> tuple[RunStats, RunStats]:
    """The plan on a fresh simulator, then again on another fresh one of the same scene
    (another seed: other repeatability noise and scene analysis) from the saved state."""
    folder.mkdir(parents=True, exist_ok=True)
    plan = folder / "plan.yaml"
    plan.write_text(plan_text, encoding="utf-8")
    scene = folder / "scene.yaml"
    scene.write_text(yaml.safe_dump(memory_scene(field_seed)), encoding="utf-8")
    state = world_state or folder / "world.json"
    state.unlink(missing_ok=True)
    first = run_once(plan, scene, seed, state, folder / "first.jsonl")
    second = run_once(plan, scene, seed + 1000, state, folder / "second.jsonl")
    return first, second


STACK = DATA / "plans" / "stack.yaml"


def stack_runs(folder: Path, field_seed: int, seed: int
               ) -> tuple[RunStats, RunStats, RunStats]:
    """5.1.5 a across runs: STACK (A on B) from nothing, and STACK from the state a run
    that grasped and released B saved ("the object to be stacked upon can actually be
    grasped first ... to find its h.t.c."), on fresh simulators of the same scene.
    Returns the lone STACK, the learning run and the STACK after it."""
    folder.mkdir(parents=True, exist_ok=True)
    learn = folder / "grasp_release.yaml"
    learn.write_text(GRASP_RELEASE, encoding="utf-8")
    scene = folder / "scene.yaml"
    scene.write_text(yaml.safe_dump(memory_scene(field_seed)), encoding="utf-8")
    fresh, state = folder / "fresh.json", folder / "world.json"
    fresh.unlink(missing_ok=True)
    state.unlink(missing_ok=True)
    alone = run_once(STACK, scene, seed, fresh, folder / "alone.jsonl")
    learned = run_once(learn, scene, seed + 500, state, folder / "learn.jsonl",
                       {"cube": "B"})
    after = run_once(STACK, scene, seed, state, folder / "after.jsonl")
    return alone, learned, after
