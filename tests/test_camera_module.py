"""The robot's camera module (A.1) over a simulated head, with believed != true models."""

from __future__ import annotations

import ast
import importlib
import math
from pathlib import Path

import numpy as np
import pytest

from planexec.errors import IllegalCommand, PotNoise
from planexec.geometry import camera as cm
from planexec.harness.camera_alone import cube, head_config, make_params, sim_camera
from planexec.hw.protocols import PotReading
from planexec.perception.camera_module import CameraModule
from planexec.units import INCH

POINT = np.array([0.05, 0.04, 0.0])


def module(believed: cm.CameraParams | None = None, seed: int = 0):
    cam, clock, scene = sim_camera([cube("B", 0.0, 0.0)], seed=seed)
    return CameraModule(cam, believed or make_params()), cam, clock


def true_image_of(cam, point) -> tuple[float, float]:
    pan, tilt, foc = cam.true_head()
    return cm.project(cam.true_params(), point, pan, tilt, foc)


def test_update_reads_the_pots_and_computes_col() -> None:
    mod, cam, _ = module()
    state = mod.update()
    pan, tilt, foc = cam.true_head()
    assert state.pan == pytest.approx(pan, abs=1e-4)
    assert state.tilt == pytest.approx(tilt, abs=1e-4)
    assert state.pots is not None and state.pots.count == 40
    np.testing.assert_allclose(state.col, cm.col_matrix(state.params, state.pan, state.tilt,
                                                        state.foc))


def test_center_with_a_true_model_puts_the_point_near_the_principal_point() -> None:
    mod, cam, clock = module()
    state = mod.center(POINT)
    xi, yi = true_image_of(cam, POINT)
    # the servo dead-zone (3 mrad full) leaves up to ~1.5 mrad per axis: about 2 px
    assert math.hypot(xi - 166.0, yi - 128.0) < 3.0
    assert state.project(POINT) == pytest.approx((xi, yi), abs=0.2)
    dof = state.depth_of_field()
    assert abs(state.range - np.linalg.norm(POINT - cm.lens_centre(state.params, state.pan,
                                                                   state.tilt))) < dof
    assert clock.now > 0.0


def test_believed_model_is_what_the_robot_uses() -> None:
    """A drifted pan pot offset: the robot thinks it centred; the true image is off."""
    believed = make_params(pan_pot_offset=-2.0 + 8e-3)  # 8 mrad wrong
    mod, cam, _ = module(believed)
    state = mod.center(POINT)
    assert state.project(POINT) == pytest.approx((166.0, 128.0), abs=3.0)
    xi, _ = true_image_of(cam, POINT)
    expected_shift = 8e-3 * 2 * INCH * 600 / INCH  # rad x focal length x KX: about 9.6 px
    assert abs(xi - 166.0) > 0.6 * expected_shift


def test_predict_does_not_move_the_head() -> None:
    mod, cam, clock = module()
    head = cam.true_head()
    pred = mod.predict(POINT)
    assert cam.true_head() == head and clock.now == 0.0
    assert pred.project(POINT) == pytest.approx((166.0, 128.0), abs=1e-9)
    assert mod.prediction is pred
    assert pred.pots is None


def test_center_with_another_lens_turns_the_turret() -> None:
    mod, cam, _ = module()
    state = mod.center(POINT, lens=2)
    assert cam.lens == 2 and state.lens == 2
    assert state.params.focal_length == pytest.approx(3 * INCH)
    assert math.hypot(*(np.array(true_image_of(cam, POINT)) - (166, 128))) < 4.5


def test_move_and_focus_keep_the_other_settings() -> None:
    mod, _, _ = module()
    start = mod.update()
    moved = mod.move(start.pan + 0.05, start.tilt)
    assert moved.pan == pytest.approx(start.pan + 0.05, abs=2e-3)
    assert moved.range == pytest.approx(start.range, abs=start.depth_of_field())
    refocused = mod.focus(30 * INCH)
    assert refocused.range == pytest.approx(30 * INCH, abs=refocused.depth_of_field() / 5)
    assert refocused.pan == pytest.approx(moved.pan, abs=2e-3)


def test_set_params_recomputes_without_reading_the_pots() -> None:
    mod, cam, clock = module()
    first = mod.update()
    t = clock.now
    mod.set_params(make_params(tilt_pot_offset=0.1 + 2e-3))
    assert clock.now == t
    assert mod.state.tilt == pytest.approx(first.tilt + 2e-3)
    assert mod.state.pots is first.pots


class NoisyPots:
    """A camera double whose averaged readings carry too much noise."""

    lens = 1
    frame_shape = (256, 333)

    def read_pots(self, count: int = 40) -> PotReading:
        return PotReading(pan=0.0, tilt=0.0, focus=0.0, noise=(0.0, 5.0, 0.0), count=count)


def test_noisy_pots_fail_the_a1_check_on_the_robot_side() -> None:
    mod = CameraModule(NoisyPots(), make_params())  # type: ignore[arg-type]
    with pytest.raises(PotNoise, match="tilt"):
        mod.update()


def test_illegal_lens_and_range_are_refused() -> None:
    mod, _, _ = module()
    with pytest.raises(IllegalCommand):
        mod.predict(POINT, lens=7)
    with pytest.raises(IllegalCommand, match="focus"):
        mod.focus(1 * INCH)


def test_state_before_update_is_an_error() -> None:
    mod, _, _ = module()
    with pytest.raises(RuntimeError, match="update"):
        _ = mod.state


def test_head_config_helper_is_consistent() -> None:
    cfg = head_config()
    assert cfg.lens_focal_lengths[cfg.lens] == pytest.approx(2 * INCH)


@pytest.mark.parametrize("name", ["planexec.geometry.camera", "planexec.perception.camera_module"])
def test_robot_side_modules_stay_behind_the_wall(name: str) -> None:
    path = Path(str(importlib.import_module(name).__file__))
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import | ast.ImportFrom):
            names = [a.name for a in node.names] + [getattr(node, "module", "") or ""]
            assert not any(n.startswith(("dartpy", "planexec.hw.sim")) for n in names)


def test_point_under_the_head_cannot_be_centred() -> None:
    mod, _, _ = module()
    p = mod.params.p
    with pytest.raises(IllegalCommand, match="centre"):
        mod.predict((p[0], p[1], 0.0))
