"""STACK's final check and the height shift it shares with the feedback loop
(docs/envelope.md item 15): where the run's shift is the weaker top-edge one, the check
allows for its error; a shift whose looks stray is not learnt; a shift the top cube kept
from being measured before the grasp is measured with the top cube held and parked."""

from __future__ import annotations

import numpy as np
import pytest
from eye_doubles import TRUE_CAMERA

from planexec.exec import MemorySink
from planexec.geometry.camera import centre_angles, foc_for_range
from planexec.perception.predict import View
from planexec.session import run_trial
from planexec.skills.height_shift import looks_agree
from planexec.skills.placement import TOP_EDGE_SHIFT_ERROR, shift_doubt
from planexec.skills.run_state import HeightShift
from planexec.units import INCH

CUBE = 1.5 * INCH


def test_the_check_allows_for_what_the_tilt_evidence_leaves_unknown():
    # a 1.25 in cube's top on a 1.5 in cube, far across the table from the camera
    top = np.array([0.0, 12 * INCH, 2.75 * INCH])
    pan, tilt, w = centre_angles(TRUE_CAMERA, (0.0, 12 * INCH, 1.4 * INCH))
    far = View(TRUE_CAMERA, pan, tilt, foc_for_range(TRUE_CAMERA.focal_length, w))
    unknown = shift_doubt(None, far, top, 0.0)
    weak = shift_doubt(HeightShift(x=0.0, y=0.0, tilt_sum=0.0, tilt_info=0.005 ** -2),
                       far, top, 0.0)
    strong = shift_doubt(HeightShift(x=0.0, y=0.0, source="vertical_edge", tilt_sum=0.0,
                                     tilt_info=0.001 ** -2), far, top, 0.0)
    assert unknown > weak > strong > 0.0
    assert strong < 0.01 * INCH < 0.04 * INCH < unknown
    # a shift per height without tilt evidence (a file written before it was pooled)
    height = 2.75 * INCH
    edge = HeightShift(x=0.0, y=0.01, source="vertical_edge")
    top_edges = HeightShift(x=0.0, y=0.01, source="top_edges")
    assert shift_doubt(edge, far, top, 0.0) == 0.0
    assert shift_doubt(top_edges, far, top, 0.0) == pytest.approx(TOP_EDGE_SHIFT_ERROR * height)
    assert shift_doubt(top_edges, far, top, 2 * height) == 0.0


def test_two_looks_that_agree_by_chance_are_not_learnt_when_the_third_strays():
    def per_height(*inches: float) -> list[float]:
        return [v * INCH / CUBE for v in inches]

    # under a pot drift of the focus: the median 0.059 in has a look 0.016 in from it, but
    # the first look is 0.077 in from the last (the camera model's was 0.003 in)
    assert not looks_agree(per_height(-0.002, 0.075, 0.059), CUBE)
    assert looks_agree(per_height(0.021, -0.006, 0.006), CUBE)  # 0.027 in across
    assert not looks_agree(per_height(0.02), CUBE)  # one look is not yet sure


def test_a_pot_drift_of_the_focus_does_not_end_in_a_claimed_success():
    # envelope family seed 100 (tune range) with the focus pot drifting from the first
    # reading: HEIGHT_SHIFT finds both ends once, the top-edge shifts stand (-0.040 and
    # +0.032 in over B), and the check, which shared the second, believed 0.048 in where
    # the stack stood 0.130 in off: (e) before
    trial = run_trial("stack", family="envelope", seed=100, faults={"faults": [
        {"kind": "pot_drift", "command": "read_pots", "focus": "0.005 in"}]})
    assert trial.data["outcome"] != "e", trial.data.get("outcome_reason")


def test_the_shift_is_measured_with_the_top_cube_away_when_it_stood_by_the_edge():
    # errors family seed 26 (tune range): before the grasp A's image comes 11.6 raster
    # units from B's vertical edge, so nothing was measured and the top-edge shift stood
    sink = MemorySink()
    trial = run_trial("stack", family="errors", seed=26, sinks=[sink])
    shifts = [r for r in sink.records if r.get("kind") == "measurement"
              and r.get("what") == "height_shift" and ("looks" in r or "crowded_by" in r)]
    assert "A" in shifts[0]["crowded_by"]
    parked = [r for r in shifts if "SHIFT_PARKED" in r["step"]]
    assert parked and parked[0]["learnt"] is True
    learnt = [r for r in sink.records if r.get("kind") == "run_state"
              and r.get("field") == "height_shift"]
    assert learnt[-1]["value"]["source"] == "vertical_edge"
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")


def test_the_shift_is_measured_on_the_top_cube_when_the_bottom_cubes_edge_gives_none():
    # envelope family seed 41 (tune range): the top end of B's vertical edge is not found
    # in three looks, so only the weaker top-edge shift stood (and, allowed for, the
    # final check could not pass the stack); A stands alone on the table before the grasp
    sink = MemorySink()
    trial = run_trial("stack", family="envelope", seed=41, sinks=[sink])
    learnt = [r for r in sink.records if r.get("kind") == "run_state"
              and r.get("field") == "height_shift"]
    assert learnt[-1]["value"]["source"] == "vertical_edge"
    assert learnt[-1]["step"] == "STACK/top_shift"
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")


def test_a_shift_measured_near_the_camera_does_not_misplace_a_stack_far_from_it():
    # placement seed 80036, (e) on the report range after items 17-19: the tilt pot 15.8
    # mrad off, the bottom cube's own shift not learnt (one look), the top cube's learnt
    # near the camera (+0.011 in over it) served the stack far from it, where the tilt
    # moves a top corner the other way (-0.037 in over the bottom cube): the check
    # believed 0.011 in where the stack stood 0.121 in off. Pooled as the angle, and the
    # check allowing for what the evidence leaves unknown, and the bottom cube's shift
    # measured again when its first looks do not agree:
    sink = MemorySink()
    trial = run_trial("stack", family="placement", seed=80036, sinks=[sink])
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
    shifts = [r["learnt"] for r in sink.records if r.get("kind") == "measurement"
              and r.get("what") == "height_shift" and r.get("step") == "STACK/shift"]
    assert shifts == [False, True]
    believed = trial.data["believed_error_in"]
    true = trial.data["truth"]["final_error_in"]
    assert max(abs(b - t) for b, t in zip(believed, true, strict=True)) < 0.03
