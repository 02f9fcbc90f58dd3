"""Calibration updating and auto-focus as skills (thesis chapter 4, appendix B).

- CALIBRATE_PAN_TILT (4.4, 6.3.1): the hand visits 13 positions farthest from the
  camera first, a hand-mark turned to the camera; each lower right corner is
  predicted with the last error added ("instant adaptation"), found with form and
  intensity match, and the pan/tilt that would have predicted it are recorded with
  the pot readings; two line fits give new PPOT0/PPOTD and TPOT0/TPOTD. The run's
  camera module (``services(ctx).camera``) gets the new model, so every later skill
  predicts with it; WM2/WM3 get the corrections the run measured (5.1.5 b).
- CALIBRATE_FOCUS (4.5): auto-focus on the hand-mark corner at positions of varied
  range, a line fit of the focus pot against the focus equation's foc.
- AUTOFOCUS (appendix B): AUTOFOC on the hand-mark corner.

The algorithms are :mod:`planexec.perception.calibration` and
:mod:`planexec.perception.autofocus`; this module adds what a plan step needs:
arguments, the world-model updates, positions kept clear of known objects (4.4
assumes an empty table); :mod:`planexec.skills.restate` keeps WM2 and WM6 valid when
the model changes.
"""

from __future__ import annotations

import dataclasses
import logging
import math
from collections.abc import Sequence
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from planexec.errors import (
    CameraFault,
    FeatureNotFound,
    FocusFailed,
    GuardViolation,
    HardwareFault,
    IllegalCommand,
)
from planexec.geometry import camera as cm
from planexec.hw.window import ImageSource, Window
from planexec.perception.autofocus import AUTO_CUT_FRACTION, ModuleFocusDrive, autofocus
from planexec.perception.calibration import (
    CALIBRATION_SEARCH,
    FOCUS_INTERVAL,
    HAND_HEIGHT,
    POSITIONS,
    HandMarkRig,
    calibration_positions,
    focus_disagreement,
    update_focus,
    update_pan_tilt,
)
from planexec.perception.corner.types import Feature, FeatureQuery, FindResult
from planexec.perception.handmark import Finder, default_finder, seek_corner
from planexec.perception.predict import predict_hand_mark
from planexec.skills.base import Skill, SkillContext
from planexec.skills.restate import ObjectUpdate, SquareUpdate, object_updates, square_updates
from planexec.skills.services import services
from planexec.units import INCH, Length
from planexec.world import Pose, WorldModel

log = logging.getLogger(__name__)

CLEARANCE = 4.0 * INCH
"""Calibration positions closer than this (horizontally) to a known object are
skipped: the thesis calibrates over an empty table (4.4), so a cube beside the
hand-mark could be taken for its corner."""
FINGER_MARGIN = 0.75 * INCH
"""How far the fingertips stay above the highest known object while calibrating."""
MIN_FOUND = 3
"""Fewest corners a pan/tilt fit is made from (two line fits with a residual)."""


class _Args(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class _Result(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


# ------------------------------------------------------------------ helpers


def clear_positions(positions: Sequence[tuple[float, float, float]], world: WorldModel | None,
                    clearance: float) -> tuple[list[tuple[float, float, float]], int]:
    """The positions at least ``clearance`` (horizontally) from every known object's
    believed place, in their order, and how many were dropped."""
    places = []
    if world is not None:
        for obj in world.state.objects.values():
            pose = obj.best_pose() or obj.ctc or obj.htc
            if pose is not None:
                places.append((pose.x, pose.y))
    kept = [p for p in positions
            if all(math.hypot(p[0] - x, p[1] - y) >= clearance for x, y in places)]
    return kept, len(positions) - len(kept)


def feature_record(window: Window, feature: Feature | None) -> dict[str, Any]:
    """A corner-finder query as the trace's ``feature`` record has it (for --record)."""
    found = None if feature is None else {
        "vertex": [float(v) for v in feature.vertex],
        "sides": [[float(c) for c in s] for s in feature.sides], "is_line": feature.is_line}
    return {"window": [window.x, window.y, window.width, window.height], "found": found}


def recording_finder(ctx: SkillContext, what: str) -> Finder:
    """The corner-finder, writing a ``feature`` record per query to the run's trace."""
    def find(source: ImageSource, window: Window, query: FeatureQuery) -> FindResult:
        result = default_finder(ctx.record)(source, window, query)
        ctx.record("feature", **feature_record(window, result.feature if result.found
                                               else None), what=what)
        return result
    return find


def safe_height(world: WorldModel | None, fingertips: float,
                margin: float = FINGER_MARGIN) -> float:
    """The lowest hand height (reference point) whose fingertips, ``fingertips`` below it,
    pass ``margin`` over the top of every known object (a stack is not an empty table)."""
    tops = [o.ctc.z + o.size / 2 for o in (world.state.objects.values() if world else ())
            if o.ctc is not None]
    return max(tops, default=0.0) + fingertips + margin


def hand_mark_rig(ctx: SkillContext) -> HandMarkRig:
    """The arm, hand and camera module the updating programs drive (the module first: a
    run without a believed camera model is told so before anything else)."""
    svc = services(ctx)
    module = svc.camera
    return HandMarkRig(ctx.arm, ctx.hand, ctx.camera, module,
                       finder=recording_finder(ctx, "right lower hand-mark corner"),
                       geometry=svc.hand)


def require_empty_hand(ctx: SkillContext, skill: str) -> None:
    """The hand-mark must be visible and nothing carried over the table (4.4)."""
    world = ctx.world
    if world is not None and world.held is not None:
        raise GuardViolation(f"{skill}: the hand holds {world.held!r}; calibration moves "
                             "the empty hand over the table", rule="hand_empty",
                             facts={"held": world.held})


def _positions(ctx: SkillContext, count: int, height: float, clearance: float,
               skill: str) -> tuple[list[tuple[float, float, float]], int]:
    """The run's calibration positions (seeded by the run), once the hand is known empty."""
    require_empty_hand(ctx, skill)
    seed = int(ctx.rng.integers(2**31))
    svc = services(ctx)
    height = max(height, safe_height(ctx.world, svc.hand.sensor_height))
    positions, dropped = clear_positions(
        calibration_positions(svc.camera.params.p, count=count, height=height, seed=seed),
        ctx.world, clearance)
    if len(positions) < MIN_FOUND:
        raise GuardViolation(f"{skill}: only {len(positions)} of {count} calibration "
                             f"positions are {clearance / INCH:.1f} in clear of the objects "
                             "on the table", rule="clear_table", dropped=dropped)
    return positions, dropped


# ------------------------------------------------------------ CALIBRATE_PAN_TILT


class PanTiltArgs(_Args):
    positions: int = Field(POSITIONS, ge=MIN_FOUND, le=40, description=(
        "Arm positions of the run (13 in the thesis, 6.3.1)."))
    height: Length = Field(HAND_HEIGHT, description=(
        "Height of the hand's reference point over the table (raised if the fingertips would "
        "pass less than 0.75 in over a known object) (a length, e.g. \"1.5 in\")."))
    solver: Literal["exact", "approximate"] = Field("exact", description=(
        "A.4's approximate pan/tilt solution, or Newton's method with SWING."))
    search: int = Field(CALIBRATION_SEARCH, ge=0, le=8, description=(
        "Spiral search space of the corner-finder (the table is empty: search wide)."))
    adapt: bool = Field(True, description=(
        "Instant adaptation (4.4 c): add the last error to the next prediction."))
    clearance: Length = Field(CLEARANCE, description=(
        "Skip positions this close to a known object (a length, e.g. \"1.5 in\")."))


class PanTiltResult(_Result):
    positions: int
    """Positions visited."""
    skipped: int
    """Positions left out for being near a known object."""
    found: int
    """Corners found."""
    before: float
    """Mean prediction error of the model the run started with, raster units."""
    fitted: float
    """Mean prediction error of the model it leaves, at the same observations."""
    accepted: bool
    """False when the fit would not have improved the model (the old one is kept)."""
    pan_pot: tuple[float, float]
    """PPOT0, PPOTD of the model left in the camera module (rad, rad per pot unit)."""
    tilt_pot: tuple[float, float]
    corrections: list[SquareUpdate]
    """The WM2/WM3 updates made after success."""
    objects: list[ObjectUpdate]
    """The c.t.c. (WM6) restated for the new model after success."""


class CALIBRATE_PAN_TILT(Skill[PanTiltArgs, PanTiltResult]):
    """Pan/tilt calibration updating from the hand-mark (4.4): refits the pot constants.

    Replaces the run's camera model; WM2/WM3 := the measured corrections (stored ones
    restated for the new model); WM6 of every object located again with the new model.

    Needs an empty hand (failure ``guard``, rule ``hand_empty``) and at least three
    positions clear of known objects (rule ``clear_table``). Fails with
    ``perception.not_found`` when fewer than three corners are found (the model is
    then unchanged; the thesis' manual mode, 4.6, is the remedy). Idempotent: it
    moves the arm to absolute positions only.
    """

    name = "CALIBRATE_PAN_TILT"
    failure_codes = (GuardViolation, FeatureNotFound, HardwareFault)

    def command(self, args: PanTiltArgs, ctx: SkillContext) -> PanTiltResult:
        positions, skipped = _positions(ctx, args.positions, args.height, args.clearance,
                                        self.name)
        rig = hand_mark_rig(ctx)
        update = update_pan_tilt(rig, positions, solver=args.solver, adapt=args.adapt,
                                 search=args.search)
        if update.found < MIN_FOUND:
            raise FeatureNotFound(f"calibration updating found {update.found} of "
                                  f"{len(positions)} hand-mark corners (needs {MIN_FOUND})",
                                  reason="too_few_corners", found=update.found,
                                  positions=len(positions))
        accepted = update.params is not update.old and update.fitted < update.before
        if not accepted and update.params is not update.old:
            rig.module.set_params(update.old)   # a fit that is no better: keep the model
            update = dataclasses.replace(update, params=update.old, fitted=update.before)
        p = update.params
        if accepted:
            ctx.run.learn_camera(p, ctx.record)
        result = PanTiltResult(
            positions=len(positions), skipped=skipped, found=update.found,
            before=update.before, fitted=update.fitted, accepted=accepted,
            pan_pot=(p.pan_pot_offset, p.pan_pot_scale),
            tilt_pot=(p.tilt_pot_offset, p.tilt_pot_scale),
            corrections=square_updates(update, ctx.world),
            objects=object_updates(update.old, update.params, ctx.world))
        ctx.record("calibration", what="pan_tilt", **update.report(), accepted=accepted,
                   model=update.params.model_dump())
        log.info("pan/tilt updating: %d of %d corners, %.2f -> %.2f raster units%s",
                 update.found, len(positions), update.before, update.fitted,
                 "" if accepted else " (model kept)")
        return result

    def after_success(self, args: PanTiltArgs, result: PanTiltResult, world: WorldModel,
                      ctx: SkillContext) -> None:
        for c in result.corrections:
            world.set_square_correction(c.square[0], c.square[1], c.dx, c.dy)
        for o in result.objects:
            was = world.object(o.object).ctc
            assert was is not None
            world.set_ctc(o.object, Pose(x=o.x, y=o.y, z=was.z, yaw=was.yaw))
            if o.stale:
                world.mark_ctc_stale(o.object)


# -------------------------------------------------------------- CALIBRATE_FOCUS


class FocusArgs(_Args):
    positions: int = Field(8, ge=2, le=40, description=(
        "Arm positions (8 ranges in the thesis, 6.3.2)."))
    height: Length = Field(HAND_HEIGHT, description=(
        "Height of the hand-mark above the table while the focus is measured (a length, e.g. "
        "\"1.5 in\")."))
    fit: Literal["line", "offset"] = Field("line", description=(
        "Line: FOCLEN0 and FOCLEN; offset: FOCLEN0 only, keeping the believed slope (the "
        "thesis' way for short lenses, 4.5)."))
    interval: Length = Field(FOCUS_INTERVAL, description=(
        "AUTOFOC's initial range interval (a length, e.g. \"1.5 in\")."))
    search: int = Field(CALIBRATION_SEARCH, ge=0, le=8, description=(
        "Spiral search space of the corner-finder around each predicted hand-mark corner "
        "(windows)."))
    clearance: Length = Field(CLEARANCE, description=(
        "Calibration positions closer than this to a known object are skipped (a length, e.g. "
        "\"1.5 in\")."))


class FocusResult(_Result):
    points: int
    """Positions where the corner was found and auto-focus succeeded."""
    failures: int
    focus_offset: float
    """FOCLEN0 of the model left in the camera module, m."""
    focus_scale: float
    """FOCLEN, m per pot unit."""
    shift: float
    """Mean change of the range in focus (old vs new model) over 16-40 in, m."""


class CALIBRATE_FOCUS(Skill[FocusArgs, FocusResult]):
    """Focus calibration updating (4.5): refits the focus pot constants by auto-focus.

    Auto-focuses on the hand-mark corner at varied ranges and fits the focus pot
    constants; replaces the run's camera model.

    Fails with ``perception.focus`` when fewer than two positions gave a focus.
    """

    name = "CALIBRATE_FOCUS"
    failure_codes = (GuardViolation, FocusFailed, HardwareFault)

    def command(self, args: FocusArgs, ctx: SkillContext) -> FocusResult:
        positions, _ = _positions(ctx, args.positions, args.height, args.clearance, self.name)
        rig = hand_mark_rig(ctx)
        slope = rig.module.params.focus_scale if args.fit == "offset" else None
        update = update_focus(rig, positions, slope=slope, interval=args.interval,
                              search=args.search)
        if update.params is update.old:
            raise FocusFailed(f"focus updating: {len(update.pots)} of {len(positions)} "
                              "positions focused (needs 2)", reason="too_few_points",
                              failures=update.failures)
        p = update.params
        ctx.run.learn_camera(p, ctx.record)
        ctx.record("calibration", what="focus", **update.report(), model=p.model_dump())
        return FocusResult(points=len(update.pots), failures=update.failures,
                           focus_offset=p.focus_offset, focus_scale=p.focus_scale,
                           shift=focus_disagreement(p, update.old))


# -------------------------------------------------------------------- AUTOFOCUS


class AutofocusArgs(_Args):
    interval: Length = Field(FOCUS_INTERVAL, description=(
        "RANGINVAL: the initial range interval (a length, e.g. \"1.5 in\")."))
    ncut: float = Field(-AUTO_CUT_FRACTION, description=(
        "NCUT: > 0 is CUT itself, <= 0 an automatic CUT (a fraction of the largest G)."))


class AutofocusResult(_Result):
    range: float
    """FOCRANG: the range in focus, m from the lens centre."""
    uncertainty: float
    """FOCDELTA, m."""
    measures: int
    """MEASURE passes made."""


class AUTOFOCUS(Skill[AutofocusArgs, AutofocusResult]):
    """AUTOFOC (appendix B) on the hand-mark corner facing the camera: leaves it focused.

    The corner is found with the corner-finder first (4.5 b); focusing goes through the
    run's camera module. Centre the camera on the hand first (CENTER_CAMERA). Fails with
    ``perception.focus`` (FOCFLG's reason in the details) or ``perception.not_found``
    when the hand-mark corner is not seen.
    """

    name = "AUTOFOCUS"
    failure_codes = (FocusFailed, FeatureNotFound, CameraFault, IllegalCommand)

    def command(self, args: AutofocusArgs, ctx: SkillContext) -> AutofocusResult:
        svc = services(ctx)
        module = svc.camera
        state = module.update()
        pose = ctx.arm.hand_pose()
        pred = predict_hand_mark(state, pose, ctx.hand.opening(), None, svc.hand).right
        feature, _ = seek_corner(ctx.camera, pred, CALIBRATION_SEARCH,
                                 recording_finder(ctx, "right lower hand-mark corner"))
        if feature is None:
            raise FeatureNotFound("auto-focus: the hand-mark corner is not in view",
                                  reason="corner_not_found", predicted=list(pred.vertex))
        x, y = feature.vertex
        window = Window(x - 2, y - 2, 18, 18)   # the mark's corner and its two edges
        est = float(cm.to_camera(state.params, pred.point, state.pan, state.tilt)[2])
        result = autofocus(ModuleFocusDrive(module, ctx.camera), window, est, args.interval,
                           args.ncut).raise_if_failed()
        ctx.record("autofocus", range=result.range, uncertainty=result.uncertainty,
                   measures=result.measures)
        return AutofocusResult(range=result.range, uncertainty=result.uncertainty,
                               measures=result.measures)
