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
def edge_moments(table: np.ndarray, h: int, w: int, col_base: int, specs: np.ndarray,
                 lr: float, lw: float, margin: float, scan_min: float, has_vertex: bool,
                 vx: float, vy: float, probes: np.ndarray, clearance_sq: float) -> np.ndarray:
    """Per side: count, sum x, sum y, sum xx, sum xy, sum yy of the subpixel edge
    positions kept, and in a last row the number of scans (subpixel._scan_rows and
    subpixel._edge_grid in one loop). ``specs`` holds per side its line (cx, cy, dx,
    dy), sign, own direction and the other side's; ``probes`` the points across a
    span tested against the other side's ray, as fractions of its half-length."""
    n_sides = specs.shape[0]
    out = np.zeros((n_sides + 1, 6))
    n_at = max(h, w)
    for k in range(n_sides):
        cx, cy, dx, dy, sign, own_x, own_y, oth_x, oth_y = (
            specs[k, 0], specs[k, 1], specs[k, 2], specs[k, 3], specs[k, 4], specs[k, 5],
            specs[k, 6], specs[k, 7], specs[k, 8])
        for steep in (True, False):
            if steep:
                da, a_c, b_c, db, n_along, n_across, sgn, base, stride = (
                    dy, cy, cx, dx, h, w, sign, 0, w)
                ra, rb = -vy, -vx
            else:
                da, a_c, b_c, db, n_along, n_across, sgn, base, stride = (
                    dx, cx, cy, dy, w, h, -sign, col_base, h)
                ra, rb = -vx, -vy
            if abs(da) < scan_min:
                continue
            out[n_sides, 0] += 1.0
            slope = db / da
            reach = 0.5 + 0.5 * abs(slope) + margin
            span_len = math.floor(2 * reach) + 2
            if (sgn > 0) == (da > 0):
                lo, hi = lr, lw
            else:
                lo, hi = lw, lr
            inv = 1.0 / (lo - hi)
            last = n_across - span_len
            c0 = b_c - reach - a_c * slope
            mid = 0.5 * last
            half = 0.5 * last + 1e-9
            shift = hi * span_len + 0.5 / inv
            fsteep = 1.0 if steep else 0.0
            probe_x = (reach + 0.5) * fsteep
            probe_y = (reach + 0.5) * (1.0 - fsteep)
            for a in range(n_at):
                along = float(a)
                if along >= n_along:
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
                    rx0 = ra0 + fsteep * (rb0 - ra0)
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
                    x = along + fsteep * (pos - along)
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


WALKED, SINGULAR, LOOPED = 0, 1, 2
"""follow_walk's outcomes: FOLLOW met the perimeter, found no next point, or looped."""


@_jit
def follow_walk(flat: np.ndarray, offs: np.ndarray, edge: np.ndarray, start: int,
                first_dir: int, max_steps: int) -> tuple[int, np.ndarray, int]:
    """FOLLOW's walk on the padded flat labels (boundary._follow_flat's loop): the
    outcome, the flat indices walked and how many lead points lie on the perimeter."""
    region = flat[start]
    pts = np.empty(max_steps + 1, dtype=np.int64)
    pts[0] = start
    n, lead, cur, d0 = 1, 1, start, first_dir
    for _ in range(max_steps):
        found = False
        d = 0
        nxt = cur
        for k in range(8):
            d = (d0 + k) & 7
            nxt = cur + offs[d]
            if flat[nxt] == region:
                found = True
                break
        if not found:
            return SINGULAR, pts[:n], lead
        if nxt == start:
            return LOOPED, pts[:n], lead
        cur = nxt
        on_edge = edge[cur]
        if on_edge and lead == n:
            lead += 1
        pts[n] = cur
        n += 1
        if on_edge and lead < n:
            return WALKED, pts[:n], lead
        d0 = (d - 1) & 7 if d % 2 == 0 else (d - 2) & 7
    return LOOPED, pts[:n], lead


@_jit
def running_table(values: np.ndarray, size: int) -> np.ndarray:
    """subpixel.EdgeImage's table: 0, the running sum of the samples in row order,
    0, the same in column order, then zeros up to ``size``."""
    h, w = values.shape
    n = h * w
    out = np.zeros(size)
    acc = 0.0
    for i in range(h):
        for j in range(w):
            acc += values[i, j]
            out[1 + i * w + j] = acc
    acc = 0.0
    for j in range(w):
        for i in range(h):
            acc += values[i, j]
            out[n + 2 + j * h + i] = acc
    return out
