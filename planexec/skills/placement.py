"""Measuring placements (thesis 5.3 c-f, 5.4 e-f): where the held cube stands against
where it should.

- PLACE_ERROR: the held cube's corner located near its prediction from the hand
  transformation, WM4 and the cube size, corrected by FIND_HAND's image error (WM2
  of the square), turned into c.t.c. with the support hypothesis and compared with
  the required position.
- STACK_ERROR: the stack checked once more after the release: both cubes measured in one
  view (their near vertical edges), so the camera model's error cancels.

The held cube's corner is sought as one corner feature at the bottom vertex
shared by the MVVF and SVVF edges (the corner-finder's CORNFIT fits the two edge
lines and intersects them, which is step 5.3 f). Measured on the simulator: the
finger in front of the MVVF hides the middle of its bottom edge, so windows on
the edge's midpoint see the finger; a window on the vertex sees the visible ends
of both edges (0.03-0.7 raster units from the true image corner over 12 poses).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from pydantic import BaseModel, ConfigDict, Field, model_validator

from planexec.errors import (
    CameraFault,
    FeatureNotFound,
    GuardViolation,
    SkillError,
    ToleranceNotReached,
)
from planexec.geometry.frames import ImagePoint
from planexec.geometry.table import fold_yaw
from planexec.geometry.tilt_error import height_sensitivity
from planexec.perception.edges import (
    CubePlacement,
    Level,
    corner_towards,
    held_cube,
    locate_cube_corner,
    predict_cube_edges,
    visible_faces,
)
from planexec.perception.predict import (
    HeadModel,
    camera_position,
    image_of,
)
from planexec.perception.saturation import SATURATION_FILTER, through_filter
from planexec.skills.base import Skill, SkillArgs, SkillContext
from planexec.skills.locate import (
    CORNER_SEARCH,
    MAX_OFF_PX,
    RELOCATE_OFF_PX,
    RELOCATE_SEARCH,
    Vertex,
    believed_cube,
    centre_from_corner,
    record_feature,
    seek_vertex,
    sight_direction,
    support_height,
    to_table_frame,
    vertex_prediction,
)
from planexec.skills.run_state import TILT_PRIOR, HeightShift
from planexec.skills.services import services
from planexec.skills.vertical_edge import vertical_edge_corner
from planexec.units import INCH, Length
from planexec.world import TABLE, GuardSubject, Pose, WorldModel

log = logging.getLogger(__name__)

PLACE_TRIES: tuple[tuple[Level, Vertex], ...] = (("bottom", "near"), ("top", "far"),
                                                 ("top", "near"))
"""Vertices PLACE_ERROR seeks, in order, for a cube on the table: the near bottom vertex
is a corner against the dark table (0.03-0.7 raster units from the true image)."""
STACK_TRIES: tuple[tuple[Level, Vertex], ...] = (("top", "far"), ("top", "near"),
                                                 ("bottom", "near"))
"""...and on another cube: its bottom edges lie 3 raster units from the bottom cube's top
edges at 0.08 V contrast, and the near top vertex is a three-region junction half hidden
by the finger (its corner comes 1.3-2.2 raster units from the true image: the plans'
margin covers it, and it must not be held to the prediction, docs/tuning.md); the far top
vertex is the top face's corner against the table behind, when the
back finger leaves it clear (measured: often it does not)."""
WIDE_TRIES: tuple[tuple[Level, Vertex], ...] = (("top", "far"), ("top", "near"))
"""On a stack, when no vertex is found near its prediction, the top face's vertices are
sought again over a wider search (as LOCATE_CUBE's): the held cube may sit farther off
than the grasp's remaining error after a carry (up to 0.45 in, docs/tuning.md).
A vertex taken wrongly there is caught by the check after the release (STACK_ERROR)."""
CARRY_OFF = 0.5 * INCH
"""...but no farther than this on the table from its prediction: the carry's remaining
error after the hand-mark's correction (measured 0.2-0.45 in). The wide search's window
bound is in raster units, and a far cube is small in the image: 3 windows at 38-40 in from
the lens are 1.7 in, where other cubes' corners and video noise were taken (placement
family STACK seeds 6 and 18, docs/envelope.md)."""

MEASURES = 2
"""On a stack PLACE_ERROR takes two vertices when it can and combines them
(:func:`combine`): one junction corner is good to 1-2 raster units only."""
AGREE = 0.06 * INCH
"""Two vertex measurements closer than this are averaged; otherwise the first (the
more reliable vertex, in the order tried) is kept."""

def image_reach(view: HeadModel, point: tuple[float, float, float],
                distance: float) -> float:
    """Raster units the image of ``point`` moves at most when the point slides
    ``distance`` on the table (any direction): a bound on the table made a bound in the
    image, which shrinks with the point's range from the lens."""
    at = np.asarray(image_of(view, point))
    return max(float(np.linalg.norm(np.asarray(image_of(view, (
        point[0] + distance * math.cos(a), point[1] + distance * math.sin(a), point[2])))
        - at)) for a in np.linspace(0.0, math.pi, 8, endpoint=False))


def combine(centres: list[tuple[float, float]]) -> tuple[float, float]:
    """One centre from the vertices measured: their mean if they agree within
    :data:`AGREE`, else the first (the vertices are tried most reliable first)."""
    if len(centres) > 1 and math.dist(centres[0], centres[1]) < AGREE:
        return (float(np.mean([c[0] for c in centres])),
                float(np.mean([c[1] for c in centres])))
    return centres[0]



# ----------------------------------------------------------------- PLACE_ERROR


class PlaceErrorArgs(SkillArgs):
    object: str = Field(description="The cube in the hand, resting on its support (after PUTDOWN).")
    onto: str = Field(TABLE, description="Table (placing, 5.3) or the cube stacked upon (5.4).")
    x: Length | None = Field(None, description=(
        "Placing: the required x of the cube's centre (t.c.s.) (a length, e.g. \"1.5 in\")."))
    y: Length | None = Field(None, description=(
        "Placing: the required y of the cube's centre (t.c.s.) (a length, e.g. \"1.5 in\")."))
    offset: tuple[Length, Length] = Field((0.0, 0.0), description=(
        "Stacking (5.4): where the top cube's near bottom corner (shared by its MVVF and SVVF) "
        "goes: the bottom cube's near top corner moved this far along the inward normals of the "
        "bottom cube's MVVF and SVVF (the distances \"perpendicular to the MVVF and SVVF\") "
        "(two lengths, e.g. [\"0.1 in\", \"0.1 in\"])."))
    """(0, 0) puts the two corners together; centring a 1.25 in cube on a 1.50 in one is (0.125 in,
    0.125 in)."""
    threshold: Length = Field(default=0.1 * INCH, gt=0.0, description=(
        "Within this in every direction, a cube on another cube is stable (rule II) (a length, "
        "e.g. \"1.5 in\")."))

    @model_validator(mode="after")
    def _target(self) -> PlaceErrorArgs:
        if self.onto == TABLE and (self.x is None or self.y is None):
            raise ValueError("placing on the table needs the target point x and y")
        if self.onto != TABLE and (self.x is not None or self.y is not None):
            raise ValueError("stacking takes its target from the bottom cube and the "
                             "offset, not x/y")
        return self


class PlaceError(BaseModel):
    """The placed cube's error (metres): measured minus required centre (placing) or
    near bottom corner (stacking)."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    dx: float
    """Along the table x axis (correct by CORRECT(dx = -dx))."""
    dy: float
    along_1: float
    """Along the inward normal of the MVVF (the bottom cube's when stacking, else the
    held cube's)."""
    along_2: float
    """Along the inward normal of the SVVF."""
    max_abs: float
    """The largest of |dx|, |dy|, |along_1|, |along_2|: under the threshold means
    within it in both the table's and the faces' directions."""
    x: float
    """The measured c.t.c. of the cube's centre."""
    y: float
    corner_x: float
    """The measured c.t.c. of its near bottom corner (MVVF and SVVF edges)."""
    corner_y: float
    inward: tuple[tuple[float, float], ...] = ()
    """The inward normals (x-y) of the MVVF and SVVF the error is along (the bottom
    cube's when stacking): the faces the task judges the stack by (WM14)."""


@dataclass(frozen=True, slots=True)
class _Target:
    """The required point (centre or corner, t.c.s.) and the inward face normals (rows)."""

    point: tuple[float, float]
    inward: np.ndarray
    corner: bool
    """Whether ``point`` is for the held cube's near bottom corner (else its centre)."""


def near_faces(cube: CubePlacement, view: HeadModel) -> np.ndarray:
    """Inward normals (rows, x-y) of the cube's MVVF and SVVF as seen from ``view``."""
    faces = visible_faces(cube, camera_position(view))
    if len(faces) < 2:
        raise FeatureNotFound("only one vertical face of the cube is visible: no corner",
                              reason="one_face_visible")
    return np.array([-cube.face_normal(k)[:2] for k in faces[:2]])


def judged_faces(world: WorldModel, name: str, cube: CubePlacement,
                 view: HeadModel) -> np.ndarray:
    """Inward normals (rows, x-y) of the MVVF and SVVF the task judges cube ``name``'s
    stack by: those WM14 stored when they were first needed (5.1.6, "store vs
    recompute"; the cube's faces closest to them now), else as seen from ``view``. Once
    stored they stay: seen nearly edge-on, which side face is the SVVF changes with the
    view, and the offsets of a task must be along the same faces from start to end."""
    if faces_unstored(world, name):
        return near_faces(cube, view)
    return np.array([-closest_face(cube, n)[:2] for n in world.object(name).normals[:2]])


def closest_face(cube: CubePlacement, normal: Sequence[float]) -> np.ndarray:
    """The outward normal of the cube's vertical face closest in direction to ``normal``."""
    n = np.asarray(normal, dtype=np.float64)[:2]
    return max((cube.face_normal(k) for k in range(4)), key=lambda f: float(f[:2] @ n))


def stored_normals(inward: npt.ArrayLike) -> tuple[tuple[float, float, float], ...]:
    """WM14's value for faces of inward normals ``inward`` (rows, x-y)."""
    return tuple((-float(r[0]), -float(r[1]), 0.0) for r in np.asarray(inward))


def faces_unstored(world: WorldModel, name: str) -> bool:
    """Whether WM14 has no faces stored for ``name`` yet (:func:`judged_faces`: the faces
    first needed stay)."""
    return len(world.object(name).normals) < 2


class PLACE_ERROR(Skill[PlaceErrorArgs, PlaceError]):
    """PLACE_ERROR(object, onto=table, x, y | offset, threshold)
    -> dx, dy, along_1, along_2, max_abs, x, y, corner_x, corner_y (5.3 d-f, 5.4 e-f).

    Run after PUTDOWN and FIND_HAND (which stored the hand-mark's image error for
    the square, WM2). Predicts the held cube's vertices from the arm model's hand
    pose, WM4 (the grasp's remaining error along the hand-mark) and the cube size
    (WM5), corrects them by WM2 (5.3 e), centres the camera (5.3 d) and finds one
    with the corner-finder (5.3 f): on the table the near bottom vertex first
    (:data:`PLACE_TRIES`), on a cube the far and near top vertices first
    (:data:`STACK_TRIES`; the near bottom one last, setting aside the bottom cube's
    top vertex, 5.4 e). The vertex goes on its plane by the support hypothesis
    (WM10's height, plus the cube's size for a top vertex), in the run's table
    frame (:func:`to_table_frame`).
    Placing compares the cube's centre with the table point (x, y); stacking
    compares the corner with the bottom cube's near top corner moved by ``offset``
    (5.4 b), along the bottom cube's MVVF and SVVF as WM14 stored them (:func:`judged_faces`).
    After success WM6 := the measured position (fresh), a cube on another cube within
    ``threshold`` is marked stable (WM11: the visual check that lets rule II release it),
    and the bottom cube's faces are stored in WM14 if they were not. Idempotent: it only
    looks.
    """

    name = "PLACE_ERROR"
    idempotent = True
    failure_codes = (FeatureNotFound, GuardViolation, CameraFault)

    def guard_subject(self, args: PlaceErrorArgs, ctx: SkillContext) -> GuardSubject:
        target = None if args.onto == TABLE else args.onto
        position = (args.x, args.y) if args.x is not None and args.y is not None else None
        return GuardSubject(object=args.object, target=target, position=position)

    def command(self, args: PlaceErrorArgs, ctx: SkillContext) -> PlaceError:
        world = ctx.need_world()
        if world.held != args.object:
            raise SkillError(f"PLACE_ERROR measures the held cube, and {args.object} is not "
                             f"held (WM1 = {world.held})")
        obj = world.object(args.object)
        bottom = support_height(world, obj.support)
        pose = ctx.arm.hand_pose()
        along = obj.in_hand.along_y if obj.in_hand is not None else 0.0
        cube = held_cube(pose, obj.size, bottom, along)
        svc = services(ctx)
        correction = svc.correction(world, pose.x, pose.y) or (0.0, 0.0)
        camera = svc.camera
        tries: tuple[tuple[Level, Vertex], ...] = PLACE_TRIES if args.onto == TABLE \
            else STACK_TRIES
        levels = [t[0] for t in tries]
        corner3 = np.asarray(predict_cube_edges(camera.state, cube, levels[0]).corner)
        view = camera.center(corner3)                                    # 5.3 d
        target = self._target(args, world, cube, view)
        exclude: tuple[tuple[float, float], ...] = ()
        if args.onto != TABLE:                                           # 5.4 e
            below = believed_cube(world.object(args.onto))
            exclude = (vertex_prediction(view, below, "top").vertex,)
        reads = 0
        centres: list[tuple[float, float]] = []
        passes = [(t, CORNER_SEARCH, MAX_OFF_PX) for t in tries]
        if args.onto != TABLE:  # then wider, on the top face only (see WIDE_TRIES)
            passes += [(t, RELOCATE_SEARCH,
                        min(RELOCATE_OFF_PX, image_reach(view, vertex_prediction(
                            view, cube, *t).point, CARRY_OFF)))
                       for t in WIDE_TRIES]
        for (level, which), search, max_off in passes:
            if centres and search != CORNER_SEARCH:
                break
            raw = vertex_prediction(view, cube, level, which)            # 5.3 e
            predicted = raw.shifted(*correction)
            feature, n = seek_vertex(ctx.camera, predicted,
                                     exclude=exclude if level == "bottom" else (),
                                     level=level, search=search, max_off=max_off,
                                     record=ctx.record)
            reads += n
            record_feature(ctx, f"{level} {which} corner of {args.object}", view,
                            predicted.vertex,
                            None if feature is None else feature.vertex, n)
            if feature is None:
                continue
            # 5.3 f: the support hypothesis (a top vertex: the known cube size above it)
            at = to_table_frame(ctx, view, view.back_project(*feature.vertex).intersect_z(
                cube.height(level)), cube.height(level))
            centres.append(centre_from_corner(cube, np.asarray(raw.point), at))
            if args.onto == TABLE or len(centres) == MEASURES:
                break
        if not centres:
            raise FeatureNotFound(f"no corner of the held {args.object} was found",
                                  reason="corner_not_found", object=args.object,
                                  windows_read=reads, predicted=list(predicted.vertex))
        x, y = combine(centres)
        near = corner_towards(cube, target.inward)  # the target's end (edge-on faces)
        corner = near + np.array([x - cube.x, y - cube.y])
        result = error_of(corner, (x, y), target)
        log.debug("%s placed %.3f, %.3f in off", args.object, result.dx / INCH,
                  result.dy / INCH)
        return result

    @staticmethod
    def _target(args: PlaceErrorArgs, world: WorldModel, held: CubePlacement,
                view: HeadModel) -> _Target:
        if args.x is not None and args.y is not None:  # on the table (the args' check)
            return _Target((args.x, args.y), near_faces(held, view), corner=False)
        return PLACE_ERROR.target_of(args.onto, args.offset, world, view)

    @staticmethod
    def target_of(onto: str, offset: tuple[float, float], world: WorldModel,
                  view: HeadModel) -> _Target:
        """The required near bottom corner on ``onto`` (5.4 b) from its c.t.c."""
        below = world.object(onto)
        if below.ctc is None or below.ctc_status != "fresh":
            raise GuardViolation(f"the c.t.c. of {onto} are not known for its current "
                                 "location", rule="I",
                                 facts={f"objects.{onto}.ctc_status": below.ctc_status})
        cube = believed_cube(below)
        inward = judged_faces(world, onto, cube, view)
        corner = corner_towards(cube, inward)
        point = corner + inward.T @ np.asarray(offset, dtype=np.float64)
        return _Target((float(point[0]), float(point[1])), inward, corner=True)

    def after_success(self, args: PlaceErrorArgs, result: PlaceError, world: WorldModel,
                      ctx: SkillContext) -> None:
        obj = world.object(args.object)
        bottom = support_height(world, obj.support)
        yaw = fold_yaw(ctx.arm.hand_pose().yaw)
        world.set_ctc(args.object, Pose(x=result.x, y=result.y, z=bottom + obj.size / 2,
                                        yaw=yaw))
        if obj.support not in (None, TABLE) and result.max_abs < args.threshold:
            world.set_stable(args.object, True)
        if args.onto != TABLE and faces_unstored(world, args.onto) and result.inward:
            world.set_normals(args.onto, stored_normals(result.inward))


# ------------------------------------------------------------------- STACK_ERROR


class StackErrorArgs(SkillArgs):
    object: str = Field(description="The top cube, released on onto.")
    onto: str = Field(description="The bottom cube the top cube was released on.")
    offset: tuple[Length, Length] = Field((0.0, 0.0), description=(
        "As PLACE_ERROR's (two lengths, e.g. [\"0.1 in\", \"0.1 in\"])."))
    threshold: Length = Field(default=0.1 * INCH, gt=0.0, description=(
        "The stack is good when its error is under this in every direction (a length, e.g. "
        "\"1.5 in\")."))
    sight_margin: Length = Field(default=0.0, ge=0.0, description=(
        "The part of the plan's margin under its tolerance that covers the check's own "
        "error along the line of sight at the depression the margin was measured at "
        "(:data:`SIGHT_REFERENCE`); seen more shallowly the error grows, and the stack "
        "must pass wherever along the line of sight the growth may put it (0: no such "
        "allowance)."))
    sight_error: Length = Field(default=0.0, ge=0.0, description=(
        "The check's own error along the line of sight at that depression as measured "
        "(its tail, docs/tuning.md); where it is larger than sight_margin, the stack must "
        "pass with the difference too, wherever along the line of sight it may put it (0: "
        "the margin covers it)."))


SIGHT_REFERENCE = 0.5
"""The sine of the depression from the lens to a stack's top corner at which the stack
plan's margins were measured: the default family's stacks, 27-31 in from a lens 17 in
above the table, 2.75 in high (docs/envelope.md item 11)."""


def sight_extra(view: HeadModel, point: np.ndarray, margin: float,
                error: float = 0.0) -> float:
    """How much farther than ``margin`` the check's error along the line of sight may reach
    at ``point`` (the top cube's top corner): ``error`` (at least ``margin``) at the
    reference depression; a head-angle error moves the point measured at the top's
    height against the one on the table by the height times the angle over the
    depression's sine squared, so it grows as (reference sine / sine) squared (5.4 f;
    docs/envelope.md items 11, 14)."""
    reach = max(margin, error)
    cam = np.asarray(camera_position(view), dtype=np.float64)
    d = np.asarray(point, dtype=np.float64)[:3] - cam
    sin = float(-d[2] / max(float(np.linalg.norm(d)), 1e-9))
    if reach <= 0.0 or sin <= 0.0:
        return 0.0
    return max(0.0, reach * (SIGHT_REFERENCE / sin) ** 2 - margin)


TOP_EDGE_SHIFT_ERROR = 0.02
"""How far a height shift from top-edge measurements (LOCATE_TOP_EDGES' corner against the
bottom vertex under it) may be from the camera model's, per height (0.03 in over a 1.5 in
cube: p95 0.027 in, max 0.033 in over 70 tune-range scenes, docs/tuning.md "The run's
height shift with the hand away")."""


def shift_doubt(shift: HeightShift | None, view: HeadModel, point: np.ndarray,
                lower: float) -> float:
    """How far along the line of sight the run's height shift may misplace ``point``
    against the point under it at height ``lower`` in ``view``: :data:`DOUBT_SIGMAS`
    standard deviations of the head's tilt error the run's evidence leaves (TILT_PRIOR
    where nothing measured it), times what that error does there, which the check and
    the feedback loop it verifies share (docs/envelope.md items 15, 20). A shift without
    tilt evidence (a file written before it was pooled): nothing after HEIGHT_SHIFT, else
    the top-edge shift's error over that height."""
    tilt = shift.tilt() if shift is not None else (0.0, TILT_PRIOR)
    if tilt is None:  # a shift per height without evidence
        if shift is not None and shift.source == "vertical_edge":
            return 0.0
        return TOP_EDGE_SHIFT_ERROR * max(0.0, float(point[2]) - lower)
    reach = height_sensitivity(view.params, view.pan, view.tilt, view.foc, point, lower,
                               tilt[0])
    return DOUBT_SIGMAS * tilt[1] * reach


DOUBT_SIGMAS = 2.0
"""How many standard deviations of the tilt error the check allows for."""


def combined_extra(margin: float, own: float, doubt: float) -> float:
    """The allowance beyond ``margin`` for the check's own error (the finders': the margin
    and ``own``, its growth seen shallowly) and the height shift's (``doubt``, the tilt
    estimate's): independent errors, so their bounds add in quadrature."""
    return math.hypot(margin + own, doubt) - margin


class STACK_ERROR(Skill[StackErrorArgs, PlaceError]):
    """STACK_ERROR(object, onto, offset, threshold) -> dx, dy, along_1, along_2, max_abs,
    x, y, corner_x, corner_y: the stack checked once more after the release, with the hand
    out of the way (after LOCATE_TOP_EDGES of the top cube, whose view it uses). Both
    cubes' near corners are measured in that one view, each from its near vertical edge
    and the top edge crossing it (:func:`near_corner`), so the check shares neither the
    camera model's error of other views (a pot's or the focus's drift moves every ray of a
    view alike, 5.4 f) nor the top edges' intersection's slide with the feedback loop's
    measurement. Fails ``tolerance`` when the error is not under ``threshold``, so a stack
    the loop misjudged ends as a known failure, never as a claimed success, and
    ``perception.not_found`` when a corner is not found (the stack is not checked). When
    it passes, the top cube gets the bottom cube's faces in WM14 (a tower's next storey
    is judged along them). Idempotent: it only looks."""

    name = "STACK_ERROR"
    idempotent = True
    failure_codes = (ToleranceNotReached, GuardViolation, FeatureNotFound, CameraFault)

    def command(self, args: StackErrorArgs, ctx: SkillContext) -> PlaceError:
        world = ctx.need_world()
        view = services(ctx).camera.state
        top = world.object(args.object)
        if top.ctc is None or top.ctc_status != "fresh":
            raise GuardViolation(f"the c.t.c. of {args.object} are not known for its "
                                 "current location", rule="I",
                                 facts={f"objects.{args.object}.ctc_status": top.ctc_status})
        believed_top = believed_cube(top)
        below = believed_cube(world.object(args.onto))
        believed = PLACE_ERROR.target_of(args.onto, args.offset, world, view)
        # 5.4 f: both near corners in one view, centred between the top cube's top corner
        # and the bottom cube's bottom corner (its top edges lie 2-3 raster units from the
        # top cube's bottom edges, and are taken for them: the table edge is clean)
        a = np.asarray(predict_cube_edges(view, believed_top, "top").corner)
        # a bottom cube on another cube: at its top (its bottom edges lie on the lower
        # cube's top edges, docs/envelope.md item 1)
        level: Level = "bottom" if abs(below.bottom) < 1e-6 else "top"
        b = np.asarray(predict_cube_edges(view, below, level).corner)
        view = services(ctx).camera.center((a + b) / 2)
        try:
            corner, point = self._corners(ctx, view, args, believed_top, below, level)
        except FeatureNotFound:
            # a bright light saturates the faces: through the green filter (2.1.3), which
            # passes about half the light, as LOOK_AGAIN does
            with through_filter(ctx.camera, SATURATION_FILTER):
                corner, point = self._corners(ctx, view, args, believed_top, below, level)
        found_top = moved_to(believed_top, corner, view)
        inward = judged_faces(world, args.onto, below, view)
        # the corners measured are this view's near ones; the judged faces' may be at the
        # other end of an MVVF seen with its SVVF edge-on (docs/envelope.md)
        point = point + corner_towards(below, inward) - _near(view, below)
        corner = corner + corner_towards(found_top, inward) - _near(view, found_top)
        point = point + inward.T @ np.asarray(args.offset, dtype=np.float64)
        target = _Target((float(point[0]), float(point[1])), inward, corner=True)
        result = error_of(corner, (found_top.x, found_top.y), target)
        # what the world model alone (WM6 of both, from other views) would have said
        wm = error_of(corner_towards(believed_top, inward), (believed_top.x, believed_top.y),
                      believed)
        top_corner = np.array([corner[0], corner[1], found_top.bottom + found_top.size])
        extra = combined_extra(
            args.sight_margin, sight_extra(view, top_corner, args.sight_margin,
                                           args.sight_error),
            shift_doubt(ctx.run.height_shift, view, top_corner, below.height(level)))
        worst = result
        sight = sight_direction(view, top_corner)
        if extra > 0.0 and sight is not None:  # where along the line of sight it may be
            u = sight * extra
            worst = max((error_of(corner + sign * u, (found_top.x + sign * u[0],
                                                      found_top.y + sign * u[1]), target)
                         for sign in (1.0, -1.0)), key=lambda e: e.max_abs)
        return judged(args, ctx, result, wm, worst=worst, extra=extra)

    def after_success(self, args: StackErrorArgs, result: PlaceError, world: WorldModel,
                      ctx: SkillContext) -> None:
        # WM14: the faces the stack was judged by stay the bottom cube's, and become the
        # top cube's (set down parallel to them): a cube stacked on it next is judged by
        # the same faces (a tower's storeys, as the goals name them)
        inward = np.asarray(result.inward)
        if len(inward) < 2:
            return
        if faces_unstored(world, args.onto):
            world.set_normals(args.onto, stored_normals(inward))
        top = believed_cube(world.object(args.object))
        world.set_normals(args.object, stored_normals(
            np.array([-closest_face(top, -r)[:2] for r in inward])))

    @staticmethod
    def _corners(ctx: SkillContext, view: HeadModel, args: StackErrorArgs,
                 top: CubePlacement, below: CubePlacement, level: Level
                 ) -> tuple[np.ndarray, np.ndarray]:
        """The top cube's near top corner and the bottom cube's near corner at ``level``."""
        return (near_corner(ctx, view, args.object, top, "top", below),
                near_corner(ctx, view, args.onto, below, level, top, on_cube=level == "top"))



def judged(args: StackErrorArgs, ctx: SkillContext, result: PlaceError,
           world_model: PlaceError, *, worst: PlaceError | None = None,
           extra: float = 0.0) -> PlaceError:
    """STACK_ERROR's result recorded (with what the world model alone said) and judged
    against the threshold; ``worst``: the result moved ``extra`` along the line of sight
    the way that is worse (:func:`sight_extra`), which must pass too: a stack that passes
    where it was measured but not there is not yet known to hold, and is corrected
    (RESTACK) until it passes both ways or the plan gives up knowingly."""
    ctx.record("measurement", what=f"stack error of {args.object}",
               error=[result.dx, result.dy], max_abs=result.max_abs,
               world_model_error=[world_model.dx, world_model.dy],
               sight_extra=extra, worst_max_abs=(worst or result).max_abs)
    if result.max_abs >= args.threshold:
        raise ToleranceNotReached(
            f"{args.object} rests {result.max_abs / INCH:.3f} in from where it should "
            f"on {args.onto} (threshold {args.threshold / INCH:.3f} in)",
            dx=result.dx, dy=result.dy, max_abs=result.max_abs)
    if worst is not None and worst.max_abs >= args.threshold:
        raise ToleranceNotReached(
            f"{args.object} rests {result.max_abs / INCH:.3f} in from where it should on "
            f"{args.onto}, but seen this shallowly the check's error along the line of "
            f"sight may be {extra / INCH:.3f} in more than the plan's margin: "
            f"{worst.max_abs / INCH:.3f} in, not under {args.threshold / INCH:.3f} in",
            dx=result.dx, dy=result.dy, max_abs=result.max_abs, sight_extra=extra)
    return result


def _near(view: HeadModel, cube: CubePlacement) -> np.ndarray:
    """The x-y of the cube's near top (and bottom) corner as seen from ``view``."""
    return np.asarray(predict_cube_edges(view, cube, "top").corner)[:2]


def moved_to(cube: CubePlacement, near: np.ndarray, view: HeadModel) -> CubePlacement:
    """The cube moved so that its near corner (from ``view``) is at ``near``."""
    d = np.asarray(near)[:2] - _near(view, cube)
    return CubePlacement(cube.x + float(d[0]), cube.y + float(d[1]), cube.bottom, cube.size,
                         cube.yaw)


def near_corner(ctx: SkillContext, view: HeadModel, name: str, cube: CubePlacement,
                level: Level, other: CubePlacement, *, on_cube: bool = False) -> np.ndarray:
    """The x-y (table frame) of a cube's near vertical edge (the MVVF's and SVVF's)
    located in ``view`` (:func:`~planexec.skills.vertical_edge.vertical_edge_corner`), put
    on that level's plane; where the vertical edge is not found, the corner's two edges
    looked at three times (:func:`agreed_edges`). Raises ``perception.not_found`` when
    neither gives the corner: the stack is then not checked."""
    image, reads, end = vertical_edge_corner(ctx, view, cube, level, other, on_cube=on_cube)
    record_feature(ctx, f"near {level} corner of {name} (vertical edge)", view, end, image,
                   reads)
    if image is None:  # two faces alike in this light: no vertical edge
        image = agreed_edges(ctx, view, name, cube, level)
    if image is None:
        raise FeatureNotFound(f"the near vertical edge of {name} was not found with a "
                              f"crossing {level} edge: the stack is not checked",
                              reason="corner_not_found", object=name, windows_read=reads)
    height = cube.height(level)
    at = view.back_project(*image).intersect_z(height)  # type: ignore[attr-defined]
    return to_table_frame(ctx, view, at, height)[:2]


def agreed_edges(ctx: SkillContext, view: HeadModel, name: str, cube: CubePlacement,
                 level: Level) -> ImagePoint | None:
    """The image of the near corner at ``level`` from its two edges' intersection, looked at
    :data:`LOOKS` times and taken (their mean) only when every look lies within
    :data:`LOOKS_AGREE_PX` of it: one look slides 3-5 raster units (:func:`near_corner`),
    looks that agree have not slid apart. None when an edge is not found or they
    disagree."""
    corners = []
    for _ in range(LOOKS):
        try:
            found = locate_cube_corner(ctx.camera, view, cube, level)
        except FeatureNotFound:
            return None
        corners.append(found.image_corner)
    mean = np.mean(np.asarray(corners, dtype=np.float64), axis=0)
    spread = max(math.dist(c, mean) for c in corners)
    ctx.record("measurement", what=f"{level} edges of {name}, {LOOKS} looks",
               found=[float(v) for v in mean], spread=spread)
    if spread > LOOKS_AGREE_PX:
        return None
    return ImagePoint((float(mean[0]), float(mean[1])))


LOOKS = 3
"""Looks at the top edges when the near vertical edge is not found."""
LOOKS_AGREE_PX = 1.0
"""...and how close every look must be to their mean (raster units): the slide that made the
(e) of docs/envelope.md spread the looks by 3.2 units."""


def error_of(corner: np.ndarray, centre: tuple[float, float], target: _Target) -> PlaceError:
    """PLACE_ERROR's result for a cube measured at ``corner`` (near bottom) and
    ``centre`` against ``target``."""
    measured = (float(corner[0]), float(corner[1])) if target.corner else centre
    err = np.subtract(measured, target.point)
    a1, a2 = (float(v) for v in target.inward @ err)
    dx, dy = float(err[0]), float(err[1])
    return PlaceError(dx=dx, dy=dy, along_1=a1, along_2=a2,
                      max_abs=max(abs(dx), abs(dy), abs(a1), abs(a2)), x=centre[0],
                      y=centre[1], corner_x=float(corner[0]), corner_y=float(corner[1]),
                      inward=tuple((float(r[0]), float(r[1])) for r in target.inward))


