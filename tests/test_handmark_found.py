"""The hand-mark found where the envelope puts the hand (docs/tuning.md, "The hand-mark
not found"): each case on a drawn scene of the tune range where FIND_HAND found
nothing even 1 in higher (LOOK_HIGHER) and the run quit (c)."""

from __future__ import annotations

from typing import Any

from planexec.exec import MemorySink
from planexec.session import run_trial


def trial_and_records(plan: str, family: str, seed: int) -> tuple[Any, list[dict[str, Any]]]:
    """The judged trial of ``plan`` on ``family``'s scene ``seed`` and its trace records."""
    sink = MemorySink()
    trial = run_trial(plan, family=family, seed=seed, sinks=[sink])
    return trial, sink.records


def failed_looks(records: list[dict[str, Any]], step: str) -> list[str]:
    """The steps under ``step`` whose FIND_HAND failed."""
    return [r["step"] for r in records if r.get("kind") == "failure"
            and r.get("stack", [])[-1:] == ["FIND_HAND"] and step in r["step"]]


def test_a_place_where_the_grasp_yaw_turns_the_mark_away_is_looked_at_facing_it():
    # placement family seed 113: A grasped at (-8.6, -10.2) in with its fingers parallel
    # to its MVVF there, carried to (3.5, -7.5) in with that yaw: there the facing
    # finger's mark was 68 deg from the camera's direction and seen from 45 deg above, so
    # narrow that no corner of it was found, nor 1 in higher. Turned over the place so
    # the fingers are parallel to the cube's MVVF there (by 90 deg), the mark is found
    trial, records = trial_and_records("place", "placement", 113)
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
    found = [r["step"] for r in records if r.get("kind") == "find_hand"]
    assert "PLACE/corrections/LOOK_FACING/look" in found, found
    assert not failed_looks(records, "LOOK_FACING")


def test_rule_iii_finds_the_mark_over_a_cube_near_the_camera():
    # placement family seed 1551: B 17.5 in from the camera at (4.7, -14.0) in. Over it
    # (rule III, FIND_CORRECTIONS, the hand 4 in up) the mark's corners were 48 raster
    # units off their uncorrected prediction: the arm's coordination error, in inches,
    # spans twice the raster units it does 35 in away, and the fixed search (4, 45
    # raster units each way) did not hold it, nor 1 in higher. The search is now sized
    # to the largest coordination error and drift at the mark's range
    trial, records = trial_and_records("grasp", "placement", 1551)
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
    assert not failed_looks(records, "FIND_CORRECTIONS")
    first = next(r for r in records if r.get("kind") == "find_hand")
    assert abs(first["error"][0]) > 45, first["error"]  # the case: beyond the old search
