"""STACK's final check seen shallowly (docs/envelope.md item 11): a head-angle error moves
the top cube's top corner against the bottom cube's corner on the table along the line of
sight by the height over the depression's sine squared, so a far stack must pass wherever
that growth may put it, or fail knowingly."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planexec.session import run_trial
from planexec.skills.placement import SIGHT_REFERENCE, sight_extra
from planexec.units import INCH


class _Lens:
    """A view whose lens centre is at ``at`` (what sight_extra asks of a view)."""

    def __init__(self, at: tuple[float, float, float]) -> None:
        self.at = at


@pytest.fixture
def lens_at(monkeypatch):
    import planexec.skills.placement as placement

    monkeypatch.setattr(placement, "camera_position", lambda view: view.at)
    return _Lens


def test_the_allowance_is_nothing_at_the_reference_and_grows_as_the_sine_squared(lens_at):
    margin = 0.034 * INCH
    top = np.array([0.0, 0.0, 0.0])
    # the lens right where the depression's sine is the reference: no allowance
    d = 30 * INCH
    at_reference = lens_at((0.0, -d * math.sqrt(1 - SIGHT_REFERENCE ** 2),
                            d * SIGHT_REFERENCE))
    assert sight_extra(at_reference, top, margin) == pytest.approx(0.0, abs=1e-12)
    # steeper (a near stack): still none
    steep = lens_at((0.0, -10 * INCH, 17 * INCH))
    assert sight_extra(steep, top, margin) == 0.0
    # half the sine: (2 ** 2 - 1) margins more
    sin = SIGHT_REFERENCE / 2
    shallow = lens_at((0.0, -d * math.sqrt(1 - sin ** 2), d * sin))
    assert sight_extra(shallow, top, margin) == pytest.approx(3 * margin)
    # no margin asked for: no allowance
    assert sight_extra(shallow, top, 0.0) == 0.0


def test_a_far_stack_is_corrected_until_the_check_is_sure_or_fails_knowingly():
    # envelope family seed 27 (tune range): B with a face seen edge-on, far from the
    # lens, tilt pot scale drift. The believed camera model puts A's top 0.11 in farther
    # along the line of sight than B's bottom; the run's height shift took out 0.02 in
    # of it, and the final check believed 0.04 in where the truth was 0.12 in: (e). Seen
    # that shallowly the check's error may exceed its margin: the stack is corrected
    # (RESTACK) until it passes wherever the line of sight may put it, or fails knowingly
    from planexec.exec import MemorySink

    sink = MemorySink()
    trial = run_trial("stack", family="envelope", seed=27, sinks=[sink])
    assert trial.data["outcome"] != "e", trial.data.get("outcome_reason")
    checks = [r for r in sink.records if r.get("kind") == "measurement"
              and str(r.get("what")).startswith("stack error")]
    assert checks and checks[0]["sight_extra"] > 0.0  # seen shallowly: an allowance
    if trial.data["outcome"] == "a":
        assert max(abs(e) for e in trial.data["truth"]["final_error_in"]) < 0.1


def test_the_checks_own_error_along_the_line_of_sight_is_allowed_for_at_every_depression(
        lens_at):
    margin, error = 0.034 * INCH, 0.05 * INCH
    top = np.array([0.0, 0.0, 0.0])
    d = 30 * INCH
    at_reference = lens_at((0.0, -d * math.sqrt(1 - SIGHT_REFERENCE ** 2),
                            d * SIGHT_REFERENCE))
    # at the reference depression: what the margin does not cover
    assert sight_extra(at_reference, top, margin, error) == pytest.approx(error - margin)
    sin = SIGHT_REFERENCE / 2
    shallow = lens_at((0.0, -d * math.sqrt(1 - sin ** 2), d * sin))
    assert sight_extra(shallow, top, margin, error) == pytest.approx(4 * error - margin)
    # an error the margin covers changes nothing
    assert sight_extra(shallow, top, margin, margin / 2) == pytest.approx(3 * margin)


def test_a_stack_the_check_cannot_be_sure_of_along_the_line_of_sight_is_corrected():
    # envelope family seed 65 (tune range): the final check believed 0.060 in, under its
    # 0.066 in threshold, but the check's own error along the line of sight, seen this
    # shallowly, may put it at 0.096 in (docs/tuning.md, "The final check's own error
    # along the line of sight"): it cannot be sure of the stack. RESTACK corrects it, and
    # it ends inside the goal, the check passing wherever that error may put it. (Light
    # seed 40 did this until the corner-finder read each edge of a three-face junction
    # between its own faces, docs/envelope.md item 22.)
    from planexec.exec import MemorySink

    sink = MemorySink()
    trial = run_trial("stack", family="envelope", seed=65, sinks=[sink])
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
    checks = [r for r in sink.records if r.get("kind") == "measurement"
              and str(r.get("what")).startswith("stack error")]
    threshold = 0.1 - 0.75 * 0.045  # STACK's final check, in inches
    assert checks[0]["max_abs"] < threshold * INCH < checks[0]["worst_max_abs"]
    assert len(checks) >= 2 and checks[-1]["worst_max_abs"] < threshold * INCH
    assert max(abs(e) for e in trial.data["truth"]["final_error_in"]) < 0.1
