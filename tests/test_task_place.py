"""PLACE (thesis 5.3) end to end on the DART simulator: the real plan, judged by the
evaluator against truth (the robot's side never sees it)."""

from __future__ import annotations

import copy
import math

import pytest
from task_runs import DEFAULT, arm_and_hand_commands, judged, skills_called, two_cubes

from planexec.units import INCH

TOL = 0.1 * INCH


def within(err: tuple[float, float] | None, tol: float = TOL) -> bool:
    return err is not None and abs(err[0]) < tol and abs(err[1]) < tol


def test_place_on_the_default_scene() -> None:
    run, rig = judged("place", DEFAULT, seed=0)
    v = run.verdict
    assert str(v.outcome) == "a", v.reason
    # judged at the place the robot's camera names (4.1.2), the true error is small
    assert within(v.check.error)
    world = rig.world
    a = world.object("A")
    assert world.held is None and a.support == "table" and a.stable
    assert a.ctc_status == "fresh" and a.htc_known           # WM8 stored by UNGRASP
    called = [s for _, s in skills_called(run)]
    # rule V before anything moves; FIND_HAND over the place before PUTDOWN (rule III)
    assert called[:3] == ["CHECK_TASK", "CHECK_EMPTY", "UNGRASP"]
    assert called.index("FIND_HAND", called.index("GRIP")) < called.index("PUTDOWN")
    assert run.data["loops"]["PLACE/feedback"] <= 3


def exact_camera(scene: dict) -> dict:
    """The scene with the robot's camera model exactly the true one (no pot drift)."""
    out = copy.deepcopy(scene)
    out["camera"]["drift"] = {}
    return out


@pytest.mark.parametrize(("a", "at"), [
    (("-3 in", "2 in", "-30 deg"), ("2.5 in", "-4 in")),
    (("-5 in", "-2 in", "35 deg"), ("-1 in", "4.5 in")),
], ids=["yaw-30-to-front", "yaw35-to-back"])
def test_place_other_positions_and_yaws_with_an_exact_camera(a: tuple[str, str, str],
                                                            at: tuple[str, str]) -> None:
    """With a true camera model the absolute true error is under 0.1 in too."""
    scene = exact_camera(two_cubes(a, ("6 in", "0 in", "10 deg")))
    run, rig = judged("place", scene, seed=3, x=at[0], y=at[1])
    assert str(run.verdict.outcome) == "a", run.verdict.reason
    c = rig.simulator.truth.cube_poses()["A"].centre
    x, y = (float(v.split()[0]) * INCH for v in at)
    assert abs(c[0] - x) < TOL and abs(c[1] - y) < TOL


def test_a_slip_during_the_carry_is_found_and_recovered() -> None:
    faults = {"faults": [{"kind": "grip_slip", "command": "move_to", "occurrence": 4,
                          "at_fraction": 0.5}]}
    run, rig = judged("place", DEFAULT, seed=0, faults=faults)
    assert [f["kind"] for f in rig.simulator.faults_injected] == ["grip_slip"]
    assert str(run.verdict.outcome) == "a", run.verdict.reason
    paths = [p for p, _ in skills_called(run)]
    assert "PLACE/carry/REGRASP_DROPPED/find" in paths
    assert any(p.startswith("PLACE/carry/REGRASP_DROPPED/regrasp/GRASP/") for p in paths)
    assert within(run.verdict.check.error)


def test_a_cube_the_robot_does_not_know_at_the_place_stops_it_before_the_arm_moves() -> None:
    """Rule V by the eye (CHECK_EMPTY): B is at the place but not in the world model."""
    run, rig = judged("place", DEFAULT, seed=0, forget=("B",), x="1.5 in", y="0 in")
    assert run.data["status"] == "failed"
    root = run.report.chain[0]
    assert root["code"] == "guard" and root["details"]["rule"] == "V"
    seen = root["details"]["facts"]["seen_at"]  # on the table plane: B's faces lie behind
    assert math.hypot(seen[0] - 1.5 * INCH, seen[1]) < 2.5 * INCH
    assert [s for _, s in skills_called(run)] == ["CHECK_TASK", "CHECK_EMPTY"]
    assert arm_and_hand_commands(run) == []
    assert str(run.verdict.outcome) != "e"


@pytest.mark.parametrize(("params", "words"), [
    ({"cube": "Z"}, "no object 'Z'"),
    ({"x": "25 in"}, "off the table"),
], ids=["unknown-cube", "off-the-table"])
def test_impossible_places_are_refused_before_anything_moves(params: dict[str, str],
                                                            words: str) -> None:
    run, rig = judged("place", DEFAULT, seed=0, **params)
    root = run.report.chain[0]
    assert root["code"] == "rejected" and words in root["message"]
    assert [s for _, s in skills_called(run)] == ["CHECK_TASK"]
    assert arm_and_hand_commands(run) == []
