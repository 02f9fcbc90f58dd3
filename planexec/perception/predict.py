"""Feature prediction: where a 3-D feature should appear in the image, and its form.

The robot predicts with its *believed* camera model and the arm model's hand
pose (h.t.c.), never with truth (4.4 b, 5.1.3, 5.1.7 FIND_HAND). A corner's
form is the image direction of each of its two sides, as unit vectors from the
vertex (the corner-finder's DIRC); the image of a straight 3-D line is straight,
so projecting any second point of a side gives its exact image direction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Protocol

import numpy as np
import numpy.typing as npt

from planexec.geometry.camera import (
    CameraParams,
    Ray,
    back_project,
    lens_centre,
    project,
)
from planexec.geometry.frames import (
    Form,
    HandPose,
    ImagePoint,
    ImageVector,
    TablePoint,
    finger_outward,
    hand_to_table,
)
from planexec.geometry.hand import HAND, HandGeometry


class HeadModel(Protocol):
    """A camera model at one head state: :class:`View` or the camera module's
    :class:`~planexec.perception.camera_module.CameraState` (CAMERA_MODEL, A.1)."""

    @property
    def params(self) -> CameraParams: ...
    @property
    def pan(self) -> float: ...
    @property
    def tilt(self) -> float: ...
    @property
    def foc(self) -> float: ...


def image_of(view: HeadModel, point: npt.ArrayLike) -> ImagePoint:
    """Image coordinates of a t.c.s. point under ``view`` (A.2)."""
    return project(view.params, point, view.pan, view.tilt, view.foc)


def ray_through(view: HeadModel, xi: float, yi: float) -> Ray:
    """The t.c.s. ray of an image point under ``view``."""
    return back_project(view.params, xi, yi, view.pan, view.tilt, view.foc)


def camera_position(view: HeadModel) -> TablePoint:
    """The lens centre in t.c.s. under ``view``."""
    return lens_centre(view.params, view.pan, view.tilt)


@dataclass(frozen=True)
class View:
    """The believed camera model at one head state (a minimal :class:`HeadModel`)."""

    params: CameraParams
    pan: float
    tilt: float
    foc: float


@dataclass(frozen=True, slots=True)
class PredictedCorner:
    """A corner's predicted image vertex and form, and the 3-D point it images."""

    vertex: ImagePoint
    form: Form
    point: tuple[float, float, float]
    """The t.c.s. point imaged at ``vertex``."""

    def shifted(self, dx: float, dy: float) -> PredictedCorner:
        """The same prediction corrected by an image offset (WM2, instant adaptation)."""
        return replace(self, vertex=ImagePoint((self.vertex[0] + dx, self.vertex[1] + dy)))


@dataclass(frozen=True, slots=True)
class PredictedLine:
    """A 3-D segment's predicted image: midpoint, unit direction and end points."""

    midpoint: ImagePoint
    direction: ImageVector
    ends: tuple[ImagePoint, ImagePoint]

    def shifted(self, dx: float, dy: float) -> PredictedLine:
        (ax, ay), (bx, by) = self.ends
        return PredictedLine(ImagePoint((self.midpoint[0] + dx, self.midpoint[1] + dy)),
                             self.direction,
                             (ImagePoint((ax + dx, ay + dy)), ImagePoint((bx + dx, by + dy))))

    @property
    def length(self) -> float:
        (ax, ay), (bx, by) = self.ends
        return math.hypot(bx - ax, by - ay)


def unit(dx: float, dy: float) -> ImageVector:
    n = math.hypot(dx, dy)
    if n == 0.0:
        raise ValueError("a side projects to a point: the form is undefined from this view")
    return dx / n, dy / n


def image_direction(view: HeadModel, point: npt.ArrayLike, towards: npt.ArrayLike
                    ) -> ImageVector:
    """Unit image direction from the image of ``point`` towards that of ``towards``."""
    x0, y0 = image_of(view, point)
    x1, y1 = image_of(view, towards)
    return unit(x1 - x0, y1 - y0)


def ordered_form(a: ImageVector, b: ImageVector) -> Form:
    """The two sides in the corner-finder's order: the first is reached
    counter-clockwise, as seen, from inside the corner (cross(first, second) > 0
    with y down, 3.1.2)."""
    return (a, b) if a[0] * b[1] - a[1] * b[0] >= 0 else (b, a)


def predict_corner(view: HeadModel, vertex: npt.ArrayLike, side1_end: npt.ArrayLike,
                   side2_end: npt.ArrayLike) -> PredictedCorner:
    """Image vertex and form of a 3-D corner whose sides run to the two given points
    (the corner's inside is the angle under 180 degrees between them)."""
    v = np.asarray(vertex, dtype=np.float64)
    form = ordered_form(image_direction(view, v, side1_end), image_direction(view, v, side2_end))
    return PredictedCorner(image_of(view, v), form, (float(v[0]), float(v[1]), float(v[2])))


def predict_line(view: HeadModel, a: npt.ArrayLike, b: npt.ArrayLike) -> PredictedLine:
    """The image of the 3-D segment a-b."""
    pa, pb = image_of(view, a), image_of(view, b)
    mid = ImagePoint(((pa[0] + pb[0]) / 2, (pa[1] + pb[1]) / 2))
    return PredictedLine(mid, unit(pb[0] - pa[0], pb[1] - pa[1]), (pa, pb))


# ------------------------------------------------------------------- the hand


def facing_finger(pose: HandPose, camera_at: npt.ArrayLike) -> int:
    """The finger (1 or 2) whose hand-mark faces the camera at ``camera_at``."""
    to_camera = np.asarray(camera_at, dtype=np.float64) - np.array([pose.x, pose.y, pose.z])
    return 2 if float(finger_outward(pose.yaw, 2) @ to_camera) >= 0 else 1


def yaw_facing(x: float, y: float, camera_at: npt.ArrayLike, finger: int = 2) -> float:
    """Hand yaw at (x, y) that turns ``finger``'s hand-mark straight to the camera
    (fig. 28 a, used by calibration updating)."""
    cx, cy = float(np.asarray(camera_at)[0]), float(np.asarray(camera_at)[1])
    yaw = math.atan2(cy - y, cx - x)
    return yaw if finger == 2 else yaw + math.pi


@dataclass(frozen=True, slots=True)
class HandMarkPrediction:
    """Both lower hand-mark corners as the eye should see them (5.1.7, 4.4 b)."""

    finger: int
    right: PredictedCorner
    """The lower corner further right in the image."""
    left: PredictedCorner
    corners: tuple[tuple[float, float, float], ...]
    """All four corners in t.c.s. (lower right, lower left, upper left, upper right
    as the camera sees them)."""
    normal: tuple[float, float, float]
    """Outward normal of the hand-mark's plane (t.c.s.)."""

    @property
    def width(self) -> float:
        """Predicted image distance between the two lower corners."""
        (ax, ay), (bx, by) = self.right.vertex, self.left.vertex
        return math.hypot(bx - ax, by - ay)

    def plane_offset(self) -> float:
        """d of the hand-mark's plane n . X = d."""
        return float(np.dot(self.normal, self.corners[0]))

    def shifted(self, dx: float, dy: float) -> HandMarkPrediction:
        return replace(self, right=self.right.shifted(dx, dy), left=self.left.shifted(dx, dy))


def hand_mark_centre(pose: HandPose, opening: float, finger: int,
                     geometry: HandGeometry = HAND) -> TablePoint:
    """The centre of ``finger``'s hand-mark in t.c.s. (where FIND_HAND centres the camera)."""
    return TablePoint(hand_to_table(pose, geometry.mark_corners(opening, finger)).mean(axis=0))


def predict_hand_mark(view: HeadModel, pose: HandPose, opening: float, finger: int | None = None,
                      geometry: HandGeometry = HAND) -> HandMarkPrediction:
    """Predict the lower hand-mark corners and their forms from the arm model's
    hand pose and the finger opening, for the finger facing the camera unless
    ``finger`` is given. A dark rectangle: the right corner's sides run left along
    the bottom edge and up the right edge; the left corner's up and right."""
    if finger is None:
        finger = facing_finger(pose, camera_position(view))
    lo_a, lo_b, up_b, up_a = hand_to_table(pose, geometry.mark_corners(opening, finger))
    if image_of(view, lo_a)[0] < image_of(view, lo_b)[0]:
        lo_a, lo_b, up_a, up_b = lo_b, lo_a, up_b, up_a
    right = predict_corner(view, lo_a, lo_b, up_a)
    left = predict_corner(view, lo_b, lo_a, up_b)
    n = finger_outward(pose.yaw, finger)
    corners = tuple((float(p[0]), float(p[1]), float(p[2])) for p in (lo_a, lo_b, up_b, up_a))
    return HandMarkPrediction(finger, right, left, corners, (float(n[0]), float(n[1]), 0.0))
