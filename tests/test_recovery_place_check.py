"""Rule V's look at the place (CHECK_EMPTY) under lost window reads: a read that failed
saw nothing, so it is read again; it is never taken for something at the place
(which quit PLACE) nor for an empty place (issue 8)."""

from __future__ import annotations

import json

from planexec.cli import main

CHECK = """plan: CHECK
steps:
  - id: check
    skill: CHECK_EMPTY
    args: {x: "-4.5 in", y: "-1.0 in", ignore: A}
    guards: [V]
    on_failure:
      - match: {failure: perception.not_found}
        action: answer
        value: {empty: true}
"""


def _run_check(tmp_path, reads: int) -> tuple[int, list[dict]]:
    plan = tmp_path / "check.yaml"
    plan.write_text(CHECK, encoding="utf-8")
    faults = tmp_path / "faults.yaml"
    faults.write_text("faults: [{kind: window_fail, command: camera.read_window, "
                      f"occurrence: 1, reads: {reads}}}]\n", encoding="utf-8")
    trace = tmp_path / "t.jsonl"
    code = main(["run", str(plan), "--faults", str(faults), "--trace", str(trace), "-q"])
    return code, [json.loads(line) for line in trace.read_text().splitlines()]


def test_a_few_lost_window_reads_are_read_again_and_the_empty_place_is_seen_empty(tmp_path):
    code, records = _run_check(tmp_path, reads=3)
    assert code == 0
    assert not [r for r in records if r["kind"] == "failure"
                and r["failure"]["code"] == "guard"]
    answered = [r for r in records if r["kind"] == "decision" and r["action"] == "answer"]
    assert answered  # empty, by the plan's answer route, after the reads came back


def test_window_reads_that_keep_failing_fail_the_look_knowingly_never_as_empty(tmp_path):
    code, records = _run_check(tmp_path, reads=1000)
    assert code != 0
    codes = {r["failure"]["code"] for r in records if r["kind"] == "failure"}
    assert codes == {"hardware.window"}
    assert not [r for r in records if r["kind"] == "decision" and r["action"] == "answer"]
