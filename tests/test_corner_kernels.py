"""The corner-finder's compiled kernels (planexec[fast]) give the numpy reference's
features, block by block and for whole searches, and a missing numba is said in one
line, not a traceback."""

import logging
import math

import numpy as np
import pytest

from planexec.errors import InputError
from planexec.perception import ArrayImage, FeatureQuery, Window, find_feature
from planexec.perception.corner import compiled
from planexec.perception.corner.boundary import Rejection, boundaries
from planexec.perception.corner.histogram import histo, setclip, slice_regions, top_heavy
from planexec.perception.synthetic import half_plane, random_corner, unit, wedge

NOISE = 1.0 / 60.0


@pytest.fixture
def restore_path():
    yield
    compiled.reset()


def features(cases, path, method="improved"):
    compiled.use(path)
    out = []
    for k, c in enumerate(cases):
        got = find_feature(ArrayImage(c.volts, NOISE, k), Window(*c.window_centre),
                           FeatureQuery(method=method))
        out.append(got.feature)
    return out


@pytest.mark.parametrize(("contrast", "method"),
                         [(0.5, "improved"), (0.2, "improved"), (0.5, "faithful")])
def test_compiled_and_numpy_paths_find_the_same_features(contrast, method, restore_path):
    pytest.importorskip("numba")
    rng = np.random.default_rng(17)
    cases = [random_corner(rng, contrast) for _ in range(150)]
    ref, fast = features(cases, "numpy", method), features(cases, "numba", method)
    found = 0
    for a, b in zip(ref, fast, strict=True):
        assert (a is None) == (b is None)
        if a is None:
            continue
        found += 1
        assert a.is_line == b.is_line
        assert math.dist(a.vertex, b.vertex) <= 0.01
        for (ax, ay), (bx, by) in zip(a.sides, b.sides, strict=True):
            assert abs(ax - bx) <= 1e-3 and abs(ay - by) <= 1e-3
    assert found >= 140


def test_asking_for_numba_when_it_is_missing_says_so(monkeypatch, caplog, restore_path):
    monkeypatch.setattr(compiled, "numba_available", lambda: False)
    with pytest.raises(InputError, match=r"planexec\[fast\]"):
        compiled.use("numba")
    monkeypatch.setenv(compiled.ENV, "numba")
    compiled.reset()
    with caplog.at_level(logging.WARNING, logger=compiled.__name__):
        assert compiled.path() == "numpy"
    assert len(caplog.records) == 1 and "planexec[fast]" in caplog.records[0].getMessage()


def test_numpy_path_is_the_default_and_numba_runs_when_asked(monkeypatch, restore_path):
    monkeypatch.delenv(compiled.ENV, raising=False)
    compiled.reset()
    assert compiled.path() == "numpy"  # numba's ~1 s load is paid only when asked for
    with pytest.raises(InputError, match="not one of"):
        compiled.use("cuda")
    if compiled.numba_available():
        monkeypatch.setenv(compiled.ENV, "numba")
        compiled.reset()
        assert compiled.path() == "numba"


def _windows(rng, n):
    """Corners (flat and sharp ones too), straight edges, three-level windows (a wedge
    over an edge: SLICE finds three regions, CORNFIT takes the sides' levels from
    beyond a middle strip) and corners off the window's centre (RECENTER moves)."""
    out = []
    for k in range(n):
        kind = k % 4
        if kind == 0:
            c = random_corner(rng, float(rng.choice([0.5, 0.2])), angles=(20.0, 178.0))
            out.append((c.volts, c.window_centre, c))
        elif kind == 1:
            p = (17.5 + rng.uniform(-3, 3), 17.5 + rng.uniform(-3, 3))
            out.append((half_plane((36, 36), p, unit(rng.uniform(0, 2 * math.pi)), 0.7, 0.3),
                        (17.5, 17.5), None))
        elif kind == 2:
            v = half_plane((36, 36), (17.5, 17.5 + rng.uniform(-4, 4)),
                           unit(rng.uniform(0, 2 * math.pi)), 0.6, 0.2)
            a0 = rng.uniform(0, 2 * math.pi)
            w = wedge((36, 36), (17.5 + rng.uniform(-2, 2), 17.5), unit(a0),
                      unit(a0 + rng.uniform(0.8, 2.5)), 1.0, 0.0)
            out.append((np.where(w > 0.5, 0.9 * w + (1 - w) * v, v),
                        (17.5 + rng.uniform(-2, 2), 17.5 + rng.uniform(-2, 2)), None))
        else:
            c = random_corner(rng, 0.4)
            out.append((c.volts, (c.window_centre[0] + rng.uniform(-5, 5),
                                  c.window_centre[1] + rng.uniform(-5, 5)), c))
    return out


def _queries(case):
    qs = [FeatureQuery(), FeatureQuery(kind="line"), FeatureQuery(bounds="high"),
          FeatureQuery(bounds="low"), FeatureQuery(search=1), FeatureQuery(search=-2),
          FeatureQuery(inside="dark"), FeatureQuery(method="faithful")]
    if case is not None:
        qs.append(FeatureQuery(form=case.sides, tolerance=0.01, inside=case.inside, search=1))
    return qs


def _results(windows, path):
    compiled.use(path)
    return [find_feature(ArrayImage(v, NOISE, 31 * k + j), Window(*wc), q)
            for k, (v, wc, case) in enumerate(windows) for j, q in enumerate(_queries(case))]


def test_both_paths_answer_every_kind_of_window_and_query_alike(restore_path):
    pytest.importorskip("numba")
    windows = _windows(np.random.default_rng(5), 48)
    ref, fast = _results(windows, "numpy"), _results(windows, "numba")
    three_regions = 0
    for a, b in zip(ref, fast, strict=True):
        assert (a.found, a.failure, a.windows_read, len(a.features)) == (
            b.found, b.failure, b.windows_read, len(b.features))
        three_regions += any(len(t.bounds) >= 2 for t in a.traces)
        for f, g in zip(a.features, b.features, strict=True):
            assert (f.is_line, f.inside, f.match, f.contra) == (
                g.is_line, g.inside, g.match, g.contra)
            assert math.dist(f.vertex, g.vertex) <= 0.01
        for t, u in zip(a.traces, b.traces, strict=True):
            # (A recentred window is centred on the vertex: within the vertices' 0.01 px.)
            assert (t.window.origin, t.clips, t.maxima, t.bounds, t.outcome) == (
                u.window.origin, u.clips, u.maxima, u.bounds, u.outcome)
            assert math.dist((t.window.x, t.window.y), (u.window.x, u.window.y)) <= 0.01
            assert [(bd.xs.tolist(), bd.ys.tolist(), bd.region, bd.wall)
                    for bd in t.boundaries] == [(bd.xs.tolist(), bd.ys.tolist(), bd.region,
                                                 bd.wall) for bd in u.boundaries]
    assert sum(r.found for r in ref) >= len(ref) // 2
    assert three_regions >= 10  # side_levels' middle-strip case is exercised


def _intensities(rng, n):
    """Window reads of two to four levels in patches, some uniform, some top-heavy."""
    out = []
    for k in range(n):
        levels = rng.choice(16, size=1 + k % 4, replace=False)
        if k % 7 == 0:
            levels = np.array([15, 14, 3])[: 1 + k % 3]
        cells = rng.integers(len(levels), size=(4, 4)).repeat(5, axis=0).repeat(5, axis=1)
        img = levels[cells[:18, :18]].astype(np.int64) + rng.integers(-1, 2, size=(18, 18))
        out.append(np.clip(img, 0, 15).astype(np.uint8))
    return out


def test_compiled_setclip_slice_and_boundary_walk_are_the_numpy_blocks(restore_path):
    pytest.importorskip("numba")
    from planexec.perception.corner import fastpass
    compiled.use("numba")
    fast = compiled.kernels()
    walked = 0
    for img in _intensities(np.random.default_rng(3), 120):
        h = histo(img)
        for snip in (True, False):
            assert fastpass.setclip_pass(fast, img, snip) == (setclip(h, snip),
                                                              top_heavy(h, 18, 18))
        for bounds in ("all", "high", "low"):
            sl = slice_regions(h, 18, 18, bounds, by_mass=True)
            for corner in range(4):
                got, pairs = fastpass.improved_pass(fast, img, bounds, corner, bounds != "high")
                assert got == sl
                if not sl.bounds:
                    continue
                compiled.use("numpy")
                ref = list(boundaries(sl.labels(img), corner, bounds != "high"))
                compiled.use("numba")
                assert len(pairs) == len(ref)
                for (b, _), r in zip(pairs, ref, strict=True):
                    if isinstance(r, Rejection):
                        assert b is r
                        continue
                    walked += 1
                    assert (b.xs.tolist(), b.ys.tolist(), b.region, b.wall) == (
                        r.xs.tolist(), r.ys.tolist(), r.region, r.wall)
    assert walked >= 200
