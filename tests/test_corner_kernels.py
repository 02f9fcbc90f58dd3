"""The corner-finder's compiled kernels (planexec[fast]) give the numpy reference's
features, and a missing numba is said in one line, not a traceback."""

import logging
import math

import numpy as np
import pytest

from planexec.errors import InputError
from planexec.perception import ArrayImage, FeatureQuery, Window, find_feature
from planexec.perception.corner import compiled
from planexec.perception.synthetic import random_corner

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
