"""FINDIMAG's blocks one at a time (thesis 3.2.2): SETCLIP, SLICE, PERIMETER/FOLLOW/PRUNE,
CORNFIT, COLT, on hand-made inputs whose answer is known."""

import numpy as np
import pytest

from planexec.hw.window import Clips
from planexec.perception.corner.boundary import (
    Rejection,
    boundaries,
    follow,
    prune,
    startcorner,
)
from planexec.perception.corner.cornfit import Fit, FitRejection, cornfit, tls_fit
from planexec.perception.corner.histogram import (
    find_maxima,
    find_maxima_by_mass,
    setclip,
    slice_regions,
    uniform,
)
from planexec.perception.corner.matching import colt, relint
from planexec.perception.corner.subpixel import EdgeImage, edge_lines, edge_samples
from planexec.perception.synthetic import half_plane, unit


def hist_of(**counts: int) -> np.ndarray:
    h = np.zeros(16, dtype=np.int64)
    for k, v in counts.items():
        h[int(k[1:])] = v
    return h


def test_setclip_brackets_the_intensities_found():
    # MINI = 4, MAXI = 12: TCLIP = (15 - 12) // 2 = 1, BCLIP = (15 - 4) // 2 = 5.
    h = hist_of(l4=100, l5=60, l11=50, l12=114)
    assert setclip(h, snip_tails=False) == Clips(1, 5)


def test_setclip_snips_a_few_outliers_off_the_tails():
    h = hist_of(l0=2, l4=100, l12=120, l15=3)
    assert setclip(h, snip_tails=False) == Clips(0, 7)
    assert setclip(h, snip_tails=True) == Clips(1, 5)


def test_clips_closed_onto_one_interval_mean_a_uniform_window():
    assert uniform(setclip(hist_of(l8=200, l9=124)))
    assert not uniform(setclip(hist_of(l2=200, l9=124)))


def test_maxima_follow_the_thesis_rule_and_threshold():
    h = hist_of(l1=30, l2=30, l3=5, l8=19, l12=40, l15=25)
    # 2 (not 1: H(1) >= H(0) but H(1) > H(2) fails), 15 (H(16) = 0); 8 is under 20.25.
    assert find_maxima(h, 20.25) == (2, 12, 15)


def test_slice_bounds_and_the_merge_options():
    h = hist_of(l2=80, l7=80, l13=80)
    assert slice_regions(h, 18, 18, "all").bounds == (4.5, 10.0)
    assert slice_regions(h, 18, 18, "high").bounds == (10.0,)
    assert slice_regions(h, 18, 18, "low").bounds == (4.5,)
    assert slice_regions(hist_of(l5=300), 18, 18).bounds == ()


def test_improved_slice_keeps_a_small_region_spread_by_noise():
    # 45 samples over four levels: no level above 20.25, but the hill holds 45.
    h = hist_of(l2=12, l3=15, l4=11, l5=7, l12=200, l13=79)
    assert len(find_maxima(h, 20.25)) == 1
    assert find_maxima_by_mass(h, 20.25) == (3, 12)


def test_improved_slice_does_not_split_one_noisy_region():
    h = hist_of(l10=60, l11=55, l12=62, l3=147)
    assert find_maxima_by_mass(h, 20.25) == (3, 12)


def edge_labels() -> np.ndarray:
    lab = np.ones((18, 18), dtype=np.int8)
    lab[:8, :] = 0  # region 0 above row 8, region 1 below
    return lab


def test_follow_walks_the_dark_side_of_a_straight_boundary():
    got = list(boundaries(edge_labels(), 0, trace_lower=True))
    assert len(got) == 1
    b = got[0]
    assert b.region == 0 and b.wall == 1
    assert np.all(b.ys == 7) and list(b.xs) == list(range(18))


def test_follow_from_the_light_side_when_tracing_higher_regions():
    (b,) = list(boundaries(edge_labels(), 0, trace_lower=False))
    assert b.region == 1 and np.all(b.ys == 8)


def test_singular_point():
    lab = np.ones((18, 18), dtype=np.int8)
    lab[5, 0] = 0
    assert follow(lab, 0, 5, 6, 9) is Rejection.SINGULAR


def test_patch_on_the_perimeter_is_too_short():
    lab = np.ones((18, 18), dtype=np.int8)
    lab[5:8, 0:2] = 0
    assert list(boundaries(lab, 0, trace_lower=True)) == [Rejection.SHORT]


def test_loop_back_to_the_first_point():
    lab = np.ones((18, 18), dtype=np.int8)
    lab[5:12, 3:10] = 0
    lab[8, 0:3] = 0  # a one-sample neck from the perimeter to the blob
    assert Rejection.LOOP in list(boundaries(lab, 0, trace_lower=True))


def test_prune_cuts_branches_and_local_loops():
    a, b, c, d, e = (0, 0), (1, 0), (2, 0), (2, 1), (3, 1)
    assert prune([a, b, c, b, d]) == [a, b, d]
    assert prune([a, b, c, d, b, e]) == [a, b, e]


def test_startcorner_is_clockwise_of_where_the_first_side_leaves():
    assert startcorner(None, 18, 18) == 0
    assert startcorner((1.0, 0.0), 18, 18) == 2    # right edge -> bottom-right
    assert startcorner((0.0, -1.0), 18, 18) == 3   # top edge -> top-right
    assert startcorner((-1.0, 0.0), 18, 18) == 0   # left edge -> top-left
    assert startcorner((0.0, 1.0), 18, 18) == 1    # bottom edge -> bottom-left


def test_cornfit_line():
    xs = np.arange(18.0)
    fit = cornfit(xs, np.full(18, 7.0), 18, 18)
    assert isinstance(fit, Fit) and fit.is_line
    assert fit.vertex == pytest.approx((8.5, 7.0))


def test_cornfit_corner_vertex():
    xs = np.r_[np.arange(0.0, 9.0), np.full(9, 9.0)]
    ys = np.r_[np.full(9, 9.0), np.arange(9.0, 0.0, -1.0)]
    fit = cornfit(xs, ys, 18, 18)
    assert isinstance(fit, Fit) and not fit.is_line
    assert fit.vertex == pytest.approx((9.0, 9.0), abs=0.05)
    assert fit.dir_a == pytest.approx((-1.0, 0.0), abs=1e-6)
    assert fit.dir_b == pytest.approx((0.0, -1.0), abs=1e-6)


def test_cornfit_rejects_a_vertex_outside_the_window():
    # Two nearly parallel pieces that meet far to the right (fig. 19).
    xs = np.r_[np.arange(0.0, 9.0), np.arange(9.0, 18.0)]
    ys = np.r_[2.0 + 0.05 * np.arange(0.0, 9.0), 12.0 - 0.05 * np.arange(9.0, 18.0)]
    assert cornfit(xs, ys, 18, 18) is FitRejection.OUTSIDE


def test_cornfit_rejects_a_boundary_with_two_corners():
    xs = np.r_[np.arange(0.0, 10.0), np.full(6, 10.0), np.arange(9.0, -1.0, -1.0)]
    ys = np.r_[np.full(10, 5.0), np.arange(6.0, 12.0), np.full(10, 12.0)]
    assert cornfit(xs, ys, 18, 18) is FitRejection.FIT


def test_relint_orders_the_sides_and_knows_the_inside():
    # Walked in from the left along y = 9, out upwards along x = 9: a left turn (as seen),
    # so the traced region is the inside and side a is the first side.
    fit = Fit(False, (9.0, 9.0), (-1.0, 0.0), (0.0, -1.0), 0.1, (4, 9), (9, 4), 9)
    sides, inside = relint(fit, region_lighter=True)
    assert sides == ((-1.0, 0.0), (0.0, -1.0)) and inside == "light"
    assert sides[0][0] * sides[1][1] - sides[0][1] * sides[1][0] > 0


@pytest.mark.parametrize("match,sides,expect", [
    ("both", ((1, 0), (0, 1)), (True, 0, False)),
    ("both", ((0, 1), (1, 0)), (False, -1, False)),
    ("both", ((-1, 0), (0, -1)), (False, 1, True)),
    ("first", ((0, 1), (1, 0)), (True, 2, False)),
    ("second", ((0, 1), (1, 0)), (True, 1, False)),
    ("either", ((0, -1), (0, 1)), (True, 2, False)),
], ids=["both", "swapped", "contra", "first", "second", "either"])
def test_colt_match_codes(match, sides, expect):
    assert colt(sides, ((1.0, 0.0), (0.0, 1.0)), 0.01, match) == expect


def clean_edge(angle: float):
    """An 18 x 18 window, 4-bit, of a straight edge through (8.3, 8.6): levels 12 on
    the side the normal (-dy, dx) points to, 4 on the other."""
    d = unit(angle)
    volts = half_plane((18, 18), (8.3, 8.6), d, 12.5 / 16, 4.5 / 16)
    return np.floor(volts * 16).astype(np.uint8), d


@pytest.mark.parametrize("angle", [0.05, 0.5, 0.785, 1.2, 1.55, 2.4])
def test_subpixel_edge_positions_of_a_clean_edge_lie_on_it(angle):
    values, d = clean_edge(angle)
    start = (8.3 + 0.25 * -d[1], 8.6 + 0.25 * d[0], d[0], d[1])  # off, as CORNFIT's
    ((xs, ys),) = edge_samples(EdgeImage(values), [(start, 1.0, None, None)], None,
                               (12.0, 4.0), 0.2)
    assert len(xs) >= 12
    off = (xs - 8.3) * -d[1] + (ys - 8.6) * d[0]
    # Each sample is off by less than one 4-bit step (1/8 of the contrast here).
    assert np.max(np.abs(off)) < 0.14 and np.median(np.abs(off)) < 0.06


def test_edge_lines_are_the_fits_through_the_edge_samples():
    values, d = clean_edge(0.6)
    other = unit(0.6 + 2.0)
    specs = [((8.3, 8.6, d[0], d[1]), 1.0, d, other),
             ((8.3, 8.6, other[0], other[1]), -1.0, other, d)]
    img = EdgeImage(values)
    samples = edge_samples(img, specs, (8.3, 8.6), (12.0, 4.0), 0.2)
    lines = edge_lines(img, specs, (8.3, 8.6), (12.0, 4.0), 0.2)
    for (xs, ys), (line, sse, n) in zip(samples, lines, strict=True):
        (cx, cy, dx, dy), want_sse = tls_fit(xs, ys)
        assert n == len(xs) and sse == pytest.approx(want_sse, abs=1e-9)
        assert (line[0], line[1]) == pytest.approx((cx, cy), abs=1e-9)
        assert abs(line[2] * dy - line[3] * dx) < 1e-9
