"""The simulator as the robot meets it: the wall, the coordination error, the eye
through the simulator, pots, and bit-for-bit repeatability with the seed."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest
from sim_scenes import DEFAULT, scene

from planexec.geometry import camera as cm
from planexec.geometry.frames import HandPose
from planexec.hw.protocols import Arm, Camera, Hand
from planexec.hw.sim import Simulator
from planexec.hw.window import Clips, Window
from planexec.units import INCH

ROOT = Path(__file__).resolve().parents[1] / "planexec"
ROBOT_SIDE = ("exec", "plan", "skills", "world", "perception")
PROTOCOL_NAMES = {
    "arm": {"move_to", "move_incremental", "move_down_until_force", "lift", "hand_pose", "halt"},
    "hand": {"max_opening", "open_to", "close_until_touch", "grip", "opening", "touch_sensors"},
    "camera": {"frame_shape", "read_window", "read_pots", "servo_to", "change_lens",
               "set_filter", "lens"},
}


@pytest.mark.parametrize("part", ["arm", "hand", "camera"])
def test_robot_side_objects_expose_only_the_protocol(part: str) -> None:
    sim = Simulator.from_scene(DEFAULT)
    obj = getattr(sim, part)
    assert isinstance(obj, {"arm": Arm, "hand": Hand, "camera": Camera}[part])
    public = {n for n in dir(obj) if not n.startswith("_")}
    assert public == PROTOCOL_NAMES[part]
    assert not hasattr(obj, "__dict__")  # nothing can hang truth on them


def test_believed_knowledge_is_not_the_truth() -> None:
    sim = Simulator.from_scene(DEFAULT)
    truth = sim.truth.cube_poses()
    assert sim.believed.camera != sim.truth.camera_params()
    for est in sim.believed.objects:
        true = truth[est.name].centre
        err = math.hypot(est.x - true[0], est.y - true[1])
        assert 0.1e-3 < err < 1.0 * INCH  # the scene analyser's c.t.c.: close, never exact


@pytest.mark.parametrize("package", ROBOT_SIDE)
def test_the_wall_robot_packages_never_import_the_simulator(package: str) -> None:
    for path in (ROOT / package).rglob("*.py"):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            for n in names:
                assert not n.startswith(("dartpy", "planexec.hw.sim")), f"{path}: {n}"


def test_arm_reports_its_model_not_the_true_pose() -> None:
    sim = Simulator.from_scene(DEFAULT, seed=3)
    goal = HandPose(2 * INCH, -3 * INCH, 4 * INCH, 0.3)
    res = sim.arm.move_to(goal)
    assert (res.pose.x, res.pose.y, res.pose.z) == pytest.approx((goal.x, goal.y, goal.z),
                                                                 abs=0.1e-3)
    true = sim.truth.hand_pose()
    err = np.array([true.x - goal.x, true.y - goal.y, true.z - goal.z])
    assert 0.02 * INCH < math.hypot(err[0], err[1]) < 0.6 * INCH
    assert err == pytest.approx(np.array(sim.truth.arm_error()), abs=0.5e-3)
    # the systematic part repeats; only the repeatability noise differs (2.1.4)
    sim.arm.move_to(HandPose(-4 * INCH, 2 * INCH, 4 * INCH, 0.0))
    sim.arm.move_to(goal)
    again = sim.truth.hand_pose()
    assert math.hypot(again.x - true.x, again.y - true.y) < 0.25 * INCH


def test_incremental_move_shifts_the_hand_by_about_the_increment() -> None:
    sim = Simulator.from_scene(DEFAULT, seed=4)
    sim.arm.move_to(HandPose(0.0, 0.0, 4 * INCH, 0.0))
    before = sim.truth.hand_pose()
    res = sim.arm.move_incremental(0.1 * INCH, -0.2 * INCH)
    after = sim.truth.hand_pose()
    assert res.duration < 1.5
    assert after.x - before.x == pytest.approx(0.1 * INCH, abs=0.15 * INCH)
    assert after.y - before.y == pytest.approx(-0.2 * INCH, abs=0.15 * INCH)


@pytest.mark.parametrize("seed", [5, 6, 7])
def test_pot_readings_average_to_the_true_value_within_the_a1_bound(seed: int) -> None:
    sim = Simulator.from_scene(DEFAULT, seed=seed)
    true = sim.truth.camera_params()
    pan, tilt, foc = sim.truth.camera_head()
    pan_pot, tilt_pot = cm.angles_to_pots(true, pan, tilt)
    focus_pot = cm.foc_to_focus_pot(true, foc)
    limits = cm.pot_noise_limits(true)
    r = sim.camera.read_pots()
    assert r.count == 40
    assert abs(r.pan - pan_pot) < limits[0]
    assert abs(r.tilt - tilt_pot) < limits[1]
    assert abs(r.focus - focus_pot) < limits[2]


def test_window_on_a_true_corner_shows_the_intensity_step() -> None:
    sim = Simulator.from_scene(DEFAULT, seed=6)
    true = sim.truth.camera_params()
    pan, tilt, foc = sim.truth.camera_head()
    b = sim.truth.cube_poses()["B"]
    rot = np.array(b.rotation)
    s = 1.5 * INCH / 2
    # B's lowest bottom corner in the image: its front face above it, the dark table below
    corners = [np.array(b.centre) + rot @ np.array([sx * s, sy * s, -s])
               for sx in (-1, 1) for sy in (-1, 1)]
    xy = [cm.project(true, c, pan, tilt, foc) for c in corners]
    x, y = max(xy, key=lambda p: p[1])
    img = sim.camera.read_window(Window(x, y), Clips.open()).astype(float)
    face = sim.camera.read_window(Window(x, y - 3, 3, 3), Clips.open()).astype(float).mean()
    table = sim.camera.read_window(Window(x, y + 3, 3, 3), Clips.open()).astype(float).mean()
    assert face > table + 6
    # the step is at the projected corner: the window's rows change there
    rows = img[:, 8:11].mean(axis=1)
    step = int(np.argmax(np.abs(np.diff(rows))))
    assert abs((Window(x, y).fline + step + 0.5) - y) < 2.0
    assert img.max() - img.min() >= 8


def _run(seed: int) -> tuple[list[tuple[float, ...]], np.ndarray]:
    sim = Simulator.from_scene(scene(), seed=seed)
    poses = []
    for goal in (HandPose(1.5 * INCH, 0.0, 3 * INCH, 0.1), HandPose(-2 * INCH, 1 * INCH,
                                                                    5 * INCH, -0.2)):
        sim.arm.move_to(goal)
        t = sim.truth.hand_pose()
        poses.append((t.x, t.y, t.z, t.yaw, sim.clock.now))
    frame = sim.camera.read_window(Window(166, 128, 333, 256), Clips.open())
    return poses, frame


def test_same_seed_gives_identical_trajectories_and_images() -> None:
    a_poses, a_img = _run(11)
    b_poses, b_img = _run(11)
    c_poses, c_img = _run(12)
    assert a_poses == b_poses
    assert np.array_equal(a_img, b_img)
    assert a_poses != c_poses
    assert not np.array_equal(a_img, c_img)


def test_hand_is_seen_by_the_camera_above_the_cubes() -> None:
    sim = Simulator.from_scene(scene(exact_arm=True), seed=0)
    empty = sim.truth.frame().copy()
    b = sim.truth.cube_poses()["B"]
    sim.arm.move_to(HandPose(b.centre[0], b.centre[1], 3 * INCH, b.yaw))
    seen = sim.truth.frame()
    true = sim.truth.camera_params()
    pan, tilt, foc = sim.truth.camera_head()
    # the lower hand-mark corners project inside the frame and the image changed there
    pts = [cm.project(true, (b.centre[0] + dx, b.centre[1] - 0.4 * INCH, 3 * INCH - 0.3 * INCH),
                      pan, tilt, foc) for dx in (-0.3 * INCH, 0.3 * INCH)]
    for x, y in pts:
        assert 0 <= x < 333 and 0 <= y < 256
    assert np.abs(seen - empty).max() > 0.3


def test_scene_analysis_is_exact_with_a_true_camera_model_and_no_image_noise() -> None:
    data = scene()
    data["camera"]["drift"] = {}
    data["scene_analysis"] = {"image_noise": 0.0}
    sim = Simulator.from_scene(data, seed=0)
    truth = sim.truth.cube_poses()
    for est in sim.believed.objects:
        assert (est.x, est.y, est.z) == pytest.approx(truth[est.name].centre, abs=1e-6)


def test_truth_says_what_rests_on_what() -> None:
    stacked = DEFAULT.parent / "stacked.yaml"
    sim = Simulator.from_scene(stacked)
    sim.step(0.2)
    assert sim.truth.supports() == {"B": "table", "A": "B"}
    assert sim.truth.at_rest()
    sim = Simulator.from_scene(DEFAULT)
    assert sim.truth.supports() == {"A": "table", "B": "table"}
