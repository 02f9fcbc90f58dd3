"""A cube's near corner from its near vertical edge (5.4 f): the edge shared by the MVVF
and SVVF, found as a line along its prediction, intersected with the edge at a level that
crosses it steeply. Not the two top edges' own intersection (LOCATE_TOP_EDGES): seen from
the camera, the top edge of the face turned away runs nearly along the vertical edge, and
the intersection slides 3-5 raster units (about 0.1 in) across the line of sight from one
look to the next with that edge's direction noise (docs/envelope.md). STACK_ERROR measures
both cubes of a stack this way."""

from __future__ import annotations

import math

import numpy as np

from planexec.geometry.frames import ImagePoint
from planexec.perception.edges import (
    CANDIDATES,
    CubePlacement,
    ImageLine,
    Level,
    line_query,
    locate_line,
    predict_cube_edges,
    steered,
    visible_faces,
    window_centres,
)
from planexec.perception.handmark import WINDOW, default_finder, window_at
from planexec.perception.predict import (
    HeadModel,
    PredictedLine,
    camera_position,
    image_of,
    predict_line,
)
from planexec.skills.base import SkillContext

UPRIGHT_AGREE_PX = 6.0
"""The near vertical edge found must pass this close to the predicted top corner (the top
edges' intersection, 3-5 raster units of slide, docs/envelope.md): a line farther off is
another edge."""
UPRIGHT_TOLERANCE = 1 - math.cos(math.radians(3.0))
"""TOLER for the near vertical edge: its image direction is well predicted (found within
1 degree of it); a line 5 degrees off, 10 raster units aside, is another edge (measured)."""
OTHER_CUBE_PX = 3.0
"""A line this close to the other cube's predicted edge (and parallel) is that edge."""
CROSSING_SIN = 0.5
"""The top edge the vertical edge is intersected with must cross it at 30 degrees or more."""


def cube_top_edges(cube: CubePlacement, view: HeadModel) -> list[tuple[np.ndarray, ...]]:
    """The 3-D end points of the top edges of the cube's MVVF and SVVF seen from ``view``."""
    return [tuple(np.asarray(p, dtype=np.float64) for p in cube.face_edge(k, "top"))
            for k in visible_faces(cube, camera_position(view))[:2]]


def upright_line(ctx: SkillContext, predicted: PredictedLine, end: ImagePoint,
                 others: tuple[ImagePoint, ...] = (), exclude: tuple[ImageLine, ...] = ()
                 ) -> tuple[ImageLine | None, int]:
    """A cube's near vertical edge: the candidate lines of each window along its prediction
    (up to :data:`CANDIDATES` a window), the nearest one passing within
    :data:`UPRIGHT_AGREE_PX` of the predicted corner ``end`` (a face seen nearly edge-on
    puts its far vertical edge 5-9 raster units beside the near one: a line nearer one of
    ``others``, the predicted tops of the cube's other vertical edges, is that edge; one on
    an ``exclude`` line, another cube's predicted edge, is that cube's: a bottom cube's top
    edge may run nearly upright beside the top cube's vertical edge). Returns the line (or
    None) and the windows read."""
    find = default_finder()
    query = line_query(predicted, -CANDIDATES, UPRIGHT_TOLERANCE)
    pred = ImageLine.from_prediction(predicted)
    reads = 0
    for centre in window_centres(predicted):
        window = window_at(*centre, size=WINDOW, frame_shape=ctx.camera.frame_shape)
        result = find(ctx.camera, window, query)
        reads += result.windows_read
        lines = [ImageLine.from_feature(f) for f in result.features if f.is_line]
        keep = [ln for ln in lines if ln.distance(end) < UPRIGHT_AGREE_PX
                and all(ln.distance(o) > ln.distance(end) for o in others)
                and not any(ln.same_as(e, OTHER_CUBE_PX) for e in exclude)]
        if keep:
            return min(keep, key=lambda ln: ln.distance(pred.point)), reads
    return None, reads


def vertical_edge_corner(ctx: SkillContext, view: HeadModel, cube: CubePlacement,
                         level: Level, other: CubePlacement | None = None, *,
                         on_cube: bool = False
                         ) -> tuple[ImagePoint | None, int, ImagePoint]:
    """The image of a cube's near corner at ``level``: its near vertical edge found in
    ``view`` (:func:`upright_line`; lines on ``other``'s predicted edges set aside)
    intersected with the edge at ``level`` that crosses it most steeply (``on_cube``: a
    stacked bottom cube's top edges lie 2-3 raster units from the top cube's bottom
    edges, so those are set aside too; where that edge is not found, the other if it
    crosses steeply enough). Returns the image point (None when no edge is found or they
    cross too shallowly), the windows read and the corner's predicted image
    (for the caller's record of the look)."""
    edges = predict_cube_edges(view, cube, level)
    top = np.asarray(predict_cube_edges(view, cube, "top").corner, dtype=np.float64)
    upright = predict_line(view, top - np.array([0.0, 0.0, cube.size]), top)
    end = upright.ends[1] if level == "top" else upright.ends[0]
    # the tops of the MVVF's and SVVF's other vertical edges: the silhouette's
    others = tuple(image_of(view, p) for line in cube_top_edges(cube, view)
                   for p in line if np.linalg.norm(p - top) > 1e-9)
    beside = () if other is None else tuple(
        ImageLine.from_prediction(p) for lv in ("top", "bottom")
        for p in predict_cube_edges(view, other, lv).lines)
    found, reads = upright_line(ctx, upright, upright.ends[1], others, beside)
    if found is None:
        return None, reads, end
    across = ImageLine.from_prediction(upright)
    # the edge that crosses it most steeply first; where that one is not found (two faces
    # alike in brightness: a light face on a lighter cube's top), the other, if it crosses
    # steeply enough (docs/envelope.md item 19)
    ranked = sorted(edges.lines, key=lambda p: -across.sin_angle(ImageLine.from_prediction(p)))
    tries = ranked[:1] + [p for p in ranked[1:]
                          if across.sin_angle(ImageLine.from_prediction(p)) > CROSSING_SIN]
    vertical = steered(found, upright, "blend")
    for edge in tries:
        # a stacked bottom cube's top edges lie 2-3 raster units from the top cube's bottom
        line, n = locate_line(ctx.camera, edge, exclude=beside if on_cube else ())
        reads += n
        if line is not None:
            crossing = steered(line, edge, "blend")
            if vertical.sin_angle(crossing) > CROSSING_SIN:
                return vertical.intersect(crossing), reads, end
    return None, reads, end
