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
_inline = numba.njit(cache=True, nogil=True, inline="always")
"""For the small helpers: typed inside their callers, not compiled (and cached) on
their own, in every literal variant of their arguments."""

SPEC = 11
"""Numbers per side in edge_moments' ``specs``."""

# The kernels copy and fill arrays in loops, not by slice assignment or array
# arithmetic: those make numba compile its broadcasting and error-message machinery,
# tens of seconds on a first (uncached) run for no speed.


@_inline
def _copy(dst: np.ndarray, at: int, src: np.ndarray, lo: int, n: int) -> None:
    """dst[at:at + n] = src[lo:lo + n]."""
    for i in range(n):
        dst[at + i] = src[lo + i]


@_inline
def _filled(n: int, value: int) -> np.ndarray:
    """An int64 array of n times ``value``."""
    out = np.empty(n, dtype=np.int64)
    for i in range(n):
        out[i] = value
    return out

@_jit
def edge_moments(table: np.ndarray, h: int, w: int, col_base: int, specs: np.ndarray,
                 margin: float, scan_min: float, has_vertex: bool,
                 vx: float, vy: float, probes: np.ndarray, clearance_sq: float) -> np.ndarray:
    """Per side: count, sum x, sum y, sum xx, sum xy, sum yy of the subpixel edge
    positions kept, and in a last row the number of scans (subpixel._scan_rows and
    subpixel._edge_grid in one loop). ``specs`` holds per side its line (cx, cy, dx,
    dy), sign, own direction, the other side's and its levels (traced region, wall);
    ``probes`` the points across a span tested against the other side's ray, as
    fractions of its half-length."""
    n_sides = specs.shape[0]
    out = np.zeros((n_sides + 1, 6))
    n_at = max(h, w)
    for k in range(n_sides):
        cx, cy, dx, dy, sign, own_x, own_y, oth_x, oth_y = (
            specs[k, 0], specs[k, 1], specs[k, 2], specs[k, 3], specs[k, 4], specs[k, 5],
            specs[k, 6], specs[k, 7], specs[k, 8])
        lr, lw = specs[k, 9], specs[k, 10]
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
                if pos < j0 - 0.5 or pos > j0 + span_len - 0.5:
                    continue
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


@_inline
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


# --- PERIMETER + FOLLOW + PRUNE (3.2.2, figs. 16-18) for a whole window in one call ---

FOLLOWED, SHORT = 0, 3
"""trace_boundaries' outcomes besides follow_walk's SINGULAR and LOOPED: a boundary
kept, or one PRUNE left with too few points."""


@_jit
def trace_boundaries(pad: np.ndarray, here: np.ndarray, steps: np.ndarray, offs: np.ndarray,
                     edge: np.ndarray, start: int, trace_lower: bool, min_points: int,
                     max_steps: int) -> np.ndarray:
    """boundary.boundaries for the whole window: PERIMETER's entries counter-clockwise
    from perimeter index ``start`` (``here``: the padded flat index of each perimeter
    point, ``steps``: the direction to the next), each FOLLOWed (follow_walk) and
    PRUNEd. One array (one boxes faster than several): the number of entries m and of
    points kept, per entry in order its outcome, region, wall, first point and point
    count, then the kept points' window columns and their rows."""
    n = here.shape[0]
    npad = pad.shape[0]
    info = np.zeros((n, 5), dtype=np.int64)
    pts = np.empty(2 * npad, dtype=np.int64)  # grown below: small, so never mmapped
    where = _filled(npad, -1)
    m = 0
    used = 0
    for r in range(n):
        i = (start + r) % n
        a = pad[here[i]]
        nxt = here[(i + 1) % n]
        b = pad[nxt]
        if not ((b > a) if trace_lower else (b < a)):
            continue
        outcome, walked, lead = follow_walk(pad, offs, edge, here[i], steps[i], max_steps)
        info[m, 1] = a
        info[m, 2] = b
        info[m, 3] = used
        if used + npad > pts.shape[0]:  # PRUNE keeps distinct points: at most npad
            grown = np.empty(2 * pts.shape[0], dtype=np.int64)
            _copy(grown, 0, pts, 0, used)
            pts = grown
        if outcome != WALKED:
            info[m, 0] = outcome
            m += 1
            continue
        # PRUNE: cut everything between two visits of a point (boundary.prune).
        k = used
        for j in range(lead - 1, walked.shape[0]):
            p = walked[j]
            at = where[p]
            if at < 0:
                where[p] = k
                pts[k] = p
                k += 1
            else:
                for q in range(at + 1, k):
                    where[pts[q]] = -1
                k = at + 1
        for q in range(used, k):
            where[pts[q]] = -1
        if k - used < min_points:
            info[m, 0] = SHORT
        else:
            info[m, 0] = FOLLOWED
            info[m, 4] = k - used
            used = k
        m += 1
    wp = offs[0] - offs[1]  # east is +1, north-east one row up: +1 - (width + 2)
    out = np.empty(2 + 5 * m + 2 * used)
    out[0], out[1] = m, used
    for e in range(m):
        for c in range(5):
            out[2 + 5 * e + c] = info[e, c]
    at = 2 + 5 * m
    for q in range(used):
        out[at + q] = pts[q] % wp - 1
        out[at + used + q] = pts[q] // wp - 1
    return out


# --- The improved CORNFIT (3.2.2 refined, subpixel.cornfit_improved) in one call ---

FIT_OK, REJECT_FIT, REJECT_OUTSIDE = 0, 1, 2
"""cornfit_improved's first cell: a fit, or cornfit.FitRejection.FIT / .OUTSIDE."""
(P_LINE, P_CORNER, P_SUBPIXEL_TEST, P_SUBPIXEL_LINE, P_REFINED_LIMIT, P_RMS_RATIO,
 P_LINE_ANGLE, P_OUTWARD, P_SCAN_MIN, P_CLEARANCE_SQ, P_BREAK_MARGIN) = range(11)
"""Where cornfit_improved finds each threshold in its ``params`` (the modules'
constants, passed in so that a cached compiled kernel never holds stale ones)."""


@_inline
def _fit(is_line: bool, vx: float, vy: float, ax: float, ay: float, bx: float, by: float,
         residual: float, pax: float, pay: float, pbx: float, pby: float, split: float,
         refined: bool) -> np.ndarray:
    """A cornfit.Fit as 15 numbers: FIT_OK, is_line, vertex, dir_a, dir_b, residual,
    point_a, point_b, split, refined."""
    f = np.empty(15)
    f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7] = (
        FIT_OK, 1.0 if is_line else 0.0, vx, vy, ax, ay, bx, by)
    f[8], f[9], f[10], f[11], f[12], f[13], f[14] = (
        residual, pax, pay, pbx, pby, split, 1.0 if refined else 0.0)
    return f


@_inline
def _rejected(code: int) -> np.ndarray:
    f = np.zeros(15)
    f[0] = code
    return f


@_inline
def _line_fit(xs: np.ndarray, ys: np.ndarray, cx: float, cy: float, dx: float, dy: float,
              residual: float) -> np.ndarray:
    """cornfit.line_fit."""
    n = xs.shape[0]
    t0 = (xs[0] - cx) * dx + (ys[0] - cy) * dy
    t1 = (xs[n - 1] - cx) * dx + (ys[n - 1] - cy) * dy
    mid = 0.5 * (t0 + t1)
    vx, vy = cx + mid * dx, cy + mid * dy
    if t1 < t0:
        dx, dy = -dx, -dy
    return _fit(True, vx, vy, dx, dy, -dx, -dy, residual, cx, cy, cx, cy, float(n), False)


@_inline
def _inside(vx: float, vy: float, w: int, h: int) -> bool:
    """cornfit.inside_window."""
    return -0.5 <= vx <= w - 0.5 and -0.5 <= vy <= h - 0.5


@_jit
def _corner_fit(k: int, la: np.ndarray, lb: np.ndarray, err: float, w: int, h: int,
                corner_threshold: float) -> np.ndarray:
    """cornfit._corner: the best break's corner, unless CORNFIT rejects it."""
    if err > corner_threshold:
        return _rejected(REJECT_FIT)
    ax, ay, adx, ady = la[0], la[1], la[2], la[3]
    bx, by, bdx, bdy = lb[0], lb[1], lb[2], lb[3]
    det = adx * bdy - ady * bdx
    if abs(det) < 1e-9:
        return _rejected(REJECT_FIT)
    t = ((bx - ax) * bdy - (by - ay) * bdx) / det
    vx, vy = ax + t * adx, ay + t * ady
    if not _inside(vx, vy, w, h):
        return _rejected(REJECT_OUTSIDE)
    if (ax - vx) * adx + (ay - vy) * ady < 0:
        adx, ady = -adx, -ady
    if (bx - vx) * bdx + (by - vy) * bdy < 0:
        bdx, bdy = -bdx, -bdy
    return _fit(False, vx, vy, adx, ady, bdx, bdy, err, ax, ay, bx, by, float(k), False)


@_inline
def _side_line(mom: np.ndarray, k: int) -> tuple[float, float, float, float, float, int]:
    """subpixel.edge_lines for one side from edge_moments' sums: its TLS line, summed
    squared normal distance and number of positions (0 when none, or no scans)."""
    n = mom[k, 0]
    if mom[mom.shape[0] - 1, 0] == 0.0 or n < 1:
        return 0.0, 0.0, 1.0, 0.0, 0.0, 0
    sx, sy, sxx, sxy, syy = mom[k, 1], mom[k, 2], mom[k, 3], mom[k, 4], mom[k, 5]
    a = sxx - sx * sx / n
    b = sxy - sx * sy / n
    c = syy - sy * sy / n
    theta = 0.5 * math.atan2(2.0 * b, a - c)
    d = a - c
    sse = max(0.5 * (a + c) - math.sqrt(0.25 * d * d + b * b), 0.0)
    return sx / n, sy / n, math.cos(theta), math.sin(theta), sse, int(round(n))


@_inline
def _outward(cx: float, cy: float, dx: float, dy: float, region_sign: float,
             outward: float) -> tuple[float, float]:
    """subpixel._outward's point."""
    nx, ny = -dy * region_sign, dx * region_sign
    k = outward * max(abs(dx), abs(dy))
    return cx - k * nx, cy - k * ny


@_jit
def _refine_line(fit: np.ndarray, table: np.ndarray, h: int, w: int, col_base: int,
                 l0: float, l1: float, margins: np.ndarray, params: np.ndarray,
                 probes: np.ndarray, dax: float, day: float, pax: float, pay: float,
                 vx: float, vy: float) -> np.ndarray:
    """subpixel.refine of a line walked along (dax, day) through (pax, pay), its
    vertex (vx, vy); ``fit`` is returned when the window gives too few samples."""
    cx, cy = _outward(pax, pay, dax, day, -1.0, params[P_OUTWARD])
    dx, dy = dax, day
    sse, n = 0.0, 0
    specs = np.zeros((1, SPEC))
    specs[0, 9], specs[0, 10] = l0, l1
    for it in range(margins.shape[0]):
        specs[0, 0], specs[0, 1], specs[0, 2], specs[0, 3], specs[0, 4] = cx, cy, dx, dy, -1.0
        mom = edge_moments(table, h, w, col_base, specs, margins[it],
                           params[P_SCAN_MIN], False, 0.0, 0.0, probes,
                           params[P_CLEARANCE_SQ])
        ncx, ncy, ndx, ndy, sse, n = _side_line(mom, 0)
        if n < 3:
            return fit
        if ndx * dx + ndy * dy < 0:
            ndx, ndy = -ndx, -ndy
        cx, cy, dx, dy = ncx, ncy, ndx, ndy
    res = math.sqrt(sse / n)
    t = (vx - cx) * dx + (vy - cy) * dy
    return _fit(True, cx + t * dx, cy + t * dy, dx, dy, -dx, -dy, res, cx, cy, cx, cy,
                fit[13], True)


@_jit
def _refine(fit: np.ndarray, table: np.ndarray, h: int, w: int, col_base: int, l0: float,
            l1: float, margins: np.ndarray, params: np.ndarray,
            probes: np.ndarray, sides: np.ndarray) -> np.ndarray:
    """subpixel.refine: lines through subpixel edge positions from an integer fit;
    ``sides`` a corner's side a's and side b's levels (4 numbers)."""
    if abs(l0 - l1) < 1.0:
        return fit
    if fit[1] != 0.0:
        return _refine_line(fit, table, h, w, col_base, l0, l1, margins, params, probes,
                            fit[4], fit[5], fit[9], fit[10], fit[2], fit[3])
    if abs(sides[0] - sides[1]) < 1.0 or abs(sides[2] - sides[3]) < 1.0:
        return fit
    dax, day, dbx, dby = fit[4], fit[5], fit[6], fit[7]
    outward = params[P_OUTWARD]
    ax, ay = _outward(fit[9], fit[10], dax, day, 1.0, outward)
    bx, by = _outward(fit[11], fit[12], dbx, dby, -1.0, outward)
    adx, ady, bdx, bdy = dax, day, dbx, dby
    det = adx * bdy - ady * bdx
    if abs(det) < 1e-9:
        vx, vy = fit[2], fit[3]
    else:
        t = ((bx - ax) * bdy - (by - ay) * bdx) / det
        vx, vy = ax + t * adx, ay + t * ady
    specs = np.zeros((2, SPEC))
    specs[0, 9], specs[0, 10], specs[1, 9], specs[1, 10] = sides[0], sides[1], sides[2], sides[3]
    sa = sb = 0.0
    n_a = n_b = 0
    for it in range(margins.shape[0]):
        specs[0, 0], specs[0, 1], specs[0, 2], specs[0, 3], specs[0, 4] = ax, ay, adx, ady, 1.0
        specs[0, 5], specs[0, 6], specs[0, 7], specs[0, 8] = dax, day, dbx, dby
        specs[1, 0], specs[1, 1], specs[1, 2], specs[1, 3], specs[1, 4] = bx, by, bdx, bdy, -1.0
        specs[1, 5], specs[1, 6], specs[1, 7], specs[1, 8] = dbx, dby, dax, day
        mom = edge_moments(table, h, w, col_base, specs, margins[it],
                           params[P_SCAN_MIN], True, vx, vy, probes,
                           params[P_CLEARANCE_SQ])
        nax, nay, nadx, nady, sa, n_a = _side_line(mom, 0)
        nbx, nby, nbdx, nbdy, sb, n_b = _side_line(mom, 1)
        if n_a < 3 or n_b < 3:
            return fit
        if nadx * adx + nady * ady < 0:
            nadx, nady = -nadx, -nady
        if nbdx * bdx + nbdy * bdy < 0:
            nbdx, nbdy = -nbdx, -nbdy
        ax, ay, adx, ady = nax, nay, nadx, nady
        bx, by, bdx, bdy = nbx, nby, nbdx, nbdy
        det = adx * bdy - ady * bdx
        if abs(det) < 1e-9:
            return fit
        t = ((bx - ax) * bdy - (by - ay) * bdx) / det
        vx, vy = ax + t * adx, ay + t * ady
        dax, day, dbx, dby = adx, ady, bdx, bdy
    res = math.sqrt((sa + sb) / (n_a + n_b))
    if math.acos(max(-1.0, min(1.0, -(dax * dbx + day * dby)))) < params[P_LINE_ANGLE]:
        # Nearly straight: a line, walked in along side a and out along side b.
        line = _fit(True, fit[2], fit[3], -fit[4], -fit[5], fit[4], fit[5], fit[8],
                    fit[2], fit[3], fit[2], fit[3], fit[13], False)
        return _refine_line(line, table, h, w, col_base, l0, l1, margins, params, probes,
                            -fit[4], -fit[5], fit[2], fit[3], fit[2], fit[3])
    if not _inside(vx, vy, w, h):
        return fit
    return _fit(False, vx, vy, dax, day, dbx, dby, res, ax, ay, bx, by, fit[13], True)


@_jit
def _integer_fit(xs: np.ndarray, ys: np.ndarray, w: int, h: int,
                 params: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The faithful CORNFIT (cornfit.fit_boundary): line_and_break's numbers and the
    answer, a line within LINE_THRESHOLD, else the best break's corner or a rejection."""
    f = line_and_break(xs, ys, int(params[P_BREAK_MARGIN]))
    if f[4] <= params[P_LINE]:
        return f, _line_fit(xs, ys, f[0], f[1], f[2], f[3], f[4])
    if f[5] == 0:  # fewer than 2 * BREAK_MARGIN points
        return f, _rejected(REJECT_FIT)
    return f, _corner_fit(int(f[5]), f[6:10], f[10:14], f[14], w, h, params[P_CORNER])


@_jit
def cornfit_improved(xs: np.ndarray, ys: np.ndarray, w: int, h: int, table: np.ndarray,
                     col_base: int, l0: float, l1: float, margins: np.ndarray,
                     params: np.ndarray, probes: np.ndarray, intens: np.ndarray,
                     peaks: np.ndarray, peak_levels: np.ndarray) -> np.ndarray:
    """subpixel.cornfit_improved in one call (CORNFIT, 3.2.2 refined): the integer fits
    (line_and_break), the subpixel refinements (edge_moments) and the line-first
    choice between them, as 15 numbers (:func:`_fit`, or a rejection code first).
    With more than two ``peaks`` (the histogram's maxima, their ``peak_levels``), a
    corner's sides are refined between their own levels read from ``intens``
    (subpixel.SideReads)."""
    f, fitted = _integer_fit(xs, ys, w, h, params)
    cx, cy, dx, dy, err = f[0], f[1], f[2], f[3], f[4]
    whole = np.array([l0, l1, l0, l1])
    if err <= params[P_LINE]:
        refined = _refine(fitted, table, h, w, col_base, l0, l1, margins, params, probes,
                          whole)
        return fitted if refined[8] > params[P_REFINED_LIMIT] else refined
    corner = fitted
    if corner[0] == FIT_OK:
        sides = whole
        if peaks.shape[0] > 2:
            sides = split_levels(xs, ys, intens, peaks, peak_levels, int(corner[13]), l0, l1,
                                 params)
        corner = _refine(corner, table, h, w, col_base, l0, l1, margins, params, probes,
                         sides)
    if err > params[P_SUBPIXEL_TEST]:
        return corner
    as_line = _refine(_line_fit(xs, ys, cx, cy, dx, dy, err), table, h, w, col_base, l0, l1,
                      margins, params, probes, whole)
    if as_line[14] == 0.0:
        return as_line if corner[0] != FIT_OK else corner
    if corner[0] != FIT_OK or corner[14] == 0.0:
        return as_line if as_line[8] <= params[P_SUBPIXEL_LINE] else corner
    if corner[1] != 0.0 or as_line[8] <= params[P_RMS_RATIO] * corner[8]:
        return as_line
    return corner


# --- HISTO + improved SLICE (3.2.2) and the window's tables, in one call ---

SLICE_HEAD = 51
"""Where slice_improved's table starts in its second array: after the number of
maxima and of bounds, 16 places for maxima, 16 for bounds, 17 for levels."""


@_inline
def _histogram(intens: np.ndarray) -> np.ndarray:
    """HISTO: the count of each of the 16 levels in a window read (histogram.histo)."""
    hist = np.zeros(16, dtype=np.int64)
    rows, cols = intens.shape
    for i in range(rows):
        for j in range(cols):
            hist[intens[i, j]] += 1
    return hist


@_inline
def _mean_level(hist: np.ndarray, first: int, last: int, fallback: float) -> float:
    """The histogram's mean level over levels ``first``..``last`` (``fallback`` where it
    counts none there): subpixel._mean_level."""
    cnt = 0
    mom = 0
    for q in range(first, last + 1):
        cnt += hist[q]
        mom += q * hist[q]
    return mom / cnt if cnt else fallback


@_jit
def slice_improved(intens: np.ndarray, hist: np.ndarray, threshold: float, valley: float,
                   bounds_mode: int, level_reach: int,
                   table_size: int) -> tuple[np.ndarray, np.ndarray]:
    """The improved SLICE of a window read, given its HISTO ``hist`` (histogram.histo,
    find_maxima_by_mass, slice_regions; ``bounds_mode`` 0 all, 1 high, 2 low), and the
    tables the later blocks use: the labels padded with -1 (boundary._padded_array),
    each region's level (subpixel.region_levels, NaN for a region without a peak) and
    the running sums (subpixel.EdgeImage). Returns the padded labels and one array of
    the number of maxima, of bounds, then maxima, bounds and levels (each from a
    fixed place) and from SLICE_HEAD the table: two arrays box faster than six."""
    rows, cols = intens.shape
    # find_maxima_by_mass on h = [0, *hist, 0].
    h = np.zeros(18, dtype=np.int64)
    _copy(h, 1, hist, 0, 16)
    n = 18
    kept = np.empty(16, dtype=np.int64)
    nk = 0
    for i in range(1, n - 1):
        if not (h[i] > 0 and h[i] >= h[i - 1] and h[i] > h[i + 1]):
            continue
        lo = i
        while lo > 1 and h[lo - 1] <= h[lo] and h[lo - 1] > 0:
            lo -= 1
        hi = i
        while hi < n - 2 and h[hi + 1] <= h[hi] and h[hi + 1] > 0:
            hi += 1
        mass = 0
        for q in range(lo, hi + 1):
            mass += h[q]
        if mass <= threshold:
            continue
        if nk > 0:
            j = kept[nk - 1]
            low = h[j]
            for q in range(j, i + 1):
                low = min(low, h[q])
            if low > valley * min(h[i], h[j]):
                if h[i] > h[j]:
                    kept[nk - 1] = i
                continue
        kept[nk] = i
        nk += 1
    maxima = np.empty(nk, dtype=np.int64)
    for k in range(nk):
        maxima[k] = kept[k] - 1
    nb = max(nk - 1, 0)
    mids = np.empty(nb)
    for k in range(nb):
        mids[k] = (maxima[k] + maxima[k + 1]) / 2.0
    if nb > 0 and bounds_mode == 1:
        mids = mids[nb - 1:]
    elif nb > 0 and bounds_mode == 2:
        mids = mids[:1]
    nb = mids.shape[0]
    # SLICE's labels, padded with a wall of -1.
    lut = np.zeros(16, dtype=np.int16)
    for level in range(16):
        for b in mids:
            if level > b:
                lut[level] += 1
    pad = np.empty((rows + 2) * (cols + 2), dtype=np.int16)
    for i in range(pad.shape[0]):
        pad[i] = -1
    for i in range(rows):
        for j in range(cols):
            pad[(i + 1) * (cols + 2) + j + 1] = lut[intens[i, j]]
    # region_levels: the histogram mean within level_reach of each region's top maximum.
    levels = np.empty(nb + 1)
    for k in range(nb + 1):
        levels[k] = np.nan
    for k in range(nb + 1):
        lo_e = -1.0 if k == 0 else mids[k - 1]
        hi_e = 16.0 if k == nb else mids[k]
        p = -1
        for m in maxima:
            if lo_e < m <= hi_e and (p < 0 or hist[m] > hist[p]):
                p = int(m)
        if p < 0:
            continue
        first = max(int(math.floor(lo_e)) + 1, p - level_reach)
        last = min(int(math.floor(hi_e)), p + level_reach, 15)
        levels[k] = _mean_level(hist, first, last, float(p))
    out = np.empty(SLICE_HEAD + table_size)
    out[0], out[1] = nk, nb
    for k in range(nk):
        out[2 + k] = maxima[k]
    _copy(out, 18, mids, 0, nb)
    _copy(out, 34, levels, 0, nb + 1)
    _copy(out, SLICE_HEAD, running_table(intens, table_size), 0, table_size)
    return pad, out


# --- FINDIMAG's blocks from SLICE to CORNFIT for one window, in one call ---

(P_PEAK_THRESHOLD, P_VALLEY, P_LEVEL_REACH, P_SIDE_REACH, P_SPLIT_MIN) = range(11, 16)
"""Further places in ``params`` (after the P_* of cornfit_improved): SLICE's peak
threshold for the window's size, its valley share, region_levels' reach,
side_levels' reach and the fewest points a corner's side reads its own levels from
(subpixel.SPLIT_MIN)."""
(W_PERIMETER, W_TABLE, W_MIN_POINTS, W_MAX_STEPS) = range(4)
"""improved_window's ``walk`` table: the number of perimeter points, the EdgeImage
table's length, FOLLOW's fewest points and most steps; then the padded flat index of
each perimeter point, the direction to the next, FOLLOW's 8 step offsets and whether
each padded index is on the perimeter."""
WINDOW_HEAD = SLICE_HEAD + 2
"""improved_window's entries start here: after slice_improved's head, the number of
entries and of points."""
ENTRY = 20
"""Numbers per entry of improved_window: trace_boundaries' five, then the fit's 15."""


@_jit
def side_levels(xs: np.ndarray, ys: np.ndarray, pad: np.ndarray, w: int, h: int,
                levels: np.ndarray, region: int, wall: int,
                reach: float) -> tuple[bool, float, float]:
    """subpixel.side_levels: whether the boundary's two sides have levels, and those of
    the traced region's side and of the wall's (``levels`` NaN where a region has
    none; the labels read from the padded ones)."""
    lr, lw = levels[region], levels[wall]
    known = lr == lr and lw == lw
    n_levels = 0
    for v in levels:
        if v == v:
            n_levels += 1
    n = xs.shape[0]
    if n_levels <= 2 or n < 5:
        return known, lr, lw
    wp = w + 2
    counts = np.zeros(levels.shape[0], dtype=np.int64)
    picked = np.empty(2, dtype=np.int64)
    for side in range(2):
        sign = -1.0 if side == 0 else 1.0
        for q in range(counts.shape[0]):
            counts[q] = 0
        total = 0
        for i in range(n - 4):
            dx, dy = xs[i + 4] - xs[i], ys[i + 4] - ys[i]
            k = reach / max(math.hypot(dx, dy), 1e-9)
            qx = round(xs[i + 2] - sign * k * dy)  # half to even, as np.rint
            qy = round(ys[i + 2] + sign * k * dx)
            if 0 <= qx < w and 0 <= qy < h:
                counts[pad[(qy + 1) * wp + qx + 1]] += 1
                total += 1
        best = 0
        for q in range(counts.shape[0]):
            if counts[q] > counts[best]:
                best = q
        picked[side] = best if total else (region if side == 0 else wall)
    a, b = picked[0], picked[1]
    if a == b or levels[a] != levels[a] or levels[b] != levels[b]:
        return known, lr, lw
    return True, levels[a], levels[b]


@_jit
def maximum_levels(hist: np.ndarray, maxima: np.ndarray, level_reach: int) -> np.ndarray:
    """subpixel.maximum_levels: each histogram maximum's level, the histogram's mean
    within ``level_reach`` of it, not past halfway to a neighbouring maximum."""
    n = maxima.shape[0]
    out = np.empty(n)
    for i in range(n):
        m = int(maxima[i])
        lo = max(m - level_reach, 0 if i == 0 else (int(maxima[i - 1]) + m) // 2 + 1)
        hi = min(m + level_reach, 15 if i == n - 1 else (m + int(maxima[i + 1]) + 1) // 2 - 1)
        out[i] = _mean_level(hist, lo, hi, float(m))
    return out


@_inline
def _side_pair(xs: np.ndarray, ys: np.ndarray, intens: np.ndarray, peaks: np.ndarray,
               peak_levels: np.ndarray, lo: int, hi: int, reach: float, split_min: int,
               out: np.ndarray, at: int) -> None:
    """subpixel.SideReads._side: the side's two levels into out[at], out[at + 1], left
    as they are (the whole boundary's) where it reads none of its own."""
    rows, cols = intens.shape
    first, end = max(lo, 2), min(hi, xs.shape[0] - 2)
    if end - first < split_min:
        return
    vals = np.empty(end - first)
    picked = np.empty(2, dtype=np.int64)
    for side in range(2):
        sign = -1.0 if side == 0 else 1.0
        nv = 0
        for i in range(first, end):
            dx, dy = xs[i + 2] - xs[i - 2], ys[i + 2] - ys[i - 2]
            k = reach / max(math.hypot(dx, dy), 1e-9)
            qx = round(xs[i] - sign * k * dy)  # half to even, as np.rint
            qy = round(ys[i] + sign * k * dx)
            if 0 <= qx < cols and 0 <= qy < rows:
                vals[nv] = intens[int(qy), int(qx)]
                nv += 1
        if nv == 0:
            return
        v = np.median(vals[:nv])
        best = 0
        for q in range(peaks.shape[0]):
            if abs(peaks[q] - v) < abs(peaks[best] - v):
                best = q
        picked[side] = best
    if picked[0] != picked[1]:
        out[at], out[at + 1] = peak_levels[picked[0]], peak_levels[picked[1]]


@_jit
def split_levels(xs: np.ndarray, ys: np.ndarray, intens: np.ndarray, peaks: np.ndarray,
                 peak_levels: np.ndarray, k: int, l0: float, l1: float,
                 params: np.ndarray) -> np.ndarray:
    """subpixel.SideReads.split for the break after k points: side a's levels, side b's
    (the whole boundary's, l0 and l1, where a side reads none of its own)."""
    out = np.array([l0, l1, l0, l1])
    reach, split_min = params[P_SIDE_REACH], int(params[P_SPLIT_MIN])
    _side_pair(xs, ys, intens, peaks, peak_levels, 0, k, reach, split_min, out, 0)
    _side_pair(xs, ys, intens, peaks, peak_levels, k, xs.shape[0], reach, split_min, out, 2)
    return out


@_jit
def improved_window(intens: np.ndarray, walk: np.ndarray, start: int, trace_lower: bool,
                    bounds_mode: int, params: np.ndarray, margins: np.ndarray,
                    probes: np.ndarray) -> np.ndarray:
    """FINDIMAG's blocks from HISTO to CORNFIT on one window read, improved (3.2.2):
    slice_improved, then, with a bound, trace_boundaries from perimeter index
    ``start``, and each boundary kept fitted by cornfit_improved between its sides'
    levels (side_levels), or by the integer CORNFIT where they are unknown (as
    findimag.analyse chooses). One array: slice_improved's head, the number of entries
    and of points, ENTRY numbers per entry (trace_boundaries' five, the fit's 15),
    then the points' columns and rows."""
    h, w = intens.shape
    n_per = walk[W_PERIMETER]
    here = walk[4:4 + n_per]
    steps = walk[4 + n_per:4 + 2 * n_per]
    offs = walk[4 + 2 * n_per:12 + 2 * n_per]
    edge = np.empty(walk.shape[0] - 12 - 2 * n_per, dtype=np.bool_)
    for i in range(edge.shape[0]):
        edge[i] = walk[12 + 2 * n_per + i] != 0
    hist = _histogram(intens)
    pad, sl = slice_improved(intens, hist, params[P_PEAK_THRESHOLD], params[P_VALLEY],
                             bounds_mode,
                             int(params[P_LEVEL_REACH]), walk[W_TABLE])
    nb = int(sl[1])
    if nb == 0:  # SLICE's second exit: nothing to follow
        out = np.zeros(WINDOW_HEAD)
        _copy(out, 0, sl, 0, SLICE_HEAD)
        return out
    levels = sl[34:35 + nb]
    table = sl[SLICE_HEAD:]
    nm = int(sl[0])
    peaks = np.empty(nm if nm > 2 else 0)
    for q in range(peaks.shape[0]):
        peaks[q] = sl[2 + q]
    peak_levels = maximum_levels(hist, peaks, int(params[P_LEVEL_REACH]))
    tb = trace_boundaries(pad, here, steps, offs, edge, start, trace_lower,
                          walk[W_MIN_POINTS], walk[W_MAX_STEPS])
    m, used = int(tb[0]), int(tb[1])
    out = np.zeros(WINDOW_HEAD + ENTRY * m + 2 * used)
    _copy(out, 0, sl, 0, SLICE_HEAD)
    out[SLICE_HEAD], out[SLICE_HEAD + 1] = m, used
    at = 2 + 5 * m
    xs_all, ys_all = tb[at:at + used], tb[at + used:at + 2 * used]
    _copy(out, WINDOW_HEAD + ENTRY * m, tb, at, 2 * used)
    for e in range(m):
        row = WINDOW_HEAD + ENTRY * e
        _copy(out, row, tb, 2 + 5 * e, 5)
        if tb[2 + 5 * e] != FOLLOWED:
            continue
        first, count = int(tb[5 + 5 * e]), int(tb[6 + 5 * e])
        xs, ys = xs_all[first:first + count], ys_all[first:first + count]
        known, lr, lw = side_levels(xs, ys, pad, w, h, levels, int(tb[3 + 5 * e]),
                                    int(tb[4 + 5 * e]), params[P_SIDE_REACH])
        if known:
            fit = cornfit_improved(xs, ys, w, h, table, h * w + 1, lr, lw, margins, params,
                                   probes, intens, peaks, peak_levels)
        else:
            fit = _integer_fit(xs, ys, w, h, params)[1]
        _copy(out, row + 5, fit, 0, ENTRY - 5)
    return out


@_jit
def setclip_window(intens: np.ndarray, snip_fraction: float, snip_tails: bool,
                   threshold: float, top_ratio: float) -> tuple[int, int, bool]:
    """HISTO and SETCLIP of the open-clip read (histogram.histo, setclip, 3.2.2) and
    whether it is top-heavy (histogram.top_heavy): TCLIP, BCLIP and that flag."""
    h = np.zeros(16, dtype=np.int64)
    rows, cols = intens.shape
    for i in range(rows):
        for j in range(cols):
            h[intens[i, j]] += 1
    heavy = h[15] > threshold and h[15] >= top_ratio * h[14]
    budget = int(rows * cols * snip_fraction) if snip_tails else 0
    mini, acc = 0, h[0]
    while acc <= budget and mini < 15:
        mini += 1
        acc += h[mini]
    maxi, acc = 15, h[15]
    while acc <= budget and maxi > 0:
        maxi -= 1
        acc += h[maxi]
    if maxi < mini:  # everything in one level: keep that level
        mini = 0
        for q in range(16):
            if h[q] > h[mini]:
                mini = q
        maxi = mini
    return (15 - maxi) // 2, (15 - mini) // 2, heavy


# --- a noisy window read's A/D conversion (perception.image.ArrayImage) ---


@_jit
def noisy_levels(noise: np.ndarray, volts: np.ndarray, sigma: float, low: float,
                 scale: float) -> np.ndarray:
    """hw.window.digitise(volts + sigma * noise) in one loop: the same operations in
    the same order on every sample (noise * sigma, + volts, - low, * scale, clipped to
    0..15, truncated), so the same levels bit for bit (tests/test_array_image.py)."""
    h, w = volts.shape
    out = np.empty((h, w), dtype=np.uint8)
    for i in range(h):
        for j in range(w):
            x = noise[i, j] * sigma
            x = x + volts[i, j]
            x = (x - low) * scale
            if x < 0.0:
                x = 0.0
            elif x > 15.0:
                x = 15.0
            out[i, j] = np.uint8(x)
    return out
