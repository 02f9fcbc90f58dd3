"""Edge location for the placing and stacking tasks (thesis 5.3 e-f, 5.4 b, e-f).

The two visible bottom edges of a held cube (those of its most and second most
visible vertical faces, MVVF and SVVF), or the two top edges of a cube, are
predicted with the believed camera model, corrected by the hand-mark's image
error, located as lines by the corner-finder near their predictions and
intersected; the image corner is turned into c.t.c. with the support
hypothesis (the plane of the edges). When the bottom cube's top edges are in
view too (5.4 e), lines that coincide with the bottom cube's edges located
before (5.4 b) are set aside, so the top cube's edges are chosen.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from planexec.errors import FeatureNotFound
from planexec.geometry.frames import HandPose, ImagePoint, ImageVector, TablePoint, hand_to_table
from planexec.hw.window import ImageSource
from planexec.perception.corner.types import Feature, FeatureQuery
from planexec.perception.handmark import WINDOW, Finder, default_finder, window_at
from planexec.perception.predict import (
    HeadModel,
    PredictedLine,
    camera_position,
    predict_line,
    ray_through,
    unit,
)

log = logging.getLogger(__name__)

LINE_TOLERANCE = 1 - math.cos(math.radians(6.0))
"""TOLER for edges: 6 degrees. The cube's vertical edges meet the top and bottom
edges at 10-20 degrees in the image near the corner; a looser tolerance lets the
spiral search stop on them."""
LINE_SEARCH = 1
"""Spiral search space for an edge around its predicted midpoint."""
CANDIDATES = 3
"""Lines asked of one window when the bottom cube's edges may be in view (SEARCH = -3)."""
SAME_LINE_PX = 1.5
"""Two image lines closer than this (raster units) and parallel are one edge."""
SAME_LINE_SIN = math.sin(math.radians(6.0))

Level = Literal["bottom", "top"]
Direction = Literal["found", "predicted", "blend"]
"""Which direction the located edges are intersected with: the corner-finder's, the
predicted one through the found point (5.1.4: the errors are in position, not in
orientation), or their mean. Measured on rendered cubes (48 corners, believed yaw
off by 0 and +-1 deg): median / p95 corner error 0.39 / 1.26 px found, 0.42 / 1.02
predicted, 0.29 / 0.75 blend -- an 18-px window's line direction is noisy."""


@dataclass(frozen=True, slots=True)
class CubePlacement:
    """A cube standing on a horizontal support: centre (x, y), bottom face height,
    edge ``size`` and ``yaw`` of one face normal from the table x axis."""

    x: float
    y: float
    bottom: float
    size: float
    yaw: float = 0.0

    def height(self, level: Level) -> float:
        return self.bottom if level == "bottom" else self.bottom + self.size

    def face_normal(self, k: int) -> npt.NDArray[np.float64]:
        a = self.yaw + k * math.pi / 2
        return np.array([math.cos(a), math.sin(a), 0.0])

    def face_edge(self, k: int, level: Level) -> tuple[npt.NDArray[np.float64], ...]:
        """End points of the horizontal edge of vertical face ``k`` at ``level``,
        counter-clockwise seen from above."""
        n = self.face_normal(k)
        t = np.array([-n[1], n[0], 0.0])
        c = np.array([self.x, self.y, self.height(level)]) + n * self.size / 2
        return c - t * self.size / 2, c + t * self.size / 2


def corner_towards(cube: CubePlacement, inward: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """The cube's vertical edge (x, y) at the end two faces' ``inward`` normals (rows,
    x-y) point away from: the near corner as another cube's near faces define it. With a
    face seen edge-on, which side face is visible changes from one view to the next, and
    with it the end of the MVVF each cube's own near corner is at; a stack's two corners
    must be at the same end (docs/envelope.md, "Findings")."""
    out = -np.asarray(inward, dtype=np.float64).sum(axis=0)
    centre = np.array([cube.x, cube.y])
    ends = [centre + (cube.face_normal(k)[:2] + cube.face_normal(k + 1)[:2]) * cube.size / 2
            for k in range(4)]
    return max(ends, key=lambda v: float((v - centre) @ out))


def held_cube(pose: HandPose, size: float, bottom: float,
              offset_along_mark: float = 0.0) -> CubePlacement:
    """The cube held by the hand, from the arm model's pose and WM4's remaining
    error along the hand-mark (h.c.s. y); its faces are parallel to the fingers."""
    x, y, _ = hand_to_table(pose, [(0.0, offset_along_mark, 0.0)])[0]
    return CubePlacement(float(x), float(y), bottom, size, pose.yaw)


def visible_faces(cube: CubePlacement, camera_at: npt.ArrayLike) -> list[int]:
    """Indices of the vertical faces the camera sees, most visible first (MVVF, SVVF)."""
    cam = np.asarray(camera_at, dtype=np.float64)
    centre = np.array([cube.x, cube.y, cube.bottom + cube.size / 2])
    look = (cam - centre) / np.linalg.norm(cam - centre)
    cosines = [(float(cube.face_normal(k) @ look), k) for k in range(4)]
    return [k for c, k in sorted(cosines, reverse=True) if c > 1e-9][:2]


@dataclass(frozen=True, slots=True)
class CubeEdges:
    """The predicted images of the MVVF and SVVF edges at one level."""

    level: Level
    faces: tuple[int, ...]
    lines: tuple[PredictedLine, ...]
    corner: tuple[float, float, float] | None
    """The 3-D vertex the two edges share (None if only one face is visible)."""

    def shifted(self, dx: float, dy: float) -> CubeEdges:
        return CubeEdges(self.level, self.faces, tuple(ln.shifted(dx, dy) for ln in self.lines),
                         self.corner)


def predict_cube_edges(view: HeadModel, cube: CubePlacement, level: Level) -> CubeEdges:
    """Predict the edges of the visible vertical faces at the cube's bottom or top."""
    faces = tuple(visible_faces(cube, camera_position(view)))
    if not faces:
        raise ValueError("no vertical face of the cube faces the camera")
    edges = [cube.face_edge(k, level) for k in faces]
    corner: tuple[float, float, float] | None = None
    if len(faces) == 2:
        a, b = edges
        shared = [p for p in a if min(np.linalg.norm(p - q) for q in b) < 1e-9]
        if shared:
            corner = (float(shared[0][0]), float(shared[0][1]), float(shared[0][2]))
    return CubeEdges(level, faces, tuple(predict_line(view, a, b) for a, b in edges), corner)


# ------------------------------------------------------------------ image lines


@dataclass(frozen=True, slots=True)
class ImageLine:
    """A located edge: a point on it and its unit direction (image coordinates)."""

    point: ImagePoint
    direction: ImageVector
    feature: Feature | None = None

    @classmethod
    def from_feature(cls, f: Feature) -> ImageLine:
        return cls(f.vertex, f.sides[0], f)

    @classmethod
    def from_prediction(cls, p: PredictedLine) -> ImageLine:
        return cls(p.midpoint, p.direction)

    def distance(self, point: ImagePoint) -> float:
        """Perpendicular distance of ``point`` from the line."""
        dx, dy = point[0] - self.point[0], point[1] - self.point[1]
        return abs(dx * self.direction[1] - dy * self.direction[0])

    def sin_angle(self, other: ImageLine) -> float:
        (ax, ay), (bx, by) = self.direction, other.direction
        return abs(ax * by - ay * bx)

    def same_as(self, other: ImageLine, px: float = SAME_LINE_PX) -> bool:
        """Whether two image lines are one edge (parallel and within ``px``)."""
        return self.sin_angle(other) < SAME_LINE_SIN and other.distance(self.point) < px

    def intersect(self, other: ImageLine) -> ImagePoint:
        (ax, ay), (bx, by) = self.direction, other.direction
        det = ax * by - ay * bx
        if abs(det) < 1e-9:
            raise ValueError("parallel lines do not intersect")
        dx, dy = other.point[0] - self.point[0], other.point[1] - self.point[1]
        t = (dx * by - dy * bx) / det
        return ImagePoint((self.point[0] + t * ax, self.point[1] + t * ay))


def line_query(predicted: PredictedLine, search: int,
               tolerance: float = LINE_TOLERANCE) -> FeatureQuery:
    d = predicted.direction
    return FeatureQuery(kind="line", search=search, tolerance=tolerance,
                        form=(d, (-d[0], -d[1])), match="either")


SHORT_EDGE_WINDOW = 12
"""A window for an edge under 1.5 regular windows long (a far cube's face seen at a
slant), tried when the regular one fails: the regular window on its midpoint holds both
its ends, three regions (the faces and the table behind), and the finder follows the
corners there instead of the edge (placement family STACK seed 0, docs/envelope.md)."""


def window_centres(predicted: PredictedLine, size: int = WINDOW) -> list[ImagePoint]:
    """Where to look for a predicted edge: its midpoint, then (for an edge longer
    than 1.5 windows) points at 30 % and 70 % along it -- FOLINE's idea of trying
    further along the line when one window does not give it."""
    out = [predicted.midpoint]
    if predicted.length > 1.5 * size:
        (ax, ay), (bx, by) = predicted.ends
        out += [ImagePoint((ax + f * (bx - ax), ay + f * (by - ay))) for f in (0.3, 0.7)]
    return out


def locate_line(source: ImageSource, predicted: PredictedLine, *,
                exclude: Sequence[ImageLine] = (), finder: Finder | None = None,
                search: int = LINE_SEARCH,
                tolerance: float = LINE_TOLERANCE) -> tuple[ImageLine | None, int]:
    """Find the edge predicted by ``predicted`` (already corrected). Lines that are
    one of the ``exclude`` edges (the bottom cube's, 5.4 e) are set aside; only if
    no other line is found and the prediction itself lies on an excluded edge (the
    cubes' edges aligned) is such a line taken. Returns the line (or None) and the
    windows read."""
    find = finder or default_finder()
    pred = ImageLine.from_prediction(predicted)
    aligned = any(pred.same_as(e, 2 * SAME_LINE_PX) for e in exclude)
    reads = 0
    queries = [line_query(predicted, -CANDIDATES, tolerance)] if exclude else []
    queries.append(line_query(predicted, search, tolerance))
    fallback: list[ImageLine] = []
    looks = [(c, WINDOW) for c in window_centres(predicted)]
    if predicted.length <= 1.5 * WINDOW:  # a short edge: then a window inside its ends
        looks.append((predicted.midpoint, SHORT_EDGE_WINDOW))
    for centre, size in looks:
        window = window_at(*centre, size=size, frame_shape=source.frame_shape)
        for query in queries:
            result = find(source, window, query)
            reads += result.windows_read
            lines = [ImageLine.from_feature(f) for f in result.features if f.is_line] \
                if result.found else []
            keep = [ln for ln in lines if not any(ln.same_as(e) for e in exclude)]
            if keep:
                return min(keep, key=lambda ln: ln.distance(pred.point)), reads
            fallback += lines
    if aligned and fallback:
        # the predicted edge lies on an excluded one: the two edges are one line
        return min(fallback, key=lambda ln: ln.distance(pred.point)), reads
    return None, reads


@dataclass(frozen=True)
class CubeCornerFound:
    """The two located edges, their intersection in the image and its c.t.c."""

    level: Level
    lines: tuple[ImageLine, ImageLine]
    image_corner: ImagePoint
    corner: TablePoint
    """c.t.c. of the corner, on the plane z = the edges' height (support hypothesis)."""
    predicted_corner: ImagePoint
    """The (corrected) predicted image corner, for the error report."""
    windows_read: int


def steered(found: ImageLine, predicted: PredictedLine, how: Direction) -> ImageLine:
    """The found edge with its direction chosen by ``how`` (see :data:`Direction`)."""
    q = predicted.direction
    d = found.direction
    if d[0] * q[0] + d[1] * q[1] < 0:
        d = (-d[0], -d[1])
    if how == "found":
        return ImageLine(found.point, d, found.feature)
    if how == "predicted":
        return ImageLine(found.point, q, found.feature)
    return ImageLine(found.point, unit(d[0] + q[0], d[1] + q[1]), found.feature)


def locate_cube_corner(source: ImageSource, view: HeadModel, cube: CubePlacement, level: Level, *,
                       correction: ImageVector = (0.0, 0.0), exclude: Sequence[ImageLine] = (),
                       finder: Finder | None = None,
                       direction: Direction = "blend") -> CubeCornerFound:
    """Locate the MVVF and SVVF edges of ``cube`` at ``level`` and intersect them
    (5.3 e-f for the held cube's bottom edges with the hand-mark's ``correction``;
    5.4 b for the bottom cube's top edges; 5.4 e-f with ``exclude`` = those).
    Raises :class:`FeatureNotFound` when an edge is not found."""
    edges = predict_cube_edges(view, cube, level).shifted(*correction)
    if len(edges.lines) < 2 or edges.corner is None:
        raise FeatureNotFound("only one vertical face of the cube is visible: no corner",
                              reason="one_face_visible")
    found: list[ImageLine] = []
    reads = 0
    for k, predicted in enumerate(edges.lines):
        line, n = locate_line(source, predicted, exclude=exclude, finder=finder)
        reads += n
        if line is None:
            raise FeatureNotFound(f"{level} edge of face {edges.faces[k]} not found",
                                  reason="edge_not_found", face=edges.faces[k],
                                  predicted=list(predicted.midpoint), windows_read=reads)
        found.append(steered(line, predicted, direction))
    image_corner = found[0].intersect(found[1])
    corner = ray_through(view, *image_corner).intersect_z(cube.height(level))
    predicted_corner = ImageLine.from_prediction(edges.lines[0]).intersect(
        ImageLine.from_prediction(edges.lines[1]))
    log.debug("%s corner at image %.2f, %.2f", level, *image_corner)
    return CubeCornerFound(level, (found[0], found[1]), image_corner, corner,
                           predicted_corner, reads)
