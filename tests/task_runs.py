"""Judged runs of the bundled task plans on simulator scenes (PLACE, STACK, INSERT tests).

The plan runs on the robot's side of the wall; the evaluator and these helpers read
the simulator's truth to score it, as a test may.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from planexec.exec import MemorySink
from planexec.exec.hardware import Rig
from planexec.plan import load_plan
from planexec.session import build_rig
from planexec.trial import JudgedRun, run_judged

DATA = Path(__file__).resolve().parents[1] / "planexec" / "data"
PLANS = DATA / "plans"
DEFAULT = DATA / "scenes" / "default.yaml"


def rig_for(scene: Any, seed: int = 0, faults: Any = None) -> Rig:
    """A fresh simulator on ``scene`` (path or dict) and the robot's starting knowledge."""
    return build_rig(scene, faults=faults, seed=seed)


def judged(plan: str, scene: Any, seed: int = 0, faults: Any = None, *,
           forget: tuple[str, ...] = (), **params: str) -> tuple[JudgedRun, Rig]:
    """Run the bundled ``plan`` (e.g. "stack") with ``-p`` style parameters, judged.
    ``forget``: objects the robot's scene analysis missed (not in its world model)."""
    rig = rig_for(scene, seed, faults)
    if forget:
        with rig.world.transaction("test", "start"):
            for name in forget:
                rig.world.remove_object(name)
    loaded = load_plan(PLANS / f"{plan}.yaml", overrides=params)
    sink = MemorySink()
    run = run_judged(loaded, rig, seed=seed, sinks=[sink])
    run.records = sink.records  # type: ignore[attr-defined]
    return run, rig


def skills_called(run: JudgedRun) -> list[tuple[str, str]]:
    """(step path, skill) of every skill step the run started, in order."""
    return skills_in(run.records)  # type: ignore[attr-defined]


def skills_in(records: list[dict[str, Any]]) -> list[tuple[str, str]]:
    """(step path, skill) of every skill step a trace's ``records`` started, in order."""
    return [(r["step"], r["skill"]) for r in records
            if r.get("kind") == "step_start" and "skill" in r]


MOVES = frozenset({"move_to", "move_incremental", "move_down_until_force", "lift",
                   "open_to", "close_until_touch", "grip"})


def arm_and_hand_commands(run: JudgedRun) -> list[str]:
    """The motion commands sent to the arm and the hand (the trace's hardware records)."""
    return [f"{r['part']}.{r['command']}" for r in run.records  # type: ignore[attr-defined]
            if r.get("kind") == "hardware" and r.get("command") in MOVES]


def two_cubes(a: tuple[str, str, str], b: tuple[str, str, str]) -> dict[str, Any]:
    """The default scene with A and B at (x, y, yaw) given as quantities."""
    from sim_scenes import cube, scene

    return scene(objects=[
        cube("A", "1.25 in", a[0], a[1], yaw=a[2], faces=[0.62, 0.50, 0.70, 0.82, 0.95, 0.30]),
        cube("B", "1.50 in", b[0], b[1], yaw=b[2], faces=[0.58, 0.46, 0.66, 0.76, 0.90, 0.28])])


def bench_scene(seed: int) -> dict[str, Any]:
    """The scene bench/tasks.py draws for ``seed`` (the scene family ``default``: drift up
    to 20 raster units, arm error up to 0.6 in): a test can replay a bench trial."""
    from planexec.families import load_family

    return load_family("default").draw(seed).scene
