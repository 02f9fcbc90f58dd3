"""A focus check from one auto-focus on the hand-mark (thesis 4.5, appendix B).

The camera model sets the magnification from the image distance it believes the focus
pot gives (FOC = FOCLEN0 + FOCLEN * FOCPOT, A.2); a drifted FOCLEN0 errs every view
alike, and nothing else the robot measures shows it. Auto-focus does: with the arm
placing the hand-mark at a known position, the range the model puts in focus at the
pot setting AUTOFOC leaves sharpest should be the range of the mark's corner the arm
and camera models predict. Their difference, beyond what AUTOFOC's repeatability and
the arm's coordination error along the line of sight explain, is the focus drift; the
one measurement refits FOCLEN0 with the believed slope (4.5's fit for short lenses,
from one position).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

from planexec.errors import FeatureNotFound
from planexec.geometry.camera import (
    CameraParams,
    foc_for_range,
    params_depth_of_field,
    range_for_foc,
    range_for_focus_pot,
    to_camera,
)
from planexec.hw.window import Window
from planexec.perception.autofocus import ModuleFocusDrive, autofocus
from planexec.perception.calibration import CALIBRATION_SEARCH, HandMarkRig, fit_offset
from planexec.units import INCH

log = logging.getLogger(__name__)

CHECK_INTERVAL = 2.0 * INCH
"""AUTOFOC's first interval for the check (as focus updating's)."""
CHECK_POINTS = 10
"""Ranges per MEASURE pass of the check's AUTOFOC."""
CHECK_IMPROVEMENTS = 1
"""Narrowing passes of the check's AUTOFOC (rule (d)): one, not 3; the check needs the
range to a fraction of an inch, not the sharpest focus (measured: 0.44 s instead of
0.85 s a check, a spread no wider; docs/tuning.md)."""
DOF_SHARE = 0.5
"""AUTOFOC's spread in the noise bound, in depths of field (measured 0.2-0.3 of one)."""
RANGE_NOISE = 0.6 * INCH
"""How far the hand-mark corner's range may be from its prediction without a focus
drift: the coordination error along the line of sight (at most the envelope's 0.6 in)
and AUTOFOC's repeatability (docs/tuning.md, "Focus check")."""


@dataclass(frozen=True, slots=True)
class FocusCheck:
    """One check: the predicted and the focused range of the hand-mark corner (m)."""

    predicted: float
    """The corner's range from the lens centre, by the arm model and the camera model."""
    focused: float
    """The range the camera model puts in focus at the pot setting AUTOFOC left."""
    uncertainty: float
    """FOCDELTA of the auto-focus."""
    focus_pot: float
    """The focus pot reading at the focus."""
    offset: float
    """FOCLEN0 that makes the model put the predicted range in focus there (m)."""
    old: CameraParams
    """The model the check was made with."""

    @property
    def disagreement(self) -> float:
        """Focused minus predicted range (m): positive when FOCLEN0 is believed short."""
        return self.focused - self.predicted

    def params(self) -> CameraParams:
        """The model with FOCLEN0 refitted from this one measurement."""
        return self.old.model_copy(update={"focus_offset": self.offset})


def check_focus(rig: HandMarkRig, position: tuple[float, float, float], *,
                interval: float = CHECK_INTERVAL, points: int = CHECK_POINTS,
                improvements: int = CHECK_IMPROVEMENTS,
                search: int = CALIBRATION_SEARCH) -> FocusCheck:
    """Place the hand at ``position`` with a hand-mark facing the camera, auto-focus on
    its lower right corner and compare the range in focus with the predicted one
    (4.5 a-c at one position). Raises FeatureNotFound when the corner is not seen and
    FocusFailed when AUTOFOC fails; the camera is left focused on the corner."""
    old = rig.module.params
    obs, _ = rig.look(position, search=search)
    if obs.found is None:
        raise FeatureNotFound("focus check: the hand-mark corner is not in view",
                              reason="corner_not_found", predicted=list(obs.predicted))
    state = rig.module.state
    predicted = float(to_camera(old, obs.point, state.pan, state.tilt)[2])
    x, y = obs.found
    window = Window(x - 2, y - 2, 18, 18)   # the mark's corner and its two edges
    result = autofocus(ModuleFocusDrive(rig.module, rig.camera), window, predicted,
                       interval, points=points,
                       improvements=improvements).raise_if_failed()
    reading = rig.module.state.pots
    pot = reading.focus if reading is not None else rig.camera.read_pots().focus
    focused = range_for_focus_pot(old, pot)
    offset = fit_offset([pot], [foc_for_range(old.focal_length, predicted)], old.focus_scale)
    log.info("focus check: corner at %.2f in predicted, %.2f in in focus (+- %.2f in)",
             predicted / INCH, focused / INCH, result.uncertainty / INCH)
    return FocusCheck(predicted, focused, result.uncertainty, pot, offset, old)


def noise_bound(params: CameraParams, range_: float, range_noise: float = RANGE_NOISE,
                dof_factor: float = DOF_SHARE) -> float:
    """The largest disagreement (m) noise explains at ``range_``: the corner's range
    error plus ``dof_factor`` depths of field of AUTOFOC's own spread."""
    return range_noise + dof_factor * params_depth_of_field(params, range_)


def range_shift(params: CameraParams, focus_offset_error: float, range_: float) -> float:
    """How far (m) the range in focus moves at ``range_`` when the true FOCLEN0 is
    ``focus_offset_error`` longer than ``params`` believe (the focus equation)."""
    # the pot that focuses the true camera at range_ reads, in the believed model, a
    # vidicon shorter by the error: the believed range in focus is farther
    believed_foc = foc_for_range(params.focal_length, range_) - focus_offset_error
    if believed_foc <= params.focal_length:
        return math.inf
    return range_for_foc(params.focal_length, believed_foc) - range_
