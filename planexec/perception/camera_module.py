"""The robot's camera module (thesis A.1): CAM_UPDATE, CAM_CENTER, CAM_PRED,
MOVE_CAM, CHNG_FOCUS, CHNG_LENS over the Camera protocol and the BELIEVED model.

Everything here is what the 1972 program knew: averaged pot readings and the
camera model it believed. The true camera is out of reach (the wall).
The thesis' globals CAMPAN, CAMTIL, CAMRANG, CAMLENS, PANPOT/TILPOT/FOCPOT,
CAMERA_MODEL and CAMERA_PRED are the fields of :class:`CameraState`; CAMFLG is
replaced by typed failures (:class:`~planexec.errors.PotNoise`,
:class:`~planexec.errors.IllegalCommand`).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from planexec.errors import IllegalCommand, PotNoise
from planexec.geometry import camera as cm
from planexec.geometry.camera import CameraParams, Ray
from planexec.hw.protocols import Camera, PotReading

log = logging.getLogger(__name__)

@dataclass(frozen=True)
class CameraState:
    """Where the camera points according to the believed model (CAMERA_MODEL / _PRED)."""

    params: CameraParams
    """The believed model of the lens in use."""
    pan: float
    """CAMPAN, rad."""
    tilt: float
    """CAMTIL, rad."""
    foc: float
    """Lens centre to vidicon face, m."""
    range: float
    """CAMRANG: the range in focus, m from the lens centre."""
    lens: int
    """CAMLENS."""
    col: np.ndarray
    """[COL], the camera transformation matrix (A.2)."""
    pots: PotReading | None = None
    """The averaged readings this state came from (None for a prediction)."""

    def project(self, point: npt.ArrayLike) -> tuple[float, float]:
        """Image point of a t.c.s. point (through the lens centre, A.2)."""
        return cm.project(self.params, point, self.pan, self.tilt, self.foc)

    def back_project(self, xi: float, yi: float) -> Ray:
        """The t.c.s. ray of an image point."""
        return cm.back_project(self.params, xi, yi, self.pan, self.tilt, self.foc)

    def image_to_table(self, xi: float, yi: float, height: float = 0.0) -> np.ndarray:
        """The support hypothesis (4.1.2, 5.1.4): the point lies on z = ``height``."""
        return self.back_project(xi, yi).intersect_z(height)

    def depth_of_field(self) -> float:
        """DOFREQ at the range in focus (appendix B)."""
        return cm.params_depth_of_field(self.params, self.range)


class CameraModule:
    """The A.1 message procedures over a :class:`~planexec.hw.protocols.Camera`.

    ``params`` is the believed model (for the lens its ``focal_length`` names;
    another lens of ``lens_focal_lengths`` is modelled with the same constants
    and that lens' focal length). Call :meth:`update` before relying on
    :attr:`state` (CAM_INIT reads the model; the first CAM_UPDATE the pots).
    """

    def __init__(self, camera: Camera, params: CameraParams,
                 lens_focal_lengths: Sequence[float] = cm.TURRET_FOCAL_LENGTHS,
                 pot_reads: int = cm.POT_READS) -> None:
        if len(lens_focal_lengths) != 4:
            raise ValueError("the turret has 4 lenses")
        self._camera = camera
        self._base = params
        self._lenses = tuple(float(f) for f in lens_focal_lengths)
        self._reads = pot_reads
        self._state: CameraState | None = None
        self._pred: CameraState | None = None

    # -------------------------------------------------------------- model

    @property
    def params(self) -> CameraParams:
        """The believed model of the lens in use."""
        return self.params_for(self._camera.lens)

    def params_for(self, lens: int) -> CameraParams:
        """The believed model with lens ``lens`` in front of the vidicon."""
        self._check_lens(lens)
        return self._base.with_lens(self._lenses[lens])

    def set_params(self, params: CameraParams) -> None:
        """Replace the believed model (calibration updating, chapter 4) and recompute
        the current state from the last pot readings, without reading them again."""
        self._base = params
        if self._state is not None and self._state.pots is not None:
            self._state = self._state_from_pots(self._state.pots, self._camera.lens)

    # ------------------------------------------------------------- A.1

    @property
    def state(self) -> CameraState:
        """CAMERA_MODEL: the state after the last CAM_UPDATE."""
        if self._state is None:
            raise RuntimeError("CameraModule.update() has not run yet")
        return self._state

    @property
    def prediction(self) -> CameraState | None:
        """CAMERA_PRED: the state of the last :meth:`predict`."""
        return self._pred

    @property
    def pan(self) -> float:
        return self.state.pan

    @property
    def tilt(self) -> float:
        return self.state.tilt

    @property
    def range(self) -> float:
        return self.state.range

    @property
    def lens(self) -> int:
        return self._camera.lens

    def update(self) -> CameraState:
        """CAM_UPDATE: read the pots 40 times, check the noise, compute [COL]."""
        reading = self._camera.read_pots(self._reads)
        params = self.params
        bad = cm.pot_noise_violations(params, reading.noise)
        if bad:
            raise PotNoise(f"averaged pot readings too noisy: {', '.join(bad)} (A.1)",
                           pots=bad, noise=list(reading.noise),
                           limits=list(cm.pot_noise_limits(params)))
        self._state = self._state_from_pots(reading, self._camera.lens)
        return self._state

    def predict(self, point: npt.ArrayLike, lens: int | None = None) -> CameraState:
        """CAM_PRED: the state that would centre ``point`` with ``lens``; no servoing."""
        lens = self._camera.lens if lens is None else lens
        params = self.params_for(lens)
        try:
            pan, tilt, rng = cm.centre_angles(params, point)
        except ValueError as exc:  # a point under the head: no setting centres it
            xyz = [float(v) for v in np.asarray(point, dtype=float).ravel()]
            raise IllegalCommand(f"cannot centre the camera on {tuple(xyz)}: {exc}",
                                 point=xyz) from None
        foc = cm.foc_for_range(params.focal_length, rng)
        self._pred = CameraState(params, pan, tilt, foc, rng, lens,
                                 cm.col_matrix(params, pan, tilt, foc))
        return self._pred

    def center(self, point: npt.ArrayLike, lens: int | None = None) -> CameraState:
        """CAM_CENTER: centre ``point`` in the image, focus on it, then CAM_UPDATE."""
        target = self.predict(point, lens)
        if target.lens != self._camera.lens:
            self._camera.change_lens(target.lens)
        return self._servo(target.pan, target.tilt, target.range)

    def move(self, pan: float, tilt: float) -> CameraState:
        """MOVE_CAM: point the head at (PAN, TILT) keeping the focus."""
        return self._servo(pan, tilt, self._current().range)

    def focus(self, range_: float) -> CameraState:
        """CHNG_FOCUS: focus at ``range_`` from the lens centre."""
        cur = self._current()
        return self._servo(cur.pan, cur.tilt, range_)

    def change_lens(self, lens: int) -> CameraState:
        """CHNG_LENS: turn the turret to lens ``lens`` and keep the range in focus."""
        self._check_lens(lens)
        cur = self._current()
        if lens != self._camera.lens:
            self._camera.change_lens(lens)
        return self._servo(cur.pan, cur.tilt, cur.range)

    # ----------------------------------------------------------- helpers

    def _current(self) -> CameraState:
        return self._state if self._state is not None else self.update()

    def _servo(self, pan: float, tilt: float, range_: float) -> CameraState:
        """The common servo routine of A.1: angles and range -> pot settings -> servo."""
        params = self.params
        if range_ <= params.focal_length:
            raise IllegalCommand(f"cannot focus at {range_:.4f} m with the "
                                 f"{params.focal_length:.4f} m lens", range=range_)
        pan_pot, tilt_pot = cm.angles_to_pots(params, pan, tilt)
        focus_pot = cm.focus_pot_for_range(params, range_)
        seconds = self._camera.servo_to(pan_pot, tilt_pot, focus_pot)
        log.debug("camera servoed in %.3f s to pan %.4f tilt %.4f range %.4f",
                  seconds, pan, tilt, range_)
        return self.update()

    def _state_from_pots(self, reading: PotReading, lens: int) -> CameraState:
        params = self.params_for(lens)
        pan, tilt = cm.pots_to_angles(params, reading.pan, reading.tilt)
        foc = cm.focus_pot_to_foc(params, reading.focus)
        # a vidicon believed inside the focal length focusses "beyond infinity"
        rng = cm.range_for_foc(params.focal_length, foc) if foc > params.focal_length \
            else math.inf
        return CameraState(params, pan, tilt, foc, rng, lens,
                           cm.col_matrix(params, pan, tilt, foc), reading)

    def _check_lens(self, lens: int) -> None:
        if not isinstance(lens, int) or not 0 <= lens < len(self._lenses):
            raise IllegalCommand(f"no lens {lens!r} on the turret (0-3)", lens=lens)
