"""The four coordinate systems of the hand-eye system, as types (thesis 4.2, 5.1.5, A).

- table (t.c.s.): origin at the centre of the table top, z up, metres
  (:mod:`planexec.geometry.table`);
- hand (h.c.s.): origin at the hand's reference point, x along the fingers' closing
  axis, z up (:mod:`planexec.geometry.hand`);
- camera (c.c.s.): origin at the lens centre, z along the principal ray
  (:mod:`planexec.geometry.camera`);
- image (i.c.s.): x along the scan line, y down the lines, raster units.

A point's frame is in its type: :data:`TablePoint`, :data:`HandPoint`,
:data:`CameraPoint` and :data:`ImagePoint` are tags (``typing.NewType``) over the
numbers the arithmetic uses (numpy arrays, an image point's pair of floats), so the
public seams say which frame they take and give, a type checker holds a hand point
apart from a table point, and nothing changes at run time. The numeric insides work on
plain arrays (:data:`Vec3`).
"""

from __future__ import annotations

import math
from typing import NewType

import numpy as np
import numpy.typing as npt

from planexec.geometry.pose import HandPose as HandPose  # numpy-free: test doubles import it

Vec3 = npt.NDArray[np.float64]
"""A (3,) vector, or (..., 3) of them: array arithmetic in no frame in particular."""
Mat3 = npt.NDArray[np.float64]
"""A (3, 3) matrix."""

TablePoint = NewType("TablePoint", Vec3)
"""A point (3,) or points (..., 3) in table coordinates (t.c.s.), metres."""
HandPoint = NewType("HandPoint", Vec3)
"""A point (3,) or points (..., 3) in hand coordinates (h.c.s.), metres."""
CameraPoint = NewType("CameraPoint", Vec3)
"""A point (3,) or points (..., 3) in camera coordinates (c.c.s.: u, v, w), metres."""
ImagePoint = NewType("ImagePoint", tuple[float, float])
"""A point (x, y) in image coordinates (i.c.s.), raster units."""
ImageVector = tuple[float, float]
"""An offset or a unit direction (dx, dy) in image coordinates."""
Form = tuple[ImageVector, ImageVector]
"""A corner's form: the unit image directions of its two sides from the vertex (DIRC, 3.3)."""


def hand_to_table(pose: HandPose, points: npt.ArrayLike) -> TablePoint:
    """h.c.s. points (..., 3) to t.c.s. for a hand pointing down at ``pose``."""
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return TablePoint(np.asarray(points, dtype=np.float64) @ rot.T
                      + np.array([pose.x, pose.y, pose.z]))


def closing_axis(yaw: float) -> Vec3:
    """h.c.s. x (the fingers' closing axis) in t.c.s. for a hand pointing down with ``yaw``."""
    return np.array([math.cos(yaw), math.sin(yaw), 0.0])


def finger_outward(yaw: float, finger: int) -> Vec3:
    """Outward normal (t.c.s.) of ``finger``'s outer face, the hand-mark's face
    (finger 1 at h.c.s. -x, finger 2 at +x)."""
    return closing_axis(yaw) * (-1.0 if finger == 1 else 1.0)
