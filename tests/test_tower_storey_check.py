"""A tower's second storey checked where the middle cube's steepest top edge is not seen
(docs/envelope.md item 19): tower seed 204 of the tune range. The top cube C was released
unmeasured (its held corner not found) nearly flush with the middle cube A's near corner,
so A's top edge that crosses its vertical edge most steeply runs along C's bottom edge,
between two faces alike in brightness, and is not found; the final check then gave up
((d), C 0.11 in off). Crossed with A's other top edge, the corner is measured, the check
fails it, RESTACK corrects it and the tower is built; the simulator's truth judges it."""

from __future__ import annotations

from planexec.exec import MemorySink
from planexec.session import run_trial


def test_a_second_storey_is_checked_by_the_middle_cubes_other_top_edge() -> None:
    sink = MemorySink()
    trial = run_trial("tower", family="tower", seed=204, sinks=[sink])
    records = sink.records
    final = [r for r in records if r.get("kind") == "measurement"
             and r.get("step", "").startswith("TOWER/second/STACK/final")
             and r.get("what") == "near top corner of A (vertical edge)"]
    assert final and all(r["found"] is not None for r in final)
    assert any(r.get("kind") == "recover" and r.get("plan") == "RESTACK"
               and "second" in r.get("step", "") for r in records)
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
