"""A carry the coordination error put grossly off (docs/envelope.md item 18), shown on the
simulator: the hand-mark over the bottom cube tells how far, and the cube is moved over
before it is put down."""

from __future__ import annotations

from planexec.exec import MemorySink
from planexec.session import run_trial
from planexec.units import INCH


def test_a_gross_carry_is_moved_over_the_bottom_cube_before_putdown():
    # envelope family seed 38 (a tune seed): the carry left A 0.6 in off B (the hand-mark
    # 16 raster units off its prediction over B). Before: PUTDOWN set A down hanging
    # over B's edge, the loop's corner-finder found no corner of the held A three times,
    # STAND_CHECK found its centre 0.01 in inside B's top face and STACK quit, (c). Now
    # HELD_ERROR reads the carry's error from the hand-mark, CORRECT moves A over B, and
    # A is put down where it stands; the check with the hand away judges the rest
    sink = MemorySink()
    trial = run_trial("stack", family="envelope", seed=38, sinks=[sink])
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
    held = [r for r in sink.records if r.get("kind") == "saved" and r.get("name") == "held"]
    assert held and held[0]["value"]["max_abs"] > 0.5 * INCH
    steps = [r["step"] for r in sink.records if r.get("kind") == "step_start"]
    assert steps.index("STACK/over") < steps.index("STACK/down")
    stood = [r for r in sink.records if r.get("kind") == "failure"
             and r.get("stack", [])[-1:] == ["STANDS"]]
    assert not stood, "A was put down where it may not stand"


def test_a_cube_that_may_not_stand_while_held_is_lifted_and_put_over_again():
    # the same seed with the carry left as it was (coarse step off): the loop finds no
    # corner, STANDS finds A's centre outside B's top face. Before: STACK quit, (c). It
    # is still in the hand: PUT_OVER lifts it, moves it over by the hand-mark, puts it
    # down again and the hand finds it standing; the check with the hand away judges it
    sink = MemorySink()
    trial = run_trial("stack", family="envelope", seed=38, params={"coarse": "10 in"},
                      sinks=[sink])
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
    recovered = [r.get("plan") for r in sink.records if r.get("kind") == "recover"]
    assert "PUT_OVER" in recovered, recovered
    stands = [r["inside"] for r in sink.records if r.get("kind") == "measurement"
              and str(r.get("what")).endswith("stands on B")
              and "PUT_OVER" in r.get("step", "")]
    assert stands and stands[0] > 0.3 * INCH
