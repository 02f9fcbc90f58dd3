"""STACK (thesis 5.4) end to end on the DART simulator: the real plan, judged by the
evaluator against truth (the robot's side never sees it)."""

from __future__ import annotations

import math
import time
from pathlib import Path

import pytest
from task_runs import (
    DATA,
    DEFAULT,
    arm_and_hand_commands,
    bench_scene,
    judged,
    rig_for,
    skills_called,
    skills_in,
    two_cubes,
)

from planexec.units import INCH

TOL = 0.1 * INCH


def within(err: tuple[float, float] | None, tol: float = TOL) -> bool:
    return err is not None and abs(err[0]) < tol and abs(err[1]) < tol


def test_stack_on_the_default_scene_in_well_under_ten_seconds() -> None:
    wall = time.perf_counter()
    run, rig = judged("stack", DEFAULT, seed=0)
    wall = time.perf_counter() - wall
    v = run.verdict
    assert str(v.outcome) == "a", v.reason
    assert within(v.check.error)
    assert wall < 10.0
    world = rig.world
    a, b = world.object("A"), world.object("B")
    # PUTDOWN: WM9 of B, WM10 of A; the visual check made A stable (rule II) to release it
    assert (b.supports, a.support, a.stable, world.held) == ("A", "B", True, None)
    assert a.ctc_status == "fresh" and b.ctc_status == "fresh"
    called = [s for _, s in skills_called(run)]
    grip = called.index("GRIP")
    # 5.4 b before the carry (c); FIND_HAND over B (rule III) before PUTDOWN (d)
    assert called[grip + 1:grip + 5] == ["LOCATE_TOP_EDGES", "MOVETO", "FIND_HAND", "PUTDOWN"]
    # after the release, with the hand away and the focus checked again, the stack is
    # checked once more
    assert called[-5:] == ["LIFT", "MOVETO", "FOCUS_CHECK", "LOCATE_TOP_EDGES", "STACK_ERROR"]
    assert run.report.saved["final"].max_abs < TOL
    assert run.data["loops"]["STACK/feedback"] <= 3


@pytest.mark.parametrize(("a", "b"), [
    (("-4 in", "3 in", "25 deg"), ("3 in", "-2 in", "-35 deg")),
    (("2 in", "-3 in", "-15 deg"), ("-2.5 in", "4 in", "40 deg")),
], ids=["A-back-left-B-front-right", "A-front-right-B-back-left"])
def test_stack_other_positions_and_yaws(a: tuple[str, str, str],
                                        b: tuple[str, str, str]) -> None:
    run, _ = judged("stack", two_cubes(a, b), seed=2)
    assert str(run.verdict.outcome) == "a", run.verdict.reason
    assert within(run.verdict.check.error)


def test_stack_at_the_users_offsets() -> None:
    """5.4: the corner offsets perpendicular to the bottom cube's MVVF and SVVF."""
    run, _ = judged("stack", DEFAULT, seed=1, offset_x="0.3 in", offset_y="0.05 in")
    assert str(run.verdict.outcome) == "a", run.verdict.reason
    assert run.verdict.goal.offset == pytest.approx((0.3 * INCH, 0.05 * INCH))
    assert within(run.verdict.check.error)


@pytest.mark.parametrize("distance", ["0.6 in", "2.0 in"])
def test_a_bumped_bottom_cube_is_located_again_or_the_run_fails_knowingly(
        distance: str) -> None:
    """6.4: the bottom cube moves when the top one is set on it; LOCATE_CUBE finds it
    again each time, so the stack is corrected to where B now is -- never (e)."""
    faults = {"faults": [{"kind": "cube_bump", "distance": distance}]}
    run, rig = judged("stack", DEFAULT, seed=0, faults=faults)
    assert [f["kind"] for f in rig.simulator.faults_injected] == ["cube_bump"]
    outcome = str(run.verdict.outcome)
    assert outcome != "e", run.verdict.reason
    b = rig.simulator.truth.cube_poses()["B"].centre
    bumped = math.hypot(b[0] - 1.5 * INCH, b[1])           # default.yaml: B at (1.5, 0) in
    if outcome == "a":
        # the error is judged against where B truly is now: it was found there again
        assert bumped > 0.1 * INCH and within(run.verdict.check.error)
        assert "STACK/feedback/recheck" in [p for p, _ in skills_called(run)]
    else:
        assert outcome in ("b", "d") and run.data["status"] != "succeeded"
    if distance == "0.6 in":  # the kick slides B about 0.2 in on the rubber pad
        assert outcome == "a", run.verdict.reason


@pytest.mark.parametrize(("params", "words"), [
    ({"bottom": "Q"}, "no object 'Q'"),
    ({"bottom": "A"}, "on itself"),
    ({"offset_x": "1.2 in"}, "stands only between"),
], ids=["unknown-bottom", "on-itself", "would-fall"])
def test_impossible_stacks_are_refused_before_the_arm_moves(params: dict[str, str],
                                                           words: str) -> None:
    run, _ = judged("stack", DEFAULT, seed=0, **params)
    root = run.report.chain[0]
    assert root["code"] == "rejected" and words in root["message"]
    assert [s for _, s in skills_called(run)] == ["CHECK_TASK"]
    assert arm_and_hand_commands(run) == []
    assert str(run.verdict.outcome) != "e"


LOOK_TWICE = """
plan: LOOK_TWICE
steps:
  - {id: top, skill: LOCATE_TOP_EDGES, args: {object: B}, save: top}
  - {id: bottom, skill: LOCATE_CUBE, args: {object: B}, save: bottom}
"""


def test_measurements_at_two_heights_agree_despite_a_drifted_camera(tmp_path: Path) -> None:
    """With 20 raster units of pot drift (worst_case.yaml) the bottom cube located by its
    top edges (5.4 b, on its top plane) and by its bottom corner (LOCATE_CUBE, on the
    table) is found at the same place: the stack's required corner and the re-check
    after PUTDOWN compare, so a bump shows as a move and nothing else does."""
    from planexec.plan import load_plan
    from planexec.trial import run_judged

    rig = rig_for(DATA / "scenes" / "worst_case.yaml", seed=0)
    plan_file = tmp_path / "look_twice.yaml"
    plan_file.write_text(LOOK_TWICE, encoding="utf-8")
    run = run_judged(load_plan(plan_file), rig, seed=0)
    assert run.data["status"] == "succeeded"
    top, bottom = run.report.saved["top"], run.report.saved["bottom"]
    assert math.hypot(top.x - bottom.x, top.y - bottom.y) < 0.03 * INCH
    assert bottom.moved < 0.03 * INCH
    # and both are the robot's camera frame, not truth: the drift puts them far off it
    true_b = rig.simulator.truth.cube_poses()["B"].centre
    assert math.hypot(top.x - true_b[0], top.y - true_b[1]) > 0.1 * INCH


def test_a_stack_the_final_check_finds_off_is_grasped_and_stacked_again() -> None:
    """Envelope family seed 63 (tune range): the loop's measure, the held cube's corner
    half hidden by the fingers, said within; the free top edges after the release said
    not (0.073 in, over the check's 0.066 in): RESTACK re-grasps A on B, corrects by the
    free edges' error, and checks again until the check passes -- truly within. (Bench
    seed 1021 did this until the corner-finder read each edge of a three-face junction
    between its own faces, docs/envelope.md item 22; its loop is now right the first
    time.)"""
    from planexec.exec import MemorySink
    from planexec.session import run_trial

    sink = MemorySink()
    trial = run_trial("stack", family="envelope", seed=63, sinks=[sink])
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
    assert within(trial.judged.verdict.check.error)
    paths = [p for p, _ in skills_in(sink.records)]
    assert "STACK/final/RESTACK/grasp/GRASP/grip" in paths
    assert paths[-1] == "STACK/final"
    assert trial.rig.world.held is None and trial.rig.world.object("A").support == "B"


def test_a_bottom_cube_hidden_by_the_arm_is_looked_at_with_the_hand_parked() -> None:
    """Bench seed 1034: A stands in front of B, so after the grasp the arm reaching over
    A from behind hides B's top edges; the held cube is parked out of the camera's way
    and B located there, instead of failing. (A also stands by B's vertical edge in the
    image before the grasp, so since docs/envelope.md item 15 the hand is parked for the
    height shift first, SHIFT_PARKED, and B is located there; else RELOCATE parks it.)"""
    run, _ = judged("stack", bench_scene(1034), seed=1034)
    assert str(run.verdict.outcome) == "a", run.verdict.reason
    paths = [p for p, _ in skills_called(run)]
    parked = [p for p in ("STACK/shift_parked/SHIFT_PARKED/away",
                          "STACK/bottom_edges/RELOCATE/away") if p in paths]
    assert parked
    assert paths.index(parked[0]) < paths.index("STACK/carry")


def test_a_held_corner_never_found_is_released_when_the_hand_says_it_stands() -> None:
    """Envelope family seed 53 (tune range): the held cube's corner is not found in three
    looks, so the loop cannot measure; STAND_CHECK puts its centre from the hand inside
    B's top face (rule II), it is released, and the free top edges judge the stack (here
    they restack it once). Bench seed 1098 did this until the height shift was measured
    with the hand away (docs/envelope.md item 12)."""
    from planexec.exec import MemorySink
    from planexec.session import run_trial

    sink = MemorySink()
    trial = run_trial("stack", family="envelope", seed=53, sinks=[sink])
    called = skills_in(sink.records)
    stands = [i for i, (p, s) in enumerate(called) if s == "STANDS"]
    release = [i for i, (p, s) in enumerate(called) if p == "STACK/release"]
    assert stands and release and stands[0] < release[0]
    finals = [i for i, (p, s) in enumerate(called) if p == "STACK/final"]
    assert finals and finals[0] > release[0]  # the free top edges judged the stack
    # the landing was gross (0.16 in): RESTACK's grasp of it now fails, a knowing failure
    # (since docs/envelope.md item 20; before, the restack brought it within)
    assert trial.data["outcome"] != "e", trial.data.get("outcome_reason")
