"""find_feature end to end on synthetic windows: every EYEFLG reason from a window made
to cause it, features of known geometry found, form matching and the search (fig. 23),
the hand-mark's lower right corner from anywhere on the mark (6.3.1 e)."""

import math
import subprocess
import sys

import numpy as np
import pytest

from planexec.errors import FeatureNotFound, WindowReadError
from planexec.perception import (
    ArrayImage,
    Clips,
    FeatureQuery,
    FindFailure,
    Window,
    find_feature,
)
from planexec.perception.synthetic import half_plane, polygon, unit, wedge

SHAPE = (64, 64)
C = (31.5, 31.5)  # the centre of an 18 x 18 window at Window(32, 32)
W = Window(32, 32)


FIRST = unit(0.3)
OPENING = math.radians(100)


def corner_image(vertex=C, first=FIRST, opening=OPENING, inside=0.75,
                 outside=0.25, noise=1 / 60, seed=0):
    second = unit(math.atan2(first[1], first[0]) + opening)
    return ArrayImage(wedge(SHAPE, vertex, first, second, inside, outside), noise, seed), second


class Refusing:
    """An image source whose window reads always fail, like a camera refusing."""

    frame_shape = SHAPE

    def read_window(self, window: Window, clips: Clips) -> np.ndarray:
        raise WindowReadError("refused")


def flat(v=0.5):
    return ArrayImage(np.full(SHAPE, v))


def patch_image():
    v = np.full(SHAPE, 0.8)
    v[30:33, 30:33] = 0.2
    return ArrayImage(v, 1 / 60, 1)


def island_image():
    v = np.full(SHAPE, 0.8)
    v[28:36, 28:36] = 0.2  # inside the window, touching no part of its perimeter
    return ArrayImage(v, 1 / 60, 1)


def bar_image():
    v = np.full(SHAPE, 0.8)
    v[28:36, :34] = 0.2  # a bar ending inside the window: a boundary with two corners
    return ArrayImage(v, 1 / 60, 1)


def jog_image():
    # Two nearly parallel edge pieces joined by a jog: their lines meet far outside.
    y, x = np.mgrid[0:64, 0:64].astype(float)
    edge = np.where(x < 32, 27.0 + 0.05 * (x - 23), 31.0 - 0.05 * (x - 23))
    return ArrayImage(np.where(y < edge, 0.2, 0.8))


def line_image():
    return ArrayImage(half_plane(SHAPE, C, unit(0.4), 0.75, 0.25), 1 / 60, 2)


FAILURES = [
    ("off-frame", lambda: flat(), Window(3, 32), FeatureQuery(), FindFailure.ILLEGAL_PARAMETERS),
    ("tiny", lambda: flat(), Window(32, 32, 4, 4), FeatureQuery(),
     FindFailure.ILLEGAL_PARAMETERS),
    ("refused", lambda: Refusing(), W, FeatureQuery(), FindFailure.WINDOW_READ),
    ("uniform", lambda: flat(), W, FeatureQuery(), FindFailure.UNIFORM),
    ("one-peak", patch_image, W, FeatureQuery(), FindFailure.ONE_PEAK),
    ("island", island_image, W, FeatureQuery(), FindFailure.NO_BOUNDARY),
    ("two-corners", bar_image, W, FeatureQuery(method="faithful"), FindFailure.FIT_REJECTED),
    ("jog", jog_image, W, FeatureQuery(method="faithful", search=-1),
     FindFailure.VERTEX_OUTSIDE),
    ("line-not-corner", line_image, W, FeatureQuery(kind="corner"), FindFailure.WRONG_KIND),
    ("light-not-dark", lambda: corner_image()[0], W, FeatureQuery(inside="dark"),
     FindFailure.INTENSITY_MISMATCH),
    ("wrong-form", lambda: corner_image()[0], W,
     FeatureQuery(form=(unit(2.0), unit(3.5)), tolerance=0.02), FindFailure.NO_FORM_MATCH),
    ("nothing-in-search", lambda: flat(), W, FeatureQuery(search=1),
     FindFailure.SEARCH_EXHAUSTED),
]


@pytest.mark.parametrize("make,window,query,reason", [f[1:] for f in FAILURES],
                         ids=[f[0] for f in FAILURES])
def test_each_failure_reason_from_a_window_built_for_it(make, window, query, reason):
    got = find_feature(make(), window, query)
    assert not got.found and got.features == ()
    assert got.failure is reason
    with pytest.raises(FeatureNotFound) as exc:
        got.raise_for_failure()
    assert exc.value.details["reason"] == reason.value


def test_a_uniform_window_costs_one_read_and_a_search_nine_windows():
    assert find_feature(flat(), W).windows_read == 1
    assert find_feature(flat(), W, FeatureQuery(search=1)).windows_read == 9


CORNERS = [(first, opening, inside, offset)
           for first, opening, inside, offset in [
               (0.3, 100, "light", (0.0, 0.0)), (2.0, 60, "dark", (1.2, -0.7)),
               (4.0, 150, "light", (-1.0, 1.0)), (5.5, 90, "dark", (0.4, 1.3)),
               (1.1, 75, "light", (-1.4, -0.2))]]


# The faithful fit runs through pixels of the traced region, half a pixel inside the
# edge: its vertex is off by up to 0.5 / sin(angle / 2), 1 px for 60 degrees.
@pytest.mark.parametrize("method,tol_px,tol_deg", [("improved", 0.25, 3), ("faithful", 1.5, 8)])
@pytest.mark.parametrize("first,opening,inside,offset", CORNERS,
                         ids=[f"{c[1]}deg-{c[2]}" for c in CORNERS])
def test_corners_of_known_geometry(method, tol_px, tol_deg, first, opening, inside, offset):
    v = (C[0] + offset[0], C[1] + offset[1])
    lit, dim = (0.75, 0.25) if inside == "light" else (0.25, 0.75)
    img, second = corner_image(v, unit(first), math.radians(opening), lit, dim, seed=11)
    got = find_feature(img, W, FeatureQuery(method=method))
    assert got.found, got.failure
    f = got.feature
    assert not f.is_line and f.inside == inside
    assert math.dist(f.vertex, v) < tol_px
    (a, b) = f.sides
    assert a[0] * b[1] - a[1] * b[0] > 0  # first side counter-clockwise from the inside
    assert math.degrees(math.acos(a[0] * math.cos(first) + a[1] * math.sin(first))) < tol_deg
    assert math.degrees(math.acos(b[0] * second[0] + b[1] * second[1])) < tol_deg


@pytest.mark.parametrize("angle", [0.1, 0.8, 1.5, 2.6])
def test_lines_of_known_geometry(angle):
    d = unit(angle)
    img = ArrayImage(half_plane(SHAPE, C, d, 0.7, 0.3), 1 / 60, 4)
    got = find_feature(img, W, FeatureQuery(kind="line", inside="light"))
    assert got.found, got.failure
    f = got.feature
    assert f.is_line and f.inside == "light"
    normal = (-d[1], d[0])
    off = (f.vertex[0] - C[0]) * normal[0] + (f.vertex[1] - C[1]) * normal[1]
    assert abs(off) < 0.1
    assert f.sides[0] == pytest.approx(d, abs=0.03)  # light side clockwise of sides[0]


LINE_SLOPES = [0.0, 0.05, 0.1, 0.2, 0.5, 1.0, 3.0, 10.0, math.inf]


def line_windows(slope: float, noise: float):
    """100 straight edges of the given slope (dy/dx, either way round), at offsets of
    up to 4 px from windows placed anywhere within a pixel, contrast 0.5 or 0.2."""
    rng = np.random.default_rng(int(1000 * min(slope, 99.0)) + int(noise > 0))
    for k in range(100):
        angle = math.atan(slope) + (math.pi if k % 2 else 0.0)
        d = unit(angle)
        centre = (24 + rng.uniform(-0.5, 0.5), 24 + rng.uniform(-0.5, 0.5))
        off = -4.0 + 8.0 * (k // 10) / 9.0
        point = (centre[0] - off * d[1], centre[1] + off * d[0])
        contrast = 0.5 if k % 4 < 2 else 0.2
        mid = rng.uniform(0.4, 0.6)
        volts = half_plane((48, 48), point, d, mid + contrast / 2, mid - contrast / 2, n=4)
        yield ArrayImage(volts, noise, k), Window(*centre), point, d


# A line has no vertex: a straight edge must not be split into a corner whose vertex
# lies outside the window (fig. 19) or into a flat corner (3.2.2, line first).
@pytest.mark.parametrize("noise", [0.0, 1 / 60], ids=["clean", "noisy"])
@pytest.mark.parametrize("slope", LINE_SLOPES)
def test_line_queries_find_straight_edges_of_any_slope_and_offset(slope, noise):
    found = 0
    for img, win, point, d in line_windows(slope, noise):
        got = find_feature(img, win, FeatureQuery(kind="line"))
        if not got.found:
            continue
        found += 1
        f = got.feature
        normal = (-d[1], d[0])
        off = (f.vertex[0] - point[0]) * normal[0] + (f.vertex[1] - point[1]) * normal[1]
        assert f.is_line and abs(off) < 0.25  # 4-bit steps on axis-aligned edges: 0.17
        assert abs(f.sides[0][0] * d[1] - f.sides[0][1] * d[0]) < math.sin(math.radians(2))
        last = got.windows[-1]
        assert abs(f.vertex[0] - last.x) <= last.width / 2 and abs(
            f.vertex[1] - last.y) <= last.height / 2  # the midpoint, within the window
    assert found >= 99


@pytest.mark.parametrize("opening", [60, 120, 150])
def test_corners_up_to_150_degrees_are_not_taken_for_lines(opening):
    rng = np.random.default_rng(opening)
    corners = 0
    for k in range(40):
        v = (C[0] + rng.uniform(-1.5, 1.5), C[1] + rng.uniform(-1.5, 1.5))
        img, _ = corner_image(v, unit(rng.uniform(0, 2 * math.pi)), math.radians(opening),
                              seed=k)
        got = find_feature(img, W, FeatureQuery(kind="corner"))
        corners += got.found and math.dist(got.feature.vertex, v) < 1.0
    assert corners == 40


def test_improved_fit_is_several_times_better_than_the_faithful_one():
    errs = {"faithful": [], "improved": []}
    rng = np.random.default_rng(3)
    for k in range(12):
        v = (C[0] + rng.uniform(-1, 1), C[1] + rng.uniform(-1, 1))
        first = rng.uniform(0, 2 * math.pi)
        for method in errs:
            img, _ = corner_image(v, unit(first), math.radians(rng.uniform(70, 140)), seed=k)
            errs[method].append(math.dist(find_feature(img, W, FeatureQuery(
                method=method)).feature.vertex, v))
    assert np.median(errs["improved"]) * 3 < np.median(errs["faithful"])


def quadrilateral():
    # A light convex quadrilateral; corner P (wrong) at upper left, Q (wanted) at upper right.
    pts = [(20.3, 20.4), (70.2, 24.6), (66.4, 60.1), (24.7, 56.3)]
    return ArrayImage(polygon((90, 90), pts, 0.8, 0.2), 1 / 60, 9), pts


def test_wrong_corner_rejected_by_form_then_search_finds_the_right_one():
    img, pts = quadrilateral()
    p, q, r = pts[0], pts[1], pts[2]
    # The form of Q: from Q along QR then along QP (first side counter-clockwise from inside).
    qr = (r[0] - q[0], r[1] - q[1])
    qp = (p[0] - q[0], p[1] - q[1])
    query = FeatureQuery(inside="light", form=(qr, qp), tolerance=0.02)
    if qr[0] * qp[1] - qr[1] * qp[0] < 0:
        query = FeatureQuery(inside="light", form=(qp, qr), tolerance=0.02)
    at_p = Window(p[0] + 1, p[1] + 1)
    assert find_feature(img, at_p, query).failure is FindFailure.NO_FORM_MATCH
    got = find_feature(img, at_p, query.model_copy(update={"search": 6}))
    assert got.found, got.detail
    assert math.dist(got.feature.vertex, q) < 0.3
    assert got.feature.match == 0
    assert any(t.outcome == "contra-match" for t in got.traces)  # P contra-matched first


def three_faces(vertex, noise_seed, left=0.66, right=0.50, top=0.77):
    """A held cube's near top vertex as the camera sees it in a bright light: the light
    top face above two edges, the side faces below of two shades meeting at the vertical
    edge under the vertex (envelope family STACK seed 60's shades)."""
    a, b = unit(math.atan2(-0.62, -0.78)), unit(math.atan2(-0.27, 0.96))
    t = wedge(SHAPE, vertex, a, b, 1.0, 0.0)
    s = wedge(SHAPE, vertex, (0.0, 1.0), a, 1.0, 0.0)
    return ArrayImage(right * (1 - t - s) + left * s + top * t, 1 / 60, noise_seed)


@pytest.mark.parametrize("path", ["numpy", "numba"])
def test_a_top_vertex_over_two_side_faces_of_different_shades(path):
    """BKGR high merges the two side faces into one wall: each of the top face's edges is
    read between its own face's levels, so the vertex is found where it is (with one pair
    for both, 2-3 raster units into the top face: the held cube's corner of
    docs/envelope.md item 22)."""
    if path == "numba":
        pytest.importorskip("numba")
    from planexec.perception.corner import compiled

    compiled.use(path)
    try:
        errors = []
        for seed in range(12):
            v = (C[0] + 0.37 * (seed % 3 - 1), C[1] + 0.29 * (seed % 4 - 1.5))
            got = find_feature(three_faces(v, seed), W, FeatureQuery(kind="corner",
                                                                     inside="light"))
            assert got.feature is not None
            errors.append(math.dist(got.feature.vertex, v))
    finally:
        compiled.reset()
    assert max(errors) < 0.6
    assert float(np.median(errors)) < 0.3


def test_foline_follows_a_line_to_the_corner():
    # A light square's corner 27 px from where the window first sees its top edge.
    img = ArrayImage(polygon((100, 100), [(10.2, 30.4), (62.3, 30.4), (62.3, 90), (10.2, 90)],
                             0.8, 0.2), 1 / 60, 6)
    start = Window(35, 30)
    assert find_feature(img, start).failure is FindFailure.WRONG_KIND
    got = find_feature(img, start, FeatureQuery(search=3))
    assert got.found, got.detail
    assert math.dist(got.feature.vertex, (62.3, 30.4)) < 0.3
    assert any(t.outcome.startswith("line found") for t in got.traces)


MARK = [(40.3, 50.2), (80.1, 50.2), (80.1, 74.6), (40.3, 74.6)]
LOWER_RIGHT = (80.1, 74.6)


@pytest.mark.parametrize("start", [(60, 62), (42, 52), (42, 73), (79, 51), (60, 51),
                                   (60, 74), (41, 62), (79, 62), (79, 73)],
                         ids=["middle", "upper-left", "lower-left", "upper-right", "top",
                              "bottom", "left", "right", "the-corner"])
def test_hand_mark_lower_right_corner_from_any_part_of_the_mark(start):
    img = ArrayImage(polygon((130, 130), MARK, 0.15, 0.8), 1 / 60, 3)
    query = FeatureQuery(inside="dark", form=((-1, 0), (0, -1)), tolerance=0.05, search=4)
    got = find_feature(img, Window(*start), query)
    assert got.found, got.detail
    assert math.dist(got.feature.vertex, LOWER_RIGHT) < 0.3


def test_several_features_wanted_in_one_window():
    # A light bar crossing the window: two parallel lines, both wanted (SEARCH = -2).
    v = np.full(SHAPE, 0.2)
    v[:, 28:36] = 0.8
    got = find_feature(ArrayImage(v, 1 / 60, 5), W, FeatureQuery(kind="line", search=-2))
    assert got.found and len(got.features) == 2
    assert sorted(f.vertex[0] for f in got.features) == pytest.approx([27.5, 35.5], abs=0.1)


def test_same_seed_same_answer():
    a = find_feature(corner_image(seed=7)[0], W)
    b = find_feature(corner_image(seed=7)[0], W)
    assert a.feature == b.feature


def test_importing_the_package_does_not_import_opencv():
    code = "import sys, planexec.perception; print('cv2' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"


def test_debug_picture_shows_every_window_analysed(tmp_path):
    import cv2

    from planexec.perception.debug import write_debug_png

    got = find_feature(corner_image(vertex=(34.0, 33.5))[0], W)
    path = write_debug_png(got, tmp_path / "corner.png", scale=10)
    pic = cv2.imread(str(path))
    assert pic is not None
    assert pic.shape[1] >= len(got.windows) * 18 * 10
