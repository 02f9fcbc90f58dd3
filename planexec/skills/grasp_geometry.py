"""Pure geometry of the grasping task (thesis 5.2), over believed quantities only.

Frames as in :mod:`planexec.geometry.frames`: the hand's closing axis is h.c.s. x,
turned by the hand's yaw about the vertical. A cube's c.t.c. is its centre and
the yaw of its faces (WM6). Nothing here touches hardware or the world model.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from planexec.geometry.frames import Vec3, closing_axis, finger_outward
from planexec.geometry.hand import HandGeometry


def grasp_offset(size: float) -> float:
    """Height of the hand's reference point above the cube's centre when grasping:
    "half way above the center of gravity" (5.2), i.e. half way to the top face."""
    return size / 4


def mvvf_normal_angle(cube_x: float, cube_y: float, cube_yaw: float,
                      camera_at: Sequence[float]) -> float:
    """Direction (rad, t.c.s.) of the outward normal of the most visible vertical face
    (MVVF, 5.2 a): of the four face normals, the one pointing closest to the camera."""
    to_cam = math.atan2(camera_at[1] - cube_y, camera_at[0] - cube_x)
    best = min((cube_yaw + k * math.pi / 2 for k in range(4)),
               key=lambda a: abs(math.remainder(a - to_cam, 2 * math.pi)))
    return math.remainder(best, 2 * math.pi)


def grasp_yaw(cube_x: float, cube_y: float, cube_yaw: float,
              camera_at: Sequence[float]) -> float:
    """Hand yaw with the fingers parallel to the MVVF (5.2 a) and finger 2's
    hand-mark on the camera side (its outward normal is h.c.s. +x)."""
    return mvvf_normal_angle(cube_x, cube_y, cube_yaw, camera_at)


def touched_finger(sensors: tuple[bool, bool]) -> int | None:
    """The finger whose touch sensor is activated (1 or 2), None if neither (or both)."""
    if sensors[0] and not sensors[1]:
        return 1
    if sensors[1] and not sensors[0]:
        return 2
    return None


def mark_plane(cube_centre: Sequence[float], size: float, yaw: float, opening: float,
               facing: int, touched: int | None, geometry: HandGeometry) -> tuple[Vec3, float]:
    """5.2 c: the plane n . X = d of the hand-mark of finger ``facing``, from the touched
    cube face (fingers parallel to it), the sensor-tip ``opening`` and the finger's
    thickness. ``touched`` None (both sensors) means the cube sits centred."""
    n = finger_outward(yaw, facing)
    c = float(n @ np.asarray(cube_centre, dtype=np.float64))
    if touched is None:
        tip = opening / 2
    elif touched == facing:
        tip = size / 2
    else:
        tip = opening - size / 2
    return n, c + tip + geometry.finger_thickness


@dataclass(frozen=True)
class HandError:
    """The hand's position error against the grasp position (5.2 e), metres."""

    dx: float
    dy: float
    dz: float
    """t.c.s. components of (measured hand - where it should be)."""
    along_x: float
    along_y: float
    """The same error along h.c.s. x (the closing axis) and y (the hand-mark's edges)."""
    height_gap: float
    """Height difference of the two lower corners (5.2 d check)."""
    width: float
    """Distance between the two lower corners as measured (5.2 d check)."""

    @property
    def max_abs(self) -> float:
        return max(abs(self.dx), abs(self.dy), abs(self.dz))


def hand_error(found: tuple[Vec3, Vec3], predicted: tuple[Sequence[float], Sequence[float]],
               pose_xyz: Sequence[float], yaw: float, goal: Sequence[float]) -> HandError:
    """5.2 e: the hand's true reference point is the arm model's plus the shift of the
    measured lower corners from where the arm model puts them (5.1.4: position errors
    only, orientation and opening taken as exact); minus the goal is the error."""
    f = (np.asarray(found[0]) + np.asarray(found[1])) / 2
    p = (np.asarray(predicted[0], dtype=np.float64) + np.asarray(predicted[1])) / 2
    ref = np.asarray(pose_xyz, dtype=np.float64) + (f - p)
    err = ref - np.asarray(goal, dtype=np.float64)
    ax = closing_axis(yaw)
    ay = np.array([-ax[1], ax[0], 0.0])
    return HandError(float(err[0]), float(err[1]), float(err[2]), float(err @ ax),
                     float(err @ ay), float(abs(found[0][2] - found[1][2])),
                     float(np.linalg.norm(np.asarray(found[0]) - np.asarray(found[1]))))
