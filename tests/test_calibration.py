"""Calibration updating (chapter 4) on the projection-only arm + camera double."""

from __future__ import annotations

import math

import numpy as np
import pytest
from eye_doubles import TRUE_CAMERA, HandEye

from planexec.geometry.camera import (
    CameraParams,
    centre_angles,
    foc_for_range,
    project,
    range_for_focus_pot,
)
from planexec.harness.scenes import calibration_scene
from planexec.perception.calibration import (
    HandMarkRig,
    calibration_positions,
    fit_line,
    fit_offset,
    mean_error,
    prediction_errors,
    solve_angles_approximate,
    solve_angles_exact,
    update_focus,
    update_pan_tilt,
)
from planexec.perception.camera_module import CameraModule
from planexec.units import INCH


def drifted(k: float) -> CameraParams:
    """The true model with its pan/tilt pot constants drifted; k = 1.25 gives
    about 20 raster units of mean prediction error (6.3.1's two weeks)."""
    t = TRUE_CAMERA
    return t.model_copy(update={
        "pan_pot_offset": t.pan_pot_offset + 0.012 * k,
        "pan_pot_scale": t.pan_pot_scale * (1 + 0.01 * k),
        "tilt_pot_offset": t.tilt_pot_offset - 0.008 * k,
        "tilt_pot_scale": t.tilt_pot_scale * (1 - 0.01 * k)})


def rig_for(believed: CameraParams, seed: int = 0) -> tuple[HandMarkRig, HandEye]:
    eye = HandEye(TRUE_CAMERA, seed=seed)
    return HandMarkRig(eye, eye, eye, CameraModule(eye, believed)), eye


# ------------------------------------------------------------- pure parts


@pytest.mark.parametrize("swing", [0.0, 0.01])
@pytest.mark.parametrize(("point", "dpan", "dtilt"), [
    ((0.1, 0.2, 0.05), 0.01, 0.005), ((-0.3, 0.3, 0.08), -0.02, 0.01),
    ((0.35, -0.2, 0.08), 0.015, -0.012)])
def test_a4_solutions_recover_the_angles(point: tuple[float, float, float], dpan: float,
                                         dtilt: float, swing: float) -> None:
    cam = TRUE_CAMERA.model_copy(update={"swing": swing})
    pc, tc, w = centre_angles(cam, point)
    foc = foc_for_range(cam.focal_length, w)
    pan, tilt = pc + dpan, tc + dtilt
    xi, yi = project(cam, point, pan, tilt, foc)
    assert math.hypot(xi - cam.pp1, yi - cam.pp2) > 5        # truly off-centre
    exact = solve_angles_exact(cam, point, xi, yi, foc)
    assert exact == pytest.approx((pan, tilt), abs=1e-9)
    approx = solve_angles_approximate(cam, point, xi, yi, foc)
    # A.4's approximation: well under a raster unit (about 0.8 mrad here)
    assert approx == pytest.approx((pan, tilt), abs=5e-4)


def test_line_fits() -> None:
    pots = [-500.0, -100.0, 200.0, 700.0]
    assert fit_line(pots, [0.3 + 2e-3 * p for p in pots]) == pytest.approx((0.3, 2e-3))
    assert fit_offset(pots, [0.3 + 2e-3 * p for p in pots], 2e-3) == pytest.approx(0.3)
    with pytest.raises(ValueError, match="two different"):
        fit_line([1.0, 1.0], [0.0, 1.0])


def test_calibration_positions_are_farthest_first() -> None:
    pts = calibration_positions(TRUE_CAMERA.p)
    assert len(pts) == 13
    d = [math.hypot(x - TRUE_CAMERA.p[0], y - TRUE_CAMERA.p[1]) for x, y, _ in pts]
    assert d == sorted(d, reverse=True)
    assert calibration_positions(TRUE_CAMERA.p, seed=3) == calibration_positions(
        TRUE_CAMERA.p, seed=3)


# ------------------------------------------------------- pan/tilt on the double


@pytest.mark.parametrize("solver", ["exact", "approximate"])
def test_one_run_brings_20_raster_units_under_1(solver: str) -> None:
    rig, _ = rig_for(drifted(1.25))
    before = mean_error(prediction_errors(rig))
    update = update_pan_tilt(rig, solver=solver)  # type: ignore[arg-type]
    after = mean_error(prediction_errors(rig))    # fresh positions, the new model installed
    assert 17 < before < 23
    assert update.found == 13
    assert update.before == pytest.approx(before, rel=0.15)
    assert after < (0.3 if solver == "exact" else 0.6)
    assert rig.module.params == update.params != update.old
    assert update.report()["found"] == 13
    corrections = update.corrections()           # WM2 seeds: what is left, per square
    assert len(corrections) >= 10
    assert max(math.hypot(*c) for c in corrections.values()) < 1.5


def test_instant_adaptation_finds_corners_a_fixed_search_misses() -> None:
    """4.4 c: the last error added to the next prediction keeps the corners in reach."""
    plain, _ = rig_for(drifted(2.0))
    adapted, _ = rig_for(drifted(2.0))
    without = update_pan_tilt(plain, adapt=False, search=2)
    with_ = update_pan_tilt(adapted, adapt=True, search=2)
    assert with_.found >= without.found + 4
    assert with_.found >= 11
    assert mean_error(prediction_errors(adapted, search=2)) < 0.5


def test_too_few_corners_leave_the_model_alone() -> None:
    rig, _ = rig_for(drifted(6.0))                 # far beyond the search space
    update = update_pan_tilt(rig, search=0)
    assert update.found < 3
    assert update.params == update.old == rig.module.params


# ------------------------------------------------------------- focus (4.5)


def test_focus_updating_corrects_the_focus_pot_constants() -> None:
    believed = TRUE_CAMERA.model_copy(update={"focus_offset": TRUE_CAMERA.focus_offset + 4e-4})
    rig, _ = rig_for(believed)
    update = update_focus(rig, calibration_positions(TRUE_CAMERA.p, count=6, seed=2))
    assert update.failures == 0 and len(update.pots) == 6
    pots = np.linspace(250, 350, 5)        # the pots in use at 30-50 in
    true = np.array([range_for_focus_pot(TRUE_CAMERA, p) for p in pots])
    old = np.array([range_for_focus_pot(believed, p) for p in pots])
    new = np.array([range_for_focus_pot(update.params, p) for p in pots])
    assert np.max(np.abs(old - true)) > 5 * INCH
    assert np.max(np.abs(new - true)) < 0.6 * INCH
    assert rig.module.params.focus_offset == update.params.focus_offset


# ------------------------------------------------------------- on the simulator


def test_on_the_simulator_one_run_brings_20_raster_units_under_1() -> None:
    from planexec.hw.sim import Simulator
    from planexec.perception.calibration import model_disagreement

    sim = Simulator.from_scene(calibration_scene(), seed=0)
    true = sim.truth.camera_params()           # for scoring only; the robot never sees it
    module = CameraModule(sim.camera, sim.believed.camera)
    rig = HandMarkRig(sim.arm, sim.hand, sim.camera, module)
    before = model_disagreement(module.params, true)
    update = update_pan_tilt(rig)
    after = model_disagreement(module.params, true)
    assert 17 < before < 25
    assert update.found == 13
    assert 17 < update.before < 25               # measured on the hand-mark
    assert after < 1.0


def test_on_the_simulator_focus_updating_follows_pan_tilt_updating() -> None:
    """4.6: pan/tilt first (so the mark is found), then focus (4.5)."""
    from planexec.hw.sim import Simulator
    from planexec.perception.calibration import focus_disagreement

    scene = calibration_scene()
    scene["camera"]["drift"]["focus_offset"] = "0.01 in"  # type: ignore[index]
    sim = Simulator.from_scene(scene, seed=1)
    true = sim.truth.camera_params()
    module = CameraModule(sim.camera, sim.believed.camera)
    rig = HandMarkRig(sim.arm, sim.hand, sim.camera, module)
    update_pan_tilt(rig)
    before = focus_disagreement(module.params, true)
    update = update_focus(rig, calibration_positions(module.params.p, count=6, seed=2))
    assert update.failures <= 1
    assert before > 1.2 * INCH
    assert focus_disagreement(module.params, true) < 0.35 * INCH
