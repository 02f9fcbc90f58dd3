"""Projection-only test doubles of the eye for the perception tests (h6).

They render flat polygons through a *true* camera model into video volts, with
defocus blur, noise and 4-bit window reads, so perception code can be tested
without the DART simulator. Every random thing takes a seed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import cv2
import numpy as np

from planexec.geometry.camera import (
    CameraParams,
    angles_to_pots,
    blur_diameter,
    centre_angles,
    foc_for_range,
    foc_to_focus_pot,
    focus_pot_to_foc,
    pots_to_angles,
    project_points,
    to_camera,
)
from planexec.geometry.frames import HandPose, hand_to_table
from planexec.geometry.hand import HAND, HandGeometry
from planexec.hw.protocols import MoveResult, PotReading
from planexec.hw.window import FRAME_SHAPE, Clips, Window, check_window, digitise
from planexec.perception.predict import hand_mark_centre
from planexec.units import INCH

TRUE_CAMERA = CameraParams(
    p=(0.0, -30 * INCH, 30 * INCH), dp=(0.004, -0.02, 0.06),
    pan_pot_offset=-1.5708, pan_pot_scale=1e-3, tilt_pot_offset=0.8, tilt_pot_scale=1e-3,
    focus_offset=0.05, focus_scale=1e-5, kx="600 / in", ky="620 / in", focal_length=0.0508,
    swing=0.01,
)
"""A camera off the -y edge of the table, 2 in lens, about 40 in from the centre."""

SUPERSAMPLE = 8


def render_polygons(polygons: Sequence[tuple[np.ndarray, float]], background: float,
                    shape: tuple[int, int] = FRAME_SHAPE, blur_sigma: float = 0.0) -> np.ndarray:
    """Volts of convex image polygons (N, 2) painted in order, antialiased by
    supersampling (pixel (i, j) has its centre at x = j, y = i)."""
    lines, samples = shape
    big = np.full((lines * SUPERSAMPLE, samples * SUPERSAMPLE), background, np.float32)
    for poly, volts in polygons:
        pts = (np.asarray(poly, np.float64) + 0.5) * SUPERSAMPLE - 0.5
        cv2.fillConvexPoly(big, np.round(pts * 16).astype(np.int32), float(volts),
                           lineType=cv2.LINE_8, shift=4)
    frame = cv2.resize(big, (samples, lines), interpolation=cv2.INTER_AREA).astype(np.float64)
    if blur_sigma > 0.05:
        frame = cv2.GaussianBlur(frame, (0, 0), blur_sigma)
    return frame


class _Vidicon:
    """What both doubles share: a fixed lens, no filters, and window reads of
    ``frame()`` with fresh video noise (1/60 V) and 4-bit digitising."""

    rng: np.random.Generator
    window_reads: int = 0

    @property
    def frame_shape(self) -> tuple[int, int]:
        return FRAME_SHAPE

    @property
    def lens(self) -> int:
        return 1

    def change_lens(self, lens: int) -> float:
        return 0.0

    def set_filter(self, name: str) -> None:
        return None

    def frame(self) -> np.ndarray:
        raise NotImplementedError

    def read_window(self, window: Window, clips: Clips) -> np.ndarray:
        check_window(window)
        self.window_reads += 1
        v = self.frame()[window.fline:window.lline + 1, window.lside:window.rside + 1]
        return digitise(v + self.rng.normal(0, 1 / 60, v.shape), clips)


@dataclass
class FocusCamera(_Vidicon):
    """A fixed camera looking at a light square at ``depth``: only focus moves.

    Implements the Camera protocol's read_pots/servo_to with the *true* focus pot
    constants of ``true``; the picture blurs with the thin-lens blur circle."""

    true: CameraParams
    depth: float
    seed: int = 0
    focus_pot: float = 0.0
    servo_calls: int = 0
    fail_servo: bool = False
    _cache: dict[int, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.rng = np.random.default_rng(self.seed)
        square = np.array([[150, 110], [185, 112], [183, 146], [148, 144]], float)
        self._sharp = [(square, 0.8)]

    def read_pots(self, count: int = 40) -> PotReading:
        return PotReading(0.0, 0.0, self.focus_pot, (0.0, 0.0, 0.0), count)

    def servo_to(self, pan_pot: float, tilt_pot: float, focus_pot: float) -> float:
        if self.fail_servo:
            from planexec.errors import CameraFault
            raise CameraFault("focus servo jammed")
        self.servo_calls += 1
        self.focus_pot = focus_pot
        return 0.1

    def frame(self) -> np.ndarray:
        foc = focus_pot_to_foc(self.true, self.focus_pot)
        key = round(foc * 1e7)
        if key not in self._cache:
            sigma = 0.4 + blur_diameter(self.true, foc, self.depth) / 4
            self._cache[key] = render_polygons(self._sharp, 0.1, blur_sigma=sigma)
        return self._cache[key]


# ------------------------------------------------------- arm + camera (calibration)


FINGER_VOLTS = 0.75
MARK_VOLTS = 0.08
TABLE_VOLTS = 0.15


def hand_polygons(true: CameraParams, pan: float, tilt: float, foc: float, pose: HandPose,
                  opening: float, g: HandGeometry = HAND) -> list[tuple[np.ndarray, float]]:
    """Image polygons of the finger facing the camera and its hand-mark (finger 2)."""
    x = opening / 2 + g.finger_thickness
    hw = g.finger_width / 2
    z0 = -g.sensor_height
    finger = np.array([[x, -hw, z0], [x, hw, z0], [x, hw, z0 + g.finger_length],
                       [x, -hw, z0 + g.finger_length]])
    mark = np.array(g.mark_corners(opening, 2))
    out = []
    for pts, volts in ((finger, FINGER_VOLTS), (mark, MARK_VOLTS)):
        xy, _ = project_points(true, hand_to_table(pose, pts), pan, tilt, foc)
        out.append((xy, volts))
    return out


class HandEye(_Vidicon):
    """Arm + camera double: the true arm puts the hand at the commanded pose plus
    a coordination error; the true camera (``true``) renders the facing finger and
    its hand-mark. The robot side sees only pots, window reads and the arm model's
    pose, as through the hw protocols."""

    def __init__(self, true: CameraParams, seed: int = 0,
                 arm_error: tuple[float, float, float] = (0.0, 0.0, 0.0),
                 pot_noise: float = 0.05, opening: float = 1.5 * INCH) -> None:
        self.true = true
        self.rng = np.random.default_rng(seed)
        self.arm_error = np.asarray(arm_error, float)
        self.pot_noise = pot_noise
        self._opening = opening
        self._pose = HandPose(0.0, 0.0, 0.1)
        pan, tilt, w = centre_angles(true, (0.0, 0.0, 0.0))
        self.pots = [*angles_to_pots(true, pan, tilt),
                     foc_to_focus_pot(true, foc_for_range(true.focal_length, w))]
        self._frame: np.ndarray | None = None
        self.window_reads = 0
        self.moves = 0

    # Arm / Hand (the parts calibration uses)
    def move_to(self, pose: HandPose, *, stop_on_touch: bool = False) -> MoveResult:
        self._pose = pose
        self._frame = None
        self.moves += 1
        return MoveResult(pose, 2.0)

    def hand_pose(self) -> HandPose:
        return self._pose

    def opening(self) -> float:
        return self._opening

    def true_pose(self) -> HandPose:
        return self._pose.moved(*self.arm_error)

    # Camera
    def read_pots(self, count: int = 40) -> PotReading:
        noisy = [p + self.rng.normal(0, self.pot_noise / math.sqrt(count)) for p in self.pots]
        return PotReading(*noisy, noise=(0.0, 0.0, 0.0), count=count)

    def servo_to(self, pan_pot: float, tilt_pot: float, focus_pot: float) -> float:
        self.pots = [pan_pot, tilt_pot, focus_pot]
        self._frame = None
        return 1.0

    def frame(self) -> np.ndarray:
        if self._frame is None:
            pan, tilt = pots_to_angles(self.true, self.pots[0], self.pots[1])
            foc = focus_pot_to_foc(self.true, self.pots[2])
            pose = self.true_pose()
            polys = hand_polygons(self.true, pan, tilt, foc, pose, self._opening)
            depth = float(to_camera(self.true, hand_mark_centre(pose, self._opening, 2),
                                    pan, tilt)[2])
            blur = 0.4 + blur_diameter(self.true, foc, depth) / 4
            self._frame = render_polygons(polys, TABLE_VOLTS, blur_sigma=blur)
        return self._frame
