"""A cube that slips out of the hand is felt, found again and regrasped (issue 8): on the
simulator where physics decides, on test doubles where the hand's signals do."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from exec_support import kinds, load, run
from task_runs import DEFAULT, judged, skills_called

from planexec.hw.sim.world import yaw_of
from planexec.units import INCH
from planexec.world import InHand, WorldModel


def _failures(records: list[dict]) -> list[tuple[str, str, str]]:
    """(step, code, message) of the failures, the usual rule III ones (the corrections
    of a square not yet known, found before the move) left out."""
    return [(r["step"], r["failure"]["code"], r["failure"]["message"]) for r in records
            if r["kind"] == "failure" and "failure" in r and r["failure"]["code"] != "guard"]


def test_a_slip_during_the_feedback_loops_lift_is_felt_by_lift_and_the_cube_put_back():
    faults = {"faults": [{"kind": "grip_slip", "command": "lift", "at_fraction": 0.5}]}
    result, _ = judged("stack", DEFAULT, seed=0, faults=faults)
    step, code, message = _failures(result.records)[0]  # type: ignore[attr-defined]
    # felt at the lift (the arm's report or LIFT's own grip check), not a surprise at
    # the next PUTDOWN
    assert (step, code) == ("STACK/feedback/lift", "hardware.grip_slipped"), message
    assert any("/RESEAT/" in p for p, _ in skills_called(result))
    assert str(result.verdict.outcome) == "a", result.verdict.reason


def test_a_cube_that_slips_late_in_the_carry_onto_the_bottom_cube_is_grasped_there():
    # it lands on B and the set-down presses on it (6.4, fig. 38 a)
    faults = {"faults": [{"kind": "grip_slip", "command": "move_to", "occurrence": 3,
                          "at_fraction": 0.716}]}
    result, _ = judged("stack", DEFAULT, seed=0, faults=faults)
    codes = [(s, c) for s, c, _m in _failures(result.records)]  # type: ignore[attr-defined]
    assert codes[0] == ("STACK/carry", "hardware.arm_stopped.opposing_force")
    assert "STACK/carry/REGRASP_DROPPED/regrasp/GRASP/grip" in [p for p, _ in
                                                                 skills_called(result)]
    assert str(result.verdict.outcome) == "a", result.verdict.reason


def test_the_default_scene_grip_slip_of_seed_0_ends_a_never_e():
    faults = {"faults": [{"kind": "grip_slip", "at_fraction": 0.5}]}
    result, _ = judged("stack", DEFAULT, seed=0, faults=faults)
    assert [f["kind"] for f in result.data["faults_injected"]] == ["grip_slip"]
    assert str(result.verdict.outcome) == "a", result.verdict.reason


def test_the_truth_gives_the_yaw_of_a_cube_that_rolled_over_in_its_fall():
    c, s = math.cos(math.radians(-13.0)), math.sin(math.radians(-13.0))
    turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    on_side = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])  # y axis up
    on_end = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])   # x axis up
    for rotation in (turn, turn @ on_side, turn @ on_end):
        assert math.degrees(yaw_of(rotation)) == pytest.approx(-13.0)


def _held_on_table() -> WorldModel:
    wm = WorldModel.from_objects([{"name": "A", "size": 1.25 * INCH, "support": "table",
                                   "ctc": {"x": 0.0, "y": 0.0, "z": 0.016},
                                   "ctc_status": "fresh"}])
    with wm.transaction("test", "setup"):
        wm.set_held("A")
        wm.set_firmly_held("A", True)
        wm.set_in_hand("A", InHand())
    return wm


def test_a_putdown_far_below_the_last_one_of_the_same_grip_says_the_cube_is_gone(
        tmp_path: Path):
    # the test arm goes down the whole max_travel each time: the second stop lies 1 in
    # under the first, which the held cube on the same support cannot have made
    plan = load(tmp_path, "plan: T\nsteps:\n  - {id: down, skill: PUTDOWN}\n"
                          "  - {id: again, skill: PUTDOWN}\n")
    wm = _held_on_table()
    report, records, _ = run(plan, wm=wm)
    assert str(report.status) == "failed"
    assert [(s, c) for s, c, _m in _failures(records)] == [("T/again",
                                                            "hardware.grip_slipped")]
    assert wm.held == "A" and not wm.object("A").firmly_held  # WM1 kept, WM12 cleared


def test_a_touch_read_before_the_fingers_moved_is_not_taken_for_the_cubes_face(
        tmp_path: Path):
    # the test hand reports a touch at once, at full opening: a stuck sensor
    plan = load(tmp_path, "plan: T\nsteps:\n  - {id: touch, skill: CLOSE_TOUCH}\n")
    report, records, hw = run(plan)
    assert str(report.status) == "failed"
    assert {c for _s, c, _m in _failures(records)} == {"hardware.touch.stuck"}
    waits = [w["seconds"] for w in kinds(records, "wait")]
    assert waits == [0.5, 1.0, 2.0, 2.0]  # the policy waited for it to come unstuck


class _Hand:
    """A hand whose signals a test sets: the opening (m) and the two touch sensors."""

    def __init__(self, opening: float, touch: tuple[bool, bool]) -> None:
        self.now = (opening, touch)

    def opening(self) -> float:
        return self.now[0]

    def touch_sensors(self) -> tuple[bool, bool]:
        return self.now[1]


@pytest.mark.parametrize("after", [(1.20 * INCH, (True, True)), (1.25 * INCH, (False, False))],
                         ids=["fingers-closed-on-nothing", "both-sensors-let-go"])
def test_lifts_grip_check_feels_a_slip_the_arm_did_not_report(after):
    from types import SimpleNamespace

    from planexec.errors import GripSlipped
    from planexec.skills.manipulation import check_grip

    hand = _Hand(1.25 * INCH, (True, True))
    ctx = SimpleNamespace(hand=hand)
    before = (hand.opening(), hand.touch_sensors())
    check_grip(ctx, "A", before, "LIFT")  # nothing changed: the grip holds
    hand.now = after
    with pytest.raises(GripSlipped, match="A slipped out of the hand during LIFT"):
        check_grip(ctx, "A", before, "LIFT")
