"""Kinematics of the simulated Stanford arm (thesis 2.1.4): pure numpy.

Joint structure R, R, P, R, R, R: J1 turns the column about the vertical at the
base, J2 pitches the boom down, J3 slides the boom out, J4 rolls about the
boom, J5 pitches the wrist, J6 turns the hand about its own axis. The wrist is
spherical (J4-J6 axes meet at the wrist centre W). The hand always points down
(5.1.7), so J4 = 0, J5 = -J2 and the closed-form inverse below is exact:
the hand's yaw is J1 + J6.

With the base at B, J1 = 0 points the boom along -y (towards the table and
the camera); J2 > 0 tilts it down: W = B + Rz(q1) Rx(q2) (0, -q3, 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from planexec.units import INCH

Array = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class ArmGeometry:
    """Design data of the arm: where its base stands and its joint ranges."""

    base: tuple[float, float, float] = (0.0, 26 * INCH, 20 * INCH)
    """J1/J2 intersection in t.c.s. (off the +y edge of the table)."""
    wrist_to_reference: float = 5.0 * INCH
    """From the wrist centre down to the hand's reference point (hand pointing down)."""
    boom_min: float = 0.12
    boom_max: float = 1.45
    """Range of the prismatic joint J3 (m)."""
    pitch_min: float = math.radians(-60.0)
    pitch_max: float = math.radians(88.0)
    """Range of J2."""
    swing_limit: float = math.radians(100.0)
    """|J1| limit."""
    floor: float = 0.0
    """Lowest allowed reference-point height above the table top."""


def inverse(geom: ArmGeometry, xs: npt.ArrayLike, ys: npt.ArrayLike, zs: npt.ArrayLike,
            yaws: npt.ArrayLike) -> Array:
    """Joint angles (N, 6) that put the reference point at (x, y, z) with ``yaw``.

    Vectorised over N poses (numbers for one); raises ``ValueError`` naming the first pose
    out of reach.
    """
    x, y, z, yaw = (np.atleast_1d(np.asarray(v, dtype=np.float64)) for v in (xs, ys, zs, yaws))
    bx, by, bz = geom.base
    dx, dy, dz = x - bx, y - by, z + geom.wrist_to_reference - bz
    h = np.hypot(dx, dy)
    q1 = np.arctan2(dx, -dy)
    q2 = np.arctan2(-dz, h)
    q3 = np.hypot(h, dz)
    q6 = np.angle(np.exp(1j * (yaw - q1)))
    bad = ((q3 < geom.boom_min) | (q3 > geom.boom_max) | (q2 < geom.pitch_min)
           | (q2 > geom.pitch_max) | (np.abs(q1) > geom.swing_limit) | (z < geom.floor - 1e-9))
    if np.any(bad):
        i = int(np.argmax(bad))
        raise ValueError(
            f"pose ({x[i]:.4f}, {y[i]:.4f}, {z[i]:.4f}) m is out of the arm's reach "
            f"(boom {q3[i]:.3f} m, pitch {math.degrees(q2[i]):.1f} deg, "
            f"swing {math.degrees(q1[i]):.1f} deg)")
    return np.stack([q1, q2, q3, np.zeros_like(q1), -q2, q6], axis=-1)


def forward(geom: ArmGeometry, q: npt.ArrayLike) -> tuple[float, float, float, float]:
    """The arm model (x, y, z, yaw) of the reference point from joint readings.

    General in J1-J6 (J4 and J5 need not hold their hand-down values), so a
    reading taken mid-move is computed correctly; the yaw is that of the hand's
    closing axis projected on the table.
    """
    q1, q2, q3, q4, q5, q6 = (float(v) for v in np.asarray(q)[:6])
    r = _rz(q1) @ _rx(q2)
    w = np.asarray(geom.base) + r @ np.array([0.0, -q3, 0.0])
    rw = r @ _raxis(np.array([0.0, -1.0, 0.0]), q4) @ _rx(q5) @ _rz(q6)
    ref = w + rw @ np.array([0.0, 0.0, -geom.wrist_to_reference])
    xa = rw[:, 0]
    return float(ref[0]), float(ref[1]), float(ref[2]), math.atan2(xa[1], xa[0])


def _rz(a: float) -> Array:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rx(a: float) -> Array:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _raxis(axis: Array, a: float) -> Array:
    k = axis / np.linalg.norm(axis)
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(a) * kx + (1.0 - math.cos(a)) * (kx @ kx)
