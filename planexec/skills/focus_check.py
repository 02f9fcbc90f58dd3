"""FOCUS_CHECK: one auto-focus on the hand-mark tells whether the focus pot drifted
(thesis 4.5, appendix B; docs/envelope.md item 17).

A drifted focus pot offset (FOCLEN0) errs the camera model's magnification in every
view alike, so the height shift, the feedback loop and the final check err together and
none of them can notice. The hand goes to a position the arm knows (the park: it waits
there anyway), turns a hand-mark to the camera, and AUTOFOC finds the pot setting that
focuses its corner; the model should put the corner's predicted range in focus there.
A disagreement beyond what the arm's coordination error along the line of sight and
AUTOFOC's spread explain refits FOCLEN0 from this one measurement (CALIBRATE_FOCUS with
``fit: offset`` at one position, without its 8 moves) and replaces the run's camera
model; else the model stands.
"""

from __future__ import annotations

import logging

from pydantic import BaseModel, ConfigDict, Field

from planexec.errors import CameraFault, FeatureNotFound, FocusFailed, GuardViolation, HardwareFault
from planexec.perception.focus_check import (
    CHECK_INTERVAL,
    CHECK_POINTS,
    RANGE_NOISE,
    check_focus,
    noise_bound,
)
from planexec.skills.base import Skill, SkillContext
from planexec.skills.calibration import hand_mark_rig, require_empty_hand
from planexec.units import INCH, Length

log = logging.getLogger(__name__)


class FocusCheckArgs(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    x: Length = Field(0.0, description=(
        "Where the hand's reference point waits for the check, x (a length, e.g. \"0 in\"); "
        "default the arm's rest (0, 14, 8 in)."))
    y: Length = Field(14 * INCH, description="The same, y (a length).")
    z: Length = Field(8 * INCH, description="The same, z (a length).")
    range_noise: Length = Field(RANGE_NOISE, ge=0.0, description=(
        "How far the hand-mark's range may be off its prediction without a drift: the "
        "coordination error along the line of sight (a length, e.g. \"0.6 in\")."))
    update: bool = Field(True, description=(
        "Refit the focus pot offset (FOCLEN0) when the check finds a drift; false only "
        "reports it."))
    interval: Length = Field(CHECK_INTERVAL, description=(
        "AUTOFOC's initial range interval (a length, e.g. \"2 in\")."))
    points: int = Field(CHECK_POINTS, ge=5, le=20, description=(
        "Ranges per MEASURE pass of AUTOFOC."))


class FocusCheckResult(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    predicted: float
    """The hand-mark corner's range by the arm and camera models, m."""
    focused: float
    """The range the camera model puts in focus where AUTOFOC focused it, m."""
    disagreement: float
    """focused - predicted, m."""
    bound: float
    """The largest disagreement noise explains at this range, m."""
    drifted: bool
    """The disagreement exceeds the bound: the focus pot offset is not what the model says."""
    updated: bool
    """The run's camera model got the refitted FOCLEN0."""
    focus_offset: float
    """FOCLEN0 of the run's camera model after the check, m."""
    old_focus_offset: float
    """FOCLEN0 before, m."""


class FOCUS_CHECK(Skill[FocusCheckArgs, FocusCheckResult]):
    """Focus check by auto-focus on the hand-mark at a known position (4.5, appendix B).

    Moves the empty hand to (x, y, z) with finger 2's hand-mark facing the camera,
    auto-focuses on its lower right corner and compares the range in focus with the
    predicted range. When they disagree by more than ``range_noise`` plus half a depth
    of field, FOCLEN0 is refitted from the measurement (the slope kept) and the run's
    camera model replaced (``update``). Needs an empty hand (failure ``guard``, rule
    ``hand_empty``); fails with ``perception.not_found`` when the corner is not seen and
    ``perception.focus`` when AUTOFOC fails (the model is then unchanged).
    """

    name = "FOCUS_CHECK"
    failure_codes = (GuardViolation, FeatureNotFound, FocusFailed, CameraFault, HardwareFault)

    def command(self, args: FocusCheckArgs, ctx: SkillContext) -> FocusCheckResult:
        require_empty_hand(ctx, self.name)
        rig = hand_mark_rig(ctx)
        check = check_focus(rig, (args.x, args.y, args.z), interval=args.interval,
                            points=args.points)
        bound = noise_bound(check.old, check.predicted, args.range_noise)
        drifted = abs(check.disagreement) > bound
        params = check.params() if drifted and args.update else check.old
        if params is not check.old:
            rig.module.set_params(params)
            ctx.run.learn_camera(params, ctx.record)
        ctx.record("calibration", what="focus_check", predicted=check.predicted,
                   focused=check.focused, uncertainty=check.uncertainty,
                   disagreement=check.disagreement, bound=bound, drifted=drifted,
                   updated=params is not check.old,
                   focus=[params.focus_offset, params.focus_scale],
                   old_focus=[check.old.focus_offset, check.old.focus_scale])
        log.info("focus check: %.2f in off (noise bound %.2f in)%s",
                 check.disagreement / INCH, bound / INCH,
                 ": focus pot offset refitted" if params is not check.old else "")
        return FocusCheckResult(
            predicted=check.predicted, focused=check.focused,
            disagreement=check.disagreement, bound=bound, drifted=drifted,
            updated=params is not check.old, focus_offset=params.focus_offset,
            old_focus_offset=check.old.focus_offset)
