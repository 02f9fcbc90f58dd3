"""FOCUS_CHECK on the DART simulator (docs/envelope.md item 17): one auto-focus on the
hand-mark at the park finds a drifted focus pot offset and refits it; an undrifted one
is left alone. Truth is read here only to score what the robot did."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from sim_scenes import scene

from planexec.exec import MemorySink, Trace
from planexec.exec.runner import Executor
from planexec.hw.sim import Simulator
from planexec.perception.focus_check import range_shift
from planexec.plan import load_plan
from planexec.session import rig_from_simulator, run_trial
from planexec.units import INCH

CHECK = "plan: F\nsteps:\n  - {skill: FOCUS_CHECK, save: focus}\n"


def check_on(tmp_path: Path, focus_drift: str | None) -> tuple[Simulator, Executor, Any]:
    """FOCUS_CHECK alone on the default scene, its focus pot offset believed
    ``focus_drift`` off (None: believed right); returns the simulator, the executor
    and the run's report."""
    data = scene()
    data["camera"]["drift"] = {"pan_pot_offset": "2 mrad", "tilt_pot_offset": "-3 mrad",
                               **({"focus_offset": focus_drift} if focus_drift else {})}
    sim = Simulator.from_scene(data, seed=4)
    rig = rig_from_simulator(sim, None)
    executor = Executor(hardware=rig.hardware, world=rig.world, seed=0,
                        trace=Trace([MemorySink()]), believed=rig.believed)
    plan = tmp_path / "plan.yaml"
    plan.write_text(CHECK, encoding="utf-8")
    return sim, executor, executor.run(load_plan(plan))


def test_a_camera_whose_focus_pot_is_believed_right_is_not_recalibrated(tmp_path):
    sim, executor, report = check_on(tmp_path, None)
    assert report.ok, report.summary()
    check = report.saved["focus"]
    assert not check.drifted and not check.updated
    assert abs(check.disagreement) < check.bound
    assert executor.ctx.run.camera is None        # the run's model stands
    assert check.focus_offset == sim.believed.camera.focus_offset


def test_a_drifted_focus_pot_offset_is_found_and_refitted_from_one_focus(tmp_path):
    sim, executor, report = check_on(tmp_path, "-0.008 in")
    assert report.ok, report.summary()
    check = report.saved["focus"]
    true = sim.truth.camera_params().focus_offset
    # 0.008 in of image distance moves the range in focus 2.3 in at the hand-mark's 35 in
    assert abs(range_shift(sim.believed.camera, true - sim.believed.camera.focus_offset,
                           check.predicted)) > 2 * INCH
    assert check.drifted and check.updated
    learned = executor.ctx.run.camera
    assert learned is not None and learned.focus_offset == check.focus_offset
    assert abs(learned.focus_offset - true) < 0.0015 * INCH    # from 0.008 in


def test_stack_under_a_focus_pot_drift_recalibrates_and_stacks():
    # envelope family seed 100 (tune range) with the focus pot drifting from the first
    # reading (0.012 in with the scene's own): before item 17 the height shift, the loop
    # and the final check erred together, (e) then (d) 0.117 in off by item 15's allowance
    sink = MemorySink()
    trial = run_trial("stack", family="envelope", seed=100, sinks=[sink], faults={
        "faults": [{"kind": "pot_drift", "command": "read_pots", "focus": "0.005 in"}]})
    checks = [r for r in sink.records
              if r.get("kind") == "calibration" and r.get("what") == "focus_check"]
    assert [r["step"] for r in checks] == ["STACK/focus", "STACK/focus_again"]
    assert checks[0]["drifted"] and checks[0]["updated"]
    assert not checks[1]["drifted"]           # the refitted model agrees at the end
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")


def test_stack_on_a_scene_without_focus_drift_does_not_recalibrate():
    # envelope family seed 29 (tune range): its focus pot offset is believed 0.0003 in off
    sink = MemorySink()
    trial = run_trial("stack", family="envelope", seed=29, sinks=[sink])
    checks = [r for r in sink.records
              if r.get("kind") == "calibration" and r.get("what") == "focus_check"]
    assert len(checks) == 2 and not any(r["drifted"] or r["updated"] for r in checks)
    assert not [r for r in sink.records
                if r.get("kind") == "run_state" and r.get("field") == "camera"]
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
