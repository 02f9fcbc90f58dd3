"""Auto-focus (appendix B) on a camera double whose picture blurs with the focus error."""

from __future__ import annotations

import numpy as np
import pytest
from eye_doubles import TRUE_CAMERA, FocusCamera

from planexec.bundled import DEFAULT_SCENE
from planexec.errors import FocusFailed
from planexec.geometry.camera import depth_of_field
from planexec.hw.window import Clips, Window
from planexec.perception.autofocus import (
    PotFocusDrive,
    autofocus,
    set_clips,
    sobel_magnitude,
    thresholded_score,
)
from planexec.units import INCH

EDGE_WINDOW = Window(150, 128, 18, 18)
"""Straddles the left edge of the light square of the double."""


def test_sobel_of_a_step_is_four_times_the_contrast_on_the_edge_only() -> None:
    step = np.zeros((6, 8))
    step[:, 4:] = 3.0
    g = sobel_magnitude(step)
    assert g.shape == (4, 6)
    np.testing.assert_allclose(g[:, 2:4], 12.0)
    np.testing.assert_allclose(g[:, [0, 1, 4, 5]], 0.0)
    assert thresholded_score(g, 12.0) == pytest.approx(96.0)
    assert thresholded_score(g, 12.5) == 0.0


def test_setclip_brackets_the_intensities() -> None:
    clips = set_clips(np.array([[3, 4], [9, 12]]))
    assert (clips.tclip, clips.bclip) == (1, 6)
    assert clips.low_volts <= 3 / 16 and clips.high_volts >= 13 / 16


@pytest.mark.parametrize(("depth_in", "start_off_in", "seed"), [
    (30.0, 1.5, 0), (30.0, -1.5, 1), (40.0, 2.5, 2), (24.0, -1.0, 3)])
def test_autofocus_finds_the_range_within_half_a_depth_of_field(
        depth_in: float, start_off_in: float, seed: int) -> None:
    depth = depth_in * INCH
    cam = FocusCamera(TRUE_CAMERA, depth, seed=seed)
    drive = PotFocusDrive(cam, TRUE_CAMERA)
    result = autofocus(drive, EDGE_WINDOW, depth + start_off_in * INCH, 3 * INCH)
    dof = depth_of_field(depth, TRUE_CAMERA.focal_length)
    assert result.ok, result.failure
    assert abs(result.range - depth) < dof / 2
    assert result.uncertainty < 3 * dof
    # the camera is left focused at the answer
    assert drive.focus_pot_for_range(result.range) == pytest.approx(cam.focus_pot)


def test_autofocus_walks_to_a_peak_outside_the_first_interval() -> None:
    """Rule (b): the best score on the interval's boundary moves the search."""
    depth = 30 * INCH
    cam = FocusCamera(TRUE_CAMERA, depth, seed=5)
    result = autofocus(PotFocusDrive(cam, TRUE_CAMERA), EDGE_WINDOW, depth - 4 * INCH, 1 * INCH)
    assert result.ok, result.failure
    assert result.measures >= 2
    assert abs(result.range - depth) < depth_of_field(depth, TRUE_CAMERA.focal_length) / 2


def test_a_window_with_nothing_above_cut_fails_rule_a() -> None:
    cam = FocusCamera(TRUE_CAMERA, 30 * INCH, seed=6)
    blank = Window(60, 60, 18, 18)                      # only the dark table
    result = autofocus(PotFocusDrive(cam, TRUE_CAMERA), blank, 30 * INCH, 2 * INCH, ncut=400.0)
    assert not result.ok
    assert "zero" in (result.failure or "")
    with pytest.raises(FocusFailed) as info:
        result.raise_if_failed()
    assert info.value.details["reason"] == result.failure


def test_a_camera_fault_is_reported_as_focflg() -> None:
    cam = FocusCamera(TRUE_CAMERA, 30 * INCH, fail_servo=True)
    result = autofocus(PotFocusDrive(cam, TRUE_CAMERA), EDGE_WINDOW, 30 * INCH, 2 * INCH)
    assert result.failure is not None and result.failure.startswith("camera: hardware.camera")


def test_an_illegal_window_is_reported_not_raised() -> None:
    cam = FocusCamera(TRUE_CAMERA, 30 * INCH)
    result = autofocus(PotFocusDrive(cam, TRUE_CAMERA), Window(2, 2, 18, 18), 30 * INCH, 2 * INCH)
    assert result.failure is not None and "hardware.window" in result.failure
    assert cam.servo_calls == 0


def test_clips_stay_legal_for_a_saturated_window() -> None:
    clips = set_clips(np.full((4, 4), 15))
    assert clips == Clips(0, 0)


def test_autofocus_on_the_simulated_hand_mark() -> None:
    import math

    from planexec.geometry import camera as cm
    from planexec.geometry.frames import HandPose
    from planexec.hw.sim import Simulator
    from planexec.perception.camera_module import CameraModule
    from planexec.perception.handmark import find_hand_mark
    from planexec.perception.predict import hand_mark_centre, yaw_facing

    sim = Simulator.from_scene(DEFAULT_SCENE, seed=0)
    module = CameraModule(sim.camera, sim.believed.camera)
    x, y = -0.1, 0.25
    pose = sim.arm.move_to(HandPose(x, y, 4 * INCH, yaw_facing(x, y, module.params.p)
                                    + math.radians(10))).pose
    state = module.center(hand_mark_centre(pose, sim.hand.opening(), 2))
    mark = find_hand_mark(sim.camera, state, pose, sim.hand.opening())
    believed_range = float(cm.to_camera(state.params, mark.prediction.right.point,
                                        state.pan, state.tilt)[2])
    x0, y0 = mark.right.vertex
    result = autofocus(PotFocusDrive(sim.camera, module.params), Window(x0 - 2, y0 - 2),
                       believed_range + 1 * INCH, 2 * INCH)
    assert result.ok, result.failure
    # scoring: the range the TRUE focus constants put in focus at the pot now read
    true = sim.truth.camera_params()
    in_focus = cm.range_for_focus_pot(true, sim.camera.read_pots().focus)
    pan, tilt, _ = sim.truth.camera_head()
    hp = sim.truth.hand_pose()
    corner = np.asarray(mark.prediction.right.point) + np.array([hp.x - pose.x, hp.y - pose.y,
                                                                 hp.z - pose.z])
    depth = float(cm.to_camera(true, corner, pan, tilt)[2])
    assert abs(in_focus - depth) < depth_of_field(depth, true.focal_length) / 2
