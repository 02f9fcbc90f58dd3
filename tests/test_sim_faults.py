"""Injected hardware faults act as the hardware would, and every one is recorded."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from sim_scenes import scene

from planexec.errors import ArmStopped, FaultFileError, GripSlipped, PotNoise, WindowReadError
from planexec.geometry.frames import HandPose
from planexec.hw.sim import Simulator
from planexec.hw.window import Clips, Window
from planexec.units import INCH

FAULT_DIR = Path(__file__).resolve().parents[1] / "planexec" / "data" / "faults"


def _sim(faults: dict | str | Path, seed: int = 0) -> Simulator:
    return Simulator.from_scene(scene(exact_arm=True), seed=seed, faults=faults)


def _over_b(sim: Simulator, z: float) -> HandPose:
    b = sim.truth.cube_poses()["B"]
    return HandPose(b.centre[0], b.centre[1], z, b.yaw)


def test_arm_stops_mid_trajectory_and_reports_where() -> None:
    sim = _sim({"faults": [{"kind": "arm_stop", "command": "move_to", "occurrence": 2,
                            "at_fraction": 0.5}]})
    sim.arm.move_to(HandPose(0.0, 5 * INCH, 6 * INCH, 0.0))  # the first move is fine
    goal = HandPose(-6 * INCH, 0.0, 4 * INCH, 0.0)
    with pytest.raises(ArmStopped) as info:
        sim.arm.move_to(goal)
    assert info.value.details["fraction"] == 0.5
    pose = sim.arm.hand_pose()
    # stopped between start and goal, and the arm model knows where
    assert -6 * INCH + 0.5 * INCH < pose.x < -0.5 * INCH
    assert pose.x == pytest.approx(sim.truth.hand_pose().x, abs=0.2e-3)
    assert [f["kind"] for f in sim.faults_injected] == ["arm_stop"]
    assert sim.faults_injected[0]["command"] == "arm.move_to"
    sim.arm.move_to(goal)  # a transient: the next command works (5.1.6)
    assert sim.arm.hand_pose().x == pytest.approx(goal.x, abs=1e-4)


@pytest.mark.parametrize(("kind", "expect_touch"), [("touch_dead", False), ("touch_stuck", True)])
def test_touch_sensor_faults(kind: str, expect_touch: bool) -> None:
    sim = _sim({"faults": [{"kind": kind, "finger": 1}, {"kind": kind, "finger": 2}]})
    sim.arm.move_to(HandPose(-5 * INCH, 5 * INCH, 2 * INCH, 0.0))
    assert sim.hand.touch_sensors() == (expect_touch, expect_touch)
    res = sim.hand.close_until_touch(0.1)
    if expect_touch:  # stuck: the reflex stops the fingers at once, still wide open
        assert res.touched and res.opening > 2.3 * INCH
    else:  # dead: the fingers close fully and nothing is reported
        assert not res.touched and res.opening < 0.5e-3
    assert len(sim.faults_injected) == 2


def test_grip_slip_drops_the_cube_and_is_reported() -> None:
    sim = _sim({"faults": [{"kind": "grip_slip", "command": "lift"}]})
    sim.arm.lift(0.5 * INCH)  # nothing held: the slip cannot happen yet, not consumed
    sim.arm.move_to(_over_b(sim, 0.75 * 1.5 * INCH))
    assert sim.hand.grip(5.0).force_reached
    with pytest.raises(GripSlipped):
        sim.arm.lift(2 * INCH)
    assert sim.truth.held_cube() is None
    sim.step(0.5)
    assert sim.truth.cube_poses()["B"].centre[2] < 1.0 * INCH  # back on the table
    assert [f["kind"] for f in sim.faults_injected] == ["grip_slip"]


def test_window_read_fails_then_recovers() -> None:
    sim = _sim({"faults": [{"kind": "window_fail", "occurrence": 2, "reads": 1}]})
    w = Window(166, 128)
    sim.camera.read_window(w, Clips.open())
    with pytest.raises(WindowReadError):
        sim.camera.read_window(w, Clips.open())
    assert sim.camera.read_window(w, Clips.open()).shape == (18, 18)


def test_pot_noise_burst_fails_the_a1_check_for_a_while() -> None:
    sim = _sim({"faults": [{"kind": "pot_noise", "scale": 50, "duration": "1 s"}]})
    with pytest.raises(PotNoise):
        sim.camera.read_pots()
    sim.step(1.1)
    sim.camera.read_pots()  # the burst is over


def test_lighting_and_pot_drift_change_what_the_camera_reports() -> None:
    base = _sim({"faults": []})
    sim = _sim({"faults": [{"kind": "lighting", "factor": 0.5},
                           {"kind": "pot_drift", "pan": "2 mrad"}]})
    w = Window(166, 150, 40, 40)
    a = base.camera.read_window(w, Clips.open()).astype(int)
    b = sim.camera.read_window(w, Clips.open()).astype(int)
    assert b.mean() < 0.7 * a.mean()
    d_pan = sim.camera.read_pots().pan - base.camera.read_pots().pan
    scale = base.believed.camera.pan_pot_scale
    assert d_pan == pytest.approx(-2e-3 / scale, abs=2.0)


def _stack_a_on_b(faults: dict) -> tuple[Simulator, np.ndarray]:
    """Grip A, set it down on B by force, let go; returns the sim and B's start."""
    objects = [{"name": "B", "size": "1.5 in", "position": ["2 in", "0 in"]},
               {"name": "A", "size": "1.25 in", "position": ["-2 in", "0.5 in"]}]
    sim = Simulator.from_scene(scene(exact_arm=True, objects=objects), seed=0, faults=faults)
    t = sim.truth
    a = t.cube_poses()["A"]
    sim.arm.move_to(HandPose(a.centre[0], a.centre[1], 0.75 * 1.25 * INCH, 0.0))
    assert sim.hand.grip(5.0).force_reached
    b0 = np.array(t.cube_poses()["B"].centre)
    sim.arm.move_to(HandPose(b0[0], b0[1], 1.5 * INCH + 0.75 * 1.25 * INCH + 0.3 * INCH, 0.0))
    sim.arm.move_down_until_force(5.0, 1 * INCH)
    sim.hand.open_to(2.4 * INCH)
    sim.step(0.5)
    return sim, b0


def test_bottom_cube_is_bumped_when_a_cube_is_set_on_it() -> None:
    sim, b0 = _stack_a_on_b({"faults": [{"kind": "cube_bump", "distance": "0.2 in"}]})
    moved = np.linalg.norm(np.array(sim.truth.cube_poses()["B"].centre)[:2] - b0[:2])
    assert moved > 1e-3
    assert [f["kind"] for f in sim.faults_injected] == ["cube_bump"]
    assert sim.faults_injected[0]["cube"] == "B"
    assert 0.5e-3 < sim.faults_injected[0]["moved"] <= moved + 1e-3


def test_without_the_bump_the_bottom_cube_stays_put() -> None:
    sim, b0 = _stack_a_on_b({"faults": []})
    t = sim.truth
    assert np.linalg.norm(np.array(t.cube_poses()["B"].centre) - b0) < 0.2e-3
    assert t.cube_poses()["A"].centre[2] == pytest.approx(1.5 * INCH + 0.625 * INCH, abs=0.5e-3)
    assert sim.faults_injected == []


def test_probability_triggers_repeat_with_the_seed() -> None:
    faults = {"faults": [{"kind": "window_fail", "probability": 0.3, "times": 100}]}

    def pattern(seed: int) -> list[bool]:
        sim = _sim(faults, seed=seed)
        out = []
        for _ in range(30):
            try:
                sim.camera.read_window(Window(100, 100), Clips.open())
                out.append(False)
            except WindowReadError:
                out.append(True)
        return out

    a, b, c = pattern(1), pattern(1), pattern(2)
    assert a == b and a != c
    assert 2 <= sum(a) <= 20


def test_time_trigger_waits_for_the_clock() -> None:
    sim = _sim({"faults": [{"kind": "window_fail", "at_time": "3 s"}]})
    sim.camera.read_window(Window(100, 100), Clips.open())
    sim.step(3.0)
    with pytest.raises(WindowReadError):
        sim.camera.read_window(Window(100, 100), Clips.open())
    assert math.isclose(sim.faults_injected[0]["time"], sim.clock.now, abs_tol=0.1)


BAD_FAULTS = {
    "unknown-kind": ("faults:\n  - kind: meteor\n", 2, "meteor"),
    "two-triggers": ("faults:\n  - kind: arm_stop\n    occurrence: 2\n    probability: 0.5\n",
                     2, "at most one"),
    "unknown-command": ("faults:\n  - kind: arm_stop\n    command: dance\n", 3, "dance"),
    "unknown-key": ("faults:\n  - kind: lighting\n    factor: 0.5\n    colour: red\n", 4,
                    "colour"),
}


@pytest.mark.parametrize(("text", "line", "message"), BAD_FAULTS.values(), ids=BAD_FAULTS.keys())
def test_bad_fault_file_is_located(tmp_path: Path, text: str, line: int, message: str) -> None:
    path = tmp_path / "faults.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(FaultFileError) as info:
        _sim(path)
    assert message in info.value.message
    assert info.value.line == line


@pytest.mark.parametrize("path", sorted(FAULT_DIR.glob("*.yaml")), ids=lambda p: p.stem)
def test_shipped_fault_files_load(path: Path) -> None:
    _sim(path)
