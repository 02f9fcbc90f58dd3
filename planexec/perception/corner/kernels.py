"""The corner-finder's per-window kernels compiled with numba (the ``fast`` extra).

Each kernel does in one compiled loop what the numpy reference does in some tens of
whole-array operations on arrays of a few hundred elements, where numpy's per-call
cost dominates. Same formulas, same order of decisions; only floating-point summation
order differs (features agree within 0.01 px, tests/test_corner_kernels.py). Imported
only through :mod:`.compiled`, never at planexec's import: numba is optional.
"""

from __future__ import annotations

import math

import numba
import numpy as np

_jit = numba.njit(cache=True, nogil=True)

@_jit
def edge_moments(table: np.ndarray, rows: np.ndarray, side_of: np.ndarray, n_sides: int,
                 n_at: int, check_along: bool, has_vertex: bool, vx: float, vy: float,
                 probes: np.ndarray, clearance_sq: float) -> np.ndarray:
    """Per side: count, sum x, sum y, sum xx, sum xy, sum yy of the subpixel edge
    positions kept (subpixel._edge_grid's scans; ``rows`` holds each scan's
    parameters as that function lays them out; ``probes`` the points across a span
    tested against the other side's ray, as fractions of its half-length)."""
    out = np.zeros((n_sides, 6))
    for s in range(rows.shape[0]):
        (c0, slope, mid, half, n_along, base, stride, length, shift, inv, steep,
         probe_x, probe_y, own_x, own_y, oth_x, oth_y, ra, rb) = (
            rows[s, 0], rows[s, 1], rows[s, 2], rows[s, 3], rows[s, 4], rows[s, 5],
            rows[s, 6], rows[s, 7], rows[s, 8], rows[s, 9], rows[s, 10], rows[s, 11],
            rows[s, 12], rows[s, 13], rows[s, 14], rows[s, 15], rows[s, 16], rows[s, 17],
            rows[s, 18])
        k = side_of[s]
        span_len = int(length)
        for a in range(n_at):
            along = float(a)
            if check_along and along >= n_along:
                continue
            j0 = math.ceil(c0 + along * slope)
            if abs(j0 - mid) > half:
                continue
            idx = int(along * stride + base + j0)
            span = table[idx + span_len] - table[idx]
            pos = (span - shift) * inv + j0
            if has_vertex:
                ra0 = along + ra
                rb0 = pos + rb
                rx0 = ra0 + steep * (rb0 - ra0)
                ry0 = rb0 + ra0 - rx0
                if not rx0 * own_x + ry0 * own_y > 0.5:
                    continue
                nearest = math.inf
                for f in probes:
                    rx = rx0 + f * probe_x
                    ry = ry0 + f * probe_y
                    t = max(rx * oth_x + ry * oth_y, 0.0)
                    d = rx * rx + ry * ry - t * t
                    if d < nearest:
                        nearest = d
                if not nearest > clearance_sq:
                    continue
                x, y = rx0 + vx, ry0 + vy
            else:
                x = along + steep * (pos - along)
                y = pos + along - x
            out[k, 0] += 1.0
            out[k, 1] += x
            out[k, 2] += y
            out[k, 3] += x * x
            out[k, 4] += x * y
            out[k, 5] += y * y
    return out


@_jit
def _tls(n: float, sx: float, sy: float, sxx: float, sxy: float, syy: float,
         out: np.ndarray, at: int) -> None:
    """cornfit.tls_from_sums into out[at:at + 4]."""
    a = sxx - sx * sx / n
    b = sxy - sx * sy / n
    c = syy - sy * sy / n
    theta = 0.5 * math.atan2(2.0 * b, a - c)
    out[at] = sx / n
    out[at + 1] = sy / n
    out[at + 2] = math.cos(theta)
    out[at + 3] = math.sin(theta)


@_jit
def line_and_break(xs: np.ndarray, ys: np.ndarray,
                   margin: int) -> np.ndarray:
    """CORNFIT's fits of a boundary in one pass (cornfit.cornfit's numpy steps):
    [0:4] the TLS line through all points, [4] their mean distance from it, then,
    when there are at least 2 * margin points, [5] the best break k, [6:10] and
    [10:14] the lines of its two sides, [14] the two lines' mean distance (else k = 0).
    """
    n = xs.shape[0]
    out = np.zeros(15)
    cum = np.empty((5, n))
    sx = sy = sxx = sxy = syy = 0.0
    for i in range(n):
        x, y = xs[i], ys[i]
        sx += x
        sy += y
        sxx += x * x
        sxy += x * y
        syy += y * y
        cum[0, i], cum[1, i], cum[2, i], cum[3, i], cum[4, i] = sx, sy, sxx, sxy, syy
    _tls(float(n), sx, sy, sxx, sxy, syy, out, 0)
    cx, cy, dx, dy = out[0], out[1], out[2], out[3]
    err = 0.0
    for i in range(n):
        err += abs((xs[i] - cx) * dy - (ys[i] - cy) * dx)
    out[4] = err / n
    if n < 2 * margin:
        return out
    best, best_k = math.inf, 0
    for k in range(margin, n - margin + 1):
        total = 0.0
        for side in range(2):
            if side == 0:
                m = float(k)
                px, py, pxx, pxy, pyy = (cum[0, k - 1], cum[1, k - 1], cum[2, k - 1],
                                         cum[3, k - 1], cum[4, k - 1])
            else:
                m = float(n - k)
                px, py, pxx, pxy, pyy = (sx - cum[0, k - 1], sy - cum[1, k - 1],
                                         sxx - cum[2, k - 1], sxy - cum[3, k - 1],
                                         syy - cum[4, k - 1])
            inv_n = 1.0 / m
            sxn = px * inv_n
            a = pxx - px * sxn
            b = pxy - py * sxn
            c = pyy - py * py * inv_n
            d = a - c
            total += (a + c) - math.sqrt(d * d + 4.0 * b * b)
        if total < best:
            best, best_k = total, k
    k = best_k
    out[5] = k
    _tls(float(k), cum[0, k - 1], cum[1, k - 1], cum[2, k - 1], cum[3, k - 1],
         cum[4, k - 1], out, 6)
    _tls(float(n - k), sx - cum[0, k - 1], sy - cum[1, k - 1], sxx - cum[2, k - 1],
         sxy - cum[3, k - 1], syy - cum[4, k - 1], out, 10)
    err = 0.0
    for i in range(n):
        at = 6 if i < k else 10
        lx, ly, ldx, ldy = out[at], out[at + 1], out[at + 2], out[at + 3]
        err += abs(xs[i] * ldy - ys[i] * ldx - (lx * ldy - ly * ldx))
    out[14] = err / n
    return out
