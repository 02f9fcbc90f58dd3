"""STARTCORNER, PERIMETER, FOLLOW and PRUNE (thesis 3.2.2, figs. 16-18, 20).

Points are window coordinates (column, row) of samples. Directions are numbered
counter-clockwise as seen on the image (y down): 0 = E, 1 = NE, 2 = N, ... 7 = SE.
The walk keeps the region being traced on its left and the other region (the
"wall") on its right hand.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterator
from dataclasses import dataclass
from enum import Enum
from functools import lru_cache
from types import ModuleType
from typing import TypeVar

import numpy as np

from planexec.perception.corner import compiled
from planexec.perception.corner.histogram import Labels

DX = (1, 1, 0, -1, -1, -1, 0, 1)
DY = (0, -1, -1, -1, 0, 1, 1, 1)


class Rejection(Enum):
    """Why FOLLOW / PRUNE gave up a boundary (3.2.2 FOLLOW a-c, PRUNE)."""

    SINGULAR = "singular point"
    LOOP = "boundary loops onto its first point"
    SHORT = "too few boundary points (a patch)"


@dataclass(frozen=True, slots=True)
class Boundary:
    """A followed, pruned boundary: points of region ``region`` next to ``wall``."""

    xs: np.ndarray
    ys: np.ndarray
    region: int
    wall: int


@dataclass(frozen=True, slots=True)
class Perimeter:
    """The window perimeter in counter-clockwise order from the top-left sample."""

    width: int
    height: int
    points: tuple[tuple[int, int], ...]
    steps: tuple[int, ...]
    """Direction from each perimeter point to the next."""

    @classmethod
    def of(cls, width: int, height: int) -> Perimeter:
        return _perimeter(width, height)

    @classmethod
    def build(cls, width: int, height: int) -> Perimeter:
        w, h = width, height
        pts = ([(0, y) for y in range(h)] + [(x, h - 1) for x in range(1, w)]
               + [(w - 1, y) for y in range(h - 2, -1, -1)]
               + [(x, 0) for x in range(w - 2, 0, -1)])
        steps = []
        for i, (x, y) in enumerate(pts):
            nx, ny = pts[(i + 1) % len(pts)]
            steps.append(next(d for d in range(8) if (DX[d], DY[d]) == (nx - x, ny - y)))
        return cls(w, h, tuple(pts), tuple(steps))

    def corner_index(self, corner: int) -> int:
        """Index of a window corner: 0 top-left, 1 bottom-left, 2 bottom-right, 3 top-right."""
        w, h = self.width, self.height
        return (0, h - 1, h - 1 + w - 1, 2 * (h - 1) + w - 1)[corner]


@lru_cache(maxsize=64)
def _perimeter(width: int, height: int) -> Perimeter:
    return Perimeter.build(width, height)


def startcorner(form_first: tuple[float, float] | None, width: int, height: int) -> int:
    """STARTCORNER: the window corner where PERIMETER starts (3.2.2, fig. 20).

    With a form to match, the first window corner clockwise (as seen) from where the
    first side, drawn from the centre, leaves the window, so that the walk meets the
    first side soon and enters FOLLOW from the inside. Without a form, top-left.
    """
    if form_first is None:
        return 0
    dx, dy = form_first
    hw, hh = width / 2.0, height / 2.0
    tx = hw / abs(dx) if abs(dx) > 1e-12 else np.inf
    ty = hh / abs(dy) if abs(dy) > 1e-12 else np.inf
    t = min(tx, ty)
    ex, ey = dx * t, dy * t  # exit point relative to the centre
    # Clockwise as seen: top edge -> right, right edge -> down, bottom -> left, left -> up.
    if abs(ey + hh) < 1e-9 and ex < hw - 1e-9:
        return 3  # top edge: next clockwise corner is top-right
    if abs(ex - hw) < 1e-9 and ey < hh - 1e-9:
        return 2  # right edge: bottom-right
    if abs(ey - hh) < 1e-9 and ex > -hw + 1e-9:
        return 1  # bottom edge: bottom-left
    return 0  # left edge: top-left


def perimeter(labels: Labels, per: Perimeter, start_corner: int,
              trace_lower: bool) -> Iterator[tuple[int, int, int]]:
    """PERIMETER: walk the perimeter counter-clockwise from ``start_corner`` and yield
    (x, y, step direction) wherever FOLLOW should be entered (3.2.2, fig. 16): where the
    next point is in a higher region when tracing lower regions (dark inside, or by
    convention with all bounds), in a lower region otherwise. The caller follows the
    boundary, then the walk continues from the next point. (FOLLOW changes no label,
    so the entry points are found for the whole walk at once.)"""
    n = len(per.points)
    s = per.corner_index(start_corner)
    here, ahead = _perimeter_index(labels.shape[1], labels.shape[0])
    flat = labels.ravel()
    a, b = flat[here], flat[ahead]
    hits = (b > a if trace_lower else b < a).nonzero()[0].tolist()
    pts, steps = per.points, per.steps
    for i in sorted(hits, key=lambda i: (i - s) % n):
        x, y = pts[i]
        yield x, y, steps[i]


@lru_cache(maxsize=64)
def _perimeter_index(width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """Flat indices of each perimeter point and of the next one."""
    pts = np.array(Perimeter.of(width, height).points)
    here = pts[:, 1] * width + pts[:, 0]
    return here, np.roll(here, -1)


def padded(labels: Labels) -> list[int]:
    """The labels as a flat list with a border of -1, so that the outside of the window
    is always wall to FOLLOW."""
    return _padded_array(labels).tolist()


def _padded_array(labels: Labels) -> np.ndarray:
    """:func:`padded` as a flat array."""
    h, w = labels.shape
    pad = _wall(w, h).copy()
    pad[1:-1, 1:-1] = labels
    return pad.ravel()


@lru_cache(maxsize=64)
def _wall(width: int, height: int) -> np.ndarray:
    """A padded label array of -1 (all wall), to be filled inside."""
    out = np.full((height + 2, width + 2), -1, dtype=np.int16)
    out.setflags(write=False)
    return out


def follow(labels: Labels, x0: int, y0: int, first_dir: int, min_points: int,
           flat: list[int] | None = None) -> list[tuple[int, int]] | Rejection:
    """FOLLOW: walk the boundary of the region at (x0, y0), right hand on the wall, until
    it meets the perimeter again (3.2.2, fig. 17). A walk that first runs along the
    perimeter (the region touches it there) continues until it has been inside the
    window; the perimeter points before the last one are not kept.

    The neighbours are checked counter-clockwise; the first one checked is the wall
    point ahead on the perimeter at the start, then the diagonal clockwise of the last
    step (D2 = D1 - 1 after a straight step, D1 - 2 after a diagonal one). Returns the
    points in order or the reason the boundary was given up. ``flat`` is
    :func:`padded` of the labels, when the caller has it already.
    """
    got = _follow_flat(labels, x0, y0, first_dir, min_points, flat)
    if isinstance(got, Rejection):
        return got
    wp = labels.shape[1] + 2
    return [(i % wp - 1, i // wp - 1) for i in got]


def _follow_flat(labels: Labels, x0: int, y0: int, first_dir: int, min_points: int,
                 flat: list[int] | None = None) -> list[int] | Rejection:
    """:func:`follow` on the padded flat indices (cheaper to walk, hash and prune)."""
    h, w = labels.shape
    wp = w + 2
    if flat is None:
        flat = padded(labels)
    offs, edge = _walk_tables(w, h)
    cur = (y0 + 1) * wp + x0 + 1
    region = flat[cur]
    first = cur
    pts = [cur]
    d0 = first_dir
    lead = 1  # points at the start that lie on the perimeter
    for _ in range(4 * w * h):
        for k in range(8):
            d = (d0 + k) & 7
            nxt = cur + offs[d]
            if flat[nxt] == region:
                break
        else:
            return Rejection.SINGULAR
        if nxt == first:
            return Rejection.LOOP
        cur = nxt
        on_edge = edge[cur]
        if on_edge and lead == len(pts):
            lead += 1  # still running along the perimeter: not yet inside the window
        pts.append(cur)
        if on_edge and lead < len(pts):
            break
        d0 = (d - 1) & 7 if d % 2 == 0 else (d - 2) & 7
    else:
        return Rejection.LOOP
    pts = prune(pts[lead - 1:])
    if len(pts) < min_points:
        return Rejection.SHORT
    return pts


@lru_cache(maxsize=64)
def _padded_coordinates(width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """Window column and row (as floats) of each padded flat index."""
    row, col = np.divmod(np.arange((height + 2) * (width + 2)), width + 2)
    out = ((col - 1).astype(np.float64), (row - 1).astype(np.float64))
    for a in out:
        a.setflags(write=False)
    return out


@lru_cache(maxsize=64)
def _walk_tables(width: int, height: int) -> tuple[tuple[int, ...], tuple[bool, ...]]:
    """FOLLOW's step offsets in the padded flat labels, and whether each padded index
    is a window perimeter point."""
    wp = width + 2
    offs = tuple(DY[d] * wp + DX[d] for d in range(8))
    edge = np.zeros((height + 2, wp), dtype=bool)
    edge[1:-1, 1:-1] = True
    edge[2:-2, 2:-2] = False
    return offs, tuple(edge.ravel().tolist())


_Point = TypeVar("_Point", bound=Hashable)
"""A boundary point: (x, y) or a flat index into the padded labels."""


def prune(points: list[_Point]) -> list[_Point]:
    """PRUNE: cut local loops and branches, all points between two occurrences of the
    same point, merging the two (3.2.2, fig. 18)."""
    if len(set(points)) == len(points):
        return list(points)  # nothing visited twice: nothing to cut
    out: list[_Point] = []
    where: dict[_Point, int] = {}
    for p in points:
        k = where.get(p)
        if k is None:
            where[p] = len(out)
            out.append(p)
        else:
            for q in out[k + 1:]:
                del where[q]
            del out[k + 1:]
    return out


def min_boundary_points(width: int, height: int) -> int:
    """Half the smaller window dimension (3.2.2 FOLLOW c, PRUNE)."""
    return min(width, height) // 2


def boundaries(labels: Labels, start_corner: int, trace_lower: bool,
               pad: np.ndarray | None = None) -> Iterator[Boundary | Rejection]:
    """PERIMETER + FOLLOW + PRUNE: each boundary met on the perimeter walk, or the
    reason it was given up, in the order met. ``pad`` is :func:`_padded_array` of the
    labels when the caller has it (the compiled SLICE makes it)."""
    h, w = labels.shape
    per = Perimeter.of(w, h)
    need = min_boundary_points(w, h)
    fast = compiled.kernels()
    if pad is None:
        pad = _padded_array(labels)
    if fast is not None:
        yield from _boundaries_compiled(fast, pad, w, h, per.corner_index(start_corner),
                                        trace_lower, need)
        return
    flat: list[int] = pad.tolist()
    wp = w + 2
    col_of, row_of = _padded_coordinates(w, h)
    for x, y, step in perimeter(labels, per, start_corner, trace_lower):
        got = _follow_flat(labels, x, y, step, need, flat)
        if isinstance(got, Rejection):
            yield got
            continue
        idx = np.array(got)
        nx, ny = x + DX[step], y + DY[step]
        yield Boundary(col_of[idx], row_of[idx], int(flat[(y + 1) * wp + x + 1]),
                       int(flat[(ny + 1) * wp + nx + 1]))


_REJECTIONS = {1: Rejection.SINGULAR, 2: Rejection.LOOP, 3: Rejection.SHORT}
"""The compiled walk's outcome codes (kernels.follow_walk, kernels.trace_boundaries)."""


def _boundaries_compiled(fast: ModuleType, pad: np.ndarray, w: int, h: int, start: int,
                         trace_lower: bool, need: int) -> Iterator[Boundary | Rejection]:
    """:func:`boundaries` with PERIMETER, FOLLOW and PRUNE for the whole window in one
    compiled call (kernels.trace_boundaries)."""
    here, steps = _perimeter_arrays(w, h)
    offs, edge = _walk_arrays(w, h)
    out = fast.trace_boundaries(pad, here, steps, offs, edge, start, trace_lower, need,
                                4 * w * h)
    m, used = int(out[0]), int(out[1])
    info = out[2:2 + 5 * m].tolist()
    xs, ys = out[2 + 5 * m:2 + 5 * m + used], out[2 + 5 * m + used:]
    for e in range(0, 5 * m, 5):
        outcome, region, wall, first, count = info[e:e + 5]
        if outcome:
            yield _REJECTIONS[int(outcome)]
            continue
        cut = slice(int(first), int(first + count))
        yield Boundary(xs[cut], ys[cut], int(region), int(wall))


@lru_cache(maxsize=64)
def _perimeter_arrays(width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """Padded flat index of each perimeter point and the direction to the next, for
    the compiled PERIMETER walk."""
    per = Perimeter.of(width, height)
    here = np.array([(y + 1) * (width + 2) + x + 1 for x, y in per.points], dtype=np.int64)
    return here, np.array(per.steps, dtype=np.int64)


@lru_cache(maxsize=64)
def _walk_arrays(width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_walk_tables` as arrays, for the compiled walk."""
    offs, edge = _walk_tables(width, height)
    return np.array(offs, dtype=np.int64), np.array(edge, dtype=np.bool_)
