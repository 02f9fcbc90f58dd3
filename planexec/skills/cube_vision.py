"""Cube vision skills of the placing and stacking tasks (thesis 5.3, 5.4, 6.4, rule V).

- LOCATE_TOP_EDGES (5.4 b): the two top edges of a cube standing free, located
  as lines, intersected, and turned into the cube's c.t.c. with its known height
  (their directions measure its yaw; through a colour filter in a bright light).
- LOCATE_CUBE (6.4): a cube found again on its support (after a bump or a slip)
  by its nearest bottom vertex, which stays in view when another cube sits on it; a
  cube that fell out of the hand, wherever it can have fallen.
- PLACE_ERROR (5.3 c-f, 5.4 e-f): the held cube's corner located near its
  prediction from the hand transformation, WM4 and the cube size, corrected by
  FIND_HAND's image error (WM2 of the square), turned into c.t.c. with the
  support hypothesis and compared with the required position.
- CHECK_EMPTY (rule V): the corner-finder finding nothing at the place is the
  success; plans turn the ``perception.not_found`` failure into ``{empty: true}``
  with an ``answer`` route.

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
from dataclasses import dataclass
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from planexec.errors import (
    FeatureNotFound,
    GuardViolation,
    SkillError,
    TaskRejected,
    ToleranceNotReached,
)
from planexec.geometry.table import TABLE_HALF, fold_yaw
from planexec.hw.window import Window
from planexec.perception.corner.types import Feature, FeatureQuery
from planexec.perception.edges import (
    CubeCornerFound,
    CubePlacement,
    Level,
    held_cube,
    locate_cube_corner,
    predict_cube_edges,
    visible_faces,
)
from planexec.perception.handmark import WINDOW, default_finder, window_at
from planexec.perception.predict import (
    HeadModel,
    PredictedCorner,
    camera_position,
    image_of,
    predict_corner,
)
from planexec.skills.base import Skill, SkillContext
from planexec.skills.grasp_geometry import grasp_offset
from planexec.skills.run_state import HeightShift
from planexec.skills.services import services
from planexec.units import INCH, Angle, Length
from planexec.world import TABLE, GuardSubject, ObjectState, Pose, WorldModel

log = logging.getLogger(__name__)

CORNER_TOLERANCE = 1 - math.cos(math.radians(20.0))
"""TOLER for a cube's vertex: the form is predicted from the believed yaw."""
CORNER_SEARCH = 1
"""Spiral search space around the (corrected) predicted vertex."""
CANDIDATES = 3
"""Corners asked of the first window, so a neighbour's vertex can be set aside (5.4 e)."""
MAX_OFF_PX = 8.0
"""A vertex farther than this from the corrected prediction is not the held cube's: the
hand-mark correction leaves only the grasp's remaining error (under 0.1 in, ~4 units)."""
PLACE_TRIES: tuple[tuple[Level, Vertex], ...] = (("bottom", "near"), ("top", "far"),
                                                 ("top", "near"))
"""Vertices PLACE_ERROR seeks, in order, for a cube on the table: the near bottom vertex
is a corner against the dark table (0.03-0.7 raster units from the true image)."""
STACK_TRIES: tuple[tuple[Level, Vertex], ...] = (("top", "far"), ("top", "near"),
                                                 ("bottom", "near"))
"""...and on another cube: its bottom edges lie 3 raster units from the bottom cube's top
edges at 0.08 V contrast, and the near top vertex is a three-region junction half hidden
by the finger (its corner comes 1.3-2.2 raster units from the true image: the plans'
margin covers it; holding it to 3 units of the prediction failed 13 of 30 drifted
stacks); the far top vertex is the top face's corner against the table behind, when the
back finger leaves it clear (measured: often it does not)."""
WIDE_TRIES: tuple[tuple[Level, Vertex], ...] = (("top", "far"), ("top", "near"))
"""On a stack, when no vertex is found near its prediction, the top face's vertices are
sought again over a wider search (as LOCATE_CUBE's): the held cube may sit farther off
than the grasp's remaining error after a carry (stack seeds 1062, 1084: 0.2-0.45 in).
A vertex taken wrongly there is caught by the check after the release (STACK_ERROR)."""

YAW_MEASURED = math.radians(3.0)
"""LOCATE_TOP_EDGES takes the yaw its two found edges give (their directions as found)
instead of the believed one when they differ by more than this: the free top edges are
then the better measurement (the held cube's yaw is the hand's, never measured, so the
check after the release must not share it). Measured (bench/tasks.py stack, seeds
1000-1019, 44 top-edge locations): the found edges differ from the believed yaw by at
most 1.6 degrees (median 0.35)."""
BOTTOM_TRY: tuple[tuple[Level, Vertex], ...] = (("bottom", "near"),)
"""The vertex LOCATE_CUBE seeks: the near bottom one, against its support."""
MEASURES = 2
"""On a stack PLACE_ERROR takes two vertices when it can and combines them
(:func:`combine`): one junction corner is good to 1-2 raster units only."""
AGREE = 0.06 * INCH
"""Two vertex measurements closer than this are averaged; otherwise the first (the
more reliable vertex, in the order tried) is kept."""
MAX_HEIGHT_SHIFT = 0.05 * INCH
"""A larger top-to-bottom shift over one cube is taken for a finder's mistake and ignored
(measured: the helpful shifts were 0.03-0.05 in; one of 0.068 in turned a good stack into
a claimed success 0.138 in off)."""
RELOCATE_SEARCH = 2
RELOCATE_OFF_PX = 3 * WINDOW
"""LOCATE_CUBE looks wider: a bumped cube may have slid (6.4: about 0.15 in, more)."""
SAME_VERTEX_PX = 2.0
"""A found vertex this close to another cube's predicted vertex is that cube's."""
EMPTY_REASONS = frozenset({"uniform_window", "one_histogram_peak", "no_boundary"})
"""Corner-finder outcomes that mean nothing is in a window (CHECK_EMPTY); any other
outcome (a feature, a rejected fit, a line where a corner was asked) is an edge there."""


class _Args(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class CubeFound(BaseModel):
    """Where a cube was found (c.t.c., metres): its centre, its corner, how far it moved."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    x: float
    y: float
    z: float
    """Height of the cube's centre."""
    corner_x: float
    corner_y: float
    moved: float
    """Horizontal distance from the c.t.c. believed before (a bump shows here)."""
    yaw: float | None = None
    """The yaw found (a dropped cube, or top edges turned from the belief), else None:
    the believed yaw is kept."""
    on: str | None = None
    """Where a dropped cube was found resting: ``table`` or a cube's name."""


# ------------------------------------------------------------------ helpers


def believed_cube(obj: ObjectState) -> CubePlacement:
    """The cube as the world model places it (WM6 if current, else WM8)."""
    pose = obj.best_pose() or obj.ctc or obj.htc
    if pose is None:
        raise SkillError(f"the world model has no position for {obj.name}")
    return CubePlacement(pose.x, pose.y, pose.z - obj.size / 2, obj.size, pose.yaw)


def support_height(world: WorldModel, support: str | None) -> float:
    """Height of the plane the support hypothesis puts a cube's bottom on (5.1.4)."""
    if support is None:
        raise SkillError("the cube is not resting on anything (WM10): the support "
                         "hypothesis needs a support; PUTDOWN first")
    if support == TABLE:
        return 0.0
    below = world.object(support)
    pose = below.best_pose() or below.ctc
    if pose is None:
        raise SkillError(f"the height of {support}'s top is unknown")
    return pose.z + below.size / 2


Vertex = Literal["near", "far"]
"""Which vertex of a level: ``near``, shared by the MVVF and SVVF edges; ``far``, the
other end of the SVVF's edge (for the top face: a corner against the table behind)."""


def vertex_prediction(view: HeadModel, cube: CubePlacement, level: str,
                      which: Vertex = "near") -> PredictedCorner:
    """The image of a vertex of the cube's face at ``level`` (see :data:`Vertex`), with
    the form of the face's corner there."""
    edges = predict_cube_edges(view, cube, level)  # type: ignore[arg-type]
    if edges.corner is None:
        raise FeatureNotFound("only one vertical face of the cube is visible: no corner",
                              reason="one_face_visible")
    v = np.asarray(edges.corner)
    (m_end,), (s_end,) = ([p for p in cube.face_edge(k, level)  # type: ignore[arg-type]
                           if np.linalg.norm(p - v) > 1e-9] for k in edges.faces)
    if which == "near":
        return predict_corner(view, v, m_end, s_end)
    return predict_corner(view, s_end, v, s_end + (m_end - v))


def seek_vertex(source: object, predicted: PredictedCorner, *,
                exclude: tuple[tuple[float, float], ...] = (),
                level: Level = "bottom", search: int = CORNER_SEARCH,
                max_off: float = MAX_OFF_PX, apart: float = SAME_VERTEX_PX
                ) -> tuple[Feature | None, int]:
    """The corner-finder on a predicted cube vertex. Candidates within ``apart`` raster
    units of an ``exclude`` point (another cube's vertex, 5.4 e) are set aside; the one
    nearest the prediction is taken. A top vertex is sought as the corner
    of the top face, the lightest region (3.3 BKGR ``high``): with the fingers hiding the
    middle of the MVVF, the three-region junction there otherwise gives only lines.
    Returns the feature (or None) and the windows read."""
    find = default_finder()
    window = window_at(*predicted.vertex, size=WINDOW,
                       frame_shape=source.frame_shape)  # type: ignore[attr-defined]
    insides: tuple[Literal["light"] | None, ...] = ("light", None) if level == "top" \
        else (None,)
    searches = (-CANDIDATES, search) if exclude else (search,)
    queries = [FeatureQuery(kind="corner", search=s, tolerance=CORNER_TOLERANCE,
                            form=predicted.form, match="both", inside=inside)
               for inside in insides for s in searches]
    reads = 0
    for q in queries:
        result = find(source, window, q)  # type: ignore[arg-type]
        reads += result.windows_read
        keep = [f for f in result.features if not f.is_line
                and math.dist(f.vertex, predicted.vertex) < max_off
                and all(math.dist(f.vertex, e) > apart for e in exclude)]
        if keep:
            return min(keep, key=lambda f: math.dist(f.vertex, predicted.vertex)), reads
    return None, reads


def centre_from_corner(cube: CubePlacement, predicted_corner: np.ndarray,
                       found_corner: np.ndarray) -> tuple[float, float]:
    """The cube's centre from its located corner: the predicted corner-to-centre offset
    (the yaw's error is neglected, 5.1.4) applied to the found corner."""
    return (float(found_corner[0] - (predicted_corner[0] - cube.x)),
            float(found_corner[1] - (predicted_corner[1] - cube.y)))


def combine(centres: list[tuple[float, float]]) -> tuple[float, float]:
    """One centre from the vertices measured: their mean if they agree within
    :data:`AGREE`, else the first (the vertices are tried most reliable first)."""
    if len(centres) > 1 and math.dist(centres[0], centres[1]) < AGREE:
        return (float(np.mean([c[0] for c in centres])),
                float(np.mean([c[1] for c in centres])))
    return centres[0]


def _record_feature(ctx: SkillContext, what: str, view: HeadModel, predicted: tuple[float, float],
                    found: tuple[float, float] | None, reads: int) -> None:
    ctx.record("measurement", what=what, predicted=[float(v) for v in predicted],
               found=None if found is None else [float(v) for v in found], windows_read=reads,
               head=[float(view.pan), float(view.tilt), float(view.foc)])


# ------------------------------------------------------------ LOCATE_TOP_EDGES


class LocateArgs(_Args):
    object: str
    """The cube to locate."""
    measure_yaw: bool = False
    """Take the yaw the found edges give whatever it is (a cube whose yaw is not known
    well: one found again after it fell), not only when it is off by more than
    :data:`YAW_MEASURED`."""
    yaw_search: Angle = Field(0.0, ge=0.0, le=math.radians(20.0))
    """If the edges are not found at the believed yaw, look for them at this much more
    and less too (a cube held, or fallen, at a slight angle: the edge-finder allows
    only 6 degrees in the image); a find there gives the yaw measured."""
    filter: Literal["clear", "red", "green", "blue"] = "clear"
    """Look through this filter of the camera's filter wheel (2.1.3), then turn back
    to clear: a colour filter passes about half the light, so in a bright light where a
    cube's faces all saturate the vidicon its edges show again."""


class LocateTopEdges(Skill):
    """LOCATE_TOP_EDGES(object) -> x, y, z, corner_x, corner_y, moved (5.4 b).

    Centres the camera on the cube's top face, predicts the top edges of its MVVF
    and SVVF from the world model (WM6, WM5), locates them as lines with the
    corner-finder, intersects them and, with the cube's known height, gets the
    c.t.c. of the corner and hence of the cube. For a cube on the table it also
    finds the bottom end of the same vertical edge in the same view: the difference
    is the run's c.t.c. shift per height, which puts every later measurement at
    another height in the table's frame (see ``_height_shift``). After success
    WM6 := that position (WM7 fresh). Needs rule I (a current c.t.c. to predict
    from). Idempotent: it only looks. Fails with ``perception.not_found`` when an
    edge is not found.
    """

    name = "LOCATE_TOP_EDGES"
    Args = LocateArgs
    Result = CubeFound
    guards = ("I",)
    idempotent = True
    failure_codes = (FeatureNotFound,)

    def command(self, args: BaseModel, ctx: SkillContext) -> CubeFound:
        assert isinstance(args, LocateArgs)
        if args.filter == "clear":
            return self._locate(args, ctx)
        ctx.camera.set_filter(args.filter)
        try:
            return self._locate(args, ctx)
        finally:
            ctx.camera.set_filter("clear")

    def _locate(self, args: LocateArgs, ctx: SkillContext) -> CubeFound:
        world = _world(ctx)
        obj = world.object(args.object)
        cube = believed_cube(obj)
        camera = services(ctx).camera
        view = camera.center((cube.x, cube.y, cube.bottom + cube.size))
        guesses = [cube.yaw]
        if args.yaw_search:
            guesses += [cube.yaw + args.yaw_search, cube.yaw - args.yaw_search]
        found: CubeCornerFound | None = None
        for k, guess in enumerate(guesses):
            trial = CubePlacement(cube.x, cube.y, cube.bottom, cube.size, guess)
            try:
                found = locate_cube_corner(ctx.camera, view, trial, "top")
            except FeatureNotFound as exc:
                _record_feature(ctx, f"top edges of {args.object}", view,
                                (math.nan, math.nan), None,
                                int(exc.details.get("windows_read", 0)))
                if k == len(guesses) - 1:
                    raise
                continue
            cube = trial
            break
        assert found is not None
        _record_feature(ctx, f"top edges of {args.object}", view, found.predicted_corner,
                        found.image_corner, found.windows_read)
        yaw = edges_yaw(view, found, cube.yaw)
        turned = args.measure_yaw or k > 0 or abs(yaw - guesses[0]) > YAW_MEASURED
        if turned:  # the edges say the cube is turned: its corner-to-centre offset too
            ctx.record("measurement", what="yaw from top edges", believed=cube.yaw, found=yaw)
            cube = CubePlacement(cube.x, cube.y, cube.bottom, cube.size, yaw)
        predicted = np.asarray(predict_cube_edges(view, cube, "top").corner)
        if abs(cube.bottom) < 1e-6:
            corner = self._height_shift(ctx, view, cube, found)
        else:
            corner = to_table_frame(ctx, found.corner, cube.bottom + cube.size)
        x, y = centre_from_corner(cube, predicted, corner)
        return CubeFound(x=x, y=y, z=cube.bottom + cube.size / 2,
                         corner_x=float(corner[0]), corner_y=float(corner[1]),
                         moved=math.hypot(x - cube.x, y - cube.y),
                         yaw=yaw if turned else None)

    def after_success(self, args: BaseModel, result: BaseModel | None, world: WorldModel,
                      ctx: SkillContext) -> None:
        _store_found(args, result, world)

    @staticmethod
    def _height_shift(ctx: SkillContext, view: HeadModel, cube: CubePlacement,
                      found: CubeCornerFound) -> np.ndarray:
        """The same vertical edge's bottom end, sought in the same view: its c.t.c. on the
        table and the top's on the top plane should coincide; what separates them is the
        camera model's error, which changes with height (a pot offset turns every ray),
        and the two finders' biases. Measured on drifted scenes (bench/tasks.py, up to 20
        raster units): 0.03-0.05 in over a 1.5 in cube; without this shift 3 of 30 drifted
        stacks claimed success 0.10-0.17 in off, with it none. The shift per height is
        kept for the run (:func:`to_table_frame`); returns the corner in the table frame
        (the bottom one, or the top one if the bottom is not found)."""
        shift = (found.image_corner[0] - found.predicted_corner[0],
                 found.image_corner[1] - found.predicted_corner[1])
        predicted = vertex_prediction(view, cube, "bottom").shifted(*shift)
        feature, reads = seek_vertex(ctx.camera, predicted)
        _record_feature(ctx, "bottom corner under the top one", view, predicted.vertex,
                        None if feature is None else feature.vertex, reads)
        top = np.asarray(found.corner, dtype=np.float64)
        height = float(top[2])
        if feature is None or height <= 0.0:
            return top
        bottom = view.back_project(*feature.vertex).intersect_z(0.0)  # type: ignore[attr-defined]
        k = line_of_sight((top[:2] - bottom[:2]) / height, view, top)
        if float(np.hypot(*k)) * height > MAX_HEIGHT_SHIFT:
            log.info("top and bottom corners %.3f in apart: not one edge; no height shift",
                     float(np.hypot(*k)) * height / INCH)
            return top
        ctx.run.learn_height_shift(HeightShift(x=float(k[0]), y=float(k[1])), ctx.record)
        ctx.record("measurement", what="height_shift", per_m=[float(k[0]), float(k[1])],
                   over_cube_in=[float(k[0] * height / INCH), float(k[1] * height / INCH)])
        return np.array([bottom[0], bottom[1], 0.0])


def line_of_sight(k: np.ndarray, view: HeadModel, at: np.ndarray) -> np.ndarray:
    """The part of a height shift along the camera's horizontal line of sight to ``at``: a
    tilt (or range) error moves c.t.c. along it in proportion to the height, while the
    lateral part over one cube is mostly the two finders' noise. Measured (bench/tasks.py
    stack, seeds 1000-1099, the final check against truth): the full shift left the lateral
    error's spread at 0.018 in, none at 0.013 in; along the line of sight the shift helps
    (0.016 in with it, 0.027 in without)."""
    cam = np.asarray(camera_position(view), dtype=np.float64)[:2]
    u = np.asarray(at, dtype=np.float64)[:2] - cam
    norm = float(np.hypot(*u))
    if norm < 1e-9:
        return np.asarray(k, dtype=np.float64)
    u /= norm
    return u * float(u @ np.asarray(k, dtype=np.float64))


def to_table_frame(ctx: SkillContext, point: np.ndarray, height: float) -> np.ndarray:
    """A c.t.c. measured on the plane z = ``height`` expressed as the camera would give
    it on the table (minus the run's height shift, see LOCATE_TOP_EDGES), so measurements
    at different heights compare (5.4 f: top cube against bottom cube)."""
    k = ctx.run.height_shift
    out = np.asarray(point, dtype=np.float64).copy()
    if k is not None:
        out[0] -= k.x * height
        out[1] -= k.y * height
    return out


def _store_found(args: BaseModel, result: BaseModel | None, world: WorldModel) -> None:
    assert isinstance(result, CubeFound)
    name: str = args.object  # type: ignore[attr-defined]
    obj = world.object(name)
    yaw = obj.ctc.yaw if obj.ctc is not None else (obj.htc.yaw if obj.htc else 0.0)
    if result.yaw is not None:
        yaw = fold_yaw(result.yaw)
    world.set_ctc(name, Pose(x=result.x, y=result.y, z=result.z, yaw=yaw))


# ----------------------------------------------------------------- LOCATE_CUBE


class LocateCubeArgs(_Args):
    object: str
    """The cube to locate."""
    dropped: bool = False
    """The cube slipped out of the hand during a move (``hardware.grip_slipped``): look
    for it on a known cube under the hand, then on the table along the way from where
    it was to under the hand."""


class LocateCube(Skill):
    """LOCATE_CUBE(object, dropped=false) -> x, y, z, corner_x, corner_y, moved (6.4:
    "locate the bottom cube again each time after the top cube was placed on it").

    Finds the cube's near bottom vertex (the corner its MVVF and SVVF bottom edges
    make against its support) near the prediction from its last known position
    (WM6, even if stale, else WM8), searching wider than PLACE_ERROR, and puts it on
    the support plane (support hypothesis). With ``dropped`` (the cube slipped out of
    the hand) it looks where the cube can have fallen (:func:`find_dropped`: where it
    was lifted, on a cube under the hand, on the table along the way carried), checks
    that what it found stands (a second vertex where a standing cube has it), takes
    the yaw from the two vertices (or the corner's sides), and after success records
    that the hand no longer holds it (WM12, WM4 and WM1 cleared, WM8 forgotten, WM10 :=
    the table or the cube it lies on, WM11 := stable on the table). After success WM6
    := the position found (WM7 fresh). A cube not found fails with
    ``perception.not_found``: the plan then knows it lost the cube. Idempotent (it
    only looks).
    """

    name = "LOCATE_CUBE"
    Args = LocateCubeArgs
    Result = CubeFound
    idempotent = True
    failure_codes = (FeatureNotFound,)

    def command(self, args: BaseModel, ctx: SkillContext) -> CubeFound:
        assert isinstance(args, LocateCubeArgs)
        world = _world(ctx)
        obj = world.object(args.object)
        if world.held == args.object and obj.firmly_held and not args.dropped:
            raise SkillError(f"{args.object} is in the hand; LOCATE_CUBE finds cubes at rest")
        last = believed_cube(obj)
        if args.dropped:
            from planexec.skills.fallen import find_dropped

            return find_dropped(ctx, world, args.object, last)
        bottom = support_height(world, obj.support) if obj.support else last.bottom
        cube = CubePlacement(last.x, last.y, bottom, last.size, last.yaw)
        camera = services(ctx).camera
        corner3 = np.asarray(predict_cube_edges(camera.state, cube, "bottom").corner)
        view = camera.center(corner3)
        predicted = vertex_prediction(view, cube, "bottom")
        feature, reads = seek_vertex(ctx.camera, predicted, search=RELOCATE_SEARCH,
                                     max_off=RELOCATE_OFF_PX)
        _record_feature(ctx, f"bottom corner of {args.object}", view, predicted.vertex,
                        None if feature is None else feature.vertex, reads)
        if feature is None:
            raise FeatureNotFound(f"the bottom corner of {args.object} was not found where "
                                  "it was believed to be", reason="corner_not_found",
                                  object=args.object, windows_read=reads,
                                  looked_at=[[cube.x, cube.y]])
        at = to_table_frame(ctx, view.back_project(*feature.vertex).intersect_z(bottom),
                            bottom)
        x, y = centre_from_corner(cube, np.asarray(predicted.point), at)
        return CubeFound(x=x, y=y, z=bottom + cube.size / 2, corner_x=float(at[0]),
                         corner_y=float(at[1]), moved=math.hypot(x - last.x, y - last.y),
                         yaw=last.yaw)

    def after_success(self, args: BaseModel, result: BaseModel | None, world: WorldModel,
                      ctx: SkillContext) -> None:
        assert isinstance(args, LocateCubeArgs) and isinstance(result, CubeFound)
        name = args.object
        if args.dropped:
            on = result.on or TABLE
            if world.object(name).firmly_held:
                world.set_firmly_held(name, False)
            world.set_in_hand(name, None)
            if world.held == name:
                world.clear_held()
            _clear_supporting(world, name)
            world.set_support(name, on)
            if on != TABLE:  # it fell back on a cube: WM9 of that cube points at it
                world.set_supported(on, name)
            world.set_stable(name, on == TABLE)  # on a cube, rule II wants a visual check
            if world.object(name).htc_known:  # an old h.t.c. would send the arm astray
                world.forget_htc(name)  # WM6 (this find, or its top edges) stands for it
        _store_found(args, result, world)


def _clear_supporting(world: WorldModel, name: str) -> None:
    """WM9 of whatever still points at ``name`` cleared (it fell off)."""
    for other in list(world.state.objects.values()):
        if other.supports == name:
            world.set_supported(other.name, None)


def _side_angles(view: HeadModel, feature: Feature, height: float) -> list[float]:
    """Directions (rad, t.c.s.) of a found corner's two sides put on the plane z =
    ``height``."""
    v = np.asarray(feature.vertex)
    ray = view.back_project  # type: ignore[attr-defined]
    p0 = ray(*v).intersect_z(height)
    out = []
    for side in feature.sides:
        p1 = ray(*(v + 8.0 * np.asarray(side))).intersect_z(height)
        out.append(math.atan2(p1[1] - p0[1], p1[0] - p0[0]))
    return out


def edges_yaw(view: HeadModel, found: CubeCornerFound, guess: float) -> float:
    """A cube's yaw from its two located edges (their directions as found, not blended
    with the prediction) put on the plane of their level: the face direction of each
    nearest ``guess``, averaged."""
    ray = view.back_project  # type: ignore[attr-defined]
    height = float(found.corner[2])
    folded = []
    for line in found.lines:
        d = line.feature.sides[0] if line.feature is not None else line.direction
        p0 = ray(*line.point).intersect_z(height)
        p1 = ray(line.point[0] + 8.0 * d[0], line.point[1] + 8.0 * d[1]).intersect_z(height)
        a = math.atan2(p1[1] - p0[1], p1[0] - p0[0])
        folded.append(guess + math.remainder(a - guess, math.pi / 2))
    return float(np.mean(folded))


def side_yaw(view: HeadModel, feature: Feature, height: float, guess: float) -> float:
    """A cube's yaw from a found corner of its bottom (or top) face: the sides' image
    directions put on the plane z = ``height``; the face direction nearest ``guess``."""
    angles = _side_angles(view, feature, height)
    # both sides are face directions: fold each to the nearest multiple of 90 deg of guess
    folded = [guess + math.remainder(a - guess, math.pi / 2) for a in angles]
    return float(np.mean(folded))


# ----------------------------------------------------------------- PLACE_ERROR


class PlaceErrorArgs(_Args):
    object: str
    """The cube in the hand, resting on its support (after PUTDOWN)."""
    onto: str = TABLE
    """``table`` (placing, 5.3) or the cube stacked upon (5.4)."""
    x: Length | None = None
    """Placing: the required x of the cube's centre (t.c.s.)."""
    y: Length | None = None
    offset: tuple[Length, Length] = (0.0, 0.0)
    """Stacking (5.4): where the top cube's near bottom corner (shared by its MVVF and
    SVVF) goes: the bottom cube's near top corner moved this far along the inward
    normals of the bottom cube's MVVF and SVVF (the distances "perpendicular to the
    MVVF and SVVF"). (0, 0) puts the two corners together; centring a 1.25 in cube on
    a 1.50 in one is (0.125 in, 0.125 in)."""
    threshold: Length = Field(default=0.1 * INCH, gt=0.0)
    """Within this in every direction, a cube on another cube is stable (rule II)."""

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


class PlaceErrorSkill(Skill):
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
    (5.4 b). After success WM6 := the measured position (fresh), and a cube on
    another cube within ``threshold`` is marked stable (WM11: the visual check that
    lets rule II release it). Idempotent: it only looks.
    """

    name = "PLACE_ERROR"
    Args = PlaceErrorArgs
    Result = PlaceError
    idempotent = True
    failure_codes = (FeatureNotFound, GuardViolation)

    def guard_subject(self, args: BaseModel, ctx: SkillContext) -> GuardSubject:
        assert isinstance(args, PlaceErrorArgs)
        target = None if args.onto == TABLE else args.onto
        position = (args.x, args.y) if args.x is not None and args.y is not None else None
        return GuardSubject(object=args.object, target=target, position=position)

    def command(self, args: BaseModel, ctx: SkillContext) -> PlaceError:
        assert isinstance(args, PlaceErrorArgs)
        world = _world(ctx)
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
            passes += [(t, RELOCATE_SEARCH, RELOCATE_OFF_PX) for t in WIDE_TRIES]
        for (level, which), search, max_off in passes:
            if centres and search != CORNER_SEARCH:
                break
            raw = vertex_prediction(view, cube, level, which)            # 5.3 e
            predicted = raw.shifted(*correction)
            feature, n = seek_vertex(ctx.camera, predicted,
                                     exclude=exclude if level == "bottom" else (),
                                     level=level, search=search, max_off=max_off)
            reads += n
            _record_feature(ctx, f"{level} {which} corner of {args.object}", view,
                            predicted.vertex,
                            None if feature is None else feature.vertex, n)
            if feature is None:
                continue
            # 5.3 f: the support hypothesis (a top vertex: the known cube size above it)
            at = to_table_frame(ctx, view.back_project(*feature.vertex).intersect_z(
                cube.height(level)), cube.height(level))
            centres.append(centre_from_corner(cube, np.asarray(raw.point), at))
            if args.onto == TABLE or len(centres) == MEASURES:
                break
        if not centres:
            raise FeatureNotFound(f"no corner of the held {args.object} was found",
                                  reason="corner_not_found", object=args.object,
                                  windows_read=reads, predicted=list(predicted.vertex))
        x, y = combine(centres)
        near = np.asarray(predict_cube_edges(view, cube, "bottom").corner)[:2]
        corner = near + np.array([x - cube.x, y - cube.y])
        result = error_of(corner, (x, y), target)
        log.debug("%s placed %.3f, %.3f in off", args.object, result.dx / INCH,
                  result.dy / INCH)
        return result

    @staticmethod
    def _target(args: PlaceErrorArgs, world: WorldModel, held: CubePlacement,
                view: HeadModel) -> _Target:
        if args.onto == TABLE:
            assert args.x is not None and args.y is not None
            return _Target((args.x, args.y), near_faces(held, view), corner=False)
        return PlaceErrorSkill.target_of(args.onto, args.offset, world, view)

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
        inward = near_faces(cube, view)
        corner = np.asarray(predict_cube_edges(view, cube, "top").corner)[:2]
        point = corner + inward.T @ np.asarray(offset, dtype=np.float64)
        return _Target((float(point[0]), float(point[1])), inward, corner=True)

    def after_success(self, args: BaseModel, result: BaseModel | None, world: WorldModel,
                      ctx: SkillContext) -> None:
        assert isinstance(args, PlaceErrorArgs) and isinstance(result, PlaceError)
        obj = world.object(args.object)
        bottom = support_height(world, obj.support)
        yaw = fold_yaw(ctx.arm.hand_pose().yaw)
        world.set_ctc(args.object, Pose(x=result.x, y=result.y, z=bottom + obj.size / 2,
                                        yaw=yaw))
        if obj.support not in (None, TABLE) and result.max_abs < args.threshold:
            world.set_stable(args.object, True)


# ------------------------------------------------------------------- STACK_ERROR


class StackErrorArgs(_Args):
    object: str
    """The top cube, released on ``onto``."""
    onto: str
    offset: tuple[Length, Length] = (0.0, 0.0)
    """As PLACE_ERROR's."""
    threshold: Length = Field(default=0.1 * INCH, gt=0.0)


class StackError(Skill):
    """STACK_ERROR(object, onto, offset, threshold) -> dx, dy, along_1, along_2, max_abs,
    x, y, corner_x, corner_y: the stack checked once more after the release, from the
    world model only (WM6 of both cubes, e.g. the top cube's c.t.c. found again by
    LOCATE_TOP_EDGES once the hand is out of the way: then no finger hides its top
    edges). Fails ``tolerance`` when the error is not under ``threshold``, so a stack
    the feedback loop misjudged ends as a known failure, never as a claimed success.
    Measured on drifted scenes (bench/tasks.py seeds 1024, 1049): the held cube's
    corner, half hidden by the fingers, was 0.07 in off where its free top edges were
    0.01 in off -- but on another scene the free edges too were 0.06 in off, so this
    check narrows misjudged stacks, it does not end them. Idempotent: it only reads
    the world model and the camera's position."""

    name = "STACK_ERROR"
    Args = StackErrorArgs
    Result = PlaceError
    idempotent = True
    failure_codes = (ToleranceNotReached, GuardViolation)

    def command(self, args: BaseModel, ctx: SkillContext) -> PlaceError:
        assert isinstance(args, StackErrorArgs)
        world = _world(ctx)
        view = services(ctx).camera.state
        top = world.object(args.object)
        if top.ctc is None or top.ctc_status != "fresh":
            raise GuardViolation(f"the c.t.c. of {args.object} are not known for its "
                                 "current location", rule="I",
                                 facts={f"objects.{args.object}.ctc_status": top.ctc_status})
        cube = believed_cube(top)
        target = PlaceErrorSkill.target_of(args.onto, args.offset, world, view)
        corner = np.asarray(predict_cube_edges(view, cube, "bottom").corner)[:2]
        result = error_of(corner, (cube.x, cube.y), target)
        ctx.record("measurement", what=f"stack error of {args.object}",
                   error=[result.dx, result.dy], max_abs=result.max_abs)
        if result.max_abs >= args.threshold:
            raise ToleranceNotReached(
                f"{args.object} rests {result.max_abs / INCH:.3f} in from where it should "
                f"on {args.onto} (threshold {args.threshold / INCH:.3f} in)",
                dx=result.dx, dy=result.dy, max_abs=result.max_abs)
        return result


def error_of(corner: np.ndarray, centre: tuple[float, float], target: _Target) -> PlaceError:
    """PLACE_ERROR's result for a cube measured at ``corner`` (near bottom) and
    ``centre`` against ``target``."""
    measured = (float(corner[0]), float(corner[1])) if target.corner else centre
    err = np.subtract(measured, target.point)
    a1, a2 = (float(v) for v in target.inward @ err)
    dx, dy = float(err[0]), float(err[1])
    return PlaceError(dx=dx, dy=dy, along_1=a1, along_2=a2,
                      max_abs=max(abs(dx), abs(dy), abs(a1), abs(a2)), x=centre[0],
                      y=centre[1], corner_x=float(corner[0]), corner_y=float(corner[1]))


# ------------------------------------------------------------------------ STANDS


class StandsArgs(_Args):
    object: str
    """The held cube, put down on ``onto`` (PUTDOWN: WM10)."""
    onto: str
    margin: Length = Field(default=0.3 * INCH, gt=0.0)
    """Its centre must lie this far inside ``onto``'s top face."""


class StandsResult(BaseModel):
    """Where the hand puts the held cube's centre in ``onto``'s face frame (metres)."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    along_1: float
    along_2: float
    inside: float
    """The smaller distance of the centre from the top face's edges."""
    x: float
    """The c.t.c. of the held cube's centre so found."""
    y: float
    z: float


class Stands(Skill):
    """STANDS(object, onto, margin=0.3 in) -> along_1, along_2, inside: rule II's
    stability without a corner measurement. When the feedback loop on a stack cannot
    measure the held cube's corner (not found, or measurements that jump about), the
    hand still tells where the cube is: the arm model's hand pose, WM4 and the square's
    image correction (WM2, the hand-mark found over the bottom cube, 5.1.5 b) put its
    centre on the bottom cube's top face to the grasp's and the arm's remaining error
    (~0.1 in). A centre ``margin`` inside the face stands (it cannot fall), so WM11 :=
    stable and the cube may be released; whether it is where the goal wants it is for
    the check after the release (STACK_ERROR, with RESTACK). Fails ``tolerance`` when
    the centre is not that far inside. Idempotent: it only reads the arm."""

    name = "STANDS"
    Args = StandsArgs
    Result = StandsResult
    idempotent = True
    failure_codes = (ToleranceNotReached,)

    def command(self, args: BaseModel, ctx: SkillContext) -> StandsResult:
        assert isinstance(args, StandsArgs)
        world = _world(ctx)
        obj, below = world.object(args.object), world.object(args.onto)
        if world.held != args.object or obj.support != args.onto:
            raise SkillError(f"STANDS needs {args.object} held and put down on {args.onto}")
        pose = ctx.arm.hand_pose()
        along = obj.in_hand.along_y if obj.in_hand is not None else 0.0
        height = support_height(world, args.onto) + obj.size / 2
        cube = held_cube(pose, obj.size, height - obj.size / 2, along)
        svc = services(ctx)
        dx, dy = svc.correction(world, pose.x, pose.y) or (0.0, 0.0)
        view = svc.camera.state
        xi, yi = image_of(view, (cube.x, cube.y, height))               # 5.3 e
        at = to_table_frame(ctx, view.back_project(xi + dx, yi + dy).intersect_z(height),
                            height)
        base = believed_cube(below)
        d = np.array([at[0] - base.x, at[1] - base.y])
        a1, a2 = (float(v) for v in near_faces(base, view) @ d)
        inside = below.size / 2 - max(abs(a1), abs(a2))
        ctx.record("measurement", what=f"{args.object} stands on {args.onto}",
                   along=[a1, a2], inside=inside)
        if inside < args.margin:
            raise ToleranceNotReached(
                f"{args.object}'s centre is {inside / INCH:.2f} in inside {args.onto}'s top "
                f"face, under {args.margin / INCH:.2f} in: it may not stand", inside=inside)
        return StandsResult(along_1=a1, along_2=a2, inside=inside, x=float(at[0]),
                            y=float(at[1]), z=height)

    def after_success(self, args: BaseModel, result: BaseModel | None, world: WorldModel,
                      ctx: SkillContext) -> None:
        assert isinstance(args, StandsArgs) and isinstance(result, StandsResult)
        yaw = fold_yaw(ctx.arm.hand_pose().yaw)
        world.set_ctc(args.object, Pose(x=result.x, y=result.y, z=result.z, yaw=yaw))
        world.set_stable(args.object, True)


# ---------------------------------------------------------------------- LOWERED


class LoweredArgs(_Args):
    object: str
    """The held cube, just put down on the holed object."""
    into: str
    """The holed object (its c.t.c. and size: its top)."""
    depth: Length = Field(gt=0.0)
    """Depth of the hole (the holed object's prototype, given by the user)."""
    fraction: float = Field(default=0.5, gt=0.0, lt=1.0)
    """Lowered past this share of the depth means in the hole."""


class LoweredResult(BaseModel):
    """How far the cube went below the holed object's top, and whether that is in."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    lowered: float
    inside: bool


class Lowered(Skill):
    """LOWERED(object, into, depth, fraction=0.5) -> lowered, inside (5.4, inserting:
    "when the top cube is placed on the bottom object we have to check how much it was
    lowered. If it was lowered past some threshold it means that it is already in the
    hole and can be released").

    From the arm model's hand height after PUTDOWN, the grasp height and the cube size
    (WM5) the cube's bottom; against the holed object's top (its c.t.c. and size).
    After success, when inside: WM6 := the hole's centre at that height (the hole
    holds it there, so its c.t.c. are known) and WM11 := stable, so rule II lets it go.
    Idempotent: it only reads the arm."""

    name = "LOWERED"
    Args = LoweredArgs
    Result = LoweredResult
    idempotent = True

    def command(self, args: BaseModel, ctx: SkillContext) -> LoweredResult:
        assert isinstance(args, LoweredArgs)
        world = _world(ctx)
        obj, block = world.object(args.object), world.object(args.into)
        pose = block.best_pose() or block.ctc
        if pose is None:
            raise SkillError(f"the position of {args.into} is unknown")
        top = pose.z + block.size / 2
        bottom = ctx.arm.hand_pose().z - grasp_offset(obj.size) - obj.size / 2
        lowered = top - bottom
        ctx.record("measurement", what="lowered", object=args.object, lowered=lowered)
        return LoweredResult(lowered=lowered, inside=lowered > args.fraction * args.depth)

    def after_success(self, args: BaseModel, result: BaseModel | None, world: WorldModel,
                      ctx: SkillContext) -> None:
        assert isinstance(args, LoweredArgs) and isinstance(result, LoweredResult)
        if not result.inside:
            return
        obj, block = world.object(args.object), world.object(args.into)
        pose = block.best_pose() or block.ctc
        assert pose is not None
        z = pose.z + block.size / 2 - result.lowered + obj.size / 2
        world.set_ctc(args.object, Pose(x=pose.x, y=pose.y, z=z, yaw=pose.yaw))
        world.set_stable(args.object, True)


# ------------------------------------------------------------------ CHECK_TASK


STAND_MARGIN = 0.05 * INCH
"""A top cube's centre must lie this far inside the bottom cube's top face to stand."""


class CheckTaskArgs(_Args):
    object: str
    """The cube to be moved."""
    onto: str = TABLE
    """``table`` (placing) or the cube to stack on."""
    x: Length | None = None
    y: Length | None = None
    """Placing: the table point for the cube's centre."""
    offset: tuple[Length, Length] = (0.0, 0.0)
    """Stacking: as PLACE_ERROR's ``offset`` (corner offsets inward from the MVVF, SVVF)."""
    centred: bool = False
    """Inserting: the object goes centred into ``onto``'s hole, so it must be smaller
    (``offset`` is then ignored)."""


class CheckTask(Skill):
    """CHECK_TASK(object, onto=table, x, y | offset | centred): refuse an impossible task
    before the
    arm moves. The cubes must be in the world model and different; a table point must
    leave the cube on the table; a stacking offset must put the top cube's centre over
    the bottom cube's top face (else it would fall: rule II could never release it).
    Fails with ``rejected`` saying what is wrong. Only reads the world model."""

    name = "CHECK_TASK"
    Args = CheckTaskArgs
    idempotent = True
    failure_codes = (TaskRejected,)

    def command(self, args: BaseModel, ctx: SkillContext) -> None:
        assert isinstance(args, CheckTaskArgs)
        world = _world(ctx)
        for name in (args.object, args.onto):
            if name != TABLE and not world.has_object(name):
                known = ", ".join(sorted(world.state.objects)) or "none"
                raise TaskRejected(f"there is no object {name!r} (known: {known})",
                                   object=name)
        obj = world.object(args.object)
        if args.onto == TABLE:
            if args.x is None or args.y is None:
                raise TaskRejected("placing needs the table point x and y")
            reach = TABLE_HALF - obj.size / math.sqrt(2)
            if max(abs(args.x), abs(args.y)) > reach:
                raise TaskRejected(f"({args.x / INCH:.2f}, {args.y / INCH:.2f}) in would put "
                                   f"{args.object} off the table (|x|, |y| <= "
                                   f"{reach / INCH:.2f} in)", x=args.x, y=args.y)
            return
        if args.onto == args.object:
            raise TaskRejected(f"{args.object} cannot be stacked on itself")
        below = world.object(args.onto)
        offset = args.offset
        if args.centred:
            if obj.size >= below.size:
                raise TaskRejected(f"{args.object} ({obj.size / INCH:.2f} in) cannot go into "
                                   f"{args.onto} ({below.size / INCH:.2f} in)")
            offset = ((below.size - obj.size) / 2,) * 2
        for k, o in enumerate(offset, start=1):
            centre = o + obj.size / 2
            if not STAND_MARGIN <= centre <= below.size - STAND_MARGIN:
                raise TaskRejected(
                    f"offset {k} = {o / INCH:.3f} in puts {args.object}'s centre "
                    f"{centre / INCH:.3f} in from {args.onto}'s face: it stands only between "
                    f"{STAND_MARGIN / INCH:.2f} and {(below.size - STAND_MARGIN) / INCH:.2f} in",
                    offset=list(args.offset))


# ----------------------------------------------------------------- CHECK_EMPTY


class CheckEmptyArgs(_Args):
    x: Length
    y: Length
    size: Length = Field(default=1.5 * INCH, gt=0.0)
    """The cube to be placed (its footprint's half diagonal is kept clear)."""
    margin: Length = Field(default=0.5 * INCH, ge=0.0)
    """Free space beyond it (rule V's clearance margin)."""
    ignore: str | None = None
    """The cube about to be moved there: windows that see it are skipped (and rule V
    ignores it), so a cube can be placed near where it stands."""


class Emptiness(BaseModel):
    """CHECK_EMPTY's answer: plans give ``{empty: true}`` by an answer route."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    empty: bool
    windows: int = 0


class CheckEmpty(Skill):
    """CHECK_EMPTY(x, y, size=1.5 in, margin=0.5 in, ignore) -> empty (rule V, 5.1.6).

    Centres the camera on the table point and runs the corner-finder over windows
    tiling the image of the vicinity (radius size / sqrt 2 + margin, at table
    height). The corner-finder finding nothing is the success: the command then
    fails with ``perception.not_found`` (reason ``nothing_found``), which the
    plan's ``answer`` route turns into ``{empty: true}``. Anything found -- an edge,
    a corner, a rejected boundary -- fails with ``guard`` (rule V) naming where.
    Idempotent: it only looks.
    """

    name = "CHECK_EMPTY"
    Args = CheckEmptyArgs
    Result = Emptiness
    idempotent = True
    failure_codes = (FeatureNotFound, GuardViolation)

    def guard_subject(self, args: BaseModel, ctx: SkillContext) -> GuardSubject:
        assert isinstance(args, CheckEmptyArgs)
        return GuardSubject(object=args.ignore, position=(args.x, args.y))

    def command(self, args: BaseModel, ctx: SkillContext) -> Emptiness:
        assert isinstance(args, CheckEmptyArgs)
        view = services(ctx).camera.center((args.x, args.y, 0.0))
        find = default_finder()
        radius = args.size / math.sqrt(2) + args.margin
        windows = vicinity_windows(view, args.x, args.y, radius, ctx.camera.frame_shape)
        world = _world(ctx)
        if args.ignore is not None:
            moving = believed_cube(world.object(args.ignore))
            windows = [w for w in windows if not sees_cube(view, w, moving)]
        query = FeatureQuery(kind="line", search=-1)
        for w in windows:
            result = find(ctx.camera, w, query)
            reason = result.failure.value if result.failure is not None else None
            if result.found or reason not in EMPTY_REASONS:
                at = view.back_project(w.x, w.y).intersect_z(0.0)
                ctx.record("measurement", what="check_empty", found=[w.x, w.y], reason=reason)
                facts: dict[str, object] = {"position": [args.x, args.y], "seen": [w.x, w.y],
                                            "seen_at": [float(at[0]), float(at[1])],
                                            "clearance": radius}
                for o in world.state.objects.values():
                    pose = o.best_pose()
                    if o.name != args.ignore and pose is not None and math.hypot(
                            pose.x - args.x, pose.y - args.y) < radius + o.size:
                        facts[f"objects.{o.name}.position"] = [pose.x, pose.y]
                raise GuardViolation(
                    f"the place ({args.x / INCH:.2f}, {args.y / INCH:.2f}) in is not empty: "
                    f"something is seen near ({at[0] / INCH:.2f}, {at[1] / INCH:.2f}) in",
                    rule="V", facts=facts)
        ctx.record("measurement", what="check_empty", found=None, windows=len(windows))
        raise FeatureNotFound(f"nothing found in {len(windows)} windows around the place",
                              reason="nothing_found", windows_read=len(windows))


def vicinity_windows(view: HeadModel, x: float, y: float, radius: float,
                     frame_shape: tuple[int, int]) -> list[Window]:
    """Regular windows tiling the image of the square of half side ``radius`` around
    the table point (x, y), at table height."""
    pts = [image_of(view, (x + sx * radius, y + sy * radius, 0.0))
           for sx in (-1, 1) for sy in (-1, 1)]
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    nx = max(1, math.ceil((max(xs) - min(xs)) / WINDOW))
    ny = max(1, math.ceil((max(ys) - min(ys)) / WINDOW))
    cx0 = (min(xs) + max(xs)) / 2 - (nx - 1) * WINDOW / 2
    cy0 = (min(ys) + max(ys)) / 2 - (ny - 1) * WINDOW / 2
    return [window_at(cx0 + i * WINDOW, cy0 + j * WINDOW, frame_shape=frame_shape)
            for j in range(ny) for i in range(nx)]


def sees_cube(view: HeadModel, window: Window, cube: CubePlacement,
              margin: float = 0.15 * INCH) -> bool:
    """Whether a ray through the window's centre or a corner passes through the cube
    (its box grown by ``margin``): that window shows the cube."""
    c, s = math.cos(cube.yaw), math.sin(cube.yaw)
    half = cube.size / 2 + margin
    heights = np.linspace(cube.bottom, cube.bottom + cube.size, 7)
    for xi, yi in ((window.x, window.y), (window.lside, window.fline),
                   (window.rside, window.fline), (window.lside, window.lline),
                   (window.rside, window.lline)):
        ray = view.back_project(xi, yi)  # type: ignore[attr-defined]
        for z in heights:
            p = ray.intersect_z(float(z))
            dx, dy = p[0] - cube.x, p[1] - cube.y
            if abs(c * dx + s * dy) <= half and abs(-s * dx + c * dy) <= half:
                return True
    return False


def _world(ctx: SkillContext) -> WorldModel:
    if ctx.world is None:
        raise SkillError(f"the skill at {ctx.step!r} needs the world model")
    return ctx.world


__all__ = ["CheckEmpty", "CheckTask", "LocateCube", "LocateTopEdges", "Lowered",
           "PlaceErrorSkill", "StackError", "Stands"]
