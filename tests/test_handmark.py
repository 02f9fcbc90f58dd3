"""Feature prediction and FIND_HAND's eye part (5.1.7) on rendered hand-marks."""

from __future__ import annotations

import math

import numpy as np
import pytest
from eye_doubles import TABLE_VOLTS, TRUE_CAMERA, hand_polygons, render_polygons

from planexec.bundled import DEFAULT_SCENE
from planexec.errors import FeatureNotFound
from planexec.geometry.camera import centre_angles, foc_for_range
from planexec.geometry.frames import HandPose, hand_to_table
from planexec.geometry.hand import HAND, HandGeometry
from planexec.perception import ArrayImage, find_feature
from planexec.perception.handmark import find_hand_mark, look_at_hand
from planexec.perception.predict import (
    View,
    facing_finger,
    hand_mark_centre,
    predict_hand_mark,
    yaw_facing,
)
from planexec.units import INCH

OPENING = 1.5 * INCH


def hand_scene(x: float, y: float, error: tuple[float, float, float] = (0.0, 0.0, 0.0),
               seed: int = 0, geometry: HandGeometry = HAND,
               occluders: tuple[tuple[np.ndarray, float], ...] = ()
               ) -> tuple[View, HandPose, HandPose, ArrayImage]:
    """The believed (= true) camera centred on the hand-mark of a hand whose true
    pose is the arm model's ``pose`` plus ``error``; the rendered picture."""
    pose = HandPose(x, y, 3 * INCH, yaw=yaw_facing(x, y, TRUE_CAMERA.p))
    pan, tilt, w = centre_angles(TRUE_CAMERA, hand_mark_centre(pose, OPENING, 2))
    view = View(TRUE_CAMERA, pan, tilt, foc_for_range(TRUE_CAMERA.focal_length, w))
    true = pose.moved(*error)
    polys = hand_polygons(TRUE_CAMERA, pan, tilt, view.foc, true, OPENING, geometry)
    volts = render_polygons([*polys, *occluders], TABLE_VOLTS, blur_sigma=0.5)
    return view, pose, true, ArrayImage(volts, noise=1 / 60, seed=seed)


# ------------------------------------------------------------------ prediction


def test_hand_frame_turns_with_yaw() -> None:
    pose = HandPose(0.1, 0.2, 0.3, yaw=math.pi / 2)
    np.testing.assert_allclose(hand_to_table(pose, [(1.0, 0.0, 0.0)]), [[0.1, 1.2, 0.3]],
                               atol=1e-12)


def test_the_finger_turned_to_the_camera_is_the_one_predicted() -> None:
    yaw = yaw_facing(0.0, 0.0, TRUE_CAMERA.p, finger=2)
    assert facing_finger(HandPose(0, 0, 0.1, yaw), TRUE_CAMERA.p) == 2
    assert facing_finger(HandPose(0, 0, 0.1, yaw + math.pi), TRUE_CAMERA.p) == 1


def test_predicted_lower_corners_and_forms_of_the_mark() -> None:
    view, pose, _, _ = hand_scene(0.1, 0.15)
    pred = predict_hand_mark(view, pose, OPENING)
    assert pred.finger == 2
    assert pred.right.vertex[0] > pred.left.vertex[0]
    # the mark is 0.5 in wide at about 35 in: some 15-20 raster units
    assert 12 < pred.width < 24
    # the right corner's sides run left and up; the corner-finder's order has
    # cross(first, second) > 0 (y down)
    (ax, ay), (bx, by) = pred.right.form
    assert ax < -0.99 and by < -0.99
    for corner in (pred.right, pred.left):
        (ax, ay), (bx, by) = corner.form
        assert ax * by - ay * bx > 0.9
    # the mark's plane contains its corners, its normal points to the camera
    n = np.asarray(pred.normal)
    assert all(abs(n @ c - pred.plane_offset()) < 1e-12 for c in np.asarray(pred.corners))
    assert n @ (np.asarray(TRUE_CAMERA.p) - np.asarray(pred.corners[0])) > 0


# ------------------------------------------------------------------ FIND_HAND


@pytest.mark.parametrize(("x", "y", "error_in", "seed"), [
    (0.10, 0.15, (0.3, 0.2, 0.1), 0),
    (-0.25, 0.30, (-0.4, 0.1, 0.0), 1),
    (0.30, -0.20, (0.1, -0.3, -0.2), 2),
])
def test_find_hand_reports_the_image_error_of_a_displaced_hand(
        x: float, y: float, error_in: tuple[float, float, float], seed: int) -> None:
    error = tuple(e * INCH for e in error_in)
    view, pose, true, image = hand_scene(x, y, error, seed)  # type: ignore[arg-type]
    truth = predict_hand_mark(view, true, OPENING, 2)
    found = find_hand_mark(image, view, pose, OPENING)
    assert found.right_first
    assert math.dist(found.right.vertex, truth.right.vertex) < 0.6
    assert math.dist(found.left.vertex, truth.left.vertex) < 0.6
    pred = predict_hand_mark(view, pose, OPENING, 2)
    expect = np.subtract(truth.right.vertex, pred.right.vertex)
    np.testing.assert_allclose(found.errors[0], expect, atol=0.6)
    # the rays cut with the (true) mark plane give the corners' c.t.c.
    right3, left3 = found.corners_on_mark_plane(truth.normal, truth.plane_offset())
    assert np.linalg.norm(right3 - truth.right.point) < 0.03 * INCH
    assert np.linalg.norm(left3 - truth.left.point) < 0.03 * INCH


def test_a_stored_correction_lets_a_small_search_succeed() -> None:
    """5.1.5: with WM2 known the window can be placed right without searching."""
    view, pose, true, image = hand_scene(0.0, 0.1, (0.6 * INCH, 0.0, 0.3 * INCH), seed=3)
    with pytest.raises(FeatureNotFound):
        find_hand_mark(image, view, pose, OPENING, search=0)
    truth = predict_hand_mark(view, true, OPENING, 2)
    pred = predict_hand_mark(view, pose, OPENING, 2)
    wm2 = tuple(np.subtract(truth.right.vertex, pred.right.vertex))
    found = find_hand_mark(image, view, pose, OPENING, search=0, correction=wm2)  # type: ignore[arg-type]
    assert found.correction == wm2
    # the errors are against the uncorrected prediction, ready to update WM2
    np.testing.assert_allclose(found.error, wm2, atol=0.6)


def test_the_left_corner_is_sought_first_when_the_right_is_not_found() -> None:
    view, pose, _, image = hand_scene(0.05, 0.05, (0.2 * INCH, 0.0, 0.0), seed=4)
    calls: list[tuple[float, float]] = []

    def flaky_finder(source, window, query):  # type: ignore[no-untyped-def]
        calls.append((window.x, window.y))
        if len(calls) == 1:                      # the right corner's first search fails
            return type(find_feature(source, window, query))(found=False)
        return find_feature(source, window, query)

    found = find_hand_mark(image, view, pose, OPENING, finger=2, finder=flaky_finder)
    assert not found.right_first
    pred = predict_hand_mark(view, pose, OPENING, 2)
    assert calls[1][0] < pred.right.vertex[0] - 5       # second search: at the left corner
    assert found.right.vertex[0] > found.left.vertex[0]


def test_a_hidden_right_corner_fails_with_the_missing_corner_named() -> None:
    view, pose, _, _ = hand_scene(0.05, 0.05)
    pred = predict_hand_mark(view, pose, OPENING, 2)
    rx, ry = pred.right.vertex
    cover = np.array([[rx - 4, ry - 40], [rx + 40, ry - 40], [rx + 40, ry + 40],
                      [rx - 4, ry + 40]])            # a dark object in front of it
    _, _, _, image = hand_scene(0.05, 0.05, occluders=((cover, 0.08),))
    with pytest.raises(FeatureNotFound) as info:
        find_hand_mark(image, view, pose, OPENING, search=1)
    assert info.value.details["reason"] == "corner_not_found"
    assert "right" in info.value.details["missing"]


def test_a_mark_of_the_wrong_width_is_not_taken_for_the_hand_mark() -> None:
    """A dark rectangle of the same form but another width (a cube's face, say)."""
    wide = HandGeometry(mark_width=0.75 * INCH, finger_width=1.0 * INCH)
    view, pose, _, image = hand_scene(0.0, 0.0, seed=5, geometry=wide)
    with pytest.raises(FeatureNotFound) as info:
        find_hand_mark(image, view, pose, OPENING)
    assert info.value.details["reason"] == "width_mismatch"


# ------------------------------------------------------------- on the simulator


@pytest.mark.parametrize(("x", "y"), [(0.0, 0.15), (0.15, 0.05)])
def test_find_hand_on_the_simulator_matches_the_true_image(x: float, y: float) -> None:
    from planexec.hw.sim import Simulator
    from planexec.perception.camera_module import CameraModule

    sim = Simulator.from_scene(DEFAULT_SCENE, seed=0)
    module = CameraModule(sim.camera, sim.believed.camera)
    yaw = yaw_facing(x, y, module.params.p) + math.radians(10)
    pose = sim.arm.move_to(HandPose(x, y, 4 * INCH, yaw)).pose
    opening = sim.hand.opening()
    state = look_at_hand(module, pose, opening)
    found = find_hand_mark(sim.camera, state, pose, opening)
    # scoring only: the true hand through the true camera at the true head state
    pan, tilt, foc = sim.truth.camera_head()
    truth = predict_hand_mark(View(sim.truth.camera_params(), pan, tilt, foc),
                              sim.truth.hand_pose(), opening, 2)
    assert found.right_first
    assert math.dist(found.right.vertex, truth.right.vertex) < 0.5
    assert math.dist(found.left.vertex, truth.left.vertex) < 0.5
    assert math.hypot(*found.error) > 3          # the drifted model's error is measured


def test_the_eye_modules_stay_on_the_robots_side_of_the_wall() -> None:
    """The wall (docs/architecture.md): these modules never import the simulator or dartpy."""
    import subprocess
    import sys

    code = ("import sys\n"
            "import planexec.perception.autofocus, planexec.perception.calibration\n"
            "import planexec.perception.handmark, planexec.perception.edges\n"
            "import planexec.perception.predict\n"
            "bad = [m for m in sys.modules if m.startswith('planexec.hw.sim') or m == 'dartpy']\n"
            "print(bad)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "[]"
