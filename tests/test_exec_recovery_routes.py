"""A failure inside a recovery plan that a route of the recovering step decides
(thesis 7.2.5): the executor applies that decision to the step instead of ending
the run (found by GRASP: an arm stop inside rule III's recovery, retried by the
approach step's own route)."""

from __future__ import annotations

from pathlib import Path

from exec_support import kinds, load, run

MAIN = """
    plan: MAIN
    steps:
      - id: s
        skill: FAIL
        args: {code: perception.not_found, times: 1}
        on_failure:
          - match: {failure: perception.not_found}
            action: recover
            plan: helper
            then: retry
          - match: {failure: hardware.arm_stopped}
            action: retry
            max: 2
"""
HELPER = """
    plan: HELPER
    steps:
      - {id: move, skill: FAIL, args: {code: hardware.arm_stopped, times: 1}}
"""


def test_a_retry_decided_inside_a_recovery_retries_the_recovering_step(tmp_path: Path) -> None:
    report, records, _ = run(load(tmp_path, MAIN, helper=HELPER))
    assert str(report.status) == "succeeded", report.failure
    decisions = [(d["step"], d["failure"], d["action"]) for d in kinds(records, "decision")]
    assert decisions == [("MAIN/s", "perception.not_found", "recover"),
                         ("MAIN/s/HELPER/move", "hardware.arm_stopped", "retry")]
    # the step ran again after the retry and succeeded
    ends = [r["outcome"] for r in kinds(records, "step_end") if r["step"] == "MAIN/s"]
    assert ends[-1] == "ok"
