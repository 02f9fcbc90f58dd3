"""HEIGHT_SHIFT: the run's height shift measured with the hand away, from one vertical edge.

A head-angle error of the believed camera model moves a point seen at one height against
one seen at another (by an amount that depends on the view, its sign too), so a
stack's check, the top cube's top corner against the bottom cube's bottom corner, carries
it unless the run's height shift takes it out (planexec.skills.locate.to_table_frame), and
carries the shift's own error nearly twice over. LOCATE_TOP_EDGES measures a shift on
every cube it locates on the table, but STACK locates the bottom cube after the grasp,
when the hand and the held cube stand out of focus in front of it in the camera's view
(docs/envelope.md item 12). HEIGHT_SHIFT measures it before, on the same vertical edge's
two ends in one view, looked at three times. What it learns is evidence of the head's
tilt error, pooled with the run's other measurements (planexec.geometry.tilt_error): one
cube's shift per height does not serve a cube elsewhere, the angle does
(docs/envelope.md item 20).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from planexec.errors import CameraFault, FeatureNotFound, SkillError
from planexec.geometry.frames import ImagePoint
from planexec.geometry.pose import HandPose
from planexec.geometry.table import footprint, segment_distance
from planexec.geometry.tilt_error import tilt_evidence
from planexec.perception.edges import CubePlacement, predict_cube_edges
from planexec.perception.predict import image_of
from planexec.skills.base import Skill, SkillArgs, SkillContext
from planexec.skills.grasp_geometry import grasp_offset
from planexec.skills.locate import believed_cube, record_feature, sight_direction
from planexec.skills.run_state import HeightShift, tilt_estimate
from planexec.skills.services import services
from planexec.skills.vertical_edge import vertical_edge_corner
from planexec.units import INCH
from planexec.world import WorldModel

log = logging.getLogger(__name__)

LOOKS_AGREE = 0.02 * INCH
"""The median look's shift over the cube must have another look this close to it, else the
shift is not learnt (finders' slips, not the camera model)."""
CLEAR_PX = 18.0
"""Another cube's image must stay this far (raster units: a window) from both ends of the
vertical edge: a cube in front whose top face meets the bottom end in the image was found
for it, the same way in every look (big-on-small seed 16: 0.044 in over the cube)."""
LOOKS_RANGE = 0.05 * INCH
"""...and every look this close to every other over the cube, else the shift is not learnt:
two looks can agree by chance while the third strays (under a pot drift of the focus), and
their median is then wrong; the widest spread over the tune range's runs was 0.044 in
(docs/tuning.md, "The height shift the final check shares with the loop")."""
MAX_SHIFT = 0.25 * INCH
"""A shift over the cube larger than this is a finder's mistake, not the camera model's: the
model's over the bottom cubes of the tune range (pot drifts up to 20 raster units) was at
most 0.05 in."""
LOOK_NOISE = 0.009 * INCH
"""The noise of one look's two ends (x-y, their difference against the truth's) that the
looks' tilt evidence is weighed by (docs/tuning.md, "The head's tilt error")."""


class HeightShiftArgs(SkillArgs):
    object: str = Field(description="A cube on the table, its c.t.c. just located.")
    looks: int = Field(3, ge=1, le=5, description=(
        "Looks at both ends of the near vertical edge, in one view; the shift is their "
        "median, learnt only if another look agrees with it and none strays far."))
    rounds: int = Field(2, ge=1, le=3, description=(
        "Sets of looks: where one set's looks do not agree, another is taken and judged "
        "on its own (measure again, rather than leave the shift unknown)."))


class HeightShiftMeasured(BaseModel):
    """The shift measured (t.c.s., metres per metre of height, along the line of sight)."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    x: float = 0.0
    y: float = 0.0
    over_cube: float = 0.0
    """Its size over the cube's height, m (what one cube's top and bottom disagree by)."""
    learnt: bool = False
    """Whether it became the run's height shift (looks that agree); else the run's stays."""
    crowded_by: tuple[str, ...] = ()
    """The cubes whose images came near an end, so nothing was looked at (one that can be
    taken away, the top cube before the grasp, lets it be measured after)."""


class HEIGHT_SHIFT(Skill[HeightShiftArgs, HeightShiftMeasured]):
    """HEIGHT_SHIFT(object, looks=3) -> x, y, over_cube, learnt, crowded_by.

    Centres the camera on the cube's near vertical edge and finds its top end (the
    vertical edge crossing the top edge that crosses it most steeply) and its bottom end
    on the table in the same view, ``looks`` times. The ends' table points differ only by
    the camera model's error, which grows with height (and the finders'): the part along
    the line of sight, per height, of the median look is recorded, and when another look
    agrees with it and every look lies near every other (:func:`looks_agree`; else the
    run's shift is kept, and ``learnt`` is false) the looks' evidence of the head's tilt
    error joins the run's, to which later top-edge measurements add nothing, so that
    STACK's check (5.4 f) compares its two heights in any view. Where another cube's
    predicted image comes within :data:`CLEAR_PX` of either end nothing is looked at
    (``learnt`` false, those cubes in ``crowded_by``: their edges would be found for the
    ends). Needs rule I (a fresh c.t.c. to predict the edge from). Fails
    ``perception.not_found`` when no look finds both ends. Idempotent: it only looks."""

    name = "HEIGHT_SHIFT"
    guards = ("I",)
    idempotent = True
    failure_codes = (FeatureNotFound, CameraFault)

    def command(self, args: HeightShiftArgs, ctx: SkillContext) -> HeightShiftMeasured:
        world = ctx.need_world()
        cube = believed_cube(world.object(args.object))
        if abs(cube.bottom) > 1e-6:
            raise SkillError(f"HEIGHT_SHIFT needs a cube on the table; {args.object} stands "
                             f"{cube.bottom / INCH:.2f} in up")
        camera = services(ctx).camera
        view = camera.center(edge_middle(cube, camera.state))
        middle = edge_middle(cube, view)
        ends = [image_of(view, middle + np.array([0.0, 0.0, dz]))
                for dz in (cube.size / 2, -cube.size / 2)]
        near = [(name, d) for name, d in ((n, min(silhouette_distance(view, o, e)
                                                  for e in ends))
                                          for n, o in other_cubes(world, args.object,
                                                                  ctx.arm.hand_pose()))
                if d < CLEAR_PX]
        if near:  # another cube's edges would be taken for the ends: not measured here
            ctx.record("measurement", what="height_shift", learnt=False,
                       crowded_by={n: d for n, d in near})
            return HeightShiftMeasured(crowded_by=tuple(n for n, _ in near))
        sight = sight_direction(view, middle)
        if sight is None:
            raise SkillError(f"{args.object} is right under the lens: no line of sight")
        result = None
        for _ in range(args.rounds):  # looks that do not agree: measure again
            found = [a for a in (self._look(ctx, view, args.object, cube, sight)
                                 for _ in range(args.looks)) if a is not None]
            if not found:
                if result is None:
                    raise FeatureNotFound(f"the near vertical edge of {args.object} was "
                                          "not found with both its ends",
                                          reason="corner_not_found", object=args.object)
                break
            result = self._judged(ctx, found, sight, cube)
            if result.learnt:
                break
        assert result is not None
        return result

    @staticmethod
    def _judged(ctx: SkillContext, found: list[Look], sight: np.ndarray,
                cube: CubePlacement) -> HeightShiftMeasured:
        """One set of looks recorded, and learnt (its tilt evidence pooled with the run's)
        when they agree."""
        looks = [a.along for a in found]
        along, spread = agreed_shift(looks)
        k = sight * along
        size = abs(along) * cube.size
        learnt = looks_agree(looks, cube.size)
        ctx.record("measurement", what="height_shift", per_m=[float(k[0]), float(k[1])],
                   over_cube_in=[float(k[0] * cube.size / INCH),
                                 float(k[1] * cube.size / INCH)],
                   looks=[a * cube.size / INCH for a in looks],
                   spread_in=spread * cube.size / INCH, learnt=learnt)
        if learnt:
            shift = HeightShift(x=float(k[0]), y=float(k[1]), source="vertical_edge",
                                tilt_sum=sum(a.evidence for a in found) / LOOK_NOISE ** 2,
                                tilt_info=sum(a.info for a in found) / LOOK_NOISE ** 2)
            ctx.run.pool_height_shift(shift, ctx.record)
        else:
            log.info("height shift looks %.3f in apart (%.3f in over the cube): not learnt",
                     spread * cube.size / INCH, size / INCH)
        return HeightShiftMeasured(x=float(k[0]), y=float(k[1]), over_cube=size,
                                   learnt=learnt)

    @staticmethod
    def _look(ctx: SkillContext, view: object, name: str, cube: CubePlacement,
              sight: np.ndarray) -> Look | None:
        """One look at both ends: the shift per height along ``sight`` (the horizontal
        line of sight) and the tilt evidence, or None when an end is not found."""
        ends = []
        for level in ("top", "bottom"):
            image, reads, end = vertical_edge_corner(ctx, view, cube, level)  # type: ignore[arg-type]
            record_feature(ctx, f"near {level} end of {name}'s vertical edge", view,  # type: ignore[arg-type]
                           end, image, reads)
            if image is None:
                return None
            height = cube.height(level)
            ends.append(np.asarray(view.back_project(*image).intersect_z(height),  # type: ignore[attr-defined]
                                   dtype=np.float64))
        top, bottom = ends
        evidence, info = tilt_evidence(view.params, view.pan, view.tilt,  # type: ignore[attr-defined]
                                       view.foc, top, bottom,  # type: ignore[attr-defined]
                                       tilt_estimate(ctx.run.height_shift))
        return Look(float(sight @ (top[:2] - bottom[:2])) / cube.size, evidence, info)


@dataclass(frozen=True, slots=True)
class Look:
    """One look at a vertical edge's two ends."""

    along: float
    """The top end minus the bottom end along the line of sight, per height."""
    evidence: float
    """Its tilt evidence (planexec.geometry.tilt_error.tilt_evidence), unweighted."""
    info: float
    """...and that evidence's weight, unweighted."""


def looks_agree(looks: list[float], size: float) -> bool:
    """Whether the looks' shift (per height) may be learnt for a cube of ``size``: the
    median has another look within :data:`LOOKS_AGREE` over the cube, every look lies
    within :data:`LOOKS_RANGE` of every other, and the shift is under :data:`MAX_SHIFT`."""
    along, spread = agreed_shift(looks)
    return (spread * size <= LOOKS_AGREE and (max(looks) - min(looks)) * size <= LOOKS_RANGE
            and abs(along) * size <= MAX_SHIFT)


def agreed_shift(looks: list[float]) -> tuple[float, float]:
    """The looks' shift per height (their median: one finder's slip does not move it; of
    two, their mean) and how far the nearest other look is from it (of two, from each
    other; infinite for one: a shift looked at once is not yet sure)."""
    if len(looks) == 1:
        return looks[0], math.inf
    if len(looks) == 2:
        return (looks[0] + looks[1]) / 2, abs(looks[0] - looks[1])
    ordered = sorted(looks)
    mid = ordered[(len(ordered) - 1) // 2]
    rest = list(ordered)
    rest.remove(mid)
    return mid, min(abs(a - mid) for a in rest)


def other_cubes(world: WorldModel, name: str, hand: HandPose | None = None
                ) -> list[tuple[str, CubePlacement]]:
    """The other cubes the world model places (WM6, else WM8), by name; the held one, once
    moved with the hand (WM6 no longer known), where the hand ``hand`` holds it (5.2)."""
    out = []
    for other, obj in world.state.objects.items():
        if other == name:
            continue
        if hand is not None and world.state.held == other and obj.best_pose() is None:
            bottom = hand.z - grasp_offset(obj.size) - obj.size / 2
            out.append((other, CubePlacement(hand.x, hand.y, bottom, obj.size, hand.yaw)))
        elif (obj.best_pose() or obj.ctc or obj.htc) is not None:
            out.append((other, believed_cube(obj)))
    return out


def silhouette_distance(view: object, cube: CubePlacement, point: ImagePoint) -> float:
    """Raster units from an image point to the cube's predicted image (0 inside it): the
    nearest of its twelve edges' images, or 0 inside one of its faces' images."""
    corners = [image_of(view, c) for c in cube_corners(cube)]  # type: ignore[arg-type]
    p = np.asarray(point, dtype=np.float64)
    pts = np.asarray(corners, dtype=np.float64)
    for face in CUBE_FACES:
        quad = pts[list(face)]
        cross = [_cross(quad[(i + 1) % 4] - quad[i], p - quad[i]) for i in range(4)]
        if all(c >= 0 for c in cross) or all(c <= 0 for c in cross):
            return 0.0
    return min(segment_distance(p, pts[a], pts[b]) for a, b in CUBE_EDGES)  # type: ignore[arg-type]


def cube_corners(cube: CubePlacement) -> list[np.ndarray]:
    """The eight corners (t.c.s.): bottom four counter-clockwise, then the top four."""
    flat = footprint(cube.x, cube.y, cube.yaw, cube.size)
    return [np.array([x, y, z]) for z in (cube.bottom, cube.bottom + cube.size)
            for x, y in flat]


CUBE_FACES = ((0, 1, 2, 3), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6),
              (3, 0, 4, 7))
"""The six faces as corners of :func:`cube_corners`, each in order round it."""
CUBE_EDGES = tuple({tuple(sorted((f[i], f[(i + 1) % 4]))) for f in CUBE_FACES
                    for i in range(4)})
"""The twelve edges."""


def _cross(a: np.ndarray, b: np.ndarray) -> float:
    """The z of the cross product of two image vectors."""
    return float(a[0] * b[1] - a[1] * b[0])


def edge_middle(cube: CubePlacement, view: object) -> np.ndarray:
    """The t.c.s. middle of the cube's near vertical edge (as ``view`` sees it)."""
    top = np.asarray(predict_cube_edges(view, cube, "top").corner, dtype=np.float64)  # type: ignore[arg-type]
    return top - np.array([0.0, 0.0, cube.size / 2])
