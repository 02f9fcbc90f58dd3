"""The ``planexec`` command: exit codes 0/1/2 and one-line errors, never a traceback."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from exec_support import write_plans

from planexec.cli import main
from planexec.world import WorldModel

GOOD = """
    plan: GOOD
    params:
      cube: {type: object, default: A}
    steps:
      - {id: grip, skill: GRIP_TEST, args: {object: "${cube}"}}
      - {id: release, skill: RELEASE_TEST}
"""
FAILS = """
    plan: FAILS
    steps:
      - {id: boom, skill: FAIL, args: {code: perception.not_found}}
"""
UNKNOWN_SKILL = """
    plan: UNKNOWN
    steps:
      - {id: open, skill: NOT_BUILT}
"""
BAD = """
    plan: BAD
    steps:
      - skill: NOOP
        argz: {}
"""


@pytest.fixture
def plans(tmp_path):
    return write_plans(tmp_path, good=GOOD, fails=FAILS, bad=BAD, unknown=UNKNOWN_SKILL)


def _world_with_cube(path):
    WorldModel.from_objects([{"name": "A", "size": 0.03175}]).save(path)
    return str(path)


def test_validate_good_plans_exits_0(plans, capsys):
    assert main(["validate", str(plans["good"]), str(plans["fails"])]) == 0
    assert "ok (plan GOOD, 2 steps)" in capsys.readouterr().out


def test_validate_a_bad_plan_exits_2_with_one_located_line(plans, capsys):
    assert main(["validate", str(plans["good"]), str(plans["bad"])]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"{plans['bad']}:4:5: unknown key 'argz'")


def test_run_succeeds_with_exit_0_and_saves_the_world(plans, tmp_path, capsys):
    state = _world_with_cube(tmp_path / "wm.json")
    report = tmp_path / "report.json"
    code = main(["run", str(plans["good"]), "--hardware", "none", "--world-state", state,
                 "--report", str(report), "--seed", "3"])
    assert code == 0, capsys.readouterr()
    assert "GOOD: succeeded after 2 skill calls" in capsys.readouterr().out
    assert json.loads(report.read_text())["status"] == "succeeded"
    saved = WorldModel.load(state)
    assert saved.held is None  # what the run did is kept for the next run (5.1.5)


def test_a_failed_run_exits_1_and_points_at_explain(plans, tmp_path, capsys):
    trace = tmp_path / "t.jsonl"
    assert main(["run", str(plans["fails"]), "--hardware", "none", "--trace", str(trace)]) == 1
    out = capsys.readouterr().out
    assert "root cause: [perception.not_found]" in out
    assert f"planexec explain {trace}" in out
    assert main(["explain", str(trace)]) == 0
    assert "Failure chain, root cause first:" in capsys.readouterr().out


@pytest.mark.parametrize(("argv", "message"), [
    (["run", "{good}", "--hardware", "none", "-p", "nope=1"], "unknown parameter 'nope'"),
    (["run", "{good}", "--hardware", "none", "-p", "cube"], "-p cube: expected name=value"),
    (["run", "{good}", "--hardware", "none", "--world-state", "{bad_state}"],
     "state.json: not valid JSON"),
    (["explain", "{good}"], "not a JSON trace line"),
    (["run", "{good}", "--hardware", "none", "--policy", "{bad}"],
     "bad.yaml:1:1: unknown key 'plan'"),
    (["--skills", "no.such.module", "skills"], "--skills no.such.module: cannot import"),
    (["run", "{unknown}", "--hardware", "none"],
     "unknown.yaml calls skills that are not built (or not loaded with --skills): NOT_BUILT"),
    (["validate", "{unknown}"], "unknown.yaml:3:23: unknown skill 'NOT_BUILT'"),
], ids=["unknown-param", "bad-override", "bad-world-state", "explain-not-a-trace",
        "bad-policy", "bad-skills-module", "run-unknown-skill", "validate-unknown-skill"])
def test_bad_input_exits_2_with_one_line(plans, tmp_path, capsys, argv, message):
    bad_state = tmp_path / "state.json"
    bad_state.write_text("{", encoding="utf-8")
    args = [a.format(good=plans["good"], bad=plans["bad"], unknown=plans["unknown"],
                     bad_state=bad_state) for a in argv]
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err


def test_run_of_a_missing_plan_names_what_is_missing(tmp_path):
    # stack.yaml is bundled (found from any folder); a plan that exists nowhere is not
    proc = subprocess.run([sys.executable, "-m", "planexec.cli", "run", "plans/stacc.yaml"],
                          capture_output=True, text=True, cwd=tmp_path, timeout=60)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    assert "plans/stacc.yaml" in lines[0]


def test_skills_lists_name_arguments_guards_idempotence_and_codes(capsys):
    assert main(["skills", "--all"]) == 0
    rows = {line.split()[0]: line for line in capsys.readouterr().out.splitlines()}
    assert rows["NAME"].split() == ["NAME", "ARGUMENTS", "GUARDS", "IDEMPOTENT", "FAILURE",
                                    "CODES"]
    assert "II" in rows["RELEASE_TEST"].split()
    assert " no " in rows["MOVE_INCREMENTAL_TEST"]
    assert "object: str" in rows["GRIP_TEST"] and "hardware.grip_failed" in rows["GRIP_TEST"]


def test_schema_prints_the_plan_json_schema(capsys):
    assert main(["schema"]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert "steps" in schema["properties"]


def test_graph_prints_mermaid(plans, capsys):
    assert main(["graph", str(plans["good"])]) == 0
    assert capsys.readouterr().out.startswith("flowchart")


def test_run_on_the_simulator_starts_from_the_believed_scene(tmp_path, capsys):
    plan = tmp_path / "move.yaml"
    plan.write_text("plan: MOVE\nsteps:\n  - {skill: MOVETO_TEST, args: {x: 0, y: 0.1 in, "
                    "z: 6 in}}\n", encoding="utf-8")
    state, trace = tmp_path / "wm.json", tmp_path / "t.jsonl"
    assert main(["run", str(plan), "--trace", str(trace), "--world-state", str(state)]) == 0
    assert "MOVE: succeeded after 1 skill calls" in capsys.readouterr().out
    wm = WorldModel.load(state)
    assert {"A", "B"} <= set(wm.state.objects)  # the default scene's cubes, as believed
    records = [json.loads(line) for line in trace.read_text().splitlines()]
    moves = [r for r in records if r["kind"] == "hardware"]
    assert [(m["part"], m["command"]) for m in moves] == [("arm", "move_to")]
    assert moves[0]["t"] > 0  # the simulated clock ran


def test_an_injected_arm_stop_on_the_simulator_is_retried_by_the_policy(tmp_path, capsys):
    plan = tmp_path / "move.yaml"
    plan.write_text("plan: MOVE\nsteps:\n  - {skill: MOVETO_TEST, args: {x: 0, y: 0.1 in, "
                    "z: 6 in}}\n", encoding="utf-8")
    faults = tmp_path / "faults.yaml"
    faults.write_text("faults:\n  - {kind: arm_stop, command: move_to, occurrence: 1}\n",
                      encoding="utf-8")
    trace = tmp_path / "t.jsonl"
    assert main(["run", str(plan), "--faults", str(faults), "--trace", str(trace)]) == 0
    assert "succeeded after 2 skill calls" in capsys.readouterr().out
    assert main(["explain", str(trace)]) == 0
    text = capsys.readouterr().out
    assert "hardware.arm_stopped -> retry MOVE/moveto_test_1" in text
    assert "decided by route at planexec/data/policy.yaml:14:5" in text
    records = [json.loads(line) for line in trace.read_text().splitlines()]
    stopped = [r for r in records if r["kind"] == "hardware" and "error" in r]
    assert [(r["command"], r["error"]) for r in stopped] == [("move_to", "hardware.arm_stopped")]
    wait = next(r for r in records if r["kind"] == "wait")
    after = next(r for r in records if r["seq"] > wait["seq"] and r["kind"] == "step_start")
    assert after["t"] == pytest.approx(wait["t"] + 0.5)  # the backoff held the arm 0.5 s


def test_the_same_seed_gives_the_same_trace_on_the_simulator(tmp_path):
    plan = tmp_path / "move.yaml"
    plan.write_text("plan: MOVE\nsteps:\n  - {skill: MOVETO_TEST, args: {x: 2 in, y: 0, "
                    "z: 5 in}}\n", encoding="utf-8")
    texts = []
    for name, seed in (("a", 5), ("b", 5), ("c", 6)):
        trace = tmp_path / f"{name}.jsonl"
        assert main(["run", str(plan), "--seed", str(seed), "--trace", str(trace)]) == 0
        texts.append(trace.read_text(encoding="utf-8"))
    assert texts[0] == texts[1]
    assert texts[0] != texts[2]
