"""The improved CORNFIT (thesis 3.2.2 refined): lines through subpixel edge positions.

The boundary points lie on the pixels of the traced region, half a pixel inside the
true edge. Along each row (or column, for flat edges) crossing a fitted side, the sum
of the normalised intensities over a span across the edge is the edge's position at
that row, exactly for an area-sampling camera; lines through those positions, away
from the vertex, locate the sides to a few hundredths of a pixel. Line first, as the
thesis: a boundary whose integer points miss the line test only by digitisation jogs
is settled by the subpixel positions, the line winning unless a corner fits them
clearly better (:func:`cornfit_improved`). The faithful fits it starts from are in
:mod:`.cornfit`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from types import ModuleType

import numpy as np
import numpy.typing as npt

from planexec.perception.corner import compiled
from planexec.perception.corner.cornfit import (
    BREAK_MARGIN,
    CORNER_THRESHOLD,
    LINE_THRESHOLD,
    Array,
    Fit,
    FitRejection,
    Line,
    fit_boundary,
    inside_window,
    intersect,
    line_fit,
    tls_line,
)
from planexec.perception.corner.histogram import VALLEY, peak_threshold
from planexec.perception.corner.positional import positional

Levels = tuple[float, float]
"""The intensities of the traced region and of the wall across one side."""

MARGINS = (0.2,)
"""How far beyond the edge's blur the spans reach, first and later iterations: the
integer fit is up to half a pixel off, a refined one far less."""
VERTEX_CLEARANCE = 0.5
"""Spans closer than this to the other side are not used (raster units)."""
LINE_ANGLE = math.radians(8.0)
"""A refined corner whose sides are this close to a straight angle is a line."""


SUBPIXEL_LINE_TEST = 0.6
"""Improved CORNFIT: a boundary whose integer points miss the line test by up to this
mean distance may still be a line: a nearly horizontal or vertical edge near half a
pixel digitises to points jumping between two rows (mean distance up to 0.5), noise
adds jogs. Such a boundary is settled by its subpixel edge positions."""
SUBPIXEL_LINE_THRESHOLD = 0.3
"""A line is kept, where the corner is rejected, when its subpixel edge positions lie
this close to it (RMS, raster units; noise at contrast 0.2 gives about 0.2)."""
REFINED_LINE_LIMIT = 0.5
"""Largest RMS of the subpixel positions along a line the integer test accepted."""
LINE_RMS_RATIO = 1.5
"""... and kept over an accepted corner when its RMS is at most this many times the
corner's: a corner fits a line's samples a little better (two more parameters, a
vertex anywhere), a true corner of the window's assumptions fits several times better."""


def cornfit_improved(xs: Array, ys: Array, width: int, height: int,
                     values: npt.ArrayLike | EdgeImage, levels: Levels,
                     reads: SideReads | None = None) -> Fit | FitRejection:
    """CORNFIT with the subpixel refinement, line first (3.2.2).

    A boundary the integer line test accepts is a line, refined. One the test rejects
    only by digitisation jogs (mean distance up to SUBPIXEL_LINE_TEST) is fitted both
    ways through subpixel edge positions, and the line wins unless the corner fits
    clearly better: the thesis' alternative rule (a line is tried when the corner's
    angle is close to pi or a side is short) in measurable form. Without this, a
    noisy line was split into two nearly parallel sides meeting outside the window
    (fig. 19) or into a flat corner. Other corners are refined (:func:`refine`), each
    side between its own levels where ``reads`` gives them (:class:`SideReads`)."""
    values = as_edge_image(values)
    fast = compiled.kernels()
    if fast is not None:
        intens, peaks, peak_levels = ((_NO_READ, _NO_PEAKS, _NO_PEAKS) if reads is None else (
            reads.intens, np.asarray(reads.maxima, dtype=np.float64),
            np.asarray(reads.levels, dtype=np.float64)))
        return _fit_from(fast.cornfit_improved(
            xs, ys, width, height, values.table, values.col_base, float(levels[0]),
            float(levels[1]), _MARGINS, kernel_params(width, height),
            _PROBE_FRACTIONS, intens, peaks, peak_levels).tolist())
    line, err, fitted = fit_boundary(xs, ys, width, height)
    if err <= LINE_THRESHOLD and isinstance(fitted, Fit):  # a line: always a Fit
        fit = fitted
        refined = refine(fit, values, levels)
        # Subpixel positions far off a line the integer points lie on: the levels are
        # not the edge's; the integer line is the better answer.
        return fit if refined.residual > REFINED_LINE_LIMIT else refined
    corner = fitted if isinstance(fitted, FitRejection) else refine(
        fitted, values, levels,
        sides=None if reads is None else reads.split(xs, ys, fitted.split, levels))
    if err > SUBPIXEL_LINE_TEST:
        return corner
    as_line = refine(line_fit(xs, ys, line, err), values, levels)
    if not as_line.refined:
        # Too near the window's border to sample across: the integer line, which
        # RECENTER brings to the middle of the next window, rather than no feature.
        return as_line if isinstance(corner, FitRejection) else corner
    if isinstance(corner, FitRejection) or not corner.refined:
        return as_line if as_line.residual <= SUBPIXEL_LINE_THRESHOLD else corner
    if corner.is_line or as_line.residual <= LINE_RMS_RATIO * corner.residual:
        return as_line
    return corner


_NO_READ = np.zeros((1, 1), dtype=np.uint8)
_NO_PEAKS = np.zeros(0)
"""kernels.cornfit_improved's arguments without :class:`SideReads`."""
_REJECTED = {1.0: FitRejection.FIT, 2.0: FitRejection.OUTSIDE}
"""kernels.cornfit_improved's rejection codes."""
_new_fit = positional(Fit)


def _fit_from(f: list[float]) -> Fit | FitRejection:
    """A Fit (or rejection) from kernels.cornfit_improved's 15 numbers."""
    if f[0]:
        return _REJECTED[f[0]]
    return _new_fit(f[1] != 0.0, (f[2], f[3]), (f[4], f[5]), (f[6], f[7]), f[8],
                    (f[9], f[10]), (f[11], f[12]), int(f[13]), f[14] != 0.0)


@lru_cache(maxsize=64)
def kernel_params(width: int, height: int) -> Array:
    """The thresholds the compiled kernels use for a window of this size, in their P_*
    order (kernels.cornfit_improved, kernels.improved_window)."""
    out = np.array([LINE_THRESHOLD, CORNER_THRESHOLD, SUBPIXEL_LINE_TEST,
                    SUBPIXEL_LINE_THRESHOLD, REFINED_LINE_LIMIT, LINE_RMS_RATIO, LINE_ANGLE,
                    OUTWARD, SCAN_MIN, VERTEX_CLEARANCE ** 2, BREAK_MARGIN,
                    peak_threshold(width, height), VALLEY, LEVEL_REACH, SIDE_REACH,
                    SPLIT_MIN],
                   dtype=np.float64)
    out.setflags(write=False)
    return out


LEVEL_REACH = 2
"""Region levels are histogram means within this many levels of the region's peak."""


def region_levels(hist: npt.NDArray[np.int64], maxima: tuple[int, ...],
                  bounds: tuple[float, ...]) -> dict[int, float]:
    """The intensity of each SLICE region: the mean of the histogram within
    LEVEL_REACH levels of its highest maximum, so that the blurred edge samples and
    the noise tails do not bias it."""
    edges = (-1.0, *bounds, 16.0)
    h = np.asarray(hist).tolist()
    out: dict[int, float] = {}
    for k in range(len(edges) - 1):
        lo, hi = edges[k], edges[k + 1]
        peaks = [m for m in maxima if lo < m <= hi]
        if not peaks:
            continue
        p = max(peaks, key=lambda m: h[m])
        out[k] = _mean_level(h, max(int(math.floor(lo)) + 1, p - LEVEL_REACH),
                             min(int(math.floor(hi)), p + LEVEL_REACH, len(h) - 1), float(p))
    return out


def _mean_level(h: list[int], first: int, last: int, fallback: float) -> float:
    """The histogram ``h``'s mean level over levels ``first``..``last`` (``fallback``
    where it counts none there)."""
    n = sum(h[i] for i in range(first, last + 1))
    return sum(i * h[i] for i in range(first, last + 1)) / n if n else fallback


SIDE_REACH = 2.0
"""How far across the boundary (raster units) :func:`side_levels` looks for the
regions on its two sides."""


def side_levels(xs: Array, ys: Array, labels: npt.NDArray[np.int8],
                levels: dict[int, float], region: int, wall: int) -> Levels | None:
    """The intensities on the two sides of a boundary when SLICE found more than two
    regions: those of the regions SIDE_REACH across the boundary, left (the traced
    region) and right (the wall) of the walk. An edge through pixel centres at 45
    degrees, or a noisy one, digitises to a strip of middle levels that SLICE can take
    for a region of its own; the edge's contrast is that of the regions beyond it."""
    lr, lw = levels.get(region), levels.get(wall)
    if len(levels) <= 2 or len(xs) < 5:
        return None if lr is None or lw is None else (lr, lw)
    dx, dy = xs[4:] - xs[:-4], ys[4:] - ys[:-4]
    k = SIDE_REACH / np.maximum(np.hypot(dx, dy), 1e-9)
    h, w = labels.shape
    picked = []
    for sign, default in ((-1.0, region), (1.0, wall)):
        qx = np.rint(xs[2:-2] - sign * k * dy).astype(np.int64)
        qy = np.rint(ys[2:-2] + sign * k * dx).astype(np.int64)
        ok = (qx >= 0) & (qx < w) & (qy >= 0) & (qy < h)
        lab = labels[qy[ok], qx[ok]]
        picked.append(int(np.bincount(lab).argmax()) if len(lab) else default)
    a, b = picked
    if a == b or a not in levels or b not in levels:
        return None if lr is None or lw is None else (lr, lw)
    return levels[a], levels[b]


SPLIT_MIN = 3
"""A corner's side is read across for its own levels when it has at least this many
boundary points to read from (else the whole boundary's levels serve it)."""


def maximum_levels(hist: npt.NDArray[np.int64], maxima: tuple[int, ...]) -> list[float]:
    """The intensity of each histogram maximum: the histogram's mean within LEVEL_REACH
    levels of it, not past halfway to a neighbouring maximum (as :func:`region_levels`
    for a region's highest)."""
    h = np.asarray(hist).tolist()
    out = []
    for i, m in enumerate(maxima):
        lo = max(m - LEVEL_REACH, 0 if i == 0 else (maxima[i - 1] + m) // 2 + 1)
        hi = min(m + LEVEL_REACH, len(h) - 1 if i == len(maxima) - 1
                 else (m + maxima[i + 1] + 1) // 2 - 1)
        out.append(_mean_level(h, lo, hi, float(m)))
    return out


@dataclass(frozen=True)
class SideReads:
    """What a corner's sides' own levels are read from when the window's histogram has
    more maxima than two (:meth:`split`): SLICE's regions can hold several (BKGR
    ``high`` merges all but the lightest), and where a light top face meets two side
    faces of different shades each of its edges has another wall. One pair of levels
    for both put the darker edge's subpixel positions up to three raster units into the
    region (docs/envelope.md item 22)."""

    intens: npt.NDArray[np.uint8]
    """The window read."""
    maxima: tuple[int, ...]
    levels: tuple[float, ...]
    """Each maximum's level (:func:`maximum_levels`)."""

    def split(self, xs: Array, ys: Array, k: int, whole: Levels) -> tuple[Levels, Levels]:
        """Side a's levels (the first k points) and side b's: each side's traced-region
        and wall intensities read SIDE_REACH across its own points, taken as the levels
        of the maxima nearest them; ``whole`` (the boundary's) where a side is too short
        or reads one maximum on both sides."""
        return (self._side(xs, ys, 0, k, whole), self._side(xs, ys, k, len(xs), whole))

    def _side(self, xs: Array, ys: Array, lo: int, hi: int, whole: Levels) -> Levels:
        h, w = self.intens.shape
        first, end = max(lo, 2), min(hi, len(xs) - 2)
        if end - first < SPLIT_MIN:
            return whole
        i = np.arange(first, end)
        dx, dy = xs[i + 2] - xs[i - 2], ys[i + 2] - ys[i - 2]
        k = SIDE_REACH / np.maximum(np.hypot(dx, dy), 1e-9)
        peaks = np.asarray(self.maxima, dtype=np.float64)
        picked = []
        for sign in (-1.0, 1.0):   # the traced region's side, then the wall's
            qx = np.rint(xs[i] - sign * k * dy).astype(np.int64)
            qy = np.rint(ys[i] + sign * k * dx).astype(np.int64)
            ok = (qx >= 0) & (qx < w) & (qy >= 0) & (qy < h)
            if not ok.any():
                return whole
            v = float(np.median(self.intens[qy[ok], qx[ok]]))
            picked.append(int(np.abs(peaks - v).argmin()))
        a, b = picked
        return whole if a == b else (self.levels[a], self.levels[b])


SCAN_MIN = 0.3
"""A side is scanned along rows when |dy| is at least this, along columns when |dx| is
(both for edges within about 17-73 degrees of the axes): flatter scans blur too wide."""
_PROBES = np.linspace(-1.0, 1.0, 7)[:, None]
_PROBES.setflags(write=False)
_PROBE_FRACTIONS = np.ascontiguousarray(_PROBES[:, 0])
_MARGINS = np.array(MARGINS, dtype=np.float64)

SideSpec = tuple[Line, float, tuple[float, float] | None, tuple[float, float] | None]
"""A side to sample: its line, the sign of its normal (-dy, dx) on the traced region's
side, its direction from the vertex and the other side's (None for a line)."""


class EdgeImage:
    """A window's intensities with running sums along its rows and its columns, made
    once per window: the span sums :func:`edge_samples` needs are two lookups each.

    ``table`` holds the running sum of the samples in row order (the sum of the first
    k at k: a span of a row is the difference of two entries), then, from
    ``col_base``, the same in column order, then zeros, so that the lookups of spans
    masked off (which may fall anywhere near the window, negative indices included)
    need no clipping. The sums of 4-bit integers are exact."""

    __slots__ = ("shape", "table", "col_base")

    def __init__(self, values: npt.ArrayLike) -> None:
        v = np.asarray(values)
        h, w = self.shape = v.shape
        n = h * w
        self.col_base = n + 1
        size = table_size(h, w)
        fast = compiled.kernels()
        if fast is not None and v.ndim == 2:
            self.table = fast.running_table(np.ascontiguousarray(v), size)
            return
        self.table = np.zeros(size)
        v.ravel().cumsum(out=self.table[1:n + 1])
        v.T.ravel().cumsum(out=self.table[n + 2:2 * n + 2])


def table_size(height: int, width: int) -> int:
    """Length of an EdgeImage's table: both running sums and the zeros after them."""
    return 2 * height * width + 2 + 8 * (height + width) + 64


_BOUNDS_MODE = {"all": 0, "high": 1, "low": 2}
"""kernels.slice_improved's codes for SLICE's bounds (BKGR)."""


def side_pairs(levels: Levels | Sequence[Levels], n: int) -> list[Levels]:
    """``levels`` for each of ``n`` sides: given as one pair for all (two numbers), or
    as one pair per side."""
    if len(levels) == 2 and not isinstance(levels[0], tuple | list):
        return [(float(levels[0]), float(levels[1]))] * n  # type: ignore[arg-type]
    return [(float(a), float(b)) for a, b in levels]  # type: ignore[misc]


def as_edge_image(values: npt.ArrayLike | EdgeImage) -> EdgeImage:
    return values if isinstance(values, EdgeImage) else EdgeImage(values)


def edge_samples(values: npt.ArrayLike | EdgeImage, specs: list[SideSpec],
                 vertex: tuple[float, float] | None, levels: Levels | Sequence[Levels],
                 margin: float) -> list[tuple[Array, Array]]:
    """The subpixel edge positions (x, y) of each side (:func:`_edge_grid`)."""
    grid = _edge_grid(values, specs, vertex, levels, margin)
    if grid is None:
        return [(np.empty(0), np.empty(0)) for _ in specs]
    xs, ys, ok, counts = grid
    n_at = len(xs) // sum(counts)
    out = []
    r0 = 0
    for n in counts:
        cut = slice(r0 * n_at, (r0 + n) * n_at)
        m = ok[cut]
        out.append((xs[cut][m], ys[cut][m]))
        r0 += n
    return out


def edge_lines(values: npt.ArrayLike | EdgeImage, specs: list[SideSpec],
               vertex: tuple[float, float] | None, levels: Levels | Sequence[Levels],
               margin: float) -> list[tuple[Line, float, int]]:
    """The TLS line through each side's subpixel edge positions, its summed squared
    normal distances and the number of positions, from masked sums of the sample grid
    (no per-side arrays are cut out). A side with no positions gets n = 0. ``levels``:
    one pair for every side, or a pair per side (a corner's two sides may border
    different regions). The sums come from the compiled kernel when it runs
    (:mod:`.compiled`)."""
    fast = compiled.kernels()
    per_side = (_edge_grid_sums(values, specs, vertex, levels, margin) if fast is None
                else _edge_kernel_sums(fast, values, specs, vertex, levels, margin))
    if per_side is None:
        return [((0.0, 0.0, 1.0, 0.0), 0.0, 0) for _ in specs]
    out = []
    for n, sx, sy, sxx, sxy, syy in per_side:
        if n < 1:
            out.append(((0.0, 0.0, 1.0, 0.0), 0.0, 0))
            continue
        line, sse = tls_line(sx / n, sy / n, sxx - sx * sx / n, sxy - sx * sy / n,
                         syy - sy * sy / n)
        out.append((line, sse, int(round(n))))
    return out


def _edge_grid_sums(values: npt.ArrayLike | EdgeImage, specs: list[SideSpec],
                    vertex: tuple[float, float] | None, levels: Levels | Sequence[Levels],
                    margin: float) -> list[list[float]] | None:
    """Per side: count and sums of x, y, xx, xy, yy of the kept positions (numpy)."""
    grid = _edge_grid(values, specs, vertex, levels, margin)
    if grid is None:
        return None
    xs, ys, ok, counts = grid
    mom = np.empty((6, len(xs)))
    wgt, wx, wy = mom[0], mom[1], mom[2]
    np.copyto(wgt, ok)
    np.multiply(xs, wgt, out=wx)
    np.multiply(ys, wgt, out=wy)
    np.multiply(wx, xs, out=mom[3])
    np.multiply(wx, ys, out=mom[4])
    np.multiply(wy, ys, out=mom[5])
    sums: list[list[float]] = (mom @ _side_sums(tuple(counts),
                                                len(xs) // sum(counts))).T.tolist()
    return sums


def _edge_kernel_sums(fast: ModuleType, values: npt.ArrayLike | EdgeImage,
                      specs: list[SideSpec], vertex: tuple[float, float] | None,
                      levels: Levels | Sequence[Levels], margin: float
                      ) -> list[list[float]] | None:
    """:func:`_edge_grid_sums` by the compiled kernel (scans laid out as
    :func:`_scan_rows` does)."""
    img = as_edge_image(values)
    h, w = img.shape
    spec = np.array([(*line, sign, *(own or (0.0, 0.0)), *(other or (0.0, 0.0)), lr, lw)
                     for (line, sign, own, other), (lr, lw)
                     in zip(specs, side_pairs(levels, len(specs)), strict=True)],
                    dtype=np.float64)
    vx, vy = vertex if vertex is not None else (0.0, 0.0)
    sums: list[list[float]] = fast.edge_moments(
        img.table, h, w, img.col_base, spec, float(margin), SCAN_MIN, vertex is not None,
        float(vx), float(vy), _PROBE_FRACTIONS, VERTEX_CLEARANCE ** 2).tolist()
    scans = sums.pop()[0]
    return sums if scans else None


@lru_cache(maxsize=64)
def _side_sums(counts: tuple[int, ...], along: int) -> Array:
    """The (rows x along, sides) 0/1 matrix that sums a flattened sample grid by side
    (each side's scans are consecutive rows)."""
    rows = np.repeat(np.arange(len(counts)), counts)
    out = np.zeros((len(rows) * along, len(counts)))
    out[np.arange(len(rows) * along), np.repeat(rows, along)] = 1.0
    out.setflags(write=False)
    return out


def _scan_rows(img: EdgeImage, specs: list[SideSpec], vertex: tuple[float, float] | None,
               levels: Levels | Sequence[Levels], margin: float
               ) -> tuple[list[tuple[float, ...]], list[int]]:
    """The parameters of every scan of every side (:func:`_edge_grid`), one tuple per
    scan, and the number of scans of each side."""
    h, w = img.shape
    vx, vy = vertex if vertex is not None else (0.0, 0.0)
    rows: list[tuple[float, ...]] = []
    counts = [0] * len(specs)
    for k, ((line, sign, own, other), (lr, lw)) in enumerate(
            zip(specs, side_pairs(levels, len(specs)), strict=True)):
        cx, cy, dx, dy = line
        ox, oy = own or (0.0, 0.0)
        qx, qy = other or (0.0, 0.0)
        for steep in (True, False):
            # Along = the scanned index (row for steep sides), across = the span index.
            if steep:
                da, a_c, b_c, db, n_along, n_across, sgn, base, stride = (
                    dy, cy, cx, dx, h, w, sign, 0, w)
            else:
                da, a_c, b_c, db, n_along, n_across, sgn, base, stride = (
                    dx, cx, cy, dy, w, h, -sign, img.col_base, h)
            if abs(da) < SCAN_MIN:
                continue
            counts[k] += 1
            slope = db / da
            reach = 0.5 + 0.5 * abs(slope) + margin
            length = math.floor(2 * reach) + 2
            # The lower-index side is where the normal points along -across: sign(da).
            lo, hi = (lr, lw) if (sgn > 0) == (da > 0) else (lw, lr)
            inv = 1.0 / (lo - hi)
            last = n_across - length
            # pos = j0 + (span - hi L - 0.5 (lo - hi)) / (lo - hi), j0 = ceil(c0 + a slope)
            rows.append((b_c - reach - a_c * slope, slope, 0.5 * last, 0.5 * last + 1e-9,
                         float(n_along), base, stride, length, hi * length + 0.5 / inv, inv,
                         float(steep), (reach + 0.5) * steep, (reach + 0.5) * (not steep),
                         ox, oy, qx, qy,
                         -vy if steep else -vx, -vx if steep else -vy))
    return rows, counts


def _edge_grid(values: npt.ArrayLike | EdgeImage, specs: list[SideSpec],
               vertex: tuple[float, float] | None, levels: Levels | Sequence[Levels],
               margin: float) -> tuple[Array, Array, npt.NDArray[np.bool_], list[int]] | None:
    """Subpixel edge positions of each side, all sides and scans in one vectorised pass:
    flat arrays of positions x, y and whether each is kept, scan after scan (each
    max(h, w) long), and the number of scans of each side.

    Along each row (steep sides) or column the side crosses, the position is
    (j0 - 0.5) + the sum of the normalised intensities over a span from j0 covering
    the edge's blur plus ``margin`` (the line's uncertainty): exact for an
    area-sampling sensor. The span sums come from the window's running sums. Near a
    corner's vertex, spans closer than VERTEX_CLEARANCE to the other side, or behind
    the vertex, are dropped.
    """
    img = as_edge_image(values)
    h, w = img.shape
    vx, vy = vertex if vertex is not None else (0.0, 0.0)
    rows, counts = _scan_rows(img, specs, vertex, levels, margin)
    if not rows:
        return None
    # Every scan's parameters repeated along it: flat arrays of one shape, which numpy
    # combines twice as fast as broadcast ones of this size.
    n_at = max(h, w)
    (c0, slope, mid, half, n_along, base, stride, length, shift, inv, steep, probe_x,
     probe_y, own_x, own_y, oth_x, oth_y, ra, rb) = np.array(rows).T.repeat(n_at, axis=1)
    along = _along(len(rows), n_at)
    j0 = np.ceil(c0 + along * slope)
    ok = np.abs(j0 - mid) <= half
    if h != w:
        ok &= along < n_along
    idx = (along * stride + base + j0).astype(np.int64)
    table = img.table
    span = table[idx + length.astype(np.int64)] - table[idx]
    pos = (span - shift) * inv + j0
    # the edge lies on the span: a position off it is another edge's, read between
    # levels that are not its own (a scan past the vertex, across the other side)
    ok &= (pos >= j0 - 0.5) & (pos <= j0 + length - 0.5)
    if vertex is not None:
        # Relative to the vertex: (along, across) coordinates in rows, then (x, y).
        ra0 = along + ra
        rb0 = pos + rb
        rx0 = ra0 + steep * (rb0 - ra0)
        ry0 = rb0 + ra0 - rx0
        ok &= rx0 * own_x + ry0 * own_y > 0.5
        # The span, as probe points along the across axis, must clear the other side's
        # ray: squared distance |r|^2 - max(r . o, 0)^2.
        # (Probes on the leading axis: numpy reduces over it fastest.)
        rx = rx0 + _PROBES * probe_x
        ry = ry0 + _PROBES * probe_y
        t = np.maximum(rx * oth_x + ry * oth_y, 0.0)
        ok &= np.minimum.reduce(rx * rx + ry * ry - t * t, axis=0) > VERTEX_CLEARANCE ** 2
        xs, ys = rx0 + vx, ry0 + vy
    else:
        xs = along + steep * (pos - along)
        ys = pos + along - xs
    return xs, ys, ok, counts


@lru_cache(maxsize=64)
def _along(scans: int, n_at: int) -> Array:
    """The along index of every entry of ``scans`` scans of ``n_at`` entries each."""
    out = np.tile(np.arange(n_at, dtype=np.float64), scans)
    out.setflags(write=False)
    return out


def _aligned(new: tuple[float, float, float, float],
             old: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
    """``new`` with its direction flipped, if need be, to agree with ``old``'s."""
    if new[2] * old[2] + new[3] * old[3] < 0:
        return new[0], new[1], -new[2], -new[3]
    return new


OUTWARD = 0.5
"""The integer boundary lies on the traced region's pixels: the edge is about this far
outside it, along the nearer axis (raster units)."""


def _outward(line: Line, region_sign: float) -> Line:
    """The line moved from the traced region's pixels out to where the edge should be."""
    cx, cy, dx, dy = line
    nx, ny = -dy * region_sign, dx * region_sign  # toward the region
    k = OUTWARD * max(abs(dx), abs(dy))
    return cx - k * nx, cy - k * ny, dx, dy


def refine(fit: Fit, values: npt.ArrayLike | EdgeImage, levels: Levels,
           iterations: int = len(MARGINS), sides: tuple[Levels, Levels] | None = None
           ) -> Fit:
    """The improved fit: lines through subpixel edge positions (module docstring),
    started from the integer fit. ``levels`` are the intensities of the traced region
    and of the wall; ``sides``, a corner's side a's and side b's own, where they differ.
    Falls back to ``fit`` when the window gives too few samples.

    The traced region lies left (as seen) of the walk, so it is on the side of the
    normal (-dy, dx) of side a's direction from the vertex, and on the other side
    for side b and for a line's walk direction.
    """
    if abs(levels[0] - levels[1]) < 1.0:
        return fit
    values = as_edge_image(values)
    h, w = values.shape
    if fit.is_line:
        d = fit.dir_a
        line = _outward((fit.point_a[0], fit.point_a[1], d[0], d[1]), -1.0)
        for it in range(iterations):
            ((new, sse, n),) = edge_lines(values, [(line, -1.0, None, None)], None, levels,
                                          MARGINS[it])
            if n < 3:
                return fit
            line = _aligned(new, line)
        res = math.sqrt(sse / n)
        cx, cy, dx, dy = line
        # Keep the vertex where the integer fit's midpoint projects onto the new line.
        t = (fit.vertex[0] - cx) * dx + (fit.vertex[1] - cy) * dy
        return Fit(True, (cx + t * dx, cy + t * dy), (dx, dy), (-dx, -dy), res, (cx, cy),
                   (cx, cy), fit.split, True)
    pair = [levels, levels] if sides is None else list(sides)
    if any(abs(a - b) < 1.0 for a, b in pair):
        return fit
    da, db = fit.dir_a, fit.dir_b
    la = _outward((fit.point_a[0], fit.point_a[1], da[0], da[1]), 1.0)
    lb = _outward((fit.point_b[0], fit.point_b[1], db[0], db[1]), -1.0)
    v = intersect(la, lb) or fit.vertex
    for it in range(iterations):
        m = MARGINS[it]
        (na, sa, n_a), (nb, sb, n_b) = edge_lines(
            values, [(la, 1.0, da, db), (lb, -1.0, db, da)], v, pair, m)
        if n_a < 3 or n_b < 3:
            return fit
        la, lb = _aligned(na, la), _aligned(nb, lb)
        nv = intersect(la, lb)
        if nv is None:
            return fit
        v = nv
        da, db = (la[2], la[3]), (lb[2], lb[3])
    res = math.sqrt((sa + sb) / (n_a + n_b))
    if math.acos(max(-1.0, min(1.0, -(da[0] * db[0] + da[1] * db[1])))) < LINE_ANGLE:
        # Nearly straight: a line, walked in along side a and out along side b.
        walk = (-fit.dir_a[0], -fit.dir_a[1])
        return refine(Fit(True, fit.vertex, walk, fit.dir_a, fit.residual, fit.vertex,
                          fit.vertex, fit.split), values, levels, iterations)
    if not inside_window(v, w, h):
        return fit
    return Fit(False, v, da, db, res, (la[0], la[1]), (lb[0], lb[1]), fit.split, True)
