"""STACK's recovery routes given to the other tasks where the same failure happens
(docs/envelope.md, "Findings" item 8), each shown on the drawn scene where it showed."""

from __future__ import annotations

from planexec.exec import MemorySink
from planexec.session import run_trial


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
