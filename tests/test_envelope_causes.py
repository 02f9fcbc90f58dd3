"""Causes found scouting the envelope (docs/envelope.md, "Findings"), each shown on the
simulator: the drawn scene where it showed, and what the fix changes."""

from __future__ import annotations

import math

from planexec.session import run_trial


def test_a_place_in_front_of_a_cube_outside_its_clearance_is_free():
    # default family seed 9: the free place is 3.3 in in front of B, outside rule V's
    # clearance; CHECK_EMPTY's windows saw B's top edges imaged onto the table there and
    # refused the place. The evaluator called that (b) ("a cube lies where the eye saw
    # something"); it is now (c) by the evaluator (tests/test_evaluator.py) and, with
    # CHECK_EMPTY passing over windows that show a known cube outside the clearance, (a)
    trial = run_trial("place", family="default", seed=9)
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")


def test_a_place_near_the_camera_finds_the_hand_mark_higher_up():
    # placement family seed 4: the place is 24.5 in from the lens, seen steeply; the
    # hand-mark's lower corners are lost among the held cube's edges over the place and
    # again with the cube set down. Before: (c) at PLACE/corrections (no route there,
    # where STACK had one); now the mark is found 1 in higher both times (LOOK_HIGHER
    # before PUTDOWN, LOOK_ABOVE in the loop, which sets the cube down again), or over
    # the place with the hand turned to the camera (LOOK_FACING)
    from planexec.exec import MemorySink

    sink = MemorySink()
    trial = run_trial("place", family="placement", seed=4, sinks=[sink])
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
    recovered = {r.get("plan") for r in sink.records if r.get("kind") == "recover"}
    assert recovered & {"look_higher", "look_above", "LOOK_HIGHER", "LOOK_ABOVE",
                         "LOOK_FACING"}, recovered


def test_a_towers_second_storey_keeps_its_bottom_located_by_its_free_top_edges():
    # tower family seed 0: in the second STACK (C on A, A standing on B) the feedback
    # loop re-located A by its bottom corner, which stands on B's top: B's own top
    # corner was found instead, 0.17-0.22 in off, and C was stacked 0.22 in off A while
    # every check agreed with that wrong A: (e). Now a bottom cube on a cube keeps the
    # location its free top edges gave (located before C hid them), and RESTACK's GRASP
    # does not re-locate C by its bottom corner on A's top either (A's top corner was found
    # for it, 9 raster units off: the restack overshot, 0.05 in measured, 0.165 in after)
    trial = run_trial("tower", family="tower", seed=0)
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
    assert max(abs(e) for e in trial.data["truth"]["final_error_in"]) < 0.1


def test_a_stacks_final_check_measures_both_cubes_in_one_view_under_camera_drift():
    # errors family seed 19 (pan and focus pot drift): STACK_ERROR compared the top cube's
    # top-edge intersection with the bottom cube's corner located on the table in another
    # view. The top edge of the face turned away runs nearly along the vertical edge in the
    # image, so the intersection slid 3-5 raster units across the line of sight: the check
    # believed 0.045 in where the truth was 0.102 in, (e). Now both cubes' near corners are
    # measured in one view from their vertical edges, and the check agrees with the truth
    trial = run_trial("stack", family="errors", seed=19)
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
    truth = trial.data["truth"]["final_error_in"]
    believed = trial.data["believed_error_in"]
    assert max(abs(e) for e in truth) < 0.1
    assert max(abs(b - t) for b, t in zip(believed, truth, strict=True)) < 0.05, \
        (believed, truth)


def test_a_far_held_cube_is_not_corrected_by_a_corner_beyond_the_carry_error():
    # placement family STACK seeds 6 and 18 (A held 38-40 in from the lens): the regular
    # search found none of A's corners and the wide search (3 windows, 1.7 in at that
    # range) took a corner 20-30 raster units from the prediction, another cube's or
    # noise: the corrections carried A 1.1-1.7 in off B, (c). Now the wide search takes
    # a corner only within the carry's error on the table (0.5 in, about 17 units there):
    # the loop fails to measure, the hand says A stands, and the check after the release
    # judges the stack
    from planexec.exec import MemorySink

    for seed in (6, 18):
        sink = MemorySink()
        trial = run_trial("stack", family="placement", seed=seed, sinks=[sink])
        assert trial.data["outcome"] == "a", (seed, trial.data.get("outcome_reason"))
        assert max(abs(e) for e in trial.data["truth"]["final_error_in"]) < 0.1
        for r in sink.records:
            if (r.get("kind") == "measurement" and r.get("step", "").endswith("/measure")
                    and r.get("found") is not None):
                off = math.dist(r["predicted"], r["found"])
                assert off < 18, (seed, r["what"], r["predicted"], r["found"])


def test_a_far_cubes_short_top_edge_is_found_and_the_misjudged_stack_restacked():
    # placement family STACK seed 0 (A on B 36 in from the lens): the top edge of A's face
    # 2 is 25 raster units long, so the regular window on its midpoint held both its ends
    # (three regions: the two faces and the table behind) and the finder followed the
    # corners there, never the edge: the check after the release was never made, and the
    # run ended (d) with A 0.11 in off. Now a window inside the edge's ends is tried too:
    # the check is made (it saw A 0.109 in off and RESTACK corrected it; since the height
    # shift is measured with the hand away, docs/envelope.md item 12, the loop already
    # leaves A within and the check says so)
    from planexec.exec import MemorySink

    sink = MemorySink()
    trial = run_trial("stack", family="placement", seed=0, sinks=[sink])
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
    assert max(abs(e) for e in trial.data["truth"]["final_error_in"]) < 0.1
    verified = [r for r in sink.records if r.get("kind") == "step_end"
                and r.get("step") == "STACK/verify"]
    assert verified and verified[-1]["outcome"] == "ok"
    assert trial.data["measured_by"] == "STACK/final"


def test_a_restacked_cube_is_not_corrected_the_wrong_way_by_its_held_corner():
    # envelope family seed 60 (tune range, docs/envelope.md item 22): RESTACK's free-edge
    # correction landed A within 0.07 in; its check with the hand then found A's near top
    # vertex, where the bright top face meets two side faces of different shades, 2.3-3.4
    # raster units high (both edges read between one pair of levels) and moved A 0.15 in
    # the wrong way, three times: (d), 0.19 in off. Each edge read between its own
    # faces' levels, the stack ends within the goal
    trial = run_trial("stack", family="envelope", seed=60)
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
    assert max(abs(e) for e in trial.data["truth"]["final_error_in"]) < 0.1
