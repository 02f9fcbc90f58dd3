"""``planexec run`` as a user sees it: the bundled plan found from any folder, a progress
line per step, the summary, exit codes, ``--report`` fields and ``--record`` files."""

from __future__ import annotations

import contextlib
import io
import json
import textwrap
from pathlib import Path

import pytest

from planexec.bundled import BUILTIN_PLANS, find_plan_file, find_scene_file
from planexec.cli import main


@pytest.fixture(scope="module")
def stack_run(tmp_path_factory):
    """One real STACK on the default scene, typed as a user would in an empty folder."""
    folder = tmp_path_factory.mktemp("anywhere")
    mp = pytest.MonkeyPatch()
    mp.chdir(folder)
    out, err = io.StringIO(), io.StringIO()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(["run", "stack.yaml", "--report", "report.json", "--record", "rec"])
    finally:
        mp.undo()
    report = json.loads((folder / "report.json").read_text(encoding="utf-8"))
    return {"code": code, "out": out.getvalue(), "err": err.getvalue(), "report": report,
            "folder": folder}


def test_stack_yaml_typed_anywhere_runs_the_bundled_plan_and_succeeds(stack_run):
    assert stack_run["code"] == 0
    assert stack_run["report"]["plan"] == "STACK"
    assert stack_run["report"]["status"] == "succeeded"
    assert stack_run["report"]["outcome"] == "a", stack_run["report"]["outcome_reason"]


def test_one_short_progress_line_per_skill_step(stack_run):
    lines = stack_run["err"].strip().splitlines()
    steps = stack_run["report"]["steps"]
    skill_lines = [ln for ln in lines if " s  " in ln and "feedback loop" not in ln
                   and "!" not in ln]
    assert len(skill_lines) == steps
    assert all(len(ln) < 120 for ln in lines)
    assert any("PLACE_ERROR" in ln and "error" in ln and "mm)" in ln for ln in lines)


def test_summary_gives_outcome_loops_errors_in_inches_and_mm_and_times(stack_run):
    out = stack_run["out"]
    assert "outcome (a)" in out
    assert "feedback loops:" in out
    believed = next(ln for ln in out.splitlines() if "final error believed" in ln)
    true = next(ln for ln in out.splitlines() if "final error true" in ln)
    for line in (believed, true):
        assert "dx" in line and "dy" in line and " in (" in line and "mm)" in line
    assert "s simulated" in out and "s wall" in out


def test_report_has_the_issues_fields(stack_run):
    r = stack_run["report"]
    assert r["status"] == "succeeded" and r["outcome"] == "a"
    assert r["loops"] and all(n >= 1 for n in r["loops"].values())
    assert len(r["believed_error_in"]) == 2 and len(r["believed_error_mm"]) == 2
    truth = r["truth"]
    assert truth["goal_holds"] is True
    assert len(truth["final_error_in"]) == 2
    assert max(abs(e) for e in truth["final_error_in"]) < 0.1
    assert truth["supports"]["A"] == "B" and truth["held"] is None
    assert r["faults_injected"] == []
    assert r["times"]["sim_s"] > 0 and r["times"]["wall_s"] > 0


def test_record_writes_one_png_per_measurement_and_a_gif(stack_run):
    rec = stack_run["folder"] / "rec"
    pngs = sorted(rec.glob("measurement_*.png"))
    assert len(pngs) == stack_run["report"]["measurements"] >= 2
    assert all(p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in pngs)
    assert (rec / "run.gif").read_bytes()[:6] == b"GIF89a"
    assert not list(stack_run["folder"].glob(".rec.*"))  # no temp folder left


@pytest.mark.parametrize("ref", ["stack.yaml", "plans/stack.yaml", "stack"])
def test_a_plan_name_not_found_here_is_the_bundled_plan(tmp_path, monkeypatch, ref):
    monkeypatch.chdir(tmp_path)
    assert Path(find_plan_file(ref)) == BUILTIN_PLANS / "stack.yaml"


def test_a_plan_file_here_wins_over_the_bundled_one(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "stack.yaml").write_text("plan: MINE\nsteps: [{skill: NOOP}]\n")
    assert find_plan_file("stack.yaml") == "stack.yaml"
    assert find_scene_file("stacked.yaml").endswith("scenes/stacked.yaml")


TAKE = """\
plan: TAKE
params:
  cube: {type: object, default: B}
goal: {kind: grasped, object: "${cube}"}
steps:
  - plan: grasp
    args: {cube: "${cube}"}
"""


def _write(tmp_path: Path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return str(path)


def test_rule_iv_on_a_stack_fails_the_run_with_b_and_exit_1(tmp_path, capsys):
    plan = _write(tmp_path, "take.yaml", TAKE)
    report = tmp_path / "r.json"
    code = main(["run", plan, "--scene", "stacked.yaml", "--report", str(report),
                 "--record", str(tmp_path / "rec")])
    assert code == 1
    r = json.loads(report.read_text())
    assert r["status"] == "failed" and r["outcome"] == "b"
    assert r["chain"][0]["code"] == "guard" and "IV" in r["outcome_reason"]
    assert "outcome (b)" in capsys.readouterr().out
    assert not list(tmp_path.glob(".planexec-record-*"))


def test_an_unrecoverable_injected_fault_is_b_and_listed(tmp_path):
    faults = _write(tmp_path, "faults.yaml", """\
        faults:
          - {kind: window_fail, command: read_window, reads: 100000}
        """)
    report = tmp_path / "r.json"
    code = main(["run", "stack.yaml", "-q", "--faults", faults, "--report", str(report)])
    assert code == 1
    r = json.loads(report.read_text())
    assert r["outcome"] == "b"
    assert [f["kind"] for f in r["faults_injected"]] == ["window_fail"]
    assert r["truth"]["goal_holds"] is False


def test_quiet_prints_only_the_summary(tmp_path, capsys):
    plan = _write(tmp_path, "take.yaml", TAKE)
    main(["run", plan, "-q", "--scene", "stacked.yaml"])
    captured = capsys.readouterr()
    assert captured.err == ""
    assert captured.out.startswith("TAKE: failed")


def test_a_bad_goal_is_input_error_exit_2_with_its_line(tmp_path, capsys):
    plan = _write(tmp_path, "bad.yaml", TAKE.replace('object: "${cube}"', 'object: "${cub}"'))
    assert main(["run", plan]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0
    assert "bad.yaml:4:" in err and "undefined name 'cub'" in err


def test_without_the_simulator_there_is_no_truth(tmp_path):
    plan = _write(tmp_path, "noop.yaml", "plan: N\nsteps: [{skill: NOOP}]\n")
    report = tmp_path / "r.json"
    assert main(["run", plan, "-q", "--hardware", "none", "--report", str(report)]) == 0
    r = json.loads(report.read_text())
    assert r["outcome"] is None and r["truth"] is None


def test_record_needs_the_simulator(tmp_path, capsys):
    plan = _write(tmp_path, "noop.yaml", "plan: N\nsteps: [{skill: NOOP}]\n")
    assert main(["run", plan, "--hardware", "none", "--record", str(tmp_path / "r")]) == 2
    assert "--record needs the simulator" in capsys.readouterr().err


MISPLACE = """\
plan: MISPLACE
params:
  cube: {type: object, default: A}
goal: {kind: placed, object: "${cube}", at: ["-3.0 in", "-1.0 in"]}
steps:
  - plan: grasp
    args: {cube: "${cube}"}
  - skill: MOVETO
    args: {x: "-4.5 in", y: "-1.0 in", z: "${0.75 * world.objects[cube].size + 0.0127}"}
  - skill: PUTDOWN
    args: {onto: table}
  - skill: UNGRASP
"""


def test_a_plan_that_claims_a_goal_it_did_not_reach_is_e(tmp_path, capsys):
    plan = _write(tmp_path, "misplace.yaml", MISPLACE)  # puts A 1.5 in from its goal
    report = tmp_path / "r.json"
    assert main(["run", plan, "-q", "--report", str(report)]) == 0  # the plan succeeded...
    r = json.loads(report.read_text())
    assert r["outcome"] == "e"  # ...but the truth says otherwise
    assert r["truth"]["goal_holds"] is False
    assert abs(r["truth"]["absolute_error_in"][0] + 1.5) < 0.3
    assert "outcome (e)" in capsys.readouterr().out


def test_the_summary_of_a_failed_run_names_the_root_cause_and_the_faults():
    from planexec.progress import summary_lines

    report = {"plan": "STACK", "status": "aborted", "steps": 7, "seed": 3, "outcome": "b",
              "outcome_reason": "an injected fault (arm_stop) it could not recover from",
              "loops": {}, "believed_error_in": None, "truth": {"goal": "A stacked on B",
                                                                "goal_holds": False},
              "faults_injected": [{"kind": "arm_stop", "command": "arm.move_to", "call": 3,
                                   "time": 4.0, "start": 4.0, "end": 4.0,
                                   "persistence": "transient"}],
              "times": {"sim_s": 12.5, "wall_s": 0.4},
              "chain": [{"type": "ArmStopped", "code": "hardware.arm_stopped",
                         "message": "the arm stopped"}]}
    text = "\n".join(summary_lines(report))
    assert text.startswith("STACK: aborted after 7 skill calls; outcome (b)")
    assert "does not hold" in text
    assert "faults injected: arm_stop on arm.move_to (call 3, at 4.00 s, transient)" in text
    assert "root cause: [hardware.arm_stopped] the arm stopped" in text
    assert "final error" not in text  # nothing was measured
