"""``planexec graph`` shows what decides the flow: ``when:`` conditions, the default
policy's routes (marked as the policy's), and with ``--expand`` the called plans inlined;
``--version``; report files readable by others (0666 minus the umask, not 0600)."""

from __future__ import annotations

import os
import re

import pytest

from planexec import __version__
from planexec.cli import main


def _graph(capsys, *argv: str) -> str:
    assert main(["graph", *argv]) == 0
    return capsys.readouterr().out


def test_graph_shows_when_conditions(capsys):
    out = _graph(capsys, "stack")
    assert '"lift: LIFT / when err.max_abs #gt;= aim"' in out
    assert '"correct: CORRECT / when err.max_abs #gt;= aim"' in out


def test_graph_draws_the_default_policy_routes_marked_as_the_policys(capsys):
    out = _graph(capsys, "stack")
    assert '>"default policy (after the plan\'s routes, any skill step)"]' in out
    assert '"policy: recover: reopen_hand, then retry"' in out
    assert re.search(r'-\. "hardware\.touch, skill CLOSE_TOUCH" \.-> n\d+', out)
    assert "policy" not in _graph(capsys, "stack", "--no-policy")


def test_graph_expand_inlines_called_plans(capsys):
    plain = _graph(capsys, "stack", "--no-policy")
    expanded = _graph(capsys, "stack", "--expand", "--no-policy")
    assert '[["grasp: plan grasp"]]' in plain and "centring" not in plain
    assert 'subgraph sg' in expanded and '["grasp: plan GRASP"]' in expanded
    assert '"GRASP(cube=${top}, threshold=${threshold})"' in expanded
    assert "centring" in expanded  # GRASP's own loop, drawn inside STACK's chart
    assert '[["grasp: plan grasp"]]' not in expanded


def test_version(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    assert capsys.readouterr().out.strip() == f"planexec {__version__}"


def test_report_files_are_readable_by_others(tmp_path, capsys):
    plan = tmp_path / "p.yaml"
    plan.write_text("plan: P\nsteps:\n  - skill: NOOP\n", encoding="utf-8")
    report = tmp_path / "r.json"
    old = os.umask(0o022)
    try:
        assert main(["run", "-q", str(plan), "--hardware", "none", "--report", str(report)]) == 0
    finally:
        os.umask(old)
    assert report.stat().st_mode & 0o777 == 0o644
