"""FIND_HAND's eye part (thesis 5.1.7, fig. 29): locate both lower hand-mark corners.

Predict both lower corners with the believed camera and arm models (corrected by
the square's stored image corrections, WM2, when known), seek the right corner
first and correct the left prediction by the right's error; if the right one is
not found, seek the left first and correct the right by it. Then check the image
distance between the corners against the predicted width, so a cube's corner of
similar form is not taken for the hand-mark. The prediction errors returned are
against the *uncorrected* prediction (5.1.5: they update the stored corrections).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from planexec.errors import FeatureNotFound
from planexec.geometry.camera import Ray
from planexec.geometry.frames import HandPose, ImageVector
from planexec.geometry.hand import HAND, HandGeometry
from planexec.hw.window import FRAME_SHAPE, ImageSource, Window
from planexec.perception.camera_module import CameraModule, CameraState
from planexec.perception.corner.types import Feature, FeatureQuery, FindResult
from planexec.perception.predict import (
    HandMarkPrediction,
    HeadModel,
    PredictedCorner,
    facing_finger,
    hand_mark_centre,
    image_of,
    predict_hand_mark,
    ray_through,
)
from planexec.units import INCH

log = logging.getLogger(__name__)

Finder = Callable[[ImageSource, Window, FeatureQuery], FindResult]
"""The corner-finder's signature (planexec.perception.find_feature)."""

WINDOW = 18
"""The regular window (3.1.3)."""
FORM_TOLERANCE = 0.06
"""TOLER for the hand-mark corners: 1 - cos(20 deg); the form is well predicted."""
SEARCH = 2
"""Spiral search space for FIND_HAND (windows of (SEARCH + 1) x 18 around the prediction)."""
SECOND_SEARCH = 0
"""The second corner, already corrected by the first's error, needs only recentering."""
COORDINATION_ERROR = 0.6 * INCH
"""The largest horizontal coordination error of the arm an uncorrected prediction may
carry (the envelope's error field, docs/envelope.md)..."""
COORDINATION_ERROR_Z = 0.08 * INCH
"""...and vertical."""
POT_DRIFT = 20.0
"""...plus the camera's pot drift, raster units (6.4: up to 20 in two weeks)."""
WIDTH_TOLERANCE = 0.25
"""Largest relative difference of the found and predicted hand-mark widths."""
WIDTH_SLACK = 2.0
"""...plus this many raster units (small marks far away)."""


def default_finder(note: Callable[..., None] | None = None) -> Finder:
    """The corner-finder, finding again through a filter where the video saturates
    (planexec.perception.saturation); ``note`` records that in the trace."""
    from planexec.perception.corner.search import find_feature
    from planexec.perception.saturation import coping_with_light
    return coping_with_light(find_feature, note)


def window_at(x: float, y: float, size: int = WINDOW,
              frame_shape: tuple[int, int] = FRAME_SHAPE) -> Window:
    """A size x size window centred near (x, y), moved onto the frame if needed."""
    lines, samples = frame_shape
    half = size / 2
    cx = min(max(x, half), samples - half - 1)
    cy = min(max(y, half), lines - half - 1)
    return Window(cx, cy, size, size)


def corner_query(predicted: PredictedCorner, search: int, tolerance: float = FORM_TOLERANCE,
                 inside: str | None = "dark") -> FeatureQuery:
    """The corner-finder's query for a predicted corner: form and relative
    intensity match demanded (4.4 c, 6.3.1)."""
    return FeatureQuery(kind="corner", inside=inside, search=search, tolerance=tolerance,
                        form=predicted.form, match="both")


def seek_corner(source: ImageSource, predicted: PredictedCorner, search: int,
                finder: Finder | None = None, tolerance: float = FORM_TOLERANCE,
                inside: str | None = "dark") -> tuple[Feature | None, FindResult]:
    """Ask the corner-finder for the predicted corner; the feature (or None) and the result."""
    find = finder or default_finder()
    x, y = predicted.vertex
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ValueError(f"prediction {predicted.vertex} is not a point")
    window = window_at(x, y, frame_shape=source.frame_shape)
    result = find(source, window, corner_query(predicted, search, tolerance, inside))
    feature = result.feature if result.found else None
    return feature, result


@dataclass(frozen=True)
class HandMarkFound:
    """FIND_HAND's findings: both lower corners and what the world model stores."""

    prediction: HandMarkPrediction
    """The uncorrected prediction (arm + believed camera models)."""
    correction: ImageVector
    """The stored image correction (WM2) applied to the prediction, (0, 0) if none."""
    right: Feature
    left: Feature
    right_first: bool
    """Whether the right corner was found first (the normal order of fig. 29)."""
    rays: tuple[Ray, Ray]
    """Rays through the right and left corners (t.c.s.), for the support hypothesis."""
    windows_read: int

    @property
    def errors(self) -> tuple[ImageVector, ImageVector]:
        """Found minus uncorrected predicted image positions, right and left corner."""
        (rx, ry), (lx, ly) = self.right.vertex, self.left.vertex
        (prx, pry), (plx, ply) = self.prediction.right.vertex, self.prediction.left.vertex
        return (rx - prx, ry - pry), (lx - plx, ly - ply)

    @property
    def error(self) -> ImageVector:
        """The image correction to store for this square (WM2): the mean error."""
        (a, b), (c, d) = self.errors
        return (a + c) / 2, (b + d) / 2

    @property
    def width(self) -> float:
        (rx, ry), (lx, ly) = self.right.vertex, self.left.vertex
        return math.hypot(rx - lx, ry - ly)

    def corners_on_mark_plane(self, normal: tuple[float, float, float] | None = None,
                              offset: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """c.t.c. of the two corners: the rays cut with the hand-mark's plane (5.2 c, d),
        by default the predicted plane; pass the plane found from the touch sensors."""
        n = self.prediction.normal if normal is None else normal
        d = self.prediction.plane_offset() if offset is None else offset
        return self.rays[0].intersect_plane(n, d), self.rays[1].intersect_plane(n, d)


def uncorrected_search(view: HeadModel, pose: HandPose, opening: float,
                       finger: int | None = None, least: int = SEARCH,
                       geometry: HandGeometry = HAND) -> int:
    """The spiral search space (3.2.3: SEARCH + 1 windows each way) that holds the
    lower corners wherever the arm's coordination error (:data:`COORDINATION_ERROR`)
    and the pot drift (:data:`POT_DRIFT`) can put them, at least ``least``. The error
    is in inches, so the nearer the hand is to the camera the more raster units it
    spans (about 1 inch is 30 raster units at typical range, 6.4): a fixed search that
    holds it far away does not near the camera."""
    pred = predict_hand_mark(view, pose, opening, finger, geometry)
    need = 0.0
    for corner in (pred.corners[0], pred.corners[1]):
        at = np.asarray(corner, dtype=np.float64)
        x0, y0 = image_of(view, at)
        moved = [image_of(view, at + d) for d in np.diag([COORDINATION_ERROR,
                                                          COORDINATION_ERROR,
                                                          COORDINATION_ERROR_Z])]
        dx = [m[0] - x0 for m in moved]
        dy = [m[1] - y0 for m in moved]
        # the largest image offset along each axis over every error of that size
        for d in (dx, dy):
            need = max(need, math.hypot(d[0], d[1]) + abs(d[2]))
    need += POT_DRIFT
    return max(least, math.ceil(need / (WINDOW / 2)) - 1)


def width_ok(found: float, predicted: float, rel: float = WIDTH_TOLERANCE,
             slack: float = WIDTH_SLACK) -> bool:
    """Whether the found hand-mark width agrees with the predicted one."""
    return abs(found - predicted) <= rel * predicted + slack


def look_at_hand(module: CameraModule, pose: HandPose, opening: float,
                 finger: int | None = None, geometry: HandGeometry = HAND) -> CameraState:
    """FIND_HAND's first step: CAM_CENTER on the hand-mark facing the camera (or
    ``finger``'s); returns the camera state to predict with."""
    if finger is None:
        finger = facing_finger(pose, module.params.p)
    return module.center(hand_mark_centre(pose, opening, finger, geometry))


def find_hand_mark(source: ImageSource, view: HeadModel, pose: HandPose, opening: float, *,
                   correction: ImageVector | None = None, finger: int | None = None,
                   search: int = SEARCH, tolerance: float = FORM_TOLERANCE,
                   finder: Finder | None = None,
                   geometry: HandGeometry = HAND) -> HandMarkFound:
    """FIND_HAND (5.1.7, fig. 29) with the camera already centred on the hand-mark.

    ``view`` is the believed camera model at the current head state, ``pose`` the
    arm model's hand pose (h.t.c.), ``opening`` the finger opening, ``correction``
    the stored WM2 of the square (None if WM3 says unknown). Raises
    :class:`FeatureNotFound` (reason ``corner_not_found`` or ``width_mismatch``).
    """
    raw = predict_hand_mark(view, pose, opening, finger, geometry)
    dx, dy = correction if correction is not None else (0.0, 0.0)
    pred = raw.shifted(dx, dy)
    reads = 0

    def seek(p: PredictedCorner, space: int) -> Feature | None:
        nonlocal reads
        feature, result = seek_corner(source, p, space, finder, tolerance)
        reads += result.windows_read
        return feature

    right = seek(pred.right, search)
    right_first = right is not None
    if right is not None:
        ex, ey = right.vertex[0] - pred.right.vertex[0], right.vertex[1] - pred.right.vertex[1]
        left = seek(pred.left.shifted(ex, ey), SECOND_SEARCH) or seek(
            pred.left.shifted(ex, ey), search)
    else:
        left = seek(pred.left, search)
        if left is not None:
            ex, ey = left.vertex[0] - pred.left.vertex[0], left.vertex[1] - pred.left.vertex[1]
            right = seek(pred.right.shifted(ex, ey), SECOND_SEARCH) or seek(
                pred.right.shifted(ex, ey), search)
    if right is None or left is None:
        missing = [n for n, f in (("right", right), ("left", left)) if f is None]
        raise FeatureNotFound(f"hand-mark: {' and '.join(missing)} lower corner not found",
                              reason="corner_not_found", missing=missing, windows_read=reads,
                              predicted=[list(pred.right.vertex), list(pred.left.vertex)])
    found_width = math.hypot(right.vertex[0] - left.vertex[0], right.vertex[1] - left.vertex[1])
    if not width_ok(found_width, raw.width):
        raise FeatureNotFound(
            f"hand-mark: corners {found_width:.1f} raster units apart, predicted "
            f"{raw.width:.1f}: not the hand-mark", reason="width_mismatch",
            width=found_width, predicted_width=raw.width, windows_read=reads)
    rays = (ray_through(view, *right.vertex), ray_through(view, *left.vertex))
    found = HandMarkFound(raw, (dx, dy), right, left, right_first, rays, reads)
    log.debug("hand-mark found, error %.2f, %.2f raster units", *found.error)
    return found
