"""The simulated camera head: window reads, pots, servo timing, turret, faults, cache."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

from planexec.errors import IllegalCommand, PotNoise, WindowReadError
from planexec.geometry import camera as cm
from planexec.harness.camera_alone import cube, head_config, make_params, sim_camera
from planexec.hw.protocols import Camera
from planexec.hw.window import Clips, Window
from planexec.units import INCH

OPEN = Clips.open()


def light_cube():
    return cube("B", 0.0, 0.0, yaw=0.0, volts=(0.8,) * 6)


def test_implements_the_camera_protocol() -> None:
    cam, _, _ = sim_camera([])
    assert isinstance(cam, Camera)
    assert cam.frame_shape == (256, 333)
    assert cam.lens == 1


def test_window_at_projected_corner_shows_the_step_there() -> None:
    """The cube's top-left corner, as the TRUE camera projects it, splits light from dark."""
    cam, _, _ = sim_camera([light_cube()])
    box = light_cube()
    tp = cam.true_params()
    pan, tilt, foc = cam.true_head()
    corner = box.corners()[3]  # (-x, +y, +z): the far-left top corner, table on two sides
    xi, yi = cm.project(tp, corner, pan, tilt, foc)
    win = Window(xi, yi, 18, 18)
    reads = np.mean([cam.read_window(win, OPEN) for _ in range(8)], axis=0)
    ox, oy = win.origin

    def at(dx: float, dy: float) -> float:
        return float(reads[round(yi + dy) - oy, round(xi + dx) - ox])

    assert at(4, 4) > 10.5  # inside the top face (0.8 V -> level 12)
    assert at(-4, -4) < 3.0  # the table (0.1 V -> level 1)
    assert at(-4, 4) < 3.0 and at(4, -4) < 3.0
    # The 50 % crossing along the row through the corner's lower neighbourhood sits on
    # the model's edge within a quarter of a pixel (noise and 4 bits included).
    row = reads[round(yi + 5) - oy]
    level = (row - row[0]) / (row[-1] - row[0])
    cross = np.argmax(level > 0.5)
    x_cross = ox + cross - 1 + (0.5 - level[cross - 1]) / (level[cross] - level[cross - 1])
    near_left = box.corners()[1]  # (-x, -y, +z): the top face's left edge runs there
    lo = cm.project(tp, near_left, pan, tilt, foc)
    t = (round(yi + 5) - yi) / (lo[1] - yi)
    assert x_cross == pytest.approx(xi + t * (lo[0] - xi), abs=0.25)


def test_same_seed_same_images_other_seed_other_noise() -> None:
    win = Window(166, 128)
    a = [sim_camera([light_cube()], seed=3)[0].read_window(win, OPEN) for _ in range(2)]
    b = sim_camera([light_cube()], seed=4)[0].read_window(win, OPEN)
    np.testing.assert_array_equal(a[0], a[1])
    assert not np.array_equal(a[0], b)


def test_noise_is_about_one_sixtieth_volt() -> None:
    cam, _, _ = sim_camera([])
    clips = Clips(7, 7)  # the narrowest 1/8 V interval: 128 levels per volt
    reads = np.stack([cam.read_window(Window(166, 128), clips) for _ in range(30)])
    sigma_levels = reads.astype(float).std()
    assert sigma_levels / 128.0 == pytest.approx(1 / 60, rel=0.25)


def test_illegal_window_is_refused() -> None:
    cam, _, _ = sim_camera([])
    with pytest.raises(WindowReadError):
        cam.read_window(Window(3, 128), OPEN)


def test_injected_read_failures_then_recovery() -> None:
    cam, clock, _ = sim_camera([])
    cam.fail_next_window_reads(2)
    for _ in range(2):
        with pytest.raises(WindowReadError, match="injected"):
            cam.read_window(Window(166, 128), OPEN)
    assert cam.read_window(Window(166, 128), OPEN).shape == (18, 18)
    assert clock.now > 0.0


def test_window_read_waits_for_the_sampled_field_scan() -> None:
    """One field in two is sampled (a field every 1/30 s); lines are scanned in 1/60 s."""
    cam, clock, _ = sim_camera([])
    times = []
    for y in (20, 240, 128, 128, 20):
        t0 = clock.now
        cam.read_window(Window(166, y), OPEN)
        times.append(clock.now - t0)
    scan = 18 / 256 / 60
    assert all(0.0 < t <= 1 / 30 + scan + 1e-12 for t in times)
    assert times[0] == pytest.approx(29 / 256 / 60)  # lines 11..28 of the first field
    assert times[1] == pytest.approx((249 - 29) / 256 / 60)  # further down the same field
    assert times[3] == pytest.approx(1 / 30)  # the same window again: the next sampled field
    assert times[4] < times[3]


def test_frame_is_rendered_only_when_something_changed() -> None:
    cam, _, scene = sim_camera([light_cube()])
    for _ in range(5):
        cam.read_window(Window(166, 128), OPEN)
    assert (cam.regions_rendered, cam.frames_rendered) == (1, 0)
    scene.set([cube("B", 0.01, 0.0)])
    cam.read_window(Window(166, 128), OPEN)
    assert (cam.regions_rendered, cam.frames_rendered) == (2, 0)
    cam.lighting = 0.5
    cam.read_window(Window(166, 128), OPEN)
    assert (cam.regions_rendered, cam.frames_rendered) == (3, 0)
    cam.frame()
    cam.frame()
    assert (cam.regions_rendered, cam.frames_rendered) == (3, 1)


def test_a_second_window_in_one_view_renders_the_frame_once() -> None:
    """The first read at a new head state renders its window only; a read elsewhere in
    the same view the whole frame, and reads after that nothing."""
    cam, _, _ = sim_camera([light_cube()])
    for x, y in ((166, 128), (166, 128), (100, 60), (250, 200), (166, 128)):
        cam.read_window(Window(x, y), OPEN)
    assert (cam.regions_rendered, cam.frames_rendered) == (1, 1)
    tp = cam.true_params()
    pan, tilt, foc = cam.true_head()
    cam.servo_to(*cm.angles_to_pots(tp, pan, tilt), cm.foc_to_focus_pot(tp, foc * 1.01))
    cam.read_window(Window(100, 60), OPEN)
    assert (cam.regions_rendered, cam.frames_rendered) == (2, 1)


@pytest.mark.parametrize("focus_error", [0.0, 2 * INCH, 8 * INCH])
def test_window_reads_after_focus_changes_are_those_of_whole_frames(
        focus_error: float) -> None:
    """Region renders change no read: the same seed gives the same intensities with
    them off, through focus changes and windows anywhere (the frame's corners too)."""
    boxes = [light_cube(), cube("A", -0.06, 0.03, size=1.25 * INCH, yaw=0.7),
             cube("C", 0.03, 0.04, z0=1.5 * INCH)]
    windows = [Window(166, 128), Window(9, 9), Window(324, 247), Window(9, 247),
               Window(324, 9), Window(150, 120), Window(166, 128, 40, 30)]
    params = make_params()
    _, _, distance = cm.centre_angles(params.with_lens(2 * INCH), (0.0, 0.0, 0.02))
    config = head_config(params, focus_range=distance + focus_error)
    reads = []
    for regions in (True, False):
        cam, _, _ = sim_camera(boxes, seed=7, config=config)
        cam.render_regions = regions
        tp = cam.true_params()
        pan, tilt, foc = cam.true_head()
        got = []
        for k, win in enumerate(windows):
            cam.servo_to(*cm.angles_to_pots(tp, pan, tilt),
                         cm.foc_to_focus_pot(tp, foc * (1.0 + 0.004 * (k % 3 - 1))))
            got += [cam.read_window(win, OPEN), cam.read_window(windows[k - 1], OPEN)]
        reads.append(got)
        assert cam.regions_rendered == (len(windows) if regions else 0)
        assert cam.frames_rendered == len(windows)  # the second read of each view
    for ours, theirs in zip(*reads, strict=True):
        np.testing.assert_array_equal(ours, theirs)
    assert np.ptp(np.concatenate([r.ravel() for r in reads[0]])) >= 6  # cubes were seen


def test_lighting_change_darkens_the_image() -> None:
    cam, _, _ = sim_camera([light_cube()])
    before = cam.frame().mean()
    cam.lighting = 0.5
    assert cam.frame().mean() == pytest.approx(0.5 * before, rel=1e-6)


def test_filter_attenuates_and_unknown_filter_is_refused() -> None:
    cam, _, _ = sim_camera([light_cube()])
    clear = cam.frame().mean()
    cam.set_filter("blue")
    assert cam.frame().mean() < 0.5 * clear
    with pytest.raises(IllegalCommand):
        cam.set_filter("purple")


def _true_pots(cam) -> np.ndarray:
    tp = cam.true_params()
    pan, tilt, foc = cam.true_head()
    return np.array([*cm.angles_to_pots(tp, pan, tilt), cm.foc_to_focus_pot(tp, foc)])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_pot_readings_average_to_the_true_value_within_the_a1_bound(seed: int) -> None:
    cam, _, _ = sim_camera([], seed=seed)
    reading = cam.read_pots()
    limits = np.array(cm.pot_noise_limits(cam.true_params()))
    err = np.abs(np.array([reading.pan, reading.tilt, reading.focus]) - _true_pots(cam))
    assert reading.count == 40
    assert np.all(err < limits)
    assert np.all(np.array(reading.noise) < limits)
    assert np.all(np.array(reading.noise) > 0.0)


def test_burst_of_pot_noise_fails_the_a1_check() -> None:
    cam, _, _ = sim_camera([])
    cam.pot_noise_scale = 40.0
    with pytest.raises(PotNoise) as info:
        cam.read_pots()
    assert "pan" in info.value.details["pots"]


def test_drift_changes_pot_readings_not_the_image() -> None:
    cam, _, _ = sim_camera([light_cube()])
    frame = cam.frame().copy()
    before = _true_pots(cam)
    cam.drift_pots(5e-3, 0.0, 0.0)
    after = _true_pots(cam)
    assert after[0] - before[0] == pytest.approx(-5e-3 / cam.true_params().pan_pot_scale)
    np.testing.assert_array_equal(cam.frame(), frame)


def _servo_by(cam, d_pan: float = 0.0, d_tilt: float = 0.0, foc: float | None = None) -> float:
    tp = cam.true_params()
    pan, tilt, cur_foc = cam.true_head()
    pan_pot, tilt_pot = cm.angles_to_pots(tp, pan + d_pan, tilt + d_tilt)
    return cam.servo_to(pan_pot, tilt_pot, cm.foc_to_focus_pot(tp, foc or cur_foc))


@pytest.mark.parametrize(("d_pan", "d_tilt", "expected"), [
    (0.13, 0.0, 1.0), (-0.26, 0.0, 2.0), (0.0, 0.06, 1.0), (0.0, -0.12, 2.0),
    (0.13, 0.12, 2.0)])
def test_pan_tilt_moves_take_the_time_the_rates_say(d_pan: float, d_tilt: float,
                                                     expected: float) -> None:
    cam, clock, _ = sim_camera([])
    seconds = _servo_by(cam, d_pan, d_tilt)
    assert seconds == pytest.approx(expected, abs=2 / 60)
    assert clock.now == pytest.approx(seconds)


def test_move_inside_the_dead_zone_takes_no_time() -> None:
    cam, _, _ = sim_camera([])
    head = cam.true_head()
    assert _servo_by(cam, 1e-3, -1e-3) == 0.0
    assert cam.true_head() == head


def test_servo_stops_within_half_the_dead_zone() -> None:
    cam, _, _ = sim_camera([])
    pan0, tilt0, _ = cam.true_head()
    _servo_by(cam, 0.2, -0.1)
    pan, tilt, _ = cam.true_head()
    assert abs(pan - (pan0 + 0.2)) <= 1.5e-3 + 1e-12
    assert abs(tilt - (tilt0 - 0.1)) <= 1.5e-3 + 1e-12


def test_refocus_20_to_50_in_takes_11_5_s() -> None:
    cam, _, _ = sim_camera([], config=head_config(focus_range=20 * INCH))
    seconds = _servo_by(cam, foc=cm.foc_for_range(2 * INCH, 50 * INCH))
    assert seconds == pytest.approx(11.5, abs=0.1)
    focussed = cm.range_for_foc(2 * INCH, cam.true_head()[2])
    dof = cm.params_depth_of_field(cam.true_params(), 50 * INCH)
    assert abs(focussed - 50 * INCH) <= dof / 10 * 1.01


def test_unreachable_servo_target_is_illegal() -> None:
    cam, _, _ = sim_camera([])
    with pytest.raises(IllegalCommand, match="tilt"):
        _servo_by(cam, 0.0, 3.0)


@pytest.mark.parametrize(("lens", "seconds"), [(1, 0.0), (2, 1.0), (3, 2.0), (0, 1.0)])
def test_turret_takes_a_second_per_position(lens: int, seconds: float) -> None:
    cam, clock, _ = sim_camera([])
    assert cam.change_lens(lens) == seconds
    assert cam.lens == lens
    assert cam.true_params().focal_length == pytest.approx((1, 2, 3, 6.5)[lens] * INCH)
    assert clock.now == seconds


def test_no_fifth_lens() -> None:
    cam, _, _ = sim_camera([])
    with pytest.raises(IllegalCommand):
        cam.change_lens(4)


def test_longer_lens_magnifies() -> None:
    cam, _, _ = sim_camera([light_cube()])
    bright_1 = (cam.frame() > 0.45).sum()
    cam.change_lens(2)
    _servo_by(cam, foc=cm.foc_for_range(3 * INCH, 39 * INCH))
    assert (cam.frame() > 0.45).sum() == pytest.approx(bright_1 * 2.25, rel=0.1)


def test_config_rejects_focus_inside_the_lens_and_unknown_keys() -> None:
    with pytest.raises(ValidationError, match="focal length"):
        head_config(focus_range="1 in")
    with pytest.raises(ValidationError):
        head_config(colour="red")
    assert head_config(model=make_params(), focus_range="30 in").focus_range == \
        pytest.approx(30 * INCH)


def test_window_read_costs_no_re_render() -> None:
    cam, _, _ = sim_camera([light_cube()])
    for _ in range(3):
        cam.read_window(Window(166, 128), OPEN)
    assert (cam.regions_rendered, cam.frames_rendered) == (1, 0)  # the window's region
    assert cam.window_reads == 3
    assert math.isfinite(float(cam.frame().sum()))
    assert cam.frames_rendered == 1
