"""calibrate.yaml and the calibration skills on the DART simulator (thesis 4.4-4.6, B).

Truth is read here only to score what the robot did (the evaluator's side of the wall).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest
from sim_scenes import scene

from planexec.exec import MemorySink, Trace
from planexec.exec.runner import Executor
from planexec.geometry import camera as cm
from planexec.geometry.camera import CameraParams
from planexec.geometry.table import table_square
from planexec.hw.sim import Simulator
from planexec.perception.calibration import (
    HAND_HEIGHT,
    focus_disagreement,
    model_disagreement,
)
from planexec.perception.predict import facing_finger, hand_mark_centre
from planexec.plan import load_plan
from planexec.session import rig_from_simulator
from planexec.skills.calibration import (
    CLEARANCE,
    clear_positions,
    safe_height,
)
from planexec.skills.restate import rebase_correction
from planexec.skills.services import services
from planexec.skills.testing import FakeArm, fake_hardware
from planexec.units import INCH
from planexec.world import ObjectState, WorldModel

PLANS = Path(__file__).resolve().parents[1] / "planexec" / "data" / "plans"
CALIBRATE = PLANS / "calibrate.yaml"


def drifted_scene(**drift: str) -> dict[str, Any]:
    """The default scene (cubes A and B on the table) with its pot constants drifted by
    about 20 raster units and no arm error field: the coordination error is the
    camera's (4.4's assumption)."""
    data = scene()
    data["camera"]["drift"] = drift or {"pan_pot_offset": "12 mrad",
                                        "tilt_pot_offset": "-10 mrad"}
    data["arm"]["error_field"] = {"max": 0.0, "z_max": 0.0}
    return data


def write_plan(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "plan.yaml"
    path.write_text(text, encoding="utf-8")
    return path


class Run:
    """One plan run on a fresh simulator, keeping the executor to look at afterwards."""

    def __init__(self, plan: Path, sim: Simulator, world: WorldModel | None = None,
                 **overrides: str) -> None:
        self.sim = sim
        rig = rig_from_simulator(sim, world)
        self.world = rig.world
        self.sink = MemorySink()
        self.executor = Executor(hardware=rig.hardware, world=self.world, seed=0,
                                 trace=Trace([self.sink]), believed=rig.believed)
        self.report = self.executor.run(load_plan(plan, overrides=overrides))

    def records(self, kind: str) -> list[dict[str, Any]]:
        return [r for r in self.sink.records if r["kind"] == kind]


@pytest.fixture(scope="module")
def calibrated() -> Run:
    """calibrate.yaml (pan/tilt only) on the drifted scene, with one far square's WM2
    known beforehand as a FIND_HAND with the drifted model would have measured it."""
    sim = Simulator.from_scene(drifted_scene(), seed=0)
    world = rig_from_simulator(sim).world
    corner = (16 * INCH, 16 * INCH, 2 * INCH)
    with world.transaction("test", "setup"):
        world.set_square_correction(*table_square(corner[0], corner[1]),
                                    *true_error(sim.believed.camera, sim, corner))
    return Run(CALIBRATE, sim, world, focus="false")


def true_error(model: CameraParams, sim: Simulator, point: tuple[float, float, float]
               ) -> tuple[float, float]:
    """What the eye would measure at ``point`` after centring with ``model``: the true
    image minus the model's prediction, raster units (truth: scoring only)."""
    true = sim.truth.camera_params()
    pan, tilt, rng = cm.centre_angles(model, point)
    foc = cm.foc_for_range(model.focal_length, rng)
    x0, y0 = cm.project(model, point, pan, tilt, foc)
    pan_pot, tilt_pot = cm.angles_to_pots(model, pan, tilt)
    tpan, ttilt = cm.pots_to_angles(true, pan_pot, tilt_pot)
    tfoc = cm.focus_pot_to_foc(true, cm.foc_to_focus_pot(model, foc))
    xt, yt = cm.project(true, point, tpan, ttilt, tfoc)
    return xt - x0, yt - y0


# ------------------------------------------------------------- calibrate.yaml


def test_one_run_brings_twenty_raster_units_under_one(calibrated: Run) -> None:
    true = calibrated.sim.truth.camera_params()
    assert calibrated.report.ok, calibrated.report.summary()
    assert model_disagreement(calibrated.sim.believed.camera, true) > 15
    learned = calibrated.executor.ctx.run.camera
    assert learned is not None
    assert model_disagreement(learned, true) < 1.0
    cal = calibrated.report.saved["cal"]
    assert cal.before > 15 and cal.fitted < 2.0 and cal.found >= 10
    assert len(calibrated.records("calibration")) == 1      # one run was enough (6.3.1)


def test_later_skills_predict_with_the_calibrated_model(calibrated: Run) -> None:
    ctx = calibrated.executor.ctx
    assert services(ctx).camera.params == ctx.run.camera
    record = calibrated.records("calibration")[-1]
    assert CameraParams(**record["model"]) == ctx.run.camera


def test_positions_near_the_cubes_are_skipped(calibrated: Run) -> None:
    moves = [r["args"][0] for r in calibrated.records("hardware")
             if r.get("command") == "move_to"]
    cal = calibrated.report.saved["cal"]
    assert len(moves) == cal.positions and cal.skipped >= 1
    cubes = [(o.x, o.y) for o in calibrated.sim.believed.objects]
    for m in moves:
        assert min(math.hypot(m["x"] - cx, m["y"] - cy) for cx, cy in cubes) >= CLEARANCE


def test_measured_squares_become_known_after_success(calibrated: Run) -> None:
    cal = calibrated.report.saved["cal"]
    measured = [c for c in cal.corrections if c.source == "measured"]
    assert len(measured) >= 8
    entries = [e for e in calibrated.world.journal
               if e.op == "set_square_correction" and e.step != "test"]
    assert entries and all(e.phase == "after_success" for e in entries)
    for c in measured:
        sq = calibrated.world.state.squares[f"{c.square[0]},{c.square[1]}"]
        assert sq.known and (sq.dx, sq.dy) == (c.dx, c.dy)
        assert math.hypot(sq.dx, sq.dy) < 4.0   # what the new model still misses


def test_a_stored_correction_is_restated_for_the_new_model(calibrated: Run) -> None:
    corner = (16 * INCH, 16 * INCH, 2 * INCH)
    i, j = table_square(corner[0], corner[1])
    before = true_error(calibrated.sim.believed.camera, calibrated.sim, corner)
    assert math.hypot(*before) > 15
    sq = calibrated.world.state.squares[f"{i},{j}"]
    (rebased,) = [c for c in calibrated.report.saved["cal"].corrections
                  if c.source == "rebased"]
    assert rebased.square == (i, j) and sq.known
    learned = calibrated.executor.ctx.run.camera
    assert learned is not None
    now = true_error(learned, calibrated.sim, corner)
    assert math.hypot(sq.dx - now[0], sq.dy - now[1]) < 1.0


def test_a_second_run_when_the_first_leaves_too_much(tmp_path: Path) -> None:
    sim = Simulator.from_scene(drifted_scene(), seed=1)
    run = Run(CALIBRATE, sim, focus="false", max_error="0.05")
    assert not run.report.ok
    assert run.report.failure is not None and run.report.failure["code"] == "tolerance"
    cals = run.records("calibration")
    assert len(cals) == 2       # "one, or at most two runs" (6.3.1), then it says so
    assert cals[1]["before"] < 4 < cals[0]["before"]


# --------------------------------------------------------------- refusals


GUARDED = """
plan: CAL
steps:
  - {skill: CALIBRATE_PAN_TILT, args: {clearance: "CLEAR"}}
"""


def test_a_cube_in_the_hand_is_refused_before_the_arm_moves(tmp_path: Path) -> None:
    hw = fake_hardware()
    world = WorldModel.from_objects([ObjectState(name="A", size=1.25 * INCH)])
    with world.transaction("test", "setup"):
        world.set_held("A")
    ex = Executor(hardware=hw, world=world)
    report = ex.run(load_plan(write_plan(tmp_path, GUARDED.replace("CLEAR", "4 in"))))
    assert report.failure is not None and report.failure["code"] == "guard"
    assert report.failure["details"]["rule"] == "hand_empty"
    assert isinstance(hw.arm, FakeArm) and hw.arm.commands == []


def test_a_table_without_room_is_refused_before_the_arm_moves(tmp_path: Path) -> None:
    sim = Simulator.from_scene(drifted_scene(), seed=0)
    start = sim.arm.hand_pose()
    run = Run(write_plan(tmp_path, GUARDED.replace("CLEAR", "30 in")), sim)
    assert run.report.failure is not None and run.report.failure["code"] == "guard"
    assert run.report.failure["details"]["rule"] == "clear_table"
    assert sim.arm.hand_pose() == start


# ------------------------------------------------------------ focus skills


def test_focus_updating_removes_a_focus_pot_drift(tmp_path: Path) -> None:
    sim = Simulator.from_scene(drifted_scene(pan_pot_offset="1 mrad",
                                             focus_offset="0.01 in"), seed=2)
    true = sim.truth.camera_params()
    plan = write_plan(tmp_path, "plan: F\nsteps:\n  - {skill: CALIBRATE_FOCUS, save: f}\n")
    run = Run(plan, sim)
    assert run.report.ok, run.report.summary()
    learned = run.executor.ctx.run.camera
    assert learned is not None
    before = focus_disagreement(sim.believed.camera, true)
    assert before > 0.3 * INCH
    assert focus_disagreement(learned, true) < before / 3


LOOK_AT_HAND = """
plan: LOOK
steps:
  - {skill: MOVETO, args: {x: "-4 in", y: "6 in", z: "3 in", face_camera: true}}
  - {skill: CENTER_CAMERA, args: {"on": hand}}
"""


def focus_error(sim: Simulator) -> float:
    """|true range in focus - true range of the hand-mark| in depths of field (truth)."""
    true = sim.truth.camera_params()
    pan, tilt, _ = sim.truth.camera_head()
    hand = sim.truth.hand_pose()
    mark = hand_mark_centre(hand, sim.hand.opening(), facing_finger(hand, true.p))
    depth = float(cm.to_camera(true, mark, pan, tilt)[2])
    in_focus = cm.range_for_focus_pot(true, sim.camera.read_pots().focus)
    return abs(in_focus - depth) / cm.depth_of_field(depth, true.focal_length)


def test_autofocus_on_the_hand_mark_focuses_within_the_depth_of_field(tmp_path: Path) -> None:
    sim = Simulator.from_scene(drifted_scene(pan_pot_offset="1 mrad",
                                             focus_offset="0.01 in"), seed=3)
    look = Run(write_plan(tmp_path, LOOK_AT_HAND), sim)
    assert look.report.ok, look.report.summary()
    assert focus_error(sim) > 2.0          # the drifted focus pot constants focus it badly
    plan = write_plan(tmp_path, "plan: F\nsteps:\n  - {skill: AUTOFOCUS, save: focus}\n")
    run = Run(plan, sim)
    assert run.report.ok, run.report.summary()
    assert focus_error(sim) < 1.0
    assert run.report.saved["focus"].measures >= 1


# ------------------------------------------------------------------- pure parts


def test_positions_keep_their_order_and_drop_the_blocked_ones() -> None:
    world = WorldModel.from_objects([ObjectState(name="A", size=0.03, ctc={"x": 0.0, "y": 0.0},
                                                 ctc_status="fresh")])
    pts = [(0.3, 0.0, 0.07), (0.05, 0.0, 0.07), (-0.3, 0.0, 0.07)]
    kept, dropped = clear_positions(pts, world, 0.1)
    assert kept == [pts[0], pts[2]] and dropped == 1


def test_rebasing_onto_the_same_model_changes_nothing() -> None:
    sim = Simulator.from_scene(drifted_scene(), seed=0)
    model = sim.believed.camera
    dx, dy = rebase_correction(model, model, (0.1, 0.1, 0.05), (3.0, -2.0))
    assert dx == pytest.approx(3.0, abs=1e-9) and dy == pytest.approx(-2.0, abs=1e-9)


def test_rebasing_onto_the_true_model_leaves_no_correction() -> None:
    sim = Simulator.from_scene(drifted_scene(), seed=0)
    point = (0.2, 0.15, 0.05)
    measured = true_error(sim.believed.camera, sim, point)
    assert math.hypot(*measured) > 15
    dx, dy = rebase_correction(sim.believed.camera, sim.truth.camera_params(), point, measured)
    assert math.hypot(dx, dy) < 1e-6


def test_every_corner_query_is_in_the_trace_for_the_recording(calibrated: Run) -> None:
    features = calibrated.records("feature")
    cal = calibrated.report.saved["cal"]
    assert len(features) >= cal.positions
    found = [f for f in features if f["found"] is not None]
    assert len(found) >= cal.found
    assert all(len(f["window"]) == 4 and len(f["found"]["sides"]) == 2 for f in found)


def test_the_cubes_ctc_are_located_again_with_the_new_model(calibrated: Run) -> None:
    truth = calibrated.sim.truth.cube_poses()
    for estimate in calibrated.sim.believed.objects:
        true = truth[estimate.name].centre
        obj = calibrated.world.object(estimate.name)
        assert obj.ctc is not None and obj.ctc_status == "fresh"
        before = math.hypot(estimate.x - true[0], estimate.y - true[1])
        after = math.hypot(obj.ctc.x - true[0], obj.ctc.y - true[1])
        assert before > 0.3 * INCH and after < 0.05 * INCH
        assert obj.htc == obj.ctc            # WM8's first guess follows (never grasped)


def test_too_few_corners_found_fails_and_keeps_the_model(tmp_path: Path) -> None:
    sim = Simulator.from_scene(drifted_scene(pan_pot_offset="60 mrad"), seed=0)
    plan = "plan: CAL\nsteps:\n  - {skill: CALIBRATE_PAN_TILT, args: {positions: 4, search: 0}}\n"
    run = Run(write_plan(tmp_path, plan), sim)
    assert run.report.failure is not None
    assert run.report.failure["code"] == "perception.not_found"
    assert run.report.failure["details"]["reason"] == "too_few_corners"
    assert run.executor.ctx.run.camera is None
    assert services(run.executor.ctx).camera.params == sim.believed.camera
    assert not any(sq.known for sq in run.world.state.squares.values())


def test_the_hand_passes_over_a_stack_with_room_to_spare() -> None:
    b = ObjectState(name="B", size=1.5 * INCH, ctc={"x": 0.0, "y": 0.0, "z": 0.75 * INCH})
    a = ObjectState(name="A", size=1.25 * INCH, ctc={"x": 0.0, "y": 0.0, "z": 2.125 * INCH},
                    support="B")
    assert safe_height(WorldModel.from_objects([b]), 0.45 * INCH) < HAND_HEIGHT
    high = safe_height(WorldModel.from_objects([b.model_copy(update={"supports": "A"}), a]),
                       0.45 * INCH)
    assert high - 0.45 * INCH >= 2.75 * INCH + 0.5 * INCH


def test_a_large_focus_drift_brings_pan_tilt_round_once_more() -> None:
    sim = Simulator.from_scene(drifted_scene(pan_pot_offset="12 mrad", tilt_pot_offset="-10 mrad",
                                             focus_offset="0.04 in"), seed=0)
    true = sim.truth.camera_params()
    run = Run(CALIBRATE, sim)
    assert run.report.ok, run.report.summary()
    assert [r["what"] for r in run.records("calibration")] == ["pan_tilt", "focus", "pan_tilt"]
    learned = run.executor.ctx.run.camera
    assert learned is not None
    assert focus_disagreement(sim.believed.camera, true) > 4 * INCH
    assert focus_disagreement(learned, true) < 0.5 * INCH
    assert model_disagreement(learned, true) < 2.0     # 4.4 with the focus drift: ~4.4
