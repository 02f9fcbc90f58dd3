"""A carry the coordination error left grossly off (docs/envelope.md item 18), shown on the
simulator: the cube, put down hanging over the bottom cube's edge and no corner of it
found, is still held; the hand-mark tells how far off, and it is put over again."""

from __future__ import annotations

from planexec.exec import MemorySink
from planexec.session import run_trial
from planexec.units import INCH


def test_a_cube_put_down_grossly_off_is_lifted_and_put_over_by_the_hand_mark():
    # envelope family seed 38 (a tune seed): the carry left A 0.6 in off B (the hand-mark
    # 16 raster units off its prediction over B), PUTDOWN set it down hanging over B's
    # edge and the loop's corner-finder found no corner of the held A three times.
    # Before: STAND_CHECK found A's centre 0.01 in inside B's top face and STACK quit,
    # (c). Now PUT_OVER reads the error from the hand-mark (HELD_ERROR), lifts A, moves
    # it over and puts it down again: the hand finds it standing well inside, it is
    # released, and the check with the hand away judges (and corrects) the stack
    sink = MemorySink()
    trial = run_trial("stack", family="envelope", seed=38, sinks=[sink])
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
    recovered = [r.get("plan") for r in sink.records if r.get("kind") == "recover"]
    assert "PUT_OVER" in recovered, recovered
    held = [r["value"] for r in sink.records if r.get("kind") == "saved"
            and r.get("name") == "held"]
    assert held and held[0]["max_abs"] > 0.5 * INCH
    steps = [r["step"] for r in sink.records if r.get("kind") == "step_start"]
    assert "STACK/feedback/PUT_OVER/down" in steps
    stands = [r["inside"] for r in sink.records if r.get("kind") == "measurement"
              and str(r.get("what")).endswith("stands on B")]
    assert stands and stands[0] > 0.3 * INCH, stands
