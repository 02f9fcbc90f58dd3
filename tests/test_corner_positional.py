"""The corner-finder's positional constructors build the same frozen results as the
dataclasses' own, and refuse the classes they cannot build safely."""

import dataclasses

import pytest

from planexec.hw.window import Clips, Window
from planexec.perception.corner.cornfit import Fit
from planexec.perception.corner.findimag import WindowTrace
from planexec.perception.corner.positional import positional
from planexec.perception.corner.types import Feature, FindFailure, FindResult


def test_the_same_object_equal_hashable_and_still_frozen():
    args = (False, (3.25, 4.5), (1.0, 0.0), (0.0, 1.0), 0.04, (2.0, 4.5), (3.25, 6.0), 17,
            True)
    built, ref = positional(Fit)(*args), Fit(*args)
    assert built == ref and hash(built) == hash(ref) and repr(built) == repr(ref)
    with pytest.raises(dataclasses.FrozenInstanceError):
        built.residual = 0.0  # type: ignore[misc]


def test_trailing_defaults_are_the_dataclass_defaults():
    feat = Feature((1.0, 2.0), ((1.0, 0.0), (0.0, 1.0)), False, "light")
    got = positional(FindResult)(True, (feat,), None, 2, (Window(5, 5),))
    assert got == FindResult(True, (feat,), None, 2, (Window(5, 5),))
    assert got.filter == "clear" and got.detail == "" and got.traces == ()
    failed = positional(FindResult)(False, (), FindFailure.ONE_PEAK, 1)
    assert failed.failure is FindFailure.ONE_PEAK and not failed.saturated


@pytest.mark.parametrize("cls", [Clips, WindowTrace, int],
                         ids=["checks-in-post-init", "not-frozen", "not-a-dataclass"])
def test_refuses_what_it_cannot_build_safely(cls):
    with pytest.raises(TypeError):
        positional(cls)
