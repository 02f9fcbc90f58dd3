"""Calibration updating (thesis chapter 4): the pan/tilt pot constants from the
hand-mark (4.4, A.4) and the focus pot constants (4.5).

Pan/tilt (4.4 a-d): the arm visits the calibration positions farthest from the
camera first, with the hand turned so one hand-mark faces the camera (fig. 28 a).
At each, the camera is centred on the predicted lower right corner, the corner
is predicted with the believed model plus the last error found ("instant
adaptation", 4.4 c) and sought with form and intensity match; the pan and tilt
that would make the believed model predict the found position are solved (A.4's
approximate solution or an exact one) and recorded with the pot readings. Two
line fits of angle against pot reading give the new PPOT0, PPOTD, TPOT0, TPOTD.

Focus (4.5): at positions of varied range the camera is centred and auto-focused
on the found corner; the focus pot reading is recorded with the foc the focus
equation gives for the corner's range; a line fit gives FOCLEN0 and FOCLEN (or
only FOCLEN0 with a known slope, as the thesis does for short lenses).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from planexec.errors import FeatureNotFound, HardwareFault
from planexec.geometry.camera import (
    CameraParams,
    angles_to_pots,
    centre_angles,
    foc_for_range,
    foc_to_focus_pot,
    focus_pot_for_range,
    focus_pot_to_foc,
    image_to_camera_direction,
    pots_to_angles,
    project,
    range_for_focus_pot,
    to_camera,
)
from planexec.geometry.frames import HandPose, ImagePoint, ImageVector
from planexec.geometry.hand import HAND, HandGeometry
from planexec.geometry.table import TABLE_HALF, table_square
from planexec.hw.protocols import Arm, Camera, Hand
from planexec.hw.window import Window
from planexec.perception.autofocus import ModuleFocusDrive, autofocus
from planexec.perception.camera_module import CameraModule
from planexec.perception.handmark import Finder, seek_corner
from planexec.perception.predict import hand_mark_centre, predict_hand_mark, yaw_facing
from planexec.units import INCH

log = logging.getLogger(__name__)

POSITIONS = 13
"""Arm positions of one pan/tilt updating run (6.3.1)."""
HAND_HEIGHT = 3.0 * INCH
"""Height of the hand's reference point above the table while calibrating."""
CALIBRATION_SEARCH = 4
"""Spiral search space: (4 + 1) x 18 raster units around the prediction; no other
object is on the table (4.4), so the corner-finder may search widely."""
FOCUS_INTERVAL = 2.0 * INCH
"""Initial auto-focus interval for focus updating."""

Solver = Literal["exact", "approximate"]


def calibration_positions(camera_at: npt.ArrayLike, count: int = POSITIONS,
                          height: float = HAND_HEIGHT, reach: float = 0.6 * TABLE_HALF,
                          seed: int = 0) -> list[tuple[float, float, float]]:
    """``count`` hand positions spread over the table (a ring of 8, an inner ring
    and the centre, jittered by ``seed``), ordered farthest from the camera first."""
    rng = np.random.default_rng(seed)
    pts = [(0.0, 0.0)]
    outer = max(1, min(8, count - 1))
    inner = count - 1 - outer
    for k in range(outer):
        a = 2 * math.pi * k / outer
        pts.append((reach * math.cos(a), reach * math.sin(a)))
    for k in range(inner):
        a = 2 * math.pi * (k + 0.5) / max(inner, 1)
        pts.append((0.5 * reach * math.cos(a), 0.5 * reach * math.sin(a)))
    jitter = rng.uniform(-0.5 * INCH, 0.5 * INCH, size=(len(pts), 2))
    cam = np.asarray(camera_at, dtype=np.float64)
    out = [(float(x + jx), float(y + jy), height) for (x, y), (jx, jy) in zip(pts, jitter,
                                                                                 strict=True)]
    return sorted(out, key=lambda p: -math.hypot(p[0] - cam[0], p[1] - cam[1]))


# ------------------------------------------------------------- A.4 solutions


def solve_angles_approximate(params: CameraParams, point: npt.ArrayLike, xi: float, yi: float,
                             foc: float) -> tuple[float, float]:
    """A.4's approximate PAN, TILT at which the model images ``point`` at (xi, yi):
    PC, TC from the centring equations, PD = alpha WC / G,
    TD = -WC (beta - alpha DP1 sin TC / G) / (WC + DP3)."""
    b = np.asarray(point, dtype=np.float64)
    pc, tc, wc = centre_angles(params, b, exact=False)
    alpha, beta, _ = image_to_camera_direction(params, xi, yi, foc)
    g = (params.p[0] - b[0]) * math.cos(pc) + (params.p[1] - b[1]) * math.sin(pc)
    dp1, _, dp3 = params.dp
    pd = alpha * wc / g
    td = -wc * (beta - alpha * dp1 * math.sin(tc) / g) / (wc + dp3)
    return pc + pd, tc + td


def solve_angles_exact(params: CameraParams, point: npt.ArrayLike, xi: float, yi: float,
                       foc: float, start: tuple[float, float] | None = None,
                       iterations: int = 20) -> tuple[float, float]:
    """PAN, TILT at which the model (with its SWING) images ``point`` at (xi, yi):
    Newton's method on u/w = alpha, v/w = beta, from A.4's approximate solution."""
    b = np.asarray(point, dtype=np.float64)
    target = image_to_camera_direction(params, xi, yi, foc)[:2]
    x = np.array(start if start is not None else
                 solve_angles_approximate(params, b, xi, yi, foc))

    def residual(pt: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        u = to_camera(params, b, pt[0], pt[1])
        return u[:2] / u[2] - target

    eps = 1e-7
    for _ in range(iterations):
        f = residual(x)
        if np.max(np.abs(f)) < 1e-14:
            break
        jac = np.column_stack([(residual(x + d) - f) / eps for d in np.eye(2) * eps])
        x = x - np.linalg.solve(jac, f)
    return float(x[0]), float(x[1])


def fit_line(pots: Sequence[float], angles: Sequence[float]) -> tuple[float, float]:
    """Least-squares (offset, scale) of angle = offset + scale * pot (4.4 d)."""
    p = np.asarray(pots, dtype=np.float64)
    a = np.asarray(angles, dtype=np.float64)
    if p.size < 2 or np.ptp(p) == 0:
        raise ValueError("need at least two different pot readings to fit a line")
    scale, offset = np.polyfit(p, a, 1)
    return float(offset), float(scale)


def fit_offset(pots: Sequence[float], values: Sequence[float], scale: float) -> float:
    """The offset of value = offset + scale * pot with a known ``scale`` (4.5)."""
    p = np.asarray(pots, dtype=np.float64)
    return float(np.mean(np.asarray(values, dtype=np.float64) - scale * p))


# ----------------------------------------------------------- observations


@dataclass(frozen=True, slots=True)
class Observation:
    """One arm position of a pan/tilt run."""

    position: tuple[float, float, float]
    pan_pot: float
    tilt_pot: float
    foc: float
    point: tuple[float, float, float]
    """The corner's h.t.c. (arm model + hand design)."""
    predicted: ImagePoint
    """Its image as the believed model predicts, without instant adaptation."""
    found: ImagePoint | None
    """Where the corner-finder found it (None when not found)."""
    pan: float | None = None
    tilt: float | None = None
    """The angles that make the model predict ``found`` (A.4)."""

    @property
    def error(self) -> float | None:
        """Prediction error in raster units (found - predicted)."""
        if self.found is None:
            return None
        return math.hypot(self.found[0] - self.predicted[0], self.found[1] - self.predicted[1])


def residual(params: CameraParams, obs: Observation) -> float:
    """The prediction error of ``params`` at a recorded observation, raster units."""
    if obs.found is None:
        raise ValueError("no corner was found at this observation")
    pan, tilt = pots_to_angles(params, obs.pan_pot, obs.tilt_pot)
    x, y = project(params, obs.point, pan, tilt, obs.foc)
    return math.hypot(obs.found[0] - x, obs.found[1] - y)


def mean_error(values: Sequence[float | None]) -> float:
    found = [v for v in values if v is not None]
    return float(np.mean(found)) if found else math.nan


@dataclass(frozen=True)
class PanTiltUpdate:
    """The result of one pan/tilt updating run."""

    params: CameraParams
    """The updated model (the old one if too few corners were found)."""
    old: CameraParams
    observations: tuple[Observation, ...]
    before: float
    """Mean prediction error of the old model over the corners found, raster units."""
    fitted: float
    """Mean prediction error of the new model at the same observations."""
    solver: Solver

    @property
    def found(self) -> int:
        return sum(o.found is not None for o in self.observations)

    def corrections(self) -> dict[tuple[int, int], ImageVector]:
        """Image corrections (found - predicted by the new model) by 4-inch table
        square, to seed WM2/WM3 (5.1.5) with what the run measured."""
        out: dict[tuple[int, int], ImageVector] = {}
        for o in self.observations:
            if o.found is None:
                continue
            pan, tilt = pots_to_angles(self.params, o.pan_pot, o.tilt_pot)
            x, y = project(self.params, o.point, pan, tilt, o.foc)
            out[table_square(o.position[0], o.position[1])] = (o.found[0] - x, o.found[1] - y)
        return out

    def report(self) -> dict[str, object]:
        """JSON-able summary (errors in raster units, constants in SI)."""
        return {"positions": len(self.observations), "found": self.found,
                "before": self.before, "fitted": self.fitted, "solver": self.solver,
                "pan_pot": [self.params.pan_pot_offset, self.params.pan_pot_scale],
                "tilt_pot": [self.params.tilt_pot_offset, self.params.tilt_pot_scale]}


class HandMarkRig:
    """What the updating programs drive: the arm, the hand (for its opening), the
    camera through the robot's camera module, and the corner-finder."""

    def __init__(self, arm: Arm, hand: Hand, camera: Camera, module: CameraModule,
                 finder: Finder | None = None, geometry: HandGeometry = HAND) -> None:
        self.arm = arm
        self.hand = hand
        self.camera = camera
        self.module = module
        self.finder = finder
        self.geometry = geometry

    def place_hand(self, position: tuple[float, float, float], finger: int = 2) -> HandPose:
        """MOVE the hand to ``position`` with ``finger``'s hand-mark facing the camera."""
        cam = self.module.params.p
        yaw = yaw_facing(position[0], position[1], cam, finger)
        return self.arm.move_to(HandPose(*position, yaw=yaw)).pose

    def look(self, position: tuple[float, float, float], finger: int = 2,
             offset: ImageVector = (0.0, 0.0), search: int = CALIBRATION_SEARCH
             ) -> tuple[Observation, HandPose]:
        """4.4 a-c at one position: place the hand, centre the camera on the hand-mark,
        predict its lower right corner (plus ``offset``), seek it."""
        pose = self.place_hand(position, finger)
        opening = self.hand.opening()
        state = self.module.center(hand_mark_centre(pose, opening, finger, self.geometry))
        pred = predict_hand_mark(state, pose, opening, finger, self.geometry).right
        feature, _ = seek_corner(self.camera, pred.shifted(*offset), search, self.finder)
        pots = state.pots
        if pots is None:
            raise RuntimeError("the camera module's state has no pot readings")
        found = feature.vertex if feature is not None else None
        obs = Observation(position, pots.pan, pots.tilt, state.foc, pred.point, pred.vertex,
                          found)
        return obs, pose


def update_pan_tilt(rig: HandMarkRig, positions: Sequence[tuple[float, float, float]] | None = None,
                    *, solver: Solver = "exact", adapt: bool = True,
                    search: int = CALIBRATION_SEARCH) -> PanTiltUpdate:
    """One pan/tilt calibration updating run (4.4, 6.3.1); installs the new model in
    ``rig.module`` when at least 3 corners were found."""
    old = rig.module.params
    if positions is None:
        positions = calibration_positions(old.p)
    solve = solve_angles_exact if solver == "exact" else solve_angles_approximate
    offset = (0.0, 0.0)
    observations: list[Observation] = []
    for position in positions:
        try:
            obs, _ = rig.look(position, offset=offset if adapt else (0.0, 0.0), search=search)
        except (HardwareFault, FeatureNotFound) as exc:
            log.info("calibration position %s skipped: %s", position, exc)
            continue
        if obs.found is not None:
            offset = (obs.found[0] - obs.predicted[0], obs.found[1] - obs.predicted[1])
            pan, tilt = solve(old, obs.point, obs.found[0], obs.found[1], obs.foc)
            obs = Observation(obs.position, obs.pan_pot, obs.tilt_pot, obs.foc, obs.point,
                              obs.predicted, obs.found, pan, tilt)
            log.debug("corner at %s: error %.2f raster units", position, obs.error)
        observations.append(obs)
    good = [o for o in observations if o.found is not None]
    before = mean_error([o.error for o in good])
    params = old
    if len(good) >= 3:
        # every found corner was solved for its angles above
        pans = [(o.pan_pot, o.pan) for o in good if o.pan is not None]
        tilts = [(o.tilt_pot, o.tilt) for o in good if o.tilt is not None]
        ppot0, ppotd = fit_line([p for p, _ in pans], [a for _, a in pans])
        tpot0, tpotd = fit_line([p for p, _ in tilts], [a for _, a in tilts])
        params = old.model_copy(update={"pan_pot_offset": ppot0, "pan_pot_scale": ppotd,
                                        "tilt_pot_offset": tpot0, "tilt_pot_scale": tpotd})
        rig.module.set_params(params)
    fitted = mean_error([residual(params, o) for o in good])
    log.info("pan/tilt updating: %d of %d corners, mean error %.2f -> %.2f raster units",
             len(good), len(observations), before, fitted)
    return PanTiltUpdate(params, old, tuple(observations), before, fitted, solver)


def prediction_errors(rig: HandMarkRig,
                      positions: Sequence[tuple[float, float, float]] | None = None,
                      search: int = CALIBRATION_SEARCH) -> list[float | None]:
    """The believed model's prediction errors (raster units) of the hand-mark corner
    at ``positions``, without adaptation: how good the model is now."""
    if positions is None:
        positions = calibration_positions(rig.module.params.p, seed=1)
    out: list[float | None] = []
    for position in positions:
        try:
            obs, _ = rig.look(position, search=search)
        except (HardwareFault, FeatureNotFound):
            out.append(None)
            continue
        out.append(obs.error)
    return out


def model_disagreement(model: CameraParams, reference: CameraParams, *, count: int = 200,
                       spread: float = 40.0, seed: int = 0) -> float:
    """Mean image distance (raster units) between what ``model`` and ``reference``
    predict for the same pot readings: table points up to 4 in high anywhere over
    the middle 24 x 24 in of the table, seen up to ``spread`` raster units from the
    image centre. Benchmarks and tests use it with the true model as reference
    (the measured hand-mark errors also contain the arm's repeatability)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        pt = np.array([rng.uniform(-12, 12) * INCH, rng.uniform(-12, 12) * INCH,
                       rng.uniform(0, 4) * INCH])
        pan, tilt, w = centre_angles(reference, pt)
        foc = foc_for_range(reference.focal_length, w)
        per_raster = 1.0 / (foc * reference.kx)
        pan += rng.uniform(-spread, spread) * per_raster
        tilt += rng.uniform(-spread, spread) * per_raster
        pan_pot, tilt_pot = angles_to_pots(reference, pan, tilt)
        x0, y0 = project(reference, pt, pan, tilt, foc)
        mpan, mtilt = pots_to_angles(model, pan_pot, tilt_pot)
        mfoc = focus_pot_to_foc(model, foc_to_focus_pot(reference, foc))
        x1, y1 = project(model, pt, mpan, mtilt, mfoc)
        out.append(math.hypot(x1 - x0, y1 - y0))
    return float(np.mean(out))


FOCUS_CHECK_RANGES = (16 * INCH, 22 * INCH, 28 * INCH, 34 * INCH, 40 * INCH)
"""The ranges :func:`focus_disagreement` compares two models at by default (m)."""


def focus_disagreement(model: CameraParams, reference: CameraParams,
                       ranges: Sequence[float] = FOCUS_CHECK_RANGES) -> float:
    """Mean |range in focus| difference (m) of two models at the focus pot
    settings ``reference`` uses to focus at ``ranges`` (for benchmarks and tests)."""
    pots = [focus_pot_for_range(reference, r) for r in ranges]
    return float(np.mean([abs(range_for_focus_pot(model, p) - r) for p, r in zip(pots, ranges,
                                                                                 strict=True)]))


# ------------------------------------------------------------------ focus (4.5)


@dataclass(frozen=True)
class FocusUpdate:
    """The result of a focus updating run: pairs of (focus pot, foc) and the new model."""

    params: CameraParams
    old: CameraParams
    pots: tuple[float, ...]
    focs: tuple[float, ...]
    failures: int

    def report(self) -> dict[str, object]:
        return {"points": len(self.pots), "failures": self.failures,
                "focus": [self.params.focus_offset, self.params.focus_scale],
                "old_focus": [self.old.focus_offset, self.old.focus_scale]}


def update_focus(rig: HandMarkRig, positions: Sequence[tuple[float, float, float]] | None = None,
                 *, slope: float | None = None, interval: float = FOCUS_INTERVAL,
                 search: int = CALIBRATION_SEARCH) -> FocusUpdate:
    """Focus calibration updating (4.5 a-d): centre on the hand-mark corner, locate
    it, auto-focus on a window at it, record the focus pot with the foc that the
    focus equation gives for the corner's range; fit FOC = FOCLEN0 + FOCLEN * POT
    (only FOCLEN0 when ``slope`` is given)."""
    old = rig.module.params
    if positions is None:
        positions = calibration_positions(old.p, count=8, seed=2)
    pots: list[float] = []
    focs: list[float] = []
    failures = 0
    for position in positions:
        try:
            obs, _ = rig.look(position, search=search)
        except (HardwareFault, FeatureNotFound):
            failures += 1
            continue
        if obs.found is None:
            failures += 1
            continue
        state = rig.module.state
        rng = float(to_camera(old, obs.point, state.pan, state.tilt)[2])
        x, y = obs.found
        window = Window(x - 2, y - 2, 18, 18)   # mostly the mark's corner and its edges
        result = autofocus(ModuleFocusDrive(rig.module, rig.camera), window, rng, interval)
        if not result.ok:
            failures += 1
            continue
        reading = rig.module.state.pots
        pots.append(reading.focus if reading is not None else rig.camera.read_pots().focus)
        focs.append(foc_for_range(old.focal_length, rng))
    params = old
    if len(pots) >= 2:
        if slope is None:
            offset, scale = fit_line(pots, focs)
        else:
            offset, scale = fit_offset(pots, focs, slope), slope
        params = old.model_copy(update={"focus_offset": offset, "focus_scale": scale})
        rig.module.set_params(params)
    return FocusUpdate(params, old, tuple(pots), tuple(focs), failures)
