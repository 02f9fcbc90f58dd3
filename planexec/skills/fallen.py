"""Finding a cube that slipped out of the hand (LOCATE_CUBE ``dropped``, thesis 5.1.6:
WM1 still points at it, WM12 no longer does).

Where it can have fallen (:func:`dropped_guesses`): where it was lifted, on a cube under
the hand, on the table along the way carried; there its vertices are sought as
LOCATE_CUBE and PLACE_ERROR seek them (on a cube: its top face's; on the table at yaws
round the quarter turn, :func:`fall_yaws`: a cube that hits the table turns), other
cubes' vertices set aside, and a find is kept only if the cube stands (:func:`_stands`:
the corner square on its plane and a second vertex where a standing cube has it).
"""

from __future__ import annotations

import math

import numpy as np

from planexec.errors import FeatureNotFound
from planexec.geometry.frames import HandPose
from planexec.perception.corner.types import Feature
from planexec.perception.edges import CubePlacement, predict_cube_edges
from planexec.perception.predict import HeadModel
from planexec.skills.base import SkillContext
from planexec.skills.locate import (
    BOTTOM_TRY,
    MAX_OFF_PX,
    RELOCATE_OFF_PX,
    RELOCATE_SEARCH,
    CubeFound,
    Level,
    Vertex,
    believed_cube,
    centre_from_corner,
    record_feature,
    seek_vertex,
    side_angles,
    side_yaw,
    to_table_frame,
    vertex_prediction,
)
from planexec.skills.placement import STACK_TRIES
from planexec.skills.services import services
from planexec.units import INCH
from planexec.world import TABLE, ObjectState, WorldModel

DROP_STEP = 0.8 * INCH
"""Spacing of the places LOCATE_CUBE(dropped) looks at along the carry."""
TOP_TRY: tuple[tuple[Level, Vertex], ...] = (("top", "far"),)
"""The vertex sought on the table when the near bottom one was not found: the top face's
corner against what lies behind."""
FALL_YAW_STEP = math.radians(22.5)
"""Spacing of the yaws LOCATE_CUBE(dropped) looks for a cube fallen on the table at:
the corner-finder matches a corner's form within 20 deg (CORNER_TOLERANCE, 3.2), and a
cube that falls from the carry's height turns by any amount as it lands, so every yaw is
within 11 deg of one looked at."""
SQUARE_SIDES = math.radians(10.0)
"""A dropped cube stands when the two sides of its found bottom corner, put on its
support's plane, are square to within this: a cube that lies tilted (leaning on another,
on an edge) does not show a right angle there, and is not grasped as if it stood."""


EDGE_ENDS = ({"near", "far"}, {"far", "back"})
"""Pairs of vertices (see Vertex) that end one edge of the top face (or, with the near
bottom one, of the SVVF's near vertical edge and the top face): a yaw on a baseline the
size of the cube, where the corner's sides give it on a few raster units."""
CONFIRM_OFF_PX = 2 * MAX_OFF_PX
"""How far from its prediction the second vertex that confirms a fallen cube may be: it
is predicted across the top face from the first, so the first's error (its yaw from
the corner's sides) grows there."""
OTHER_VERTEX_PX = 4.0
"""LOCATE_CUBE(dropped) sets aside a vertex this close (raster units) to where another
known cube's vertex images: a cube fallen near another is not mistaken for it (the other
cube's c.t.c. is fresh to 1-2 units; the fallen cube's own vertices lie farther off)."""


def _other_vertices(view: HeadModel, world: WorldModel, name: str
                    ) -> tuple[tuple[float, float], ...]:
    """Image points of the near bottom and both top vertices of every other known cube."""
    out: list[tuple[float, float]] = []
    for o in world.state.objects.values():
        if o.name == name or o.ctc is None or not o.size:
            continue
        cube = believed_cube(o)
        for level, which in (("bottom", "near"), ("top", "near"), ("top", "far")):
            try:
                v = vertex_prediction(view, cube, level, which).vertex  # type: ignore[arg-type]
            except FeatureNotFound:  # one face visible: no vertex to mistake
                continue
            out.append((float(v[0]), float(v[1])))
    return tuple(out)


def _placed(view: HeadModel, cube: CubePlacement, level: Level, which: Vertex,
            feature: Feature, measured_yaw: bool = False) -> tuple[CubePlacement, np.ndarray]:
    """The cube put where the found vertex says, its yaw from the corner's sides (a
    fallen cube may have turned; ``measured_yaw``: ``cube``'s yaw is measured better),
    and the vertex's point on its level's plane."""
    height = cube.height(level)
    at = view.back_project(*feature.vertex).intersect_z(height)  # type: ignore[attr-defined]
    yaw = cube.yaw if measured_yaw else side_yaw(view, feature, height, cube.yaw)
    turned = CubePlacement(cube.x, cube.y, cube.bottom, cube.size, yaw)
    x, y = centre_from_corner(turned, np.asarray(vertex_prediction(view, turned, level,
                                                                    which).point), at)
    return CubePlacement(x, y, cube.bottom, cube.size, yaw), np.asarray(at)


def _stands(ctx: SkillContext, view: HeadModel, seen: CubePlacement, level: Level,
            which: Vertex, feature: Feature,
            others: tuple[tuple[float, float], ...]
            ) -> tuple[bool, int, tuple[Vertex, Feature] | None]:
    """Whether the cube found at ``seen`` stands on its support (rule II's worry: it
    may lie tilted, leaning on another): the found corner's sides are square on its
    plane, and another vertex is where a cube standing there has it (the far top
    vertex, its top face's corner against what lies behind, the near top vertex, or the
    top face's back one: with the MVVF seen face-on the near top vertex is where three
    light faces meet, the far and back ones stand against the background). A shadow or
    another cube's corner taken for it fails the second look too.
    Returns the answer, the windows read and the second vertex found (which, feature)."""
    if not sides_square(view, feature, seen.height(level)):
        return False, 0, None
    reads = 0
    for second in (("top", "far"), ("top", "near"), ("top", "back")):
        if second == (level, which):
            continue
        predicted = vertex_prediction(view, seen, *second)
        found, n = seek_vertex(ctx.camera, predicted, level="top", exclude=others,
                               apart=OTHER_VERTEX_PX, search=RELOCATE_SEARCH,
                               max_off=CONFIRM_OFF_PX)
        reads += n
        record_feature(ctx, f"top {second[1]} corner of the fallen cube", view,
                        predicted.vertex, None if found is None else found.vertex, n)
        if found is not None:
            return True, reads, (second[1], found)
    return False, reads, None


def _edge_yaw(view: HeadModel, seen: CubePlacement, first: tuple[Level, Feature],
              second: tuple[Level, Feature]) -> float:
    """A cube's yaw from a near and a far vertex found (their points on their levels'
    planes): the near vertex, or the one under it, and the far one end the SVVF's top
    edge, a far longer baseline than a corner's sides."""
    (l1, f1), (l2, f2) = first, second
    p1 = view.back_project(*f1.vertex).intersect_z(seen.height(l1))  # type: ignore[attr-defined]
    p2 = view.back_project(*f2.vertex).intersect_z(seen.height(l2))  # type: ignore[attr-defined]
    a = math.atan2(p2[1] - p1[1], p2[0] - p1[0])
    return seen.yaw + math.remainder(a - seen.yaw, math.pi / 2)


def find_dropped(ctx: SkillContext, world: WorldModel, name: str,
                 last: CubePlacement) -> CubeFound:
    """LOCATE_CUBE(dropped): look for the fallen cube at each of
    :func:`dropped_guesses` (on a cube: its top face's vertices, as PLACE_ERROR on a
    stack; on the table: its near bottom vertex, at each of :func:`fall_yaws`), setting
    aside other cubes' vertices, and take the first find that stands (:func:`_stands`)."""
    camera = services(ctx).camera
    hand = ctx.arm.hand_pose()
    guesses = dropped_guesses(world, name, last, hand)
    # on another cube its bottom edges hardly show (see STACK_TRIES); then, found nowhere
    # there, wider on the table (:func:`wider_guesses`)
    looks = [(support, guess, STACK_TRIES if support != TABLE else BOTTOM_TRY)
             for support, guess in guesses]
    looks += [(TABLE, guess, tries) for guess, tries in wider_guesses(world, name, last,
                                                                        hand)]
    reads = 0
    refused: list[list[float]] = []
    for support, guess, tries in looks:
        corner3 = np.asarray(predict_cube_edges(camera.state, guess, tries[0][0]).corner)
        view = camera.center(corner3)
        others = _other_vertices(view, world, name)
        yaws = fall_yaws(guess.yaw) if support == TABLE else (guess.yaw,)
        for yaw, (level, which) in ((y, t) for y in yaws for t in tries):
            cube = CubePlacement(guess.x, guess.y, guess.bottom, guess.size, yaw)
            predicted = vertex_prediction(view, cube, level, which)
            feature, n = seek_vertex(ctx.camera, predicted, level=level,
                                     search=RELOCATE_SEARCH, max_off=RELOCATE_OFF_PX,
                                     exclude=others, apart=OTHER_VERTEX_PX)
            reads += n
            record_feature(ctx, f"{level} {which} corner of {name}", view,
                            predicted.vertex, None if feature is None else feature.vertex, n)
            if feature is None:
                continue
            seen, at = _placed(view, cube, level, which, feature)
            ok, n, second = _stands(ctx, view, seen, level, which, feature, others)
            reads += n
            if not ok:
                refused.append([seen.x, seen.y])
                continue
            if second is not None and {second[0], which} in EDGE_ENDS:
                yaw = _edge_yaw(view, seen, (level, feature), ("top", second[1]))
                seen, at = _placed(view, CubePlacement(seen.x, seen.y, seen.bottom, seen.size,
                                                       yaw), level, which, feature,
                                   measured_yaw=True)
            height = cube.height(level)
            at = to_table_frame(ctx, view, at, height)
            x, y = centre_from_corner(seen, np.asarray(
                vertex_prediction(view, seen, level, which).point), at)
            return CubeFound(x=x, y=y, z=cube.bottom + cube.size / 2, corner_x=float(at[0]),
                             corner_y=float(at[1]), moved=math.hypot(x - last.x, y - last.y),
                             yaw=seen.yaw, on=support)
    why = (f"; {len(refused)} corner(s) found did not belong to a cube standing there"
           if refused else "")
    raise FeatureNotFound(f"{name} was not found where it can have fallen{why}",
                          reason="not_standing" if refused else "corner_not_found",
                          object=name, windows_read=reads,
                          looked_at=[[c.x, c.y] for _s, c, _t in looks], refused=refused)


def fall_yaws(guess: float) -> tuple[float, ...]:
    """The yaws a cube fallen onto the table is looked for at: ``guess`` first, then
    every FALL_YAW_STEP round the quarter turn (a cube that hits the table turns as it
    tumbles; the corner-finder matches a form only within CORNER_TOLERANCE)."""
    n = round((math.pi / 2) / FALL_YAW_STEP)
    steps = sorted(range(1 - n // 2, n // 2 + 1), key=abs)  # nearest the guess first
    return tuple(guess + k * FALL_YAW_STEP for k in steps)


def dropped_guesses(world: WorldModel, name: str, last: CubePlacement,
                    hand: HandPose) -> list[tuple[str, CubePlacement]]:
    """Where a cube that slipped out of the hand may rest, each with its support, in
    the order LOCATE_CUBE(dropped) looks: where it was last seen if it was only lifted
    since (its c.t.c. stale, not unknown: it fell back about there), under the hand, then
    along the way from its last known place to under the hand. A point over another
    known cube means resting on that cube (a slip as it lifted off it, or at the end of
    a carry to it), looked for about that cube's centre first, then at the point; else
    on the table. A held cube's faces are parallel to the fingers
    (5.2), so under the hand its yaw is the hand's; along the way it turns towards the
    yaw it had before."""
    out: list[tuple[str, CubePlacement]] = []
    for x, y, yaw in _way(world, name, last, hand):
        below = _below(world, name, last, x, y)
        if below is None:
            out.append((TABLE, CubePlacement(x, y, 0.0, last.size, yaw)))
        elif all(support != below.name for support, _c in out):
            assert below.ctc is not None
            top = below.ctc.z + below.size / 2
            # a cube that stays on another stands with its centre over that one's top
            # face (else it tips off): about the support's centre first, which the
            # point along the way may miss by up to half both sizes (envelope seed 20)
            out.append((below.name, CubePlacement(below.ctc.x, below.ctc.y, top,
                                                  last.size, yaw)))
            out.append((below.name, CubePlacement(x, y, top, last.size, yaw)))
    return out


def wider_guesses(world: WorldModel, name: str, last: CubePlacement, hand: HandPose
                   ) -> list[tuple[CubePlacement, tuple[tuple[Level, Vertex], ...]]]:
    """Where on the table LOCATE_CUBE(dropped) looks next, found nowhere at
    :func:`dropped_guesses`, each with the vertices sought there: along the way again by
    the top face's far vertex (the near bottom one hidden by a cube in front of it, which
    its top overtops), and on the table under each point over a known cube (the cube
    slid off that one, or knocked it aside as it fell). Not beside the way: a cube that
    bounced off the carry's line is not looked for (looking there found a cube shifted
    by its size along its face-on MVVF, whose near bottom and far top vertices are the
    true cube's other two, docs/tuning.md)."""
    out: list[tuple[CubePlacement, tuple[tuple[Level, Vertex], ...]]] = []
    for x, y, yaw in _way(world, name, last, hand):
        free = _below(world, name, last, x, y) is None
        out.append((CubePlacement(x, y, 0.0, last.size, yaw),
                    TOP_TRY if free else BOTTOM_TRY + TOP_TRY))
    return out


def _way(world: WorldModel, name: str, last: CubePlacement, hand: HandPose
         ) -> list[tuple[float, float, float]]:
    """(x, y, yaw) of the points along the way (see :func:`dropped_guesses`)."""
    turn = math.remainder(last.yaw - hand.yaw, math.pi / 2)
    span = math.hypot(hand.x - last.x, hand.y - last.y)
    n = max(1, math.ceil(span / DROP_STEP))
    points = [(last.x, last.y, last.yaw)] if world.object(name).ctc_status == "stale" else []
    points += [(hand.x + (last.x - hand.x) * k / n, hand.y + (last.y - hand.y) * k / n,
                hand.yaw + turn * k / n) for k in range(n + 1)]
    return points


def _below(world: WorldModel, name: str, last: CubePlacement, x: float, y: float
           ) -> ObjectState | None:
    """The known cube (other than ``name``) a cube centred at (x, y) would rest on."""
    return next((o for o in world.state.objects.values()
                 if o.name != name and o.ctc is not None and o.size
                 and math.hypot(x - o.ctc.x, y - o.ctc.y) < (o.size + last.size) / 2), None)


def sides_square(view: HeadModel, feature: Feature, height: float) -> bool:
    """Whether a found bottom corner's sides make a right angle on the plane z =
    ``height`` (within :data:`SQUARE_SIDES`): a cube standing on that plane."""
    a, b = side_angles(view, feature, height)
    return abs(abs(math.remainder(a - b, math.pi)) - math.pi / 2) <= SQUARE_SIDES
