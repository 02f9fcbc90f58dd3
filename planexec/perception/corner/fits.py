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

Array = npt.NDArray[np.float64]

LINE_THRESHOLD = 0.25
"""Largest mean distance of the boundary points from a line (3.2.2 CORNFIT)."""
CORNER_THRESHOLD = 0.5
"""Largest mean distance from the two lines of a corner (3.2.2 CORNFIT)."""
BREAK_MARGIN = 3
"""The break runs from after the 3rd point to before the 3rd from last."""
MARGINS = (0.8, 0.15)
"""How far beyond the edge's blur the spans reach, first and later iterations: the
integer fit is up to half a pixel off, a refined one far less."""
VERTEX_CLEARANCE = 0.5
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
    n = len(xs)
    cx, cy = float(xs.sum()) / n, float(ys.sum()) / n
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


SUBPIXEL_LINE_TEST = 0.4
"""Improved CORNFIT: a boundary whose integer points miss the line test by little ...
"""
SUBPIXEL_LINE_THRESHOLD = 0.12
"""... is a line when its subpixel edge positions lie this close to one (raster units)."""


def cornfit_improved(xs: Array, ys: Array, width: int, height: int, values: Array,
                     levels: tuple[float, float]) -> Fit | FitRejection:
    """CORNFIT with the subpixel refinement: a boundary the integer line test rejects
    because of digitisation jogs is still a line if its subpixel edge positions say
    so; corners are refined (:func:`refine`)."""
    line = tls_line(xs, ys)
    err = mean_distance(xs, ys, line)
    if LINE_THRESHOLD < err <= SUBPIXEL_LINE_TEST:
        as_line = refine(_line_fit(xs, ys, line, err), values, levels)
        if as_line.refined and as_line.residual <= SUBPIXEL_LINE_THRESHOLD:
            return as_line
    fit = cornfit(xs, ys, width, height)
    return fit if isinstance(fit, FitRejection) else refine(fit, values, levels)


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


LEVEL_REACH = 2
"""Region levels are histogram means within this many levels of the region's peak."""


def region_levels(hist: npt.NDArray[np.int64], maxima: tuple[int, ...],
                  bounds: tuple[float, ...]) -> dict[int, float]:
    """The intensity of each SLICE region: the mean of the histogram within
    LEVEL_REACH levels of its highest maximum, so that the blurred edge samples and
    the noise tails do not bias it."""
    edges = (-1.0, *bounds, 16.0)
    out: dict[int, float] = {}
    for k in range(len(edges) - 1):
        lo, hi = edges[k], edges[k + 1]
        peaks = [m for m in maxima if lo < m <= hi]
        if not peaks:
            continue
        p = max(peaks, key=lambda m: hist[m])
        a = max(int(math.floor(lo)) + 1, p - LEVEL_REACH)
        b = min(int(math.floor(hi)), p + LEVEL_REACH, len(hist) - 1)
        hs = hist[a:b + 1]
        n = int(hs.sum())
        out[k] = float((np.arange(a, b + 1) * hs).sum() / n) if n else float(p)
    return out


def edge_samples(values: Array, line: tuple[float, float, float, float], region_side: float,
                 level_region: float, level_wall: float, steep: bool,
                 margin: float) -> tuple[Array, Array]:
    """Subpixel edge positions along the rows (``steep``) or columns the line crosses:
    (j0 - 0.5) + the sum of the normalised intensities over a span from j0 that
    covers the edge's blur plus ``margin`` (the line's uncertainty) on each side.
    ``region_side`` is the sign of the normal (-dy, dx) on the traced region's side."""
    h, w = values.shape
    cx, cy, dx, dy = line
    if not steep:  # scan columns: transpose the problem
        values = values.T
        cx, cy, dx, dy = cy, cx, dy, dx
        h, w = w, h
        region_side = -region_side  # transposing mirrors the normal
    if abs(dy) < 1e-6:
        empty = np.empty(0)
        return empty, empty
    slope = dx / dy
    reach = 0.5 + 0.5 * abs(slope) + margin
    length = int(math.floor(2.0 * reach)) + 2
    rows = np.arange(h, dtype=np.float64)
    xl = cx + (rows - cy) * slope
    j0 = np.ceil(xl - reach).astype(np.int64)
    ok = (j0 >= 0) & (j0 + length - 1 <= w - 1)
    if not ok.any():
        empty = np.empty(0)
        return empty, empty
    rows_i = np.flatnonzero(ok)
    j0 = j0[ok]
    span = values[rows_i[:, None], j0[:, None] + np.arange(length)]
    # The lower-index side is where the normal (-dy, dx) points along -x: sign(dy).
    low_is_region = (region_side > 0) == (dy > 0)
    lo_level, hi_level = ((level_region, level_wall) if low_is_region
                          else (level_wall, level_region))
    cov = (span - hi_level) / (lo_level - hi_level)
    pos = j0 - 0.5 + cov.sum(axis=1)
    along = rows_i.astype(np.float64)
    return (pos, along) if steep else (along, pos)


_SPAN_POINTS = np.linspace(-1.0, 1.0, 7)


def _ray_clearance(px: Array, py: Array, steep: bool, vertex: tuple[float, float],
                   d: tuple[float, float], reach: float) -> Array:
    """Distance from each sample's span (half-length ``reach`` along the scan axis,
    probed at 7 points) to the ray from the vertex along d."""
    offs = _SPAN_POINTS * reach
    if steep:
        rx, ry = (px - vertex[0])[:, None] + offs, (py - vertex[1])[:, None]
    else:
        rx, ry = (px - vertex[0])[:, None], (py - vertex[1])[:, None] + offs
    t = np.maximum(rx * d[0] + ry * d[1], 0.0)
    return np.hypot(rx - t * d[0], ry - t * d[1]).min(axis=1)


BOTH_SCANS = 0.5
"""Lines whose normal has both components above this are scanned along rows and
columns (edges within 30-60 degrees of the axes)."""


def _side_samples(values: Array, line: tuple[float, float, float, float], region_side: float,
                  levels: tuple[float, float], vertex: tuple[float, float] | None,
                  own: tuple[float, float] | None, other: tuple[float, float] | None,
                  margin: float) -> tuple[Array, Array]:
    _, _, dx, dy = line
    scans = [abs(dy) >= abs(dx)]
    if min(abs(dx), abs(dy)) >= BOTH_SCANS:
        scans = [True, False]
    out_x, out_y = [], []
    for steep in scans:
        xs, ys = edge_samples(values, line, region_side, *levels, steep, margin)
        if vertex is not None and other is not None and own is not None and len(xs):
            slope = abs(dx / dy) if steep else abs(dy / dx)
            reach = 1.0 + 0.5 * slope + margin
            keep = ((xs - vertex[0]) * own[0] + (ys - vertex[1]) * own[1] > 0.5)
            keep &= _ray_clearance(xs, ys, steep, vertex, other, reach) > VERTEX_CLEARANCE
            xs, ys = xs[keep], ys[keep]
        out_x.append(xs)
        out_y.append(ys)
    if len(out_x) == 1:
        return out_x[0], out_y[0]
    return np.concatenate(out_x), np.concatenate(out_y)


def _aligned(new: tuple[float, float, float, float],
             old: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
    """``new`` with its direction flipped, if need be, to agree with ``old``'s."""
    if new[2] * old[2] + new[3] * old[3] < 0:
        return new[0], new[1], -new[2], -new[3]
    return new


def refine(fit: Fit, values: Array, levels: tuple[float, float],
           iterations: int = len(MARGINS)) -> Fit:
    """The improved fit: lines through subpixel edge positions (module docstring),
    started from the integer fit. ``levels`` are the intensities of the traced region
    and of the wall. Falls back to ``fit`` when the window gives too few samples.

    The traced region lies left (as seen) of the walk, so it is on the side of the
    normal (-dy, dx) of side a's direction from the vertex, and on the other side
    for side b and for a line's walk direction.
    """
    if abs(levels[0] - levels[1]) < 1.0:
        return fit
    h, w = values.shape
    if fit.is_line:
        d = fit.dir_a
        line = (fit.point_a[0], fit.point_a[1], d[0], d[1])
        for it in range(iterations):
            sx, sy = _side_samples(values, line, -1.0, levels, None, None, None, MARGINS[it])
            if len(sx) < 3:
                return fit
            line = _aligned(tls_line(sx, sy), line)
        res = mean_distance(sx, sy, line)
        cx, cy, dx, dy = line
        # Keep the vertex where the integer fit's midpoint projects onto the new line.
        t = (fit.vertex[0] - cx) * dx + (fit.vertex[1] - cy) * dy
        return Fit(True, (cx + t * dx, cy + t * dy), (dx, dy), (-dx, -dy), res, (cx, cy),
                   (cx, cy), fit.split, True)
    da, db = fit.dir_a, fit.dir_b
    la = (fit.point_a[0], fit.point_a[1], da[0], da[1])
    lb = (fit.point_b[0], fit.point_b[1], db[0], db[1])
    v = fit.vertex
    for it in range(iterations):
        m = MARGINS[it]
        ax, ay = _side_samples(values, la, 1.0, levels, v, da, db, m)
        bx, by = _side_samples(values, lb, -1.0, levels, v, db, da, m)
        if len(ax) < 3 or len(bx) < 3:
            return fit
        la, lb = _aligned(tls_line(ax, ay), la), _aligned(tls_line(bx, by), lb)
        nv = intersect(la, lb)
        if nv is None:
            return fit
        v = nv
        da, db = (la[2], la[3]), (lb[2], lb[3])
    res = (mean_distance(ax, ay, la) * len(ax) + mean_distance(bx, by, lb) * len(bx)) / (
        len(ax) + len(bx))
    if math.acos(max(-1.0, min(1.0, -(da[0] * db[0] + da[1] * db[1])))) < LINE_ANGLE:
        # Nearly straight: a line, walked in along side a and out along side b.
        walk = (-fit.dir_a[0], -fit.dir_a[1])
        return refine(Fit(True, fit.vertex, walk, fit.dir_a, fit.residual, fit.vertex,
                          fit.vertex, fit.split), values, levels, iterations)
    if not inside_window(v, w, h):
        return fit
    return Fit(False, v, da, db, res, (la[0], la[1]), (lb[0], lb[1]), fit.split, True)


def _project_span(xs: Array, ys: Array, line: tuple[float, float, float, float]
                  ) -> tuple[float, float]:
    """Midpoint, on the line, of the projections of the first and last boundary points."""
    cx, cy, dx, dy = line
    t0 = (xs[0] - cx) * dx + (ys[0] - cy) * dy
    t1 = (xs[-1] - cx) * dx + (ys[-1] - cy) * dy
    m = 0.5 * float(t0 + t1)
    return cx + m * dx, cy + m * dy
