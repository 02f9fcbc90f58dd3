"""The run's height shift measured with the hand away, from one vertical edge
(HEIGHT_SHIFT, docs/envelope.md item 12): STACK's final check compares a point at the top
cube's top with one on the table, so a shift measured wrong moves the check by nearly
twice as much."""

from __future__ import annotations

import pytest

from planexec.exec import MemorySink
from planexec.session import run_trial


@pytest.fixture(scope="module")
def placement_14():
    # placement family seed 14 (tune range). Once A is held, the hand and A stand out of
    # focus in front of B in the camera's view, over B's bottom corner: the shift from
    # B's corners then read 0.030 in over B where the camera model's is 0.001 in, and the
    # final check believed the stack 0.062 in farther along y than it stood
    sink = MemorySink()
    return run_trial("stack", family="placement", seed=14, sinks=[sink]), sink.records


def test_the_check_believes_what_stands_when_the_shift_is_measured_with_the_hand_away(
        placement_14):
    trial, _ = placement_14
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
    believed = trial.data["believed_error_in"]
    true = trial.data["truth"]["final_error_in"]
    assert abs(believed[1] - true[1]) < 0.03
    assert abs(believed[0] - true[0]) < 0.03


def test_the_vertical_edge_shift_stands(placement_14):
    _, records = placement_14
    learnt = [r for r in records if r.get("kind") == "run_state"
              and r.get("field") == "height_shift"]
    assert learnt and learnt[-1]["value"]["source"] == "vertical_edge"
    shifts = {r["step"].rsplit("/", 1)[-1]: r for r in records
              if r.get("kind") == "measurement" and r.get("what") == "height_shift"}
    assert shifts["shift"]["learnt"] is True
    assert len(shifts["shift"]["looks"]) == 3
    # the top-edge measurement after the grasp (the hand in view) does not replace it
    assert shifts["bottom_edges"]["learnt"] is False
    assert abs(shifts["shift"]["over_cube_in"][1]) < abs(shifts["bottom_edges"]["over_cube_in"][1])


def test_no_shift_is_measured_where_another_cube_meets_the_edge_in_the_image():
    # big-on-small family seed 16 (tune range): the big cube B stands in front of the
    # small one, A, its top face touching A's bottom corner in the image. The shift from
    # A's vertical edge took B's edge for the bottom end in all three looks (0.044 in over
    # A off) and the stack ended (e), 0.103 in off where the check believed 0.023 in
    sink = MemorySink()
    trial = run_trial("stack", family="big_on_small", seed=16, sinks=[sink])
    assert trial.data["outcome"] != "e", trial.data.get("outcome_reason")
    shift = next(r for r in sink.records if r.get("kind") == "measurement"
                 and r.get("what") == "height_shift" and r["step"].endswith("/shift"))
    assert shift["learnt"] is False and "B" in shift["crowded_by"]
