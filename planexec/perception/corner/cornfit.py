"""CORNFIT (thesis 3.2.2), faithful: a line, else the best two-line break, fitted to
the integer boundary points.

Total-least-squares ("least square normal distance") lines through the boundary
points; a line is kept when the mean distance is at most 0.25 raster units, a corner
when the best break's mean distance is at most 0.5; the break runs from after the 3rd
point to before the 3rd from last, chosen by the running sums and sums of squares as
the thesis does. The improved finder refines these fits (:mod:`.subpixel`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from functools import lru_cache

import numpy as np
import numpy.typing as npt

from planexec.perception.corner import compiled

Array = npt.NDArray[np.float64]
Line = tuple[float, float, float, float]
"""A line as (x, y) of a point on it and its unit direction (dx, dy)."""

LINE_THRESHOLD = 0.25
"""Largest mean distance of the boundary points from a line (3.2.2 CORNFIT)."""
CORNER_THRESHOLD = 0.5
"""Largest mean distance from the two lines of a corner (3.2.2 CORNFIT)."""
BREAK_MARGIN = 3
"""The break runs from after the 3rd point to before the 3rd from last."""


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


def tls_fit(xs: Array, ys: Array) -> tuple[Line, float]:
    """Total-least-squares line (centroid and unit direction) and its summed squared
    normal distances."""
    n = len(xs)
    cx, cy = float(xs.sum()) / n, float(ys.sum()) / n
    u, v = xs - cx, ys - cy
    a, b, c = float(u @ u), float(u @ v), float(v @ v)
    return tls_line(cx, cy, a, b, c)


def tls_line(cx: float, cy: float, a: float, b: float, c: float) -> tuple[Line, float]:
    """The TLS line through centroid (cx, cy) of points with central moments a = Suu,
    b = Suv, c = Svv, and its summed squared normal distances."""
    theta = 0.5 * math.atan2(2.0 * b, a - c)
    sse = 0.5 * (a + c) - math.sqrt(0.25 * (a - c) ** 2 + b * b)
    return (cx, cy, math.cos(theta), math.sin(theta)), max(sse, 0.0)


def tls_from_sums(n: int, sx: float, sy: float, sxx: float, sxy: float, syy: float) -> Line:
    """The TLS line from running sums of x, y, xx, xy, yy over n points."""
    return tls_line(sx / n, sy / n, sxx - sx * sx / n, sxy - sx * sy / n, syy - sy * sy / n)[0]


def _two_line_distance(xs: Array, ys: Array, k: int, la: Line, lb: Line) -> float:
    """Mean distance of the first k points from line a and of the rest from line b."""
    n = len(xs)
    # Each line as x dy - y dx = c; per-point coefficients, side a then side b.
    ca = la[0] * la[3] - la[1] * la[2]
    cb = lb[0] * lb[3] - lb[1] * lb[2]
    a, b, c = np.array([[la[3], lb[3]], [-la[2], -lb[2]], [ca, cb]]).repeat((k, n - k), axis=1)
    return float(np.abs(xs * a + ys * b - c).sum()) / n


def mean_distance(xs: Array, ys: Array, line: tuple[float, float, float, float]) -> float:
    cx, cy, dx, dy = line
    return float(np.abs((xs - cx) * dy - (ys - cy) * dx).sum()) / len(xs)


def _lambda_min(inv_n: Array, sums: Array) -> Array:
    """Twice the smallest eigenvalue of the scatter matrix from running sums (x, y, xx,
    xy, yy) and 1 / the point counts: twice the summed squared normal distance from
    the TLS line."""
    sx, sy, sxx, sxy, syy = sums
    sxn = sx * inv_n
    a = sxx - sx * sxn
    b = sxy - sy * sxn
    c = syy - sy * sy * inv_n
    d = a - c
    return (a + c) - np.sqrt(d * d + 4.0 * b * b)


def running_sums(xs: Array, ys: Array) -> Array:
    """Running sums of x, y, xx, xy, yy along the boundary, shape (5, n)."""
    out = np.empty((5, len(xs)))
    out[0], out[1] = xs, ys
    np.multiply(xs, xs, out=out[2])
    np.multiply(xs, ys, out=out[3])
    np.multiply(ys, ys, out=out[4])
    return out.cumsum(axis=1, out=out)


@lru_cache(maxsize=256)
def _breaks(n: int) -> tuple[npt.NDArray[np.int64], Array, int]:
    """The break positions k CORNFIT tries, the indices of their running sums, 1 / the
    point counts of both sides (first sides, then second), and their number."""
    ks = np.arange(BREAK_MARGIN, n - BREAK_MARGIN + 1)
    inv = 1.0 / np.concatenate((ks, n - ks)).astype(np.float64)
    inv.setflags(write=False)
    return ks - 1, inv, len(ks)


def best_break(xs: Array, ys: Array, cum: Array | None = None) -> tuple[int, Line, Line]:
    """The break k (side a = the first k points) with the least summed squared
    normal distance, from running sums (3.2.2 CORNFIT), and the two sides' lines."""
    n = len(xs)
    cum = running_sums(xs, ys) if cum is None else cum
    at, inv, m = _breaks(n)
    pre = cum[:, BREAK_MARGIN - 1:n - BREAK_MARGIN]  # = cum[:, at]
    both = _lambda_min(inv, np.concatenate((pre, cum[:, -1:] - pre), axis=1))
    k = int(at[int((both[:m] + both[m:]).argmin())]) + 1
    p, tot = cum[:, k - 1].tolist(), cum[:, -1].tolist()
    return (k, tls_from_sums(k, *p),
            tls_from_sums(n - k, *(t - q for t, q in zip(tot, p, strict=True))))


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


def line_fit(xs: Array, ys: Array, line: tuple[float, float, float, float],
             residual: float, refined: bool = False) -> Fit:
    """The points as a line feature: walked from the first point to the last, its
    vertex the middle of their span along ``line``."""
    cx, cy, dx, dy = line
    t0 = (float(xs[0]) - cx) * dx + (float(ys[0]) - cy) * dy
    t1 = (float(xs[-1]) - cx) * dx + (float(ys[-1]) - cy) * dy
    mid = 0.5 * (t0 + t1)
    d = (dx, dy) if t1 >= t0 else (-dx, -dy)
    v = (cx + mid * dx, cy + mid * dy)
    return Fit(True, v, d, (-d[0], -d[1]), residual, (cx, cy), (cx, cy), len(xs), refined)


def inside_window(v: tuple[float, float], width: int, height: int) -> bool:
    """Whether point ``v`` lies on the window's pixels (their outer edges included)."""
    return -0.5 <= v[0] <= width - 0.5 and -0.5 <= v[1] <= height - 0.5


def fit_boundary(xs: Array, ys: Array, width: int, height: int
                 ) -> tuple[Line, float, Fit | FitRejection]:
    """The TLS line through all the boundary points, their mean distance from it, and
    CORNFIT's answer (:func:`cornfit`), by the compiled kernel when it runs."""
    fast = compiled.kernels()
    if fast is None:
        cum = running_sums(xs, ys)
        line = tls_from_sums(len(xs), *cum[:, -1].tolist())
        err = mean_distance(xs, ys, line)
        return line, err, cornfit(xs, ys, width, height, line, cum, err)
    f = fast.line_and_break(xs, ys, BREAK_MARGIN).tolist()
    line, err = (f[0], f[1], f[2], f[3]), f[4]
    if err <= LINE_THRESHOLD:
        return line, err, line_fit(xs, ys, line, err)
    if f[5] == 0:  # fewer than 2 * BREAK_MARGIN points
        return line, err, FitRejection.FIT
    return line, err, _corner(int(f[5]), (f[6], f[7], f[8], f[9]), (f[10], f[11], f[12], f[13]),
                              f[14], width, height)


def cornfit(xs: Array, ys: Array, width: int, height: int, line: Line | None = None,
            cum: Array | None = None, err: float | None = None) -> Fit | FitRejection:
    """CORNFIT on integer boundary points, as the thesis does (3.2.2, fig. 19).
    ``line``, ``cum`` and ``err`` are the TLS line through all the points, their
    running sums and mean distance, when the caller has them (numpy path)."""
    if line is None and cum is None and err is None and compiled.kernels() is not None:
        return fit_boundary(xs, ys, width, height)[2]
    if cum is None:
        cum = running_sums(xs, ys)
    line = line or tls_from_sums(len(xs), *cum[:, -1].tolist())
    if err is None:
        err = mean_distance(xs, ys, line)
    if err <= LINE_THRESHOLD:
        return line_fit(xs, ys, line, err)
    if len(xs) < 2 * BREAK_MARGIN:
        return FitRejection.FIT
    k, la, lb = best_break(xs, ys, cum)
    return _corner(k, la, lb, _two_line_distance(xs, ys, k, la, lb), width, height)


def _corner(k: int, la: Line, lb: Line, err: float, width: int,
            height: int) -> Fit | FitRejection:
    """The corner of the best break's two lines, unless CORNFIT rejects it."""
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
