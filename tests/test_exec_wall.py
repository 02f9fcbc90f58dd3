"""The wall (docs/architecture.md): the executor and skills never import the simulator or DART,
and a run's starting world model comes from believed estimates, not truth."""

from __future__ import annotations

import ast
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

import planexec
from planexec.exec.hardware import world_from_believed

ROOT = Path(planexec.__file__).resolve().parent
ROBOT_SIDE = sorted([*(ROOT / "exec").rglob("*.py"), ROOT / "skills" / "base.py",
                     ROOT / "skills" / "testing.py"])
FORBIDDEN = ("dartpy", "planexec.hw.sim")


def _imports(path: Path) -> list[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names: list[str] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.append(node.module)
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            names.append(node.value)  # importlib.import_module("...") strings too
    return names


@pytest.mark.parametrize("path", ROBOT_SIDE, ids=lambda p: str(p.relative_to(ROOT)))
def test_robot_side_modules_never_name_the_simulator(path):
    bad = [n for n in _imports(path) if any(n == f or n.startswith(f + ".") for f in FORBIDDEN)]
    assert bad == []


def test_running_a_plan_loads_neither_dart_nor_the_simulator(tmp_path):
    plan = tmp_path / "p.yaml"
    plan.write_text("plan: P\nsteps:\n  - skill: NOOP\n", encoding="utf-8")
    code = ("import sys\n"
            "from planexec.cli import main\n"
            f"rc = main(['run', {str(plan)!r}, '--hardware', 'none'])\n"
            "assert rc == 0, rc\n"
            "bad = [m for m in sys.modules if m.startswith(('dartpy', 'planexec.hw.sim'))]\n"
            "assert not bad, bad\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 0, proc.stderr


@dataclass(frozen=True)
class _Estimate:
    name: str
    size: float
    x: float
    y: float
    z: float
    yaw: float
    support: str


def test_world_from_believed_estimates_links_supports_and_marks_ctc_fresh():
    wm = world_from_believed([_Estimate("B", 0.038, 0.1, 0.0, 0.019, 0.0, "table"),
                              _Estimate("A", 0.032, 0.1, 0.0, 0.054, 0.1, "B")])
    a, b = wm.object("A"), wm.object("B")
    assert (a.support, b.supports, b.support) == ("B", "A", "table")
    assert a.ctc_status == "fresh" and a.ctc.x == pytest.approx(0.1)
    assert a.htc == a.ctc and a.htc_known is False  # WM8: WM6 copied as a first guess
    assert wm.held is None
