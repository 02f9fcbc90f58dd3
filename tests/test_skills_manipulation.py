"""The manipulation skills' world-model update timing (thesis 5.1.6-5.1.7) and the
grasp geometry (5.2 c-e): on test doubles, and one pick-and-place on the simulator."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from exec_support import kinds, load, run
from grasp_support import run_plan_on_sim

from planexec.errors import ArmStopped, HardwareFault
from planexec.geometry.frames import finger_outward
from planexec.geometry.hand import HAND
from planexec.hw.protocols import GripResult, MoveResult
from planexec.skills import grasp_geometry as gg
from planexec.skills.base import registry
from planexec.skills.testing import FakeArm, FakeHand, fake_hardware
from planexec.units import INCH
from planexec.world import InHand, WorldModel

CUBE = 1.25 * INCH
SCENES = Path(__file__).resolve().parents[1] / "planexec" / "data" / "scenes"


def _world(**a: Any) -> WorldModel:
    """A on B on the table, A as given."""
    pose = {"x": 0.0, "y": 0.0, "z": 0.05}
    b = {"name": "B", "size": 1.5 * INCH, "ctc": pose, "ctc_status": "fresh", "supports": "A"}
    wm = WorldModel.from_objects([
        {"name": "A", "size": CUBE, "ctc": pose, "ctc_status": "fresh", "support": "B", **a},
        b])
    return wm


def _on_table() -> WorldModel:
    """A alone on the table, not held: the start of a grip."""
    wm = _world(supports=None)
    with wm.transaction("test", "setup"):
        wm.set_supported("B", None)
        wm.set_support("A", "table")
    return wm


def _held(wm: WorldModel, firmly: bool = True) -> WorldModel:
    with wm.transaction("test", "setup"):
        wm.set_held("A")
        wm.set_firmly_held("A", firmly)
        wm.set_in_hand("A", InHand(along_x=0.0, along_y=0.002))
    return wm


def _plan(tmp_path: Path, *steps: str) -> Any:
    body = "\n".join(f"  - {s}" for s in steps)
    return load(tmp_path, f"plan: T\nsteps:\n{body}\n")


def _seq(records: list[dict[str, Any]], op: str) -> int:
    return next(r["seq"] for r in kinds(records, "world") for e in r["ops"] if e["op"] == op)


def _command_seq(records: list[dict[str, Any]], command: str) -> int:
    return next(r["seq"] for r in kinds(records, "hardware") if r["command"] == command)


# ------------------------------------------------------------------------ UNGRASP


def test_ungrasp_refuses_to_open_on_an_unstable_cube(tmp_path: Path) -> None:
    wm = _held(_world(stable=False, support=None))
    hw = fake_hardware()
    report, records, _ = run(_plan(tmp_path, "{skill: UNGRASP}"), wm=wm, hardware=hw)
    assert str(report.status) == "failed"
    assert "open_to" not in hw.hand.commands
    assert wm.held == "A" and wm.object("A").firmly_held


def test_ungrasp_clears_wm12_before_opening_then_stores_htc_and_clears_wm1(
        tmp_path: Path) -> None:
    wm = _held(_world())
    hw = fake_hardware()
    report, records, _ = run(_plan(tmp_path, "{skill: UNGRASP}"), wm=wm, hardware=hw)
    assert str(report.status) == "succeeded"
    assert _seq(records, "set_firmly_held") < _command_seq(records, "open_to") \
        < _seq(records, "set_htc") <= _seq(records, "clear_held")
    a = wm.object("A")
    pose = hw.arm.hand_pose()
    # WM8 is the cube's centre by the arm model: below the hand by the grasp offset,
    # and off the reference point by the remaining error along the hand-mark (WM4)
    assert a.htc_known and a.htc.z == pytest.approx(pose.z - CUBE / 4)
    assert a.htc.y == pytest.approx(pose.y - 0.002) and a.htc.x == pytest.approx(pose.x)
    assert wm.held is None and a.in_hand is None


class _StuckHand(FakeHand):
    def open_to(self, distance: float) -> float:
        self.commands.append("open_to")
        raise HardwareFault("the fingers did not open")


def test_a_failed_release_clears_wm12_but_keeps_wm1(tmp_path: Path) -> None:
    wm = _held(_world())
    hw = fake_hardware()
    hw.hand = _StuckHand()
    report, _, _ = run(_plan(tmp_path, "{skill: UNGRASP}"), wm=wm, hardware=hw)
    assert str(report.status) == "failed"
    assert wm.held == "A" and not wm.object("A").firmly_held


# --------------------------------------------------------------------------- LIFT


def test_lift_marks_the_cube_loose_before_the_command_and_frees_its_support_after(
        tmp_path: Path) -> None:
    wm = _held(_world())
    report, records, _ = run(_plan(tmp_path, "{skill: LIFT}"), wm=wm)
    assert str(report.status) == "succeeded"
    lift = _command_seq(records, "lift")
    for op in ("set_support", "set_stable", "mark_ctc_stale"):
        assert _seq(records, op) < lift
    assert _seq(records, "set_supported") > lift
    a = wm.object("A")
    assert a.support is None and not a.stable and a.ctc_status == "stale"
    assert wm.object("B").supports is None


class _StoppingArm(FakeArm):
    def lift(self, height: float) -> MoveResult:
        self.commands.append("lift")
        self.pose = self.pose.moved(dz=height / 2)  # half way up, then the stop
        raise ArmStopped("stopped mid-lift")

    def move_incremental(self, dx: float, dy: float, dz: float = 0.0,
                         dyaw: float = 0.0) -> MoveResult:
        self.commands.append("move_incremental")
        raise ArmStopped("stopped mid-correction")


def test_a_failed_lift_keeps_the_before_updates_and_the_support_pointer(
        tmp_path: Path) -> None:
    wm = _held(_world())
    hw = fake_hardware()
    hw.arm = _StoppingArm(hw.clock)
    start = hw.arm.pose.z
    report, _, _ = run(_plan(tmp_path, "{skill: LIFT}"), wm=wm, hardware=hw)
    assert str(report.status) == "failed"
    # LIFT is not idempotent, but the policy's retries resume it (5.1.6): from where the
    # arm stopped towards the height fixed when it began, never beyond it
    assert hw.arm.commands.count("lift") == 4
    assert start < hw.arm.pose.z < start + 0.5 * INCH
    assert wm.object("A").support is None and wm.object("B").supports == "A"


# ------------------------------------------------------------------------ PUTDOWN


@pytest.mark.parametrize(("onto", "stable"), [("table", True), ("B", False)])
def test_putdown_points_the_support_at_the_cube_first_and_sets_wm10_after(
        tmp_path: Path, onto: str, stable: bool) -> None:
    wm = _held(_world(support=None, stable=False))
    with wm.transaction("test", "setup"):
        wm.set_supported("B", None)
    report, records, _ = run(_plan(tmp_path, f"{{skill: PUTDOWN, args: {{onto: {onto}}}}}"),
                             wm=wm)
    assert str(report.status) == "succeeded"
    down = _command_seq(records, "move_down_until_force")
    if onto == "B":
        assert _seq(records, "set_supported") < down
        assert wm.object("B").supports == "A"
    assert _seq(records, "set_support") > down
    # on a cube, stability needs the stacking task's visual check (rule II)
    assert wm.object("A").support == onto and wm.object("A").stable is stable


class _NoFloorArm(FakeArm):
    def move_down_until_force(self, threshold: float, max_travel: float) -> MoveResult:
        self.commands.append("move_down_until_force")
        return self._moved(self.pose.moved(dz=-max_travel), 1.0, stopped_by_force=False)


def test_putdown_without_a_support_felt_fails_and_sets_no_support(tmp_path: Path) -> None:
    wm = _held(_world(support=None, stable=False))
    hw = fake_hardware()
    hw.arm = _NoFloorArm(hw.clock)
    report, _, _ = run(_plan(tmp_path, "{skill: PUTDOWN}"), wm=wm, hardware=hw)
    assert str(report.status) == "failed"
    assert report.failure["code"] == "hardware.grip_failed"
    assert wm.object("A").support is None and not wm.object("A").stable


# ------------------------------------------------------------------------- MOVETO


@pytest.mark.parametrize("firmly", [True, False], ids=["firmly-held", "wm1-only"])
def test_moveto_loosens_a_firmly_held_cube_before_moving(tmp_path: Path, firmly: bool) -> None:
    wm = _held(_world(), firmly=firmly)
    report, records, hw = run(
        _plan(tmp_path, "{skill: MOVETO, args: {x: '3 in', y: '2 in', z: '4 in'}}"), wm=wm)
    assert str(report.status) == "succeeded"
    pose = hw.arm.hand_pose()
    assert (pose.x, pose.y, pose.z) == pytest.approx((3 * INCH, 2 * INCH, 4 * INCH))
    a = wm.object("A")
    if firmly:
        assert _seq(records, "mark_ctc_unknown") < _command_seq(records, "move_to") \
            < _seq(records, "set_supported")
        assert not a.stable and a.ctc_status == "unknown" and a.support is None
        assert wm.object("B").supports is None
    else:  # WM12 unset: the cube does not move with the hand
        assert a.stable and a.ctc_status == "fresh" and wm.object("B").supports == "A"


# --------------------------------------------------------------------- GRIP, CORRECT


class _WeakHand(FakeHand):
    def grip(self, force_threshold: float) -> GripResult:
        self.commands.append("grip")
        return GripResult(False, 0.0)


def test_a_failed_grip_keeps_wm1_and_leaves_wm12_unset(tmp_path: Path) -> None:
    wm = _on_table()
    hw = fake_hardware()
    hw.hand = _WeakHand()
    report, records, _ = run(_plan(tmp_path, "{skill: GRIP, args: {object: A}}"), wm=wm,
                             hardware=hw)
    assert str(report.status) == "failed"
    assert _seq(records, "set_held") < _command_seq(records, "grip")
    assert wm.held == "A" and not wm.object("A").firmly_held


def test_a_stopped_correction_is_not_blindly_repeated(tmp_path: Path) -> None:
    hw = fake_hardware()
    hw.arm = _StoppingArm(hw.clock)
    report, _, _ = run(_plan(tmp_path, "{skill: CORRECT, args: {dx: '0.2 in'}}"),
                       hardware=hw)
    assert str(report.status) == "failed"
    # the default policy retries arm stops, but only of idempotent skills
    assert hw.arm.commands.count("move_incremental") == 1
    assert not registry.get("CORRECT").idempotent


# ------------------------------------------------------------------- the geometry


@pytest.mark.parametrize("cube_yaw_deg", [-44.0, -12.0, 0.0, 8.0, 30.0])
def test_the_mvvf_is_the_face_turned_most_to_the_camera(cube_yaw_deg: float) -> None:
    camera = (0.0, -0.6, 0.4)
    yaw = math.radians(cube_yaw_deg)
    best = gg.mvvf_normal_angle(0.0, 0.0, yaw, camera)
    to_cam = math.atan2(camera[1], camera[0])
    normals = [yaw + k * math.pi / 2 for k in range(4)]
    assert min(abs(math.remainder(n - to_cam, 2 * math.pi)) for n in normals) == \
        pytest.approx(abs(math.remainder(best - to_cam, 2 * math.pi)))
    assert abs(math.remainder(best - yaw, math.pi / 2)) < 1e-9


@pytest.mark.parametrize(("facing", "touched", "expected"), [
    (2, 2, CUBE / 2), (2, 1, 2 * INCH - CUBE / 2), (2, None, 1 * INCH),
    (1, 1, CUBE / 2), (1, 2, 2 * INCH - CUBE / 2)])
def test_the_hand_mark_plane_follows_from_the_touched_face(
        facing: int, touched: int | None, expected: float) -> None:
    centre = np.array([0.1, 0.2, 0.02])
    n, d = gg.mark_plane(centre, CUBE, 0.3, 2 * INCH, facing, touched, HAND)
    assert d - float(n @ centre) == pytest.approx(expected + HAND.finger_thickness)
    assert float(n @ finger_outward(0.3, facing)) == pytest.approx(1.0)


def test_the_hand_error_is_the_shift_of_the_found_corners() -> None:
    predicted = (np.array([0.01, 0.0, 0.02]), np.array([-0.01, 0.0, 0.02]))
    shift = np.array([0.002, -0.001, 0.0005])
    found = (predicted[0] + shift, predicted[1] + shift)
    err = gg.hand_error(found, predicted, (0.0, 0.05, 0.03), 0.0, (0.001, 0.05, 0.03))
    assert (err.dx, err.dy, err.dz) == pytest.approx((0.001, -0.001, 0.0005))
    assert err.max_abs == pytest.approx(0.001)
    assert (err.along_x, err.along_y) == pytest.approx((0.001, -0.001))
    assert err.width == pytest.approx(0.02) and err.height_gap == pytest.approx(0.0)


# -------------------------------------------------------------- on the simulator

PICK_FROM_STACK = """
plan: PICK_FROM_STACK
steps:
  - {id: grasp, plan: grasp, args: {cube: A}}
  - {id: lift, skill: LIFT}
  - {id: away, skill: MOVETO, args: {x: "-4 in", y: "3 in"}}
  - {id: down, skill: PUTDOWN, args: {onto: table, max_travel: "3 in"}}
  - {id: release, skill: UNGRASP}
"""


def test_a_cube_taken_off_a_stack_is_put_on_the_table_and_released(tmp_path: Path) -> None:
    plan = tmp_path / "pick.yaml"
    plan.write_text(PICK_FROM_STACK, encoding="utf-8")
    run = run_plan_on_sim(plan, SCENES / "stacked.yaml")
    assert str(run.report.status) == "succeeded", run.report.failure
    assert run.sim.truth.supports()["A"] == "table"
    (lift,) = [r["seq"] for r in run.hardware("lift")]
    before = [seq for seq, e in run.ops("set_support") if e["args"]["support"] is None]
    assert before and before[0] < lift
    freed = [seq for seq, e in run.ops("set_supported") if e["args"]["object"] == "B"]
    assert freed and freed[0] > lift
    a = run.world.object("A")
    assert a.support == "table" and a.stable and run.world.held is None and a.htc_known
    x, y, _ = run.sim.truth.cube_poses()["A"].centre
    # WM8 (the arm model's cube centre) within the arm's accuracy of the truth
    assert math.hypot(a.htc.x - x, a.htc.y - y) < 0.6 * INCH


def test_a_release_after_a_failed_grip_stores_no_htc(tmp_path: Path) -> None:
    wm = _held(_world(), firmly=False)
    report, _, _ = run(_plan(tmp_path, "{skill: UNGRASP}"), wm=wm)
    assert str(report.status) == "succeeded"
    a = wm.object("A")
    assert wm.held is None and not a.htc_known and a.in_hand is None


class _FrictionHand(FakeHand):
    """One cushion stays under the threshold unless the squeeze is hard enough."""

    def grip(self, force_threshold: float) -> GripResult:
        self.commands.append(f"grip {force_threshold:g}")
        return GripResult(force_threshold > 8.0, CUBE)


def test_a_grip_held_back_by_friction_squeezes_once_harder(tmp_path: Path) -> None:
    wm = _on_table()
    hw = fake_hardware()
    hw.hand = _FrictionHand()
    report, _, _ = run(_plan(tmp_path, "{skill: GRIP, args: {object: A}}"), wm=wm, hardware=hw)
    assert str(report.status) == "succeeded"
    assert hw.hand.commands == ["grip 5", "grip 10"]
    assert wm.object("A").firmly_held
