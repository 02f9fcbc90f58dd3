"""Object names checked before the arm moves: a literal object name in a plan (or a plan
it calls) and an ``object`` parameter's value (``-p top=...``) that the scene does not
have are exit 2 with file:line and the closest name, before any skill runs."""

from __future__ import annotations

from exec_support import write_plans

from planexec.cli import main
from planexec.world import WorldModel

CALLS_TYPO = """
    plan: CALLS
    steps:
      - {id: grip, skill: GRIP_TEST, args: {object: A}}
      - {id: lift, skill: LIFT_TEST}
      - {id: put, skill: PUTDOWN_TEST, args: {onto: tabel}}
"""
CALLER = """
    plan: CALLER
    steps:
      - {id: sub, plan: ./callee.yaml, args: {cube: Z}}
"""
CALLEE = """
    plan: CALLEE
    params:
      cube: {type: object}
    steps:
      - {id: grip, skill: GRIP_TEST, args: {object: "${cube}"}}
"""
GOOD = """
    plan: GOOD
    params: {cube: {type: object, default: A}}
    steps:
      - {id: grip, skill: GRIP_TEST, args: {object: "${cube}"}}
      - {id: put, skill: PUTDOWN_TEST, args: {onto: table}}
"""


def _run(tmp_path, plan, *more):
    world = tmp_path / "w.json"
    WorldModel.from_objects([{"name": "A", "size": 0.03175},
                             {"name": "B", "size": 0.03175}]).save(world)
    trace = tmp_path / "t.jsonl"
    code = main(["run", "-q", "--hardware", "none", "--world-state", str(world),
                 "--trace", str(trace), str(plan), *more])
    return code, trace


def test_a_literal_object_typo_is_exit_2_at_its_step_before_anything_runs(tmp_path, capsys):
    plans = write_plans(tmp_path, calls=CALLS_TYPO)
    code, trace = _run(tmp_path, plans["calls"])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert err.startswith(f"{plans['calls']}:5:5: step 'put' (PUTDOWN_TEST): onto: 'tabel' "
                          "is not an object in the scene (did you mean 'table'?); its "
                          "objects: A, B"), err
    assert not trace.exists()  # nothing ran


def test_an_unknown_object_parameter_given_with_p_is_exit_2_at_its_declaration(tmp_path,
                                                                              capsys):
    plans = write_plans(tmp_path, good=GOOD)
    code, _ = _run(tmp_path, plans["good"], "-p", "cube=b")
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert err.startswith(f"{plans['good']}:2:10: parameter 'cube' (given as -p cube=b): 'b' "
                          "is not an object in the scene (did you mean 'B'?)"), err


def test_a_literal_name_passed_to_a_called_plan_is_checked(tmp_path, capsys):
    plans = write_plans(tmp_path, caller=CALLER, callee=CALLEE)
    code, _ = _run(tmp_path, plans["caller"])
    assert code == 2
    assert "step 'sub' (plan CALLEE): cube: 'Z' is not an object in the scene" in \
        capsys.readouterr().err


def test_known_names_and_the_table_run(tmp_path, capsys):
    plans = write_plans(tmp_path, good=GOOD)
    code, _ = _run(tmp_path, plans["good"], "-p", "cube=B")
    assert code == 0, capsys.readouterr()
