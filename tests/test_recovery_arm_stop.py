"""An arm stop is a transient (thesis 5.1.6): a LIFT stopped part of the way is resumed
from where the arm stopped to the height it set out for, never repeated (issue 8)."""

from __future__ import annotations

import pytest
from exec_support import load
from task_runs import DEFAULT, judged

from planexec.errors import PlanError
from planexec.units import INCH


def test_an_arm_stop_during_the_lift_after_the_release_is_resumed_to_a():
    # the second lift of a STACK on the default scene (after the feedback loop's one) is
    # the empty hand's, after the release
    faults = {"faults": [{"kind": "arm_stop", "command": "lift", "occurrence": 2,
                          "at_fraction": 0.5}]}
    result, _ = judged("stack", DEFAULT, seed=0, faults=faults)
    assert [f["command"] for f in result.data["faults_injected"]] == ["arm.lift"]
    lifts = [r for r in result.records  # type: ignore[attr-defined]
             if r["kind"] == "hardware" and r["command"] == "lift" and r["step"] == "STACK/clear"]
    first, resumed = (r["args"][0] for r in lifts)
    assert first == pytest.approx(2 * INCH)
    assert 0.4 * first < resumed < 0.6 * first  # the rest of the way, not 2 in again
    assert str(result.verdict.outcome) == "a", result.verdict.reason


def _lift_retried_on(tmp_path, failure: str) -> None:
    load(tmp_path, "plan: P\nsteps:\n  - {skill: LIFT, on_failure: [{match: {failure: "
                   f"{failure}}}, action: retry}}]}}\n")


def test_a_plan_may_retry_a_lift_after_an_arm_stop_but_not_after_anything(tmp_path):
    _lift_retried_on(tmp_path, "hardware.arm_stopped")  # it resumes: loads
    with pytest.raises(PlanError, match="not idempotent"):
        _lift_retried_on(tmp_path, "hardware")  # a slip, say: it would lift again
