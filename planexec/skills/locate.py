"""Locating cubes (thesis 5.4 b, 6.4): a cube's vertices predicted from the world model
and sought with the corner-finder, turned into c.t.c. on their support plane.

- LOCATE_TOP_EDGES (5.4 b): the two top edges of a cube standing free, located
  as lines, intersected, and turned into the cube's c.t.c. with its known height
  (their directions measure its yaw; through a colour filter in a bright light).

The helpers here (a vertex's prediction, the search for it, the table frame of a
measurement at a height) serve LOCATE_CUBE (planexec.skills.locate_again), the search
for a fallen cube, the placement measurements and the hand checks too.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from planexec.errors import (
    CameraFault,
    FeatureNotFound,
    SkillError,
)
from planexec.geometry.table import fold_yaw
from planexec.geometry.tilt_error import as_on_table, tilt_evidence
from planexec.perception.corner.types import Feature, FeatureQuery
from planexec.perception.edges import (
    CubeCornerFound,
    CubePlacement,
    Level,
    locate_cube_corner,
    predict_cube_edges,
)
from planexec.perception.handmark import WINDOW, default_finder, window_at
from planexec.perception.predict import (
    HeadModel,
    PredictedCorner,
    camera_position,
    predict_corner,
)
from planexec.perception.saturation import through_filter
from planexec.skills.base import Skill, SkillArgs, SkillContext
from planexec.skills.run_state import HeightShift, tilt_estimate
from planexec.skills.services import services
from planexec.units import INCH, Angle
from planexec.world import TABLE, ObjectState, Pose, WorldModel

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
YAW_MEASURED = math.radians(3.0)
"""LOCATE_TOP_EDGES takes the yaw its two found edges give (their directions as found)
instead of the believed one when they differ by more than this: the free top edges are
then the better measurement (the held cube's yaw is the hand's, never measured, so the
check after the release must not share it). The found edges of cubes not turned differ
from the believed yaw by at most 1.6 degrees (docs/tuning.md, "Cube vision")."""
BOTTOM_TRY: tuple[tuple[Level, Vertex], ...] = (("bottom", "near"),)
"""The vertex LOCATE_CUBE seeks: the near bottom one, against its support."""
MAX_HEIGHT_SHIFT = 0.05 * INCH
"""A larger top-to-bottom shift over one cube is taken for a finder's mistake and ignored
(measured: the helpful shifts were 0.03-0.05 in; one of 0.068 in turned a good stack into
a claimed success 0.138 in off)."""
TOP_EDGE_NOISE = 0.02 * INCH
"""The noise of one top-edge measurement of a vertical edge's two ends (the top edges'
corner against the bottom vertex under it), in x-y: what its tilt evidence is weighed by
(docs/tuning.md, "The head's tilt error")."""
RELOCATE_SEARCH = 2
RELOCATE_OFF_PX = 3 * WINDOW
"""LOCATE_CUBE looks wider: a bumped cube may have slid (6.4: about 0.15 in, more)."""
SAME_VERTEX_PX = 2.0
"""A found vertex this close to another cube's predicted vertex is that cube's."""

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


Vertex = Literal["near", "far", "back"]
"""Which vertex of a level: ``near``, shared by the MVVF and SVVF edges; ``far``, the
other end of the SVVF's edge (for the top face: a corner against the table behind);
``back``, across the face from ``near`` (the top face's other corner against what lies
behind: with the MVVF seen face-on, the near one is a junction of three light faces)."""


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
    if which == "back":
        return predict_corner(view, s_end + (m_end - v), s_end, m_end)
    return predict_corner(view, s_end, v, s_end + (m_end - v))


def seek_vertex(source: object, predicted: PredictedCorner, *,
                exclude: tuple[tuple[float, float], ...] = (),
                level: Level = "bottom", search: int = CORNER_SEARCH,
                max_off: float = MAX_OFF_PX, apart: float = SAME_VERTEX_PX,
                record: Callable[..., None] | None = None
                ) -> tuple[Feature | None, int]:
    """The corner-finder on a predicted cube vertex. Candidates within ``apart`` raster
    units of an ``exclude`` point (another cube's vertex, 5.4 e) are set aside; the one
    nearest the prediction is taken. A top vertex is sought as the corner
    of the top face, the lightest region (3.3 BKGR ``high``): with the fingers hiding the
    middle of the MVVF, the three-region junction there otherwise gives only lines.
    ``record`` (the skill's ``ctx.record``) notes a find made again through a filter
    where the video saturated. Returns the feature (or None) and the windows read."""
    find = default_finder(record)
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


def record_feature(ctx: SkillContext, what: str, view: HeadModel, predicted: tuple[float, float],
                    found: tuple[float, float] | None, reads: int) -> None:
    ctx.record("measurement", what=what, predicted=[float(v) for v in predicted],
               found=None if found is None else [float(v) for v in found], windows_read=reads,
               head=[float(view.pan), float(view.tilt), float(view.foc)])



# ------------------------------------------------------------ LOCATE_TOP_EDGES


class LocateArgs(SkillArgs):
    object: str = Field(description="The cube to locate.")
    measure_yaw: bool = Field(False, description=(
        "Take the yaw the found edges give whatever it is (a cube whose yaw is not known well: "
        "one found again after it fell), not only when it is off by more than YAW_MEASURED."))
    yaw_search: Angle = Field(0.0, ge=0.0, le=math.radians(20.0), description=(
        "If the edges are not found at the believed yaw, look for them at this much more and "
        "less too (a cube held, or fallen, at a slight angle: the edge-finder allows only 6 "
        "degrees in the image); a find there gives the yaw measured (an angle, e.g. \"5 deg\")."))
    filter: Literal["clear", "red", "green", "blue"] = Field("clear", description=(
        "Look through this filter of the camera's filter wheel (2.1.3), then turn back to "
        "clear: a colour filter passes about half the light, so in a bright light where a "
        "cube's faces all saturate the vidicon its edges show again."))


class LOCATE_TOP_EDGES(Skill[LocateArgs, CubeFound]):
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
    guards = ("I",)
    idempotent = True
    failure_codes = (FeatureNotFound, CameraFault)

    def command(self, args: LocateArgs, ctx: SkillContext) -> CubeFound:
        if args.filter == "clear":
            return self._locate(args, ctx)
        with through_filter(ctx.camera, args.filter):
            return self._locate(args, ctx)

    def _locate(self, args: LocateArgs, ctx: SkillContext) -> CubeFound:
        world = ctx.need_world()
        obj = world.object(args.object)
        cube = believed_cube(obj)
        camera = services(ctx).camera
        view = camera.center((cube.x, cube.y, cube.bottom + cube.size))
        guesses = [cube.yaw]
        if args.yaw_search:
            guesses += [cube.yaw + args.yaw_search, cube.yaw - args.yaw_search]
        found, k = self._find_top(args, ctx, view, cube, guesses)
        cube = CubePlacement(cube.x, cube.y, cube.bottom, cube.size, guesses[k])
        record_feature(ctx, f"top edges of {args.object}", view, found.predicted_corner,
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
            corner = to_table_frame(ctx, view, found.corner, cube.bottom + cube.size)
        x, y = centre_from_corner(cube, predicted, corner)
        return CubeFound(x=x, y=y, z=cube.bottom + cube.size / 2,
                         corner_x=float(corner[0]), corner_y=float(corner[1]),
                         moved=math.hypot(x - cube.x, y - cube.y),
                         yaw=yaw if turned else None)

    @staticmethod
    def _find_top(args: LocateArgs, ctx: SkillContext, view: HeadModel, cube: CubePlacement,
                  guesses: list[float]) -> tuple[CubeCornerFound, int]:
        """The top edges found at the first yaw guess that shows them, and its index."""
        for k, guess in enumerate(guesses):
            trial = CubePlacement(cube.x, cube.y, cube.bottom, cube.size, guess)
            try:
                return locate_cube_corner(ctx.camera, view, trial, "top",
                                          finder=default_finder(ctx.record)), k
            except FeatureNotFound as exc:
                record_feature(ctx, f"top edges of {args.object}", view,
                               (math.nan, math.nan), None,
                               int(exc.details.get("windows_read", 0)))
                if k == len(guesses) - 1:
                    raise
        raise FeatureNotFound("no yaw to look for the top edges at", reason="no_guess")

    def after_success(self, args: LocateArgs, result: CubeFound, world: WorldModel,
                      ctx: SkillContext) -> None:
        store_found(args.object, result, world)

    @staticmethod
    def _height_shift(ctx: SkillContext, view: HeadModel, cube: CubePlacement,
                      found: CubeCornerFound) -> np.ndarray:
        """The same vertical edge's bottom end, sought in the same view: its c.t.c. on the
        table and the top's on the top plane should coincide; what separates them is the
        camera model's error, which changes with height (a pot offset turns every ray),
        and the two finders' biases: 0.03-0.05 in over a 1.5 in cube on drifted scenes,
        enough for stacks to claim success 0.17 in off without it (docs/tuning.md, "Cube
        vision"). The shift per height is
        kept for the run (:func:`to_table_frame`); returns the corner in the table frame
        (the bottom one, or the top one if the bottom is not found)."""
        shift = (found.image_corner[0] - found.predicted_corner[0],
                 found.image_corner[1] - found.predicted_corner[1])
        predicted = vertex_prediction(view, cube, "bottom").shifted(*shift)
        feature, reads = seek_vertex(ctx.camera, predicted, record=ctx.record)
        record_feature(ctx, "bottom corner under the top one", view, predicted.vertex,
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
        kept = ctx.run.height_shift
        learnt = kept is None or kept.source == "top_edges"
        if learnt:  # HEIGHT_SHIFT's measurement stands (the hand may be in view here)
            bottom_end = np.array([bottom[0], bottom[1], 0.0])
            evidence, info = tilt_evidence(view.params, view.pan, view.tilt, view.foc,
                                           top, bottom_end, tilt_estimate(kept))
            measured = HeightShift(x=float(k[0]), y=float(k[1]),
                                   tilt_sum=evidence / TOP_EDGE_NOISE ** 2,
                                   tilt_info=info / TOP_EDGE_NOISE ** 2)
            ctx.run.pool_height_shift(measured, ctx.record)
        ctx.record("measurement", what="height_shift", per_m=[float(k[0]), float(k[1])],
                   over_cube_in=[float(k[0] * height / INCH), float(k[1] * height / INCH)],
                   learnt=learnt)
        return np.array([bottom[0], bottom[1], 0.0])


def sight_direction(view: HeadModel, at: np.ndarray) -> np.ndarray | None:
    """The unit vector of the camera's horizontal line of sight to ``at`` (None right
    under the lens)."""
    u = np.asarray(at, dtype=np.float64)[:2] - np.asarray(camera_position(view),
                                                          dtype=np.float64)[:2]
    norm = float(np.hypot(*u))
    return None if norm < 1e-9 else u / norm


def line_of_sight(k: np.ndarray, view: HeadModel, at: np.ndarray) -> np.ndarray:
    """The part of a height shift along the camera's horizontal line of sight to ``at``: a
    tilt (or range) error moves c.t.c. along it in proportion to the height, while the
    lateral part over one cube is mostly the two finders' noise: only the part along the line
    of sight narrows the final error (docs/tuning.md, "Cube vision")."""
    u = sight_direction(view, at)
    if u is None:
        return np.asarray(k, dtype=np.float64)
    return u * float(u @ np.asarray(k, dtype=np.float64))


def to_table_frame(ctx: SkillContext, view: HeadModel, point: np.ndarray,
                   height: float) -> np.ndarray:
    """A c.t.c. measured in ``view`` on the plane z = ``height`` expressed as the camera
    would give it on the table (the run's height shift taken out, see HEIGHT_SHIFT), so
    measurements at different heights compare (5.4 f: top cube against bottom cube): by
    the head's tilt error the run's measurements pooled, turned into this view's shift
    at this point (planexec.geometry.tilt_error); by the last shift per height where
    none was pooled."""
    k = ctx.run.height_shift
    out = np.asarray(point, dtype=np.float64).copy()
    if k is None:
        return out
    tilt = k.tilt()
    if tilt is not None:
        at = np.array([out[0], out[1], height])
        out[:2] = as_on_table(view.params, view.pan, view.tilt, view.foc, at, tilt[0])
        return out
    out[0] -= k.x * height
    out[1] -= k.y * height
    return out


def store_found(name: str, result: CubeFound, world: WorldModel) -> None:
    """WM6 := the position found (fresh), with the yaw found if it was measured."""
    obj = world.object(name)
    yaw = obj.ctc.yaw if obj.ctc is not None else (obj.htc.yaw if obj.htc else 0.0)
    if result.yaw is not None:
        yaw = fold_yaw(result.yaw)
    world.set_ctc(name, Pose(x=result.x, y=result.y, z=result.z, yaw=yaw))


def clear_supporting(world: WorldModel, name: str) -> None:
    """WM9 of whatever still points at ``name`` cleared (it fell off)."""
    for other in list(world.state.objects.values()):
        if other.supports == name:
            world.set_supported(other.name, None)


def side_angles(view: HeadModel, feature: Feature, height: float) -> list[float]:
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
    angles = side_angles(view, feature, height)
    # both sides are face directions: fold each to the nearest multiple of 90 deg of guess
    folded = [guess + math.remainder(a - guess, math.pi / 2) for a in angles]
    return float(np.mean(folded))


