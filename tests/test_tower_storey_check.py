"""A tower's second storey checked through the middle cube's near vertical edge
(docs/envelope.md item 19). Where the top cube C is released nearly flush with the middle
cube A's near corner, A's top edge that crosses its vertical edge most steeply runs along
C's bottom edge, between two faces alike in brightness, and may not be found (tower seed
204 before docs/envelope.md item 22: the check gave up, (d), C 0.11 in off); crossed with
A's other top edge, the corner is measured. Since item 22 the corner-finder finds that
edge on the tune seeds, so the case is made here by a finder that misses it; the
simulator's truth judges the tower."""

from __future__ import annotations

import planexec.skills.vertical_edge as vertical_edge
from planexec.exec import MemorySink
from planexec.session import run_trial


def _storey_checks(records: list[dict]) -> list[dict]:
    return [r for r in records if r.get("kind") == "measurement"
            and r.get("step", "").startswith("TOWER/second/STACK/final")
            and r.get("what") == "near top corner of A (vertical edge)"]


def test_a_second_storey_found_off_is_restacked_and_checked_again() -> None:
    # tower seed 201 (tune range): the check finds C 0.11 in off, RESTACK corrects it
    sink = MemorySink()
    trial = run_trial("tower", family="tower", seed=201, sinks=[sink])
    records = sink.records
    final = _storey_checks(records)
    assert len(final) >= 2 and all(r["found"] is not None for r in final)
    assert any(r.get("kind") == "recover" and r.get("plan") == "RESTACK"
               and "second" in r.get("step", "") for r in records)
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")


def test_a_second_storey_is_checked_by_the_middle_cubes_other_top_edge(monkeypatch) -> None:
    # the finder misses the steepest crossing edge of every vertical-edge corner it looks
    # for: the other edge, crossing steeply enough, must give the corner
    real_line, real_corner = vertical_edge.locate_line, vertical_edge.vertical_edge_corner
    state = {"checking": False, "edges": 0}

    def corner(*args, **kwargs):
        state["checking"], state["edges"] = True, 0
        try:
            return real_corner(*args, **kwargs)
        finally:
            state["checking"] = False

    def locate(*args, **kwargs):
        if state["checking"]:
            state["edges"] += 1
            if state["edges"] == 1:  # the steepest, tried first: missed
                return None, 0
        return real_line(*args, **kwargs)

    monkeypatch.setattr(vertical_edge, "locate_line", locate)
    monkeypatch.setattr("planexec.skills.placement.vertical_edge_corner", corner)
    sink = MemorySink()
    trial = run_trial("tower", family="tower", seed=204, sinks=[sink])
    final = _storey_checks(sink.records)
    assert final and all(r["found"] is not None for r in final)
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
