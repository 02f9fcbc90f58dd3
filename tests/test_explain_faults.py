"""Faults and messages in what a person reads: ``explain`` names the injected fault behind
a failure chain's root and shows positions in inches and mm; a failure route's
``message:`` is shown in the summary, the report and explain, and an abort the plan's own
route chose is reported as the plan's decision."""

from __future__ import annotations

import json

from exec_support import write_plans

from planexec.cli import main
from planexec.exec.explain import explain, length_text
from planexec.plan import plan_json_schema

ABORTS = """
    plan: ABORTS
    steps:
      - id: look
        skill: FAIL
        args: {code: perception.not_found}
        on_failure:
          - match: {failure: perception}
            action: abort
            message: the cube is not where the plan needs it; a person should look
"""
RETRIES = """
    plan: RETRIES
    steps:
      - id: look
        skill: FAIL
        args: {code: perception.not_found, times: 1}
        on_failure:
          - {match: {failure: perception}, action: retry, max: 1,
             message: a look that missed is only a look}
"""


def test_an_abort_the_plan_chose_is_its_decision_with_its_message(tmp_path, capsys):
    plans = write_plans(tmp_path, aborts=ABORTS)
    report, trace = tmp_path / "r.json", tmp_path / "t.jsonl"
    assert main(["run", str(plans["aborts"]), "--hardware", "none", "--report", str(report),
                 "--trace", str(trace)]) == 1
    said = "the cube is not where the plan needs it; a person should look"
    out = capsys.readouterr().out
    assert f"  the plan's decision: abort (route at {plans['aborts']}:7:9): {said}" in out
    data = json.loads(report.read_text())
    assert data["status"] == "aborted"
    assert data["decided_by"]["message"] == said and data["decided_by"]["action"] == "abort"
    assert data["outcome_reason"].endswith(f"the plan's decision: abort (route at "
                                           f"{plans['aborts']}:7:9): {said}")
    assert main(["explain", str(trace)]) == 0
    text = capsys.readouterr().out
    assert f"The plan's own decision: its route at {plans['aborts']}:7:9 aborted the run: " \
           f"{said}" in text


def test_a_route_message_is_shown_where_the_route_decides(tmp_path, capsys):
    plans = write_plans(tmp_path, retries=RETRIES)
    trace = tmp_path / "t.jsonl"
    assert main(["run", "-q", str(plans["retries"]), "--hardware", "none",
                 "--trace", str(trace)]) == 0
    assert main(["explain", str(trace)]) == 0
    assert "      the route says: a look that missed is only a look" in capsys.readouterr().out


def test_message_is_in_the_schema_and_an_empty_one_is_refused(tmp_path, capsys):
    route = plan_json_schema()["$defs"]["Route"]["properties"]
    assert "message" in route
    plans = write_plans(tmp_path, empty=ABORTS.replace(
        "message: the cube is not where the plan needs it; a person should look",
        "message: ''"))
    assert main(["validate", str(plans["empty"])]) == 2
    assert "message: String should have at least 1 character" in capsys.readouterr().err


def _records(*faults: dict) -> list[dict]:
    """A failed run's trace with injected faults, as the harness writes them."""
    recs = [{"seq": 0, "t": 0.0, "kind": "run_start", "plan": "P", "seed": 0, "file": "p.yaml"}]
    recs += [{"seq": 1 + i, "t": f["start"], "kind": "fault", "event": "start", **f}
             for i, f in enumerate(faults)]
    recs += [
        {"seq": 5, "t": 9.0, "kind": "guard", "step": "P/grip", "ok": False,
         "violation": {"rule": "III", "message": "square unknown",
                       "facts": {"position": [-0.0401, 0.0165], "distance": 0.0254}}},
        {"seq": 6, "t": 9.5, "kind": "failure", "step": "P/grip", "phase": "command",
         "attempt": 1, "stack": ["P", "CLOSE_TOUCH"],
         "failure": {"code": "hardware.touch", "message": "closed on nothing"}},
        {"seq": 7, "t": 9.5, "kind": "run_end", "status": "failed", "steps": 3,
         "chain": [{"code": "hardware.touch", "message": "closed on nothing"}]}]
    return recs


TOUCH = {"fault": "touch_dead", "command": "arm.move_to", "call": 2, "start": 4.0, "end": None,
         "persistence": "lasting", "disables": ["touch"], "details": {"finger": 1}}
LIGHT = {"fault": "lighting", "command": "camera.read_window", "call": 1, "start": 1.0,
         "end": None, "persistence": "lasting", "disables": ["vision"],
         "details": {"factor": 0.3}}


def _judge(entry, code, where, quit_at):
    ok = "touch" in entry["disables"] and code == "hardware.touch"
    return ok, f"{entry['kind']}: {'it disables touch' if ok else 'not what failed'}"


def test_explain_names_the_fault_behind_the_root_cause():
    text = explain(_records(LIGHT, TOUCH), judge=_judge)
    lines = text.splitlines()
    root = lines.index("  1. [hardware.touch] closed on nothing")
    assert lines[root + 2] == "     behind it, the injected fault touch_dead: it disables touch"
    faults = lines.index("Faults injected (the simulator's truth; the robot never reads it):")
    assert lines[faults + 1] == "  lighting on camera.read_window (call 1, from 1.00 s, lasting)"
    assert lines[faults + 2] == "      not what failed"
    assert lines[faults + 3] == "  touch_dead on arm.move_to (call 2, from 4.00 s, lasting)"


def test_explain_without_a_fault_that_explains_it_says_so():
    text = explain(_records(LIGHT), judge=_judge)
    assert "no injected fault explains it (see Faults injected below)" in text


def test_explain_shows_positions_in_inches_and_mm_not_raw_metres():
    text = explain(_records())
    assert "position = (-1.579, 0.650) in = (-40.10, 16.50) mm" in text
    assert "distance = 1.000 in (25.40 mm)" in text
    assert "-0.0401" not in text
    assert length_text(0.0254) == "1.000 in (25.40 mm)"


def test_explain_of_a_real_run_names_the_touch_fault_behind_it(tmp_path, capsys):
    """STACK with finger 1's touch sensor dead from the start fails in GRASP: explain
    names the fault under the root cause (the evaluator's judgement)."""
    faults = tmp_path / "faults.yaml"
    faults.write_text("faults:\n  - {kind: touch_dead, finger: 1, at_time: 1 s}\n",
                      encoding="utf-8")
    trace = tmp_path / "t.jsonl"
    assert main(["run", "-q", "stack", "--faults", str(faults), "--trace", str(trace)]) == 1
    capsys.readouterr()
    assert main(["explain", str(trace)]) == 0
    lines = capsys.readouterr().out.splitlines()
    root = next(i for i, line in enumerate(lines) if line.startswith("  1. [hardware.touch]"))
    assert lines[root + 2].startswith("     behind it, the injected fault touch_dead on "), lines
    assert "it disables touch, which hardware.touch" in lines[root + 2]
