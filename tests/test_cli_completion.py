"""Shell completion (the optional ``completion`` extra, argcomplete): commands, bundled
plan names, plan files here and skill names complete; without a completion request
nothing of argcomplete is imported."""

from __future__ import annotations

import os
import subprocess
import sys

import argcomplete  # noqa: F401  (the completion extra; the test extra brings it)


def _complete(monkeypatch, line: str) -> list[str]:
    """What the shell gets for ``line`` from ``planexec`` (as bash's hook asks it)."""
    out = os.path.join(os.getcwd(), ".completions")
    env = {**os.environ, "_ARGCOMPLETE": "1", "COMP_LINE": line,
           "COMP_POINT": str(len(line)), "_ARGCOMPLETE_IFS": "\n",
           "_ARGCOMPLETE_STDOUT_FILENAME": out}
    subprocess.run([sys.executable, "-m", "planexec.cli"], env=env, timeout=60,
                   capture_output=True, check=False)
    with open(out, encoding="utf-8") as f:
        words = f.read().split("\n")
    os.unlink(out)
    return sorted(w.strip() for w in words if w.strip())


def test_commands_complete(monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    assert {"plans", "run", "skills", "validate"} <= set(_complete(monkeypatch, "planexec "))


def test_bundled_plan_names_complete(monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "stacking.yaml").write_text("plan: X\nsteps: [{skill: NOOP}]\n")
    assert _complete(monkeypatch, "planexec plans show sta") == ["stack", "stack_check",
                                                                  "stand_check"]
    got = _complete(monkeypatch, "planexec validate sta")
    assert "stacking.yaml" in got and "stack" in got


def test_skill_names_complete(monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    assert _complete(monkeypatch, "planexec skills GRA") == ["GRASP_ERROR"]


def test_a_normal_run_does_not_import_argcomplete(tmp_path):
    code = ("import sys\nfrom planexec.cli import main\nmain(['plans', 'show', 'grasp'])\n"
            "assert 'argcomplete' not in sys.modules\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 0, proc.stderr
