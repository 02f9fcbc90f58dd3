"""Bundled plans everywhere: every command finds them by name, ``planexec plans`` lists
them with goal and parameters, ``plans show`` prints one, ``plans copy`` writes one out."""

from __future__ import annotations

import os

import pytest

from planexec.bundled import BUILTIN_PLANS
from planexec.cli import main


@pytest.fixture
def elsewhere(tmp_path, monkeypatch):
    """A folder outside the repository, as a new user's."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.mark.parametrize("ref", ["stack", "stack.yaml", "plans/stack.yaml"])
def test_validate_and_graph_find_a_bundled_plan_by_name(ref, elsewhere, capsys):
    assert main(["validate", ref]) == 0
    assert f"{ref}: ok (plan STACK, 19 steps) (the bundled plan)" in capsys.readouterr().out
    assert main(["graph", ref]) == 0
    assert '"plan STACK"' in capsys.readouterr().out


def test_a_misspelt_plan_name_is_exit_2_with_did_you_mean(elsewhere, capsys):
    assert main(["validate", "stak.yaml"]) == 2
    err = capsys.readouterr().err
    assert "stak.yaml: plan file not found" in err and "(did you mean 'stack'?)" in err


def test_plans_lists_every_bundled_plan_with_its_goal_and_parameters(capsys):
    assert main(["plans"]) == 0
    out = capsys.readouterr().out
    for path in BUILTIN_PLANS.glob("*.yaml"):
        assert f"\n{path.stem} " in out or out.startswith(path.stem), path.stem
    stack = out[out.index("\nstack "):out.index("recovery and helper")]
    assert "goal: stacked (object ${top}, on ${bottom})" in stack
    for param in ("top: object = A", "bottom: object = B", "offset_x: length = 0.125 in"):
        assert param in " ".join(stack.split()), param
    assert out.index("tasks (") < out.index("\nstack ") < out.index("recovery and helper")


def test_plans_show_prints_the_plan_file(capsys):
    assert main(["plans", "show", "stack"]) == 0
    assert capsys.readouterr().out == (BUILTIN_PLANS / "stack.yaml").read_text()


def test_plans_copy_writes_the_plan_and_never_overwrites_without_force(elsewhere, capsys):
    original = (BUILTIN_PLANS / "grasp.yaml").read_text()
    assert main(["plans", "copy", "grasp"]) == 0
    target = elsewhere / "grasp.yaml"
    assert target.read_text() == original
    umask = os.umask(0)
    os.umask(umask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~umask  # not the temporary's 0600
    target.write_text("edited\n")
    assert main(["plans", "copy", "grasp"]) == 2
    assert "exists; not overwritten (use --force" in capsys.readouterr().err
    assert target.read_text() == "edited\n"
    assert main(["plans", "copy", "grasp", "--force"]) == 0
    assert target.read_text() == original
    (elsewhere / "mine").mkdir()
    assert main(["plans", "copy", "grasp", "mine"]) == 0
    assert (elsewhere / "mine" / "grasp.yaml").read_text() == original
    assert main(["plans", "copy", "grasp", "edit.yaml"]) == 0
    assert main(["validate", "edit.yaml"]) == 0
    assert "edit.yaml: ok (plan GRASP" in capsys.readouterr().out


def test_plans_show_of_an_unknown_name_is_exit_2_with_did_you_mean(capsys):
    assert main(["plans", "show", "grsap"]) == 2
    assert "no bundled plan 'grsap' (did you mean 'grasp'?)" in capsys.readouterr().err
