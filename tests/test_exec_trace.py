"""The trace: deterministic per seed, complete enough for ``explain`` to say why."""

from __future__ import annotations

import json

import pytest
from exec_support import kinds, load, run, world

from planexec.errors import InputError
from planexec.exec import JsonlSink, Trace, read_trace, run_plan
from planexec.exec.explain import explain
from planexec.skills.testing import fake_hardware

NOISY = """
    plan: NOISY
    steps:
      - {skill: GRIP_TEST, args: {object: A}}
      - id: correct
        loop:
          until: "err.max_abs < 0.001"
          max: 8
          steps:
            - {id: measure, skill: MEASURE_TEST, args: {noise: 0.02 in}, save: err}
            - {skill: FAIL, args: {times: 1}}
"""


def _trace_text(plan, seed, tmp_path, name):
    path = tmp_path / name
    sink = JsonlSink(path)
    trace = Trace([sink])
    run_plan(plan, hardware=fake_hardware(), world=world("A"), seed=seed, trace=trace)
    trace.close()
    return path.read_text(encoding="utf-8")


def test_the_same_seed_gives_the_same_trace_byte_for_byte(tmp_path):
    plan = load(tmp_path, NOISY)
    a = _trace_text(plan, 7, tmp_path, "a.jsonl")
    b = _trace_text(plan, 7, tmp_path, "b.jsonl")
    c = _trace_text(plan, 8, tmp_path, "c.jsonl")
    assert a == b
    assert a != c  # the seed reaches the skills' measurements
    assert "wall" not in a and "time" not in json.loads(a.splitlines()[0])


def test_the_trace_records_every_kind_of_event(tmp_path):
    plan = load(tmp_path, NOISY)
    _, records, _ = run(plan, wm=world("A"), seed=1)
    seen = {r["kind"] for r in records}
    assert {"run_start", "step_start", "world", "hardware", "saved", "failure",
            "decision", "loop", "step_end", "run_end", "measured"} <= seen
    assert [r["seq"] for r in records] == list(range(len(records)))
    start = kinds(records, "step_start")[0]
    assert start["src"].endswith("main.yaml:3:5")  # where the step was written
    world_rec = kinds(records, "world")[0]
    assert world_rec["ops"][0]["diff"] == [{"field": "held", "old": None, "new": "A"}]


def test_explain_tells_the_root_cause_the_rule_and_the_facts(tmp_path):
    plan = load(tmp_path, """
        plan: DROP
        steps:
          - {skill: GRIP_TEST, args: {object: A}}
          - skill: LIFT_TEST
          - id: sub
            plan: release
    """, release="""
        plan: RELEASE
        steps:
          - {id: open, skill: RELEASE_TEST}
        on_failure:
          - {match: {failure: guard, rule: II}, action: escalate}
    """)
    path = tmp_path / "t.jsonl"
    trace = Trace([JsonlSink(path)])
    report = run_plan(plan, hardware=fake_hardware(), world=world("A"), trace=trace)
    trace.close()
    assert report.status == "failed"
    text = explain(read_trace(path))
    lines = text.splitlines()
    assert "Outcome: failed" in lines[1]
    root = lines.index("Failure chain, root cause first:") + 1
    assert lines[root].startswith("  1. [guard] A is not known to be stable")
    assert "at DROP/sub/RELEASE/open (phase guards" in lines[root + 1]
    assert lines[root + 2].startswith("  2. [guard] plan RELEASE failed (step 'sub' of DROP)")
    assert f"escalated by the route at {tmp_path / 'release.yaml'}:5:5" in text
    assert "guard -> fail the run (no further route matched: the run fails)" in text
    assert "rule II: A is not known to be stable" in text
    assert "objects.A.stable = False" in text


def test_explain_of_a_successful_run_says_so(tmp_path):
    plan = load(tmp_path, "plan: P\nsteps:\n  - skill: NOOP\n")
    _, records, _ = run(plan)
    assert "No failures." in explain(records)
    assert "Outcome: succeeded after 1 skill calls" in explain(records)


@pytest.mark.parametrize(("content", "message"), [
    ("not json\n", "not a JSON trace line"),
    ('{"seq": 0}\n', "not a planexec trace record"),
])
def test_a_bad_trace_file_is_an_input_error_with_its_line(tmp_path, content, message):
    path = tmp_path / "t.jsonl"
    path.write_text(content, encoding="utf-8")
    with pytest.raises(InputError) as err:
        list(read_trace(path))
    assert str(err.value).startswith(f"{path}:1:1: {message}")


def test_an_executor_runs_once(tmp_path):
    from planexec.exec import Executor

    plan = load(tmp_path, "plan: P\nsteps:\n  - skill: NOOP\n")
    ex = Executor(hardware=fake_hardware())
    assert ex.run(plan).ok
    with pytest.raises(RuntimeError, match="runs one plan once"):
        ex.run(plan)


def test_a_failure_a_skill_did_not_declare_is_flagged(tmp_path):
    plan = load(tmp_path, """
        plan: P
        steps:
          - {skill: MOVE_INCREMENTAL_TEST, args: {fail: perception.focus}}
    """)
    _, records, _ = run(plan)
    assert kinds(records, "failure")[0]["undeclared"] is True
