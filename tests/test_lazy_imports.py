"""What a run imports: a plan of test skills on ``--hardware none`` starts without the
simulator, OpenCV, matplotlib, the corner-finder or numpy (each is imported where used;
the packaged policy's recovery plans and their skills on first use), a skill is found by
importing the one module that defines it, and a simulation without a fault file imports
no fault spec (the injector alone)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PLAN = ROOT / "tests" / "plans" / "good" / "grasp_like.yaml"


def _modules_after(code: str) -> set[str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    script = code + "\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))\n"
    proc = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                          text=True, check=True)
    return set(json.loads(proc.stdout.splitlines()[-1]))


def test_a_run_on_test_doubles_imports_no_simulator_opencv_corner_finder_or_numpy():
    mods = _modules_after(
        "import sys\nfrom planexec.cli import main\n"
        f"sys.argv = ['planexec', 'run', '--hardware', 'none', '-q', {str(PLAN)!r}]\n"
        "try:\n    main()\nexcept SystemExit as exc:\n    assert not exc.code, exc.code\n")
    assert "planexec.skills.testing" in mods  # the run did happen
    heavy = {"dartpy", "cv2", "matplotlib", "planexec.hw.sim", "planexec.perception.corner.search",
             "planexec.skills.locate", "planexec.skills.calibration", "numpy",
             "planexec.skills.manipulation", "planexec.memory"}
    assert not heavy & mods, sorted(heavy & mods)


def test_looking_up_a_skill_imports_only_its_module_and_an_unknown_one_imports_all():
    mods = _modules_after("from planexec.skills.base import registry\n"
                          "assert registry.get('NOOP').name == 'NOOP'\n")
    assert "planexec.skills.testing" in mods
    assert "planexec.skills.calibration" not in mods
    mods = _modules_after("from planexec.skills.base import registry\n"
                          "assert 'NO_SUCH_SKILL' not in registry\n")
    assert "planexec.skills.calibration" in mods


def test_a_simulation_without_a_fault_file_imports_no_fault_spec():
    mods = _modules_after("from planexec.hw.sim.simulator import Simulator\n"
                          "from planexec.bundled import DEFAULT_SCENE\n"
                          "Simulator.from_scene(DEFAULT_SCENE, seed=0)\n")
    assert "planexec.hw.sim.injector" in mods  # the simulator was built
    assert "planexec.hw.sim.faults" not in mods
