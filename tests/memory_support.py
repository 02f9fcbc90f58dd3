"""Hand-eye coordination memory across runs (thesis 5.1.5), for tests/test_memory.py and
bench/memory.py: the same plan run twice through ``planexec run --world-state FILE`` on
fresh simulators of the same scene (the same arm and camera, "no major change of the
arm and camera hardware", other noise), counting the feedback loops of each run.
"""

from __future__ import annotations

import contextlib
import copy
import io
import json
import math
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import yaml

from planexec.cli import main
from planexec.units import INCH

DEFAULT_SCENE = (Path(__file__).resolve().parents[1] / "planexec" / "data" / "scenes"
                 / "default.yaml")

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


@cache
def _default() -> dict[str, Any]:
    return yaml.safe_load(DEFAULT_SCENE.read_text(encoding="utf-8"))


def memory_scene(field_seed: int, field_max: str = "0.6 in") -> dict[str, Any]:
    """The default scene with a coordination error of up to ``field_max`` (6.4: the most
    visual feedback corrected) whose shape is fixed by ``field_seed``, whatever the
    simulator's seed: the same arm on every run."""
    data = copy.deepcopy(_default())
    data["arm"]["error_field"] = {**data["arm"]["error_field"], "max": field_max,
                                  "seed": field_seed}
    return data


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


STACK = Path(__file__).resolve().parents[1] / "planexec" / "data" / "plans" / "stack.yaml"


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
                       ("-p", "cube=B"))
    after = run_once(STACK, scene, seed, state, folder / "after.jsonl")
    return alone, learned, after
