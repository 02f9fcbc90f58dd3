"""The simulated world's physics does what the thesis' tasks rely on (1.3, 2.1.4, 5.2, 6.4)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from sim_scenes import cube, exact_sim

from planexec.geometry.frames import HandPose
from planexec.geometry.hand import HAND
from planexec.units import INCH


def _hand_frame(sim, name: str) -> np.ndarray:
    """The cube's centre in the true hand frame."""
    t = sim.truth
    h = t.hand_pose()
    c = np.array(t.cube_poses()[name].centre) - np.array([h.x, h.y, h.z])
    cy, sy = math.cos(h.yaw), math.sin(h.yaw)
    return np.array([cy * c[0] + sy * c[1], -sy * c[0] + cy * c[1], c[2]])


def _over(sim, name: str, z: float, dx: float = 0.0) -> HandPose:
    p = sim.truth.cube_poses()[name]
    x, y, _ = p.centre
    return HandPose(x + dx * math.cos(p.yaw), y + dx * math.sin(p.yaw), z, p.yaw)


@pytest.mark.parametrize("step", ["1 ms", "2 ms"])
@pytest.mark.parametrize(("offset_mm", "falls"), [(22.0, True), (2.0, False)],
                         ids=["22mm-off-falls", "2mm-off-stays"])
def test_cube_on_cube_falls_only_past_the_edge(offset_mm: float, falls: bool,
                                               step: str) -> None:
    # B's half width is 19.05 mm: 22 mm puts A's centre of mass 3 mm past B's edge (1.3)
    sim = exact_sim(objects=[
        cube("B", "1.50 in", "0 in", "0 in"),
        cube("A", "1.25 in", f"{offset_mm} mm", "0 in", support="B"),
    ], physics={"timestep": step})
    sim.step(1.0)
    a = sim.truth.cube_poses()["A"]
    if falls:
        assert a.centre[2] < 1.25 * INCH  # on the table now (or leaning), not on B
    else:
        assert a.centre[2] == pytest.approx(1.5 * INCH + 1.25 * INCH / 2, abs=0.5e-3)
        assert a.centre[0] == pytest.approx(offset_mm * 1e-3, abs=0.5e-3)


@pytest.mark.parametrize("step", ["1 ms", "2 ms"])
def test_touch_trips_within_half_a_millimetre_of_first_contact(step: str) -> None:
    sim = exact_sim(physics={"timestep": step})
    size = 1.5 * INCH
    d = 4e-3  # hand off-centre along the closing axis: finger 1 reaches the cube first
    sim.arm.move_to(_over(sim, "B", 0.75 * size, dx=d))
    before = np.array(sim.truth.cube_poses()["B"].centre)
    res = sim.hand.close_until_touch()
    assert res.touched and res.sensors == (True, False)
    # finger 1's cushion meets the face at half-opening size/2 + d
    assert res.opening == pytest.approx(size + 2 * d, abs=0.5e-3)
    moved = np.linalg.norm(np.array(sim.truth.cube_poses()["B"].centre) - before)
    assert moved < 0.5e-3  # the touch is light: the heavy cube is not pushed (5.2 b)
    assert sim.hand.touch_sensors()[0]


def test_fingers_closing_off_centre_sweep_the_cube_to_the_middle() -> None:
    sim = exact_sim()
    sim.arm.move_to(_over(sim, "B", 0.75 * 1.5 * INCH, dx=10e-3))
    res = sim.hand.grip(5.0)
    assert res.force_reached
    assert res.opening == pytest.approx(1.5 * INCH, abs=0.3e-3)
    # fig. 30: the cube ends centred between the fingers whatever its start
    assert abs(_hand_frame(sim, "B")[0]) < 0.5e-3


def test_gripped_cube_carried_and_set_down_without_slip() -> None:
    sim = exact_sim()
    s = 1.5 * INCH
    sim.arm.move_to(_over(sim, "B", 0.75 * s))
    assert sim.hand.grip(5.0).force_reached
    assert sim.truth.held_cube() == "B"
    rel0 = _hand_frame(sim, "B")
    sim.arm.lift(5 * INCH)
    assert sim.truth.cube_poses()["B"].centre[2] == pytest.approx(s / 2 + 5 * INCH, abs=1e-3)
    p = sim.arm.hand_pose()
    sim.arm.move_to(HandPose(p.x - 10 * INCH, p.y, p.z, p.yaw))
    res = sim.arm.move_down_until_force(5.0, 6 * INCH)
    assert res.stopped_by_force
    slip = np.linalg.norm(_hand_frame(sim, "B") - rel0)
    assert slip < 1e-3
    sim.hand.open_to(HAND.max_opening)
    assert sim.truth.held_cube() is None
    sim.step(0.3)
    b = sim.truth.cube_poses()["B"]
    assert b.centre[2] == pytest.approx(s / 2, abs=0.3e-3)  # resting on the table
    assert b.centre[0] == pytest.approx(-10 * INCH + 1.5 * INCH, abs=1e-3)


@pytest.mark.parametrize("holding", [False, True], ids=["empty-hand", "cube-in-hand"])
def test_move_down_until_force_stops_at_the_surface(holding: bool) -> None:
    sim = exact_sim()
    s = 1.5 * INCH
    if holding:
        sim.arm.move_to(_over(sim, "B", 0.75 * s))
        sim.hand.grip(5.0)
        sim.arm.lift(0.5 * INCH)
    else:
        sim.arm.move_to(HandPose(-5 * INCH, 5 * INCH, 2 * INCH, 0.0))
    res = sim.arm.move_down_until_force(4.0, 4 * INCH)
    assert res.stopped_by_force
    if holding:
        bottom = sim.truth.cube_poses()["B"].centre[2] - s / 2
    else:
        bottom = sim.truth.hand_pose().z - HAND.sensor_height  # the fingertips
    assert bottom == pytest.approx(0.0, abs=0.5e-3)
    # the arm model saw the same stop (no coordination error here)
    assert res.pose.z == pytest.approx(sim.truth.hand_pose().z, abs=0.5e-3)


def test_move_down_without_anything_below_runs_its_travel() -> None:
    sim = exact_sim()
    sim.arm.move_to(HandPose(-5 * INCH, 5 * INCH, 4 * INCH, 0.0))
    res = sim.arm.move_down_until_force(4.0, 1 * INCH)
    assert not res.stopped_by_force
    assert res.pose.z == pytest.approx(3 * INCH, abs=0.2e-3)


def test_closing_on_nothing_ends_with_the_fingers_together() -> None:
    sim = exact_sim()
    sim.arm.move_to(HandPose(-5 * INCH, 5 * INCH, 2 * INCH, 0.0))
    res = sim.hand.close_until_touch(0.1)
    # 6.4: the fingers miss, close till they touch each other, the sensors activate
    assert res.touched and res.opening < 0.5e-3
    grip = sim.hand.open_to(HAND.max_opening)
    assert grip == pytest.approx(HAND.max_opening, abs=0.2e-3)
    assert not sim.hand.grip(5.0).force_reached
    assert sim.truth.held_cube() is None


def test_enabled_touch_sensor_stops_a_move_at_the_contact() -> None:
    sim = exact_sim(objects=[cube("B", "1.50 in", "0 in", "0 in"),
                             cube("A", "1.25 in", "0 in", "0 in", support="B")])
    s = 1.5 * INCH
    sim.arm.move_to(_over(sim, "B", 0.75 * s))  # fingers open around the stack
    before = {n: np.array(p.centre) for n, p in sim.truth.cube_poses().items()}
    res = sim.arm.move_to(_over(sim, "B", 0.75 * s, dx=20e-3), stop_on_touch=True)
    # finger 1's cushion meets the stack's -x face on the way: the reflex stops the arm
    assert res.stopped_by_touch
    pad_x = _hand_frame(sim, "B")[0] + sim.hand.opening() / 2  # finger 1 to the centre
    assert pad_x == pytest.approx(s / 2, abs=0.5e-3) or pad_x == pytest.approx(
        1.25 * INCH / 2, abs=0.5e-3)
    for n, p in sim.truth.cube_poses().items():
        assert np.linalg.norm(np.array(p.centre) - before[n]) < 0.5e-3


def test_cushions_can_grip_a_cube_their_sensors_miss() -> None:
    # fig. 38 c: a large error along the fingers' width: the rubber closes on the cube's
    # edge but the sensors in the middle of the cushions do not touch it
    sim = exact_sim()
    p = sim.truth.cube_poses()["B"]
    d = 1.03 * INCH
    sim.arm.move_to(HandPose(p.centre[0] - d * math.sin(p.yaw), p.centre[1] + d * math.cos(p.yaw),
                             0.75 * 1.5 * INCH, p.yaw))
    res = sim.hand.close_until_touch()
    assert not res.touched
    assert res.opening == pytest.approx(1.5 * INCH, abs=0.5e-3)


@pytest.mark.parametrize("pose", [HandPose(0.0, -40 * INCH, 2 * INCH, 0.0),
                                  HandPose(0.0, 0.0, -1 * INCH, 0.0)],
                         ids=["out-of-reach", "through-the-table"])
def test_impossible_moves_are_refused_before_moving(pose: HandPose) -> None:
    from planexec.errors import IllegalCommand

    sim = exact_sim()
    before = sim.truth.hand_pose()
    with pytest.raises(IllegalCommand):
        sim.arm.move_to(pose)
    assert sim.truth.hand_pose() == before


def test_a_planned_move_into_a_cube_stops_on_the_opposing_force() -> None:
    from planexec.errors import ArmBlocked

    sim = exact_sim()
    s = 1.5 * INCH
    sim.hand.open_to(1.0 * INCH)
    sim.arm.move_to(_over(sim, "B", s + 2 * INCH))
    before = np.array(sim.truth.cube_poses()["B"].centre)
    with pytest.raises(ArmBlocked) as info:  # fig. 38 a: pressing the cube from above
        sim.arm.move_to(_over(sim, "B", s - 0.5 * INCH))
    assert info.value.details["reason"] == "opposing force"
    assert "hardware.arm_stopped" in ArmBlocked.family()  # routes for ArmStopped match it
    fingertips = sim.truth.hand_pose().z - HAND.sensor_height
    assert fingertips == pytest.approx(s, abs=1.5e-3)
    assert np.linalg.norm(np.array(sim.truth.cube_poses()["B"].centre) - before) < 1e-3


@pytest.mark.parametrize(("offset_mm", "falls"), [(22.0, True), (2.0, False)],
                         ids=["22mm-off-falls", "2mm-off-stays"])
def test_cube_released_on_a_cube_by_the_hand(offset_mm: float, falls: bool) -> None:
    sim = exact_sim(objects=[cube("B", "1.50 in", "2 in", "0 in"),
                             cube("A", "1.25 in", "-2 in", "0.5 in")])
    t = sim.truth
    sim.arm.move_to(_over(sim, "A", 0.75 * 1.25 * INCH))
    assert sim.hand.grip(5.0).force_reached
    sim.arm.lift(0.5 * INCH)
    b = t.cube_poses()["B"].centre
    a_yaw = t.cube_poses()["A"].yaw
    sim.arm.move_to(HandPose(b[0] + offset_mm * 1e-3, b[1], 1.5 * INCH + 0.9 * 1.25 * INCH, a_yaw))
    assert sim.arm.move_down_until_force(5.0, 1 * INCH).stopped_by_force
    sim.hand.open_to(HAND.max_opening)
    sim.arm.lift(2 * INCH)
    sim.step(1.0)
    a = t.cube_poses()["A"]
    if falls:
        assert a.centre[2] < 1.25 * INCH
    else:
        assert a.centre[2] == pytest.approx(1.5 * INCH + 0.625 * INCH, abs=0.5e-3)
        assert a.centre[0] - b[0] == pytest.approx(offset_mm * 1e-3, abs=0.5e-3)


@pytest.mark.parametrize("seed", [1, 4, 7, 17])
def test_blind_pick_and_place_with_coordination_errors(seed: int) -> None:
    """With the default errors the hand still closes on B, grips and sets it down: the
    hardware never stalls (these seeds once left the finger servo stuck on its stop)."""
    from sim_scenes import DEFAULT

    from planexec.hw.sim import Simulator

    sim = Simulator.from_scene(DEFAULT, seed=seed)
    b = sim.believed.object("B")
    sim.hand.open_to(HAND.max_opening)
    sim.arm.move_to(HandPose(b.x, b.y, b.z + 0.25 * b.size, b.yaw))
    touch = sim.hand.close_until_touch()
    assert touch.touched and b.size - 0.5e-3 < touch.opening < HAND.max_opening
    sim.hand.open_to(HAND.max_opening)
    assert sim.hand.grip(5.0).force_reached and sim.truth.held_cube() == "B"
    sim.arm.lift(0.5 * INCH)
    sim.arm.move_to(HandPose(b.x - 6 * INCH, b.y + 2 * INCH, b.z + 0.75 * b.size, b.yaw))
    assert sim.arm.move_down_until_force(5.0, 1 * INCH).stopped_by_force
    sim.hand.open_to(HAND.max_opening)
    assert sim.truth.supports()["B"] == "table"
