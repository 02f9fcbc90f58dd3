"""Hand-eye skills: CENTER_CAMERA, FIND_HAND (5.1.7), HAND_OFFSET and GRASP_ERROR (5.2 c-e).

They see the world only through the camera protocol and the believed camera
model of the run's camera module (:mod:`planexec.skills.services`), and the arm
model's hand pose (h.t.c.): never the simulator's truth.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from planexec.errors import (
    CameraFault,
    FeatureNotFound,
    IllegalCommand,
    PerceptionFailure,
    SkillError,
    WindowReadError,
)
from planexec.geometry.frames import HandPose
from planexec.perception.handmark import (
    SEARCH,
    HandMarkFound,
    default_finder,
    find_hand_mark,
    look_at_hand,
    uncorrected_search,
)
from planexec.skills.base import Skill, SkillContext
from planexec.skills.grasp_geometry import (
    grasp_offset,
    hand_error,
    mark_plane,
    touched_finger,
)
from planexec.skills.services import services
from planexec.units import INCH, Length
from planexec.world import GuardSubject, ObjectState, Pose, WorldModel

log = logging.getLogger(__name__)

FIRST_SEARCH = 4
"""Least spiral search space where no corrections are known yet: the prediction carries
the whole coordination error and camera drift (up to 0.6 in and 20 raster units, 6.4),
which this holds about 40 in from the camera; nearer, the search is widened to hold it
(planexec.perception.handmark.uncorrected_search)."""
KNOWN_SEARCH = 1
"""Spiral search space when the square's corrections are known (5.1.5 b: a corrected
prediction needs a smaller search than :data:`SEARCH`)."""
HEIGHT_GAP = 0.15 * INCH
"""5.2 d: the two lower corners must have about the same height."""
WIDTH_SLACK = 0.2 * INCH
"""5.2 d: their distance must match the hand-mark's width within this."""


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


@dataclass(frozen=True)
class HandSighting:
    """One FIND_HAND finding with the arm-model pose and opening it was made at."""

    found: HandMarkFound
    pose: HandPose
    opening: float

    def matches(self, pose: HandPose, opening: float, tol: float = 1e-5) -> bool:
        """Whether the hand is still where this sighting was made."""
        return (max(abs(pose.x - self.pose.x), abs(pose.y - self.pose.y),
                    abs(pose.z - self.pose.z)) <= tol and abs(opening - self.opening) <= tol)


# ------------------------------------------------------------------ CENTER_CAMERA


class CenterArgs(_Model):
    on: str = Field("hand", description=(
        "Hand (its hand-mark facing the camera), point, or an object's name."))
    point: tuple[Length, Length, Length] | None = Field(None, description=(
        "The t.c.s. point to centre on when on is point (two lengths, e.g. [\"0.1 in\", \"0.1 "
        "in\"])."))


class CENTER_CAMERA(Skill[CenterArgs, None]):
    """CAM_CENTER (A.1) on the hand-mark, a table point or an object (its best known
    position: fresh c.t.c., else h.t.c.). Idempotent. In YAML quote the key
    (``{"on": A}``): a bare ``on`` is YAML 1.1 for true."""

    name = "CENTER_CAMERA"
    failure_codes = (IllegalCommand, CameraFault)

    def guard_subject(self, args: CenterArgs, ctx: SkillContext) -> GuardSubject:
        known = args.on not in ("hand", "point")
        return GuardSubject(object=args.on if known else None)

    def command(self, args: CenterArgs, ctx: SkillContext) -> None:
        svc = services(ctx)
        if args.on == "hand":
            look_at_hand(svc.camera, ctx.arm.hand_pose(), ctx.hand.opening(),
                         geometry=svc.hand)
            return
        if args.on == "point":
            if args.point is None:
                raise SkillError("CENTER_CAMERA on a point needs `point: [x, y, z]`")
            svc.camera.center(np.asarray(args.point, dtype=np.float64))
            return
        if ctx.world is None:
            raise SkillError("CENTER_CAMERA on an object needs a world model")
        pose = ctx.world.object(args.on).best_pose()
        if pose is None:
            raise SkillError(f"CENTER_CAMERA: no position known for {args.on}")
        svc.camera.center(np.array([pose.x, pose.y, pose.z]))


# ---------------------------------------------------------------------- FIND_HAND


class FindHandArgs(_Model):
    finger: int | None = Field(None, description=(
        "The finger whose hand-mark to find; default the one facing the camera."))


class FindHandResult(_Model):
    dx: float
    dy: float
    """The prediction error found (raster units): the square's new WM2."""
    i: int
    j: int
    """The table square under the hand."""
    corrected: bool
    """Whether the square's stored corrections (WM3 known) corrected the prediction."""
    windows_read: int


class FIND_HAND(Skill[FindHandArgs, FindHandResult]):
    """5.1.7 FIND_HAND: centre the camera on the hand-mark; predict both lower corners
    with the arm and camera models, corrected by the square's WM2 if WM3; seek the
    right corner first and the left corrected by the right's error (left first if the
    right is not found); check the width. After success WM2 := the prediction errors
    (against the uncorrected prediction), WM3 := known, for the square under the hand.
    With corrections known the search space is smaller (5.1.5 b); if that fails the
    full search is tried before giving up. Fails ``perception.not_found``. Idempotent."""

    name = "FIND_HAND"
    failure_codes = (FeatureNotFound, WindowReadError, CameraFault, IllegalCommand)

    def guard_subject(self, args: FindHandArgs, ctx: SkillContext) -> GuardSubject:
        pose = ctx.arm.hand_pose()
        return GuardSubject(position=(pose.x, pose.y))

    def command(self, args: FindHandArgs, ctx: SkillContext) -> FindHandResult:
        svc = services(ctx)
        pose, opening = ctx.arm.hand_pose(), ctx.hand.opening()
        module = svc.camera
        look_at_hand(module, pose, opening, args.finger, geometry=svc.hand)
        corr = svc.correction(ctx.world, pose.x, pose.y) if ctx.world is not None else None
        searches: list[tuple[tuple[float, float] | None, int]]
        if corr is None:  # the whole error, in raster units at the mark's range (6.4)
            searches = [(corr, uncorrected_search(module.state, pose, opening, args.finger,
                                                  FIRST_SEARCH, svc.hand))]
        else:
            searches = [(corr, KNOWN_SEARCH), (corr, SEARCH)]
        found: HandMarkFound | None = None
        reads = 0
        for n, (c, search) in enumerate(searches):
            try:
                found = find_hand_mark(ctx.camera, module.state, pose, opening, correction=c,
                                       finger=args.finger, search=search, geometry=svc.hand,
                                       finder=default_finder(ctx.record))
                break
            except FeatureNotFound as exc:
                reads += int(exc.details.get("windows_read", 0))
                if n == len(searches) - 1:
                    raise
                log.info("hand-mark not found with the stored corrections and search %d; "
                         "searching wider", search)
        assert found is not None
        svc.last_hand = HandSighting(found, pose, opening)
        i, j = svc.square_of(pose.x, pose.y)
        dx, dy = found.error
        ctx.record("find_hand", square=[i, j], error=[dx, dy], corrected=corr is not None,
                   right=list(found.right.vertex), left=list(found.left.vertex),
                   predicted=[list(found.prediction.right.vertex),
                              list(found.prediction.left.vertex)],
                   right_first=found.right_first, search=searches[-1][1],
                   windows_read=reads + found.windows_read)
        return FindHandResult(dx=dx, dy=dy, i=i, j=j, corrected=corr is not None,
                              windows_read=reads + found.windows_read)

    def after_success(self, args: FindHandArgs, result: FindHandResult, world: WorldModel,
                      ctx: SkillContext) -> None:
        world.set_square_correction(result.i, result.j, result.dx, result.dy)


# -------------------------------------------------------------------- HAND_OFFSET


class HandOffsetArgs(_Model):
    object: str = Field(description=(
        "The cube the hand is over (its c.t.c., WM6, is the reference)."))


class HandOffsetResult(_Model):
    dx: float
    dy: float
    """Horizontal error of the hand's reference point from over the cube's centre, m."""
    max_abs: float


class HAND_OFFSET(Skill[HandOffsetArgs, HandOffsetResult]):
    """Where the hand, high over a cube, is relative to the cube's c.t.c. (5.1.5 b: the
    hand-mark found over the object before grasping), so the fingers can be centred
    before they come down and do not press on the cube from above (6.4, fig. 38 a).
    The rays of the two corners FIND_HAND found are cut with the horizontal plane of
    the arm model's corner height: the height hypothesis 5.1.4 warns about, good only
    for this coarse step (the arm's height error is small against the fingers'
    clearance); the grasp itself is measured against the touch plane (GRASP_ERROR).
    Needs FIND_HAND at the current hand pose. Idempotent."""

    name = "HAND_OFFSET"
    failure_codes = (PerceptionFailure,)

    def command(self, args: HandOffsetArgs, ctx: SkillContext) -> HandOffsetResult:
        world, pose, _, sight = _sighted(self.name, ctx)
        _, ctc = _known_ctc(self.name, world, args.object)
        pred = sight.found.prediction.corners
        ray0, ray1 = sight.found.rays  # the hand-mark's two lower corners
        found = (ray0.intersect_z(pred[0][2]), ray1.intersect_z(pred[1][2]))
        err = hand_error(found, (pred[0], pred[1]), (pose.x, pose.y, pose.z), pose.yaw,
                         (ctc.x, ctc.y, pose.z))
        ctx.record("hand_offset", object=args.object, error=[err.dx, err.dy])
        return HandOffsetResult(dx=err.dx, dy=err.dy, max_abs=max(abs(err.dx), abs(err.dy)))


def _sighted(skill: str,
             ctx: SkillContext) -> tuple[WorldModel, HandPose, float, HandSighting]:
    """The world model, hand pose, opening and FIND_HAND sighting a measurement of the hand
    against a cube starts from; refused when the hand moved since FIND_HAND."""
    if ctx.world is None:
        raise SkillError(f"{skill} needs a world model")
    pose, opening = ctx.arm.hand_pose(), ctx.hand.opening()
    sight = services(ctx).last_hand
    if sight is None or not sight.matches(pose, opening):
        raise SkillError(f"{skill} needs FIND_HAND at the current hand pose first")
    return ctx.world, pose, opening, sight


def _known_ctc(skill: str, world: WorldModel, name: str) -> tuple[ObjectState, Pose]:
    """The cube the hand is measured against and its c.t.c. (WM6), which must be known."""
    obj = world.object(name)
    if obj.ctc is None:
        raise SkillError(f"{skill}: the c.t.c. of {name} are not known")
    return obj, obj.ctc


# -------------------------------------------------------------------- GRASP_ERROR


class GraspErrorArgs(_Model):
    object: str = Field(description="The cube being grasped (its c.t.c., WM6, is the reference).")


class GraspErrorResult(_Model):
    dx: float
    dy: float
    dz: float
    """The hand's position error in t.c.s. (measured minus the grasp position), m:
    correct by moving (-dx, -dy, -dz)."""
    max_abs: float
    """The largest of |dx|, |dy|, |dz| (5.2 e compares each with the threshold)."""
    along_x: float
    along_y: float
    """The error along h.c.s. x (closing axis) and y (the hand-mark's horizontal edge)."""


class GRASP_ERROR(Skill[GraspErrorArgs, GraspErrorResult]):
    """5.2 c-e: the plane of the camera-side hand-mark from the touched face (fingers
    parallel to it), the touch-sensor opening and the finger thickness; the rays of the
    two lower corners FIND_HAND found, cut with that plane; their heights and distance
    checked (not the hand-mark otherwise: ``perception.not_found``); the hand's position
    error against the grasp position (over the cube's centre, half way above it).
    Needs CLOSE_TOUCH and FIND_HAND at the current hand pose first. Idempotent."""

    name = "GRASP_ERROR"
    failure_codes = (PerceptionFailure,)

    def command(self, args: GraspErrorArgs, ctx: SkillContext) -> GraspErrorResult:
        svc = services(ctx)
        world, pose, opening, sight = _sighted(self.name, ctx)
        touch = svc.last_touch
        if touch is None or abs(touch.opening - opening) > 1e-4:
            raise SkillError("GRASP_ERROR needs CLOSE_TOUCH at the current opening first")
        obj, ctc = _known_ctc(self.name, world, args.object)
        centre = (ctc.x, ctc.y, ctc.z)
        found = sight.found
        n, d = mark_plane(centre, obj.size, pose.yaw, opening, found.prediction.finger,
                          touched_finger(touch.sensors), svc.hand)
        corners = found.corners_on_mark_plane(tuple(n), d)
        pred = found.prediction.corners
        goal = (centre[0], centre[1], centre[2] + grasp_offset(obj.size))
        err = hand_error(corners, (pred[0], pred[1]), (pose.x, pose.y, pose.z), pose.yaw, goal)
        ctx.record("grasp_error", object=args.object, error=[err.dx, err.dy, err.dz],
                   along=[err.along_x, err.along_y], height_gap=err.height_gap,
                   width=err.width, sensors=list(touch.sensors), opening=opening)
        if err.height_gap > HEIGHT_GAP or abs(err.width - svc.hand.mark_width) > WIDTH_SLACK:
            raise FeatureNotFound(
                f"GRASP_ERROR: the corners found are {err.width / INCH:.2f} in apart and "
                f"{err.height_gap / INCH:.2f} in different in height: not the hand-mark",
                reason="not_hand_mark", width=err.width, height_gap=err.height_gap)
        svc.last_grasp_error[args.object] = err
        return GraspErrorResult(dx=err.dx, dy=err.dy, dz=err.dz, max_abs=err.max_abs,
                                along_x=err.along_x, along_y=err.along_y)
