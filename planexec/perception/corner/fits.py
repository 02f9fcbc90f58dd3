"""CORNFIT (thesis 3.2.2): a line, else the best two-line break, fitted to the
boundary points; and the improved refinement through subpixel edge positions.

Faithful: total-least-squares ("least square normal distance") lines through the
integer boundary points; a line is kept when the mean distance is at most 0.25
raster units, a corner when the best break's mean distance is at most 0.5; the
break runs from after the 3rd point to before the 3rd from last, chosen by the
running sums and sums of squares as the thesis does.

Improved: the boundary points lie on the pixels of the traced region, half a pixel
inside the true edge. Along each row (or column, for flat edges) crossing a fitted
side, the sum of the normalised intensities over a span across the edge is the
edge's position at that row, exactly for an area-sampling camera; lines through
those positions, away from the vertex, locate the sides to a few hundredths of a
pixel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np
import numpy.typing as npt

from planexec.perception.corner.histogram import Labels

Array = npt.NDArray[np.float64]

LINE_THRESHOLD = 0.25
"""Largest mean distance of the boundary points from a line (3.2.2 CORNFIT)."""
CORNER_THRESHOLD = 0.5
"""Largest mean distance from the two lines of a corner (3.2.2 CORNFIT)."""
BREAK_MARGIN = 3
"""The break runs from after the 3rd point to before the 3rd from last."""
SPAN = 6
"""Samples summed across an edge by the subpixel refinement."""
VERTEX_CLEARANCE = 1.2
"""Spans closer than this to the other side are not used (raster units)."""
LINE_ANGLE = math.radians(8.0)
"""A refined corner whose sides are this close to a straight angle is a line."""


class FitRejection(Enum):
    """Why CORNFIT gave up a boundary."""

    FIT = "neither a line nor a corner within the thresholds"
    OUTSIDE = "vertex outside the window"


@dataclass(frozen=True, slots=True)
class Fit:
    """A fitted line or corner in window coordinates (x = column, y = row).

    ``dir_a`` runs from the vertex along the side fitted to the points found first,
    ``dir_b`` along the other (for a line, ``dir_b = -dir_a``). ``point_a`` / ``point_b``
    are points on the two lines (for the debugging picture).
    """

    is_line: bool
    vertex: tuple[float, float]
    dir_a: tuple[float, float]
    dir_b: tuple[float, float]
    residual: float
    point_a: tuple[float, float]
    point_b: tuple[float, float]
    split: int
    """Number of boundary points fitted by side a (all of them for a line)."""
    refined: bool = False


def tls_line(xs: Array, ys: Array) -> tuple[float, float, float, float]:
    """Total-least-squares line: centroid (cx, cy) and unit direction (dx, dy)."""
    cx, cy = float(xs.mean()), float(ys.mean())
    u, v = xs - cx, ys - cy
    a, b, c = float(u @ u), float(u @ v), float(v @ v)
    theta = 0.5 * math.atan2(2.0 * b, a - c)
    return cx, cy, math.cos(theta), math.sin(theta)


def mean_distance(xs: Array, ys: Array, line: tuple[float, float, float, float]) -> float:
    cx, cy, dx, dy = line
    return float(np.abs((xs - cx) * dy - (ys - cy) * dx).mean())


def _lambda_min(n: Array, sx: Array, sy: Array, sxx: Array, sxy: Array, syy: Array) -> Array:
    a = sxx - sx * sx / n
    b = sxy - sx * sy / n
    c = syy - sy * sy / n
    return 0.5 * (a + c) - np.sqrt(0.25 * (a - c) ** 2 + b * b)


def best_break(xs: Array, ys: Array) -> int:
    """The break k (side a = the first k points) with the least summed squared
    normal distance, from running sums (3.2.2 CORNFIT)."""
    n = len(xs)
    ks = np.arange(BREAK_MARGIN, n - BREAK_MARGIN + 1)
    cs = [np.concatenate(([0.0], np.cumsum(v))) for v in (xs, ys, xs * xs, xs * ys, ys * ys)]
    tot = [c[-1] for c in cs]
    pre = [c[ks] for c in cs]
    suf = [t - p for t, p in zip(tot, pre, strict=True)]
    kf = ks.astype(np.float64)
    sse = _lambda_min(kf, *pre) + _lambda_min(n - kf, *suf)
    return int(ks[int(np.argmin(sse))])


def intersect(la: tuple[float, float, float, float],
              lb: tuple[float, float, float, float]) -> tuple[float, float] | None:
    ax, ay, adx, ady = la
    bx, by, bdx, bdy = lb
    det = adx * bdy - ady * bdx
    if abs(det) < 1e-9:
        return None
    t = ((bx - ax) * bdy - (by - ay) * bdx) / det
    return ax + t * adx, ay + t * ady


def _toward(d: tuple[float, float], frm: tuple[float, float],
            to: tuple[float, float]) -> tuple[float, float]:
    """Direction d or -d, whichever points from ``frm`` toward ``to``."""
    if (to[0] - frm[0]) * d[0] + (to[1] - frm[1]) * d[1] < 0:
        return -d[0], -d[1]
    return d


def _line_fit(xs: Array, ys: Array, line: tuple[float, float, float, float],
              residual: float, refined: bool = False) -> Fit:
    cx, cy, dx, dy = line
    t = (xs - cx) * dx + (ys - cy) * dy
    mid = 0.5 * (float(t[0]) + float(t[-1]))
    d = (dx, dy) if t[-1] >= t[0] else (-dx, -dy)
    v = (cx + mid * dx, cy + mid * dy)
    return Fit(True, v, d, (-d[0], -d[1]), residual, (cx, cy), (cx, cy), len(xs), refined)


def inside_window(v: tuple[float, float], width: int, height: int) -> bool:
    return -0.5 <= v[0] <= width - 0.5 and -0.5 <= v[1] <= height - 0.5


def cornfit(xs: Array, ys: Array, width: int, height: int) -> Fit | FitRejection:
    """CORNFIT on integer boundary points, as the thesis does (3.2.2, fig. 19)."""
    line = tls_line(xs, ys)
    err = mean_distance(xs, ys, line)
    if err <= LINE_THRESHOLD:
        return _line_fit(xs, ys, line, err)
    if len(xs) < 2 * BREAK_MARGIN:
        return FitRejection.FIT
    k = best_break(xs, ys)
    la, lb = tls_line(xs[:k], ys[:k]), tls_line(xs[k:], ys[k:])
    err = (mean_distance(xs[:k], ys[:k], la) * k
           + mean_distance(xs[k:], ys[k:], lb) * (len(xs) - k)) / len(xs)
    if err > CORNER_THRESHOLD:
        return FitRejection.FIT
    v = intersect(la, lb)
    if v is None:
        return FitRejection.FIT
    if not inside_window(v, width, height):
        return FitRejection.OUTSIDE
    da = _toward((la[2], la[3]), v, (la[0], la[1]))
    db = _toward((lb[2], lb[3]), v, (lb[0], lb[1]))
    return Fit(False, v, da, db, err, (la[0], la[1]), (lb[0], lb[1]), k)


# ------------------------------------------------------------------ improved path


def interior_mean(values: Array, labels: Labels, label: int) -> float | None:
    """Mean intensity of the samples of region ``label`` whose 8 neighbours share it."""
    h, w = labels.shape
    pad = np.pad(labels, 1, mode="edge")
    same = labels == label
    inner = same.copy()
    for dy in (0, 1, 2):
        for dx in (0, 1, 2):
            if dx != 1 or dy != 1:
                inner &= pad[dy:dy + h, dx:dx + w] == label
    if inner.any():
        return float(values[inner].mean())
    return float(values[same].mean()) if same.any() else None


def edge_samples(values: Array, line: tuple[float, float, float, float], region_side: float,
                 level_region: float, level_wall: float) -> tuple[Array, Array]:
    """Subpixel edge positions along the rows (steep lines) or columns (flat lines)
    the line crosses: (j0 - 0.5) + the sum of the normalised intensities over a span
    starting on the side of lower index. ``region_side`` is the sign of the normal
    (-dy, dx) on the traced region's side."""
    h, w = values.shape
    cx, cy, dx, dy = line
    steep = abs(dy) >= abs(dx)
    if not steep:  # scan columns: transpose the problem
        values = values.T
        cx, cy, dx, dy = cy, cx, dy, dx
        h, w = w, h
        region_side = -region_side  # transposing mirrors the normal
    rows = np.arange(h, dtype=np.float64)
    xl = cx + (rows - cy) * dx / dy
    j0 = np.floor(xl).astype(np.int64) - 2
    ok = (j0 >= 0) & (j0 + SPAN - 1 <= w - 1)
    if not ok.any():
        empty = np.empty(0)
        return empty, empty
    rows_i = np.flatnonzero(ok)
    j0 = j0[ok]
    span = values[rows_i[:, None], j0[:, None] + np.arange(SPAN)]
    # The lower-index side is where the normal (-dy, dx) points along -x: sign(dy).
    low_is_region = (region_side > 0) == (dy > 0)
    lo_level, hi_level = ((level_region, level_wall) if low_is_region
                          else (level_wall, level_region))
    cov = (span - hi_level) / (lo_level - hi_level)
    pos = j0 - 0.5 + cov.sum(axis=1)
    along = rows_i.astype(np.float64)
    return (pos, along) if steep else (along, pos)


def _ray_clearance(px: Array, py: Array, steep: bool, vertex: tuple[float, float],
                   d: tuple[float, float]) -> Array:
    """Smallest distance from each sample's span to the ray from the vertex along d."""
    offs = np.linspace(-3.0, 3.0, 13)
    if steep:
        sx, sy = px[:, None] + offs, np.broadcast_to(py[:, None], (len(py), 13))
    else:
        sx, sy = np.broadcast_to(px[:, None], (len(px), 13)), py[:, None] + offs
    rx, ry = sx - vertex[0], sy - vertex[1]
    t = np.maximum(rx * d[0] + ry * d[1], 0.0)
    return np.hypot(rx - t * d[0], ry - t * d[1]).min(axis=1)


def _side_samples(values: Array, line: tuple[float, float, float, float], region_side: float,
                  levels: tuple[float, float], vertex: tuple[float, float] | None,
                  own: tuple[float, float] | None, other: tuple[float, float] | None
                  ) -> tuple[Array, Array]:
    xs, ys = edge_samples(values, line, region_side, *levels)
    if vertex is not None and other is not None and own is not None and len(xs):
        steep = abs(line[3]) >= abs(line[2])
        keep = ((xs - vertex[0]) * own[0] + (ys - vertex[1]) * own[1] > 0.5)
        keep &= _ray_clearance(xs, ys, steep, vertex, other) > VERTEX_CLEARANCE
        xs, ys = xs[keep], ys[keep]
    return xs, ys


def _region_side(xs: Array, ys: Array, line: tuple[float, float, float, float]) -> float:
    cx, cy, dx, dy = line
    s = float(((xs - cx) * -dy + (ys - cy) * dx).mean())
    return 1.0 if s >= 0 else -1.0


def refine(fit: Fit, bxs: Array, bys: Array, values: Array, labels: Labels,
           region: int, wall: int, iterations: int = 2) -> Fit:
    """The improved fit: lines through subpixel edge positions (module docstring).
    Falls back to ``fit`` when the window gives too few samples."""
    lr = interior_mean(values, labels, region)
    lw = interior_mean(values, labels, wall)
    if lr is None or lw is None or abs(lr - lw) < 1.0:
        return fit
    levels = (lr, lw)
    h, w = labels.shape
    if fit.is_line:
        line = tls_line(bxs, bys)
        side = _region_side(bxs, bys, line)
        for _ in range(iterations):
            sx, sy = _side_samples(values, line, side, levels, None, None, None)
            if len(sx) < 3:
                return fit
            line = tls_line(sx, sy)
        res = mean_distance(sx, sy, line)
        out = _line_fit(sx, sy, line, res, refined=True)
        t0 = _project_span(bxs, bys, line)
        return Fit(True, t0, out.dir_a, out.dir_b, res, out.point_a, out.point_b,
                   fit.split, True)
    k = fit.split
    la, lb = tls_line(bxs[:k], bys[:k]), tls_line(bxs[k:], bys[k:])
    sa, sb = _region_side(bxs[:k], bys[:k], la), _region_side(bxs[k:], bys[k:], lb)
    v, da, db = fit.vertex, fit.dir_a, fit.dir_b
    for _ in range(iterations):
        ax, ay = _side_samples(values, la, sa, levels, v, da, db)
        bx, by = _side_samples(values, lb, sb, levels, v, db, da)
        if len(ax) < 3 or len(bx) < 3:
            return fit
        la, lb = tls_line(ax, ay), tls_line(bx, by)
        nv = intersect(la, lb)
        if nv is None:
            return fit
        v = nv
        da = _toward((la[2], la[3]), v, (float(ax.mean()), float(ay.mean())))
        db = _toward((lb[2], lb[3]), v, (float(bx.mean()), float(by.mean())))
    res = (mean_distance(ax, ay, la) * len(ax) + mean_distance(bx, by, lb) * len(bx)) / (
        len(ax) + len(bx))
    if math.acos(max(-1.0, min(1.0, -(da[0] * db[0] + da[1] * db[1])))) < LINE_ANGLE:
        return refine(Fit(True, fit.vertex, fit.dir_a, fit.dir_b, fit.residual, fit.point_a,
                          fit.point_a, len(bxs)), bxs, bys, values, labels, region, wall,
                      iterations)
    if not inside_window(v, w, h):
        return fit
    return Fit(False, v, da, db, res, (la[0], la[1]), (lb[0], lb[1]), k, True)


def _project_span(xs: Array, ys: Array, line: tuple[float, float, float, float]
                  ) -> tuple[float, float]:
    """Midpoint, on the line, of the projections of the first and last boundary points."""
    cx, cy, dx, dy = line
    t0 = (xs[0] - cx) * dx + (ys[0] - cy) * dy
    t1 = (xs[-1] - cx) * dx + (ys[-1] - cy) * dy
    m = 0.5 * float(t0 + t1)
    return cx + m * dx, cy + m * dy
