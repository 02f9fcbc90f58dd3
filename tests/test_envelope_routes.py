"""STACK's recovery routes given to the other tasks where the same failure happens
(docs/envelope.md, "Findings" item 8), each shown on the drawn scene where it showed."""

from __future__ import annotations

from typing import Any

from planexec.exec import MemorySink
from planexec.session import run_trial

CARRY_SLIP = {"faults": [{"kind": "grip_slip", "command": "move_to", "at_fraction": 0.5}]}
"""The held cube slipping out half way through a carry."""


def place_after_carry_slip(seed: int) -> tuple[Any, set[str | None]]:
    """PLACE on the envelope family's scene ``seed`` with :data:`CARRY_SLIP`: the trial and
    the recovery plans it ran."""
    sink = MemorySink()
    trial = run_trial("place", family="envelope", seed=seed, faults=CARRY_SLIP, sinks=[sink])
    return trial, {r.get("plan") for r in sink.records if r.get("kind") == "recover"}


def test_grasps_rule_iii_look_finds_the_hand_mark_on_a_second_look():
    # unstack family seed 32: GRASP's approach found the square's corrections unknown
    # (rule III); FIND_CORRECTIONS' one look took two corners 7 raster units apart for
    # the hand-mark (its are 25 apart) and the run quit (c), where STACK's FIND_HAND
    # steps look again and then 1 in higher. Now FIND_CORRECTIONS has those routes
    sink = MemorySink()
    trial = run_trial("unstack", family="unstack", seed=32, sinks=[sink])
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
    looks = [r for r in sink.records if r.get("kind") == "decision"
             and "FIND_CORRECTIONS/look" in str(r.get("step", ""))]
    assert looks, "the hand-mark was found at the first look: the route was not needed"


def test_a_place_whose_held_corner_is_not_found_is_judged_with_the_hand_away():
    # envelope family seed 37, the cube slipping out on the carry (grip_slip, move_to at
    # half way): regrasped where it fell at -27 deg, PLACE_ERROR found none of the held
    # cube's corners after the PUTDOWN (three looks, 6-46 windows each) and PLACE quit
    # (c) with the cube in the hand 0.11 in off, where STACK's loop has a route
    # (STAND_CHECK, then the check with the hand away). Now PLACE_AGAIN releases it,
    # locates it free and corrects it from there
    trial, recovered = place_after_carry_slip(37)
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
    assert "PLACE_AGAIN" in recovered, recovered


def test_a_cube_dropped_onto_another_is_found_about_that_cubes_centre():
    # envelope family seed 20, the cube slipping out on the carry (grip_slip, move_to at
    # half way): A fell onto B, 0.35 in from B's centre. REGRASP_DROPPED looked for it
    # on B only about the point of the carry first over B (up to half both sizes, 1.4 in,
    # from B's centre), found none of its corners and aborted (d). A cube resting on
    # another stands with its centre over that one's top face, so it is now looked for
    # about B's centre first: found, grasped again and placed
    trial, recovered = place_after_carry_slip(20)
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
    assert "REGRASP_DROPPED" in recovered, recovered
