"""Saturated video in a bright light (docs/envelope.md, "Findings"): noticed in the
window reads, and coped with as the camera operator would, through a filter."""

from __future__ import annotations

import numpy as np

from planexec.hw.window import Clips, digitise
from planexec.perception.corner.histogram import SATURATION_PROBE, histo, saturated, top_heavy


def _read(volts: float, clips: Clips, n: int = 18, seed: int = 0) -> np.ndarray:
    """An n x n window of one face at ``volts``, through the 1 V limiter, with the
    camera's 1/60 V of noise."""
    rng = np.random.default_rng(seed)
    clean = np.full((n, n), min(volts, 1.0))
    return digitise(clean + rng.standard_normal(clean.shape) / 60.0, clips)


def _looks_saturated(volts: float, seed: int) -> bool:
    """FINDIMAG's test: a top-heavy open read, then the probe through the top 1/8 V."""
    if not top_heavy(histo(_read(volts, Clips.open(), seed=seed)), 18, 18):
        return False
    return saturated(histo(_read(volts, SATURATION_PROBE, seed=seed + 100)), 18, 18)


def test_a_face_at_the_limiter_reads_saturated_and_one_just_under_it_does_not():
    for seed in range(10):
        assert _looks_saturated(0.95 * 1.17, seed)      # the top face in a bright light
        assert _looks_saturated(1.0, seed)
        # the default light's top face fills the open read's top level too, but is not
        # top-heavy; a face at 0.96 V is, but the probe shows it under the limiter
        assert not top_heavy(histo(_read(0.95, Clips.open(), seed=seed)), 18, 18)
        assert not _looks_saturated(0.96, seed)
        assert not _looks_saturated(0.60, seed)


def test_a_held_cube_in_a_bright_light_is_seen_through_a_filter_and_stacked():
    # light family seed 15 (lighting 1.17): the held cube's top face (0.95 V x 1.17) and
    # its light face (0.82 V x 1.17) both read at the top level, merged; its corners were
    # never found (PLACE_ERROR failed 3 times) and the run failed knowingly, A 0.85 in off
    # along the line of sight: (c). Now the windows read saturated are read again
    # through the green filter, the corners show, and A stands on B: (a)
    from planexec.exec import MemorySink
    from planexec.session import run_trial

    sink = MemorySink()
    trial = run_trial("stack", family="light", seed=15, sinks=[sink])
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
    assert max(abs(e) for e in trial.data["truth"]["final_error_in"]) < 0.1
    looks = [r for r in sink.records if r.get("what") == "saturated window"]
    assert looks and all(r["filter"] == "green" for r in looks)
    assert any(r["found_filtered"] and not r["found_clear"] for r in looks)
