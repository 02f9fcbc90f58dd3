"""Planned arm trajectories (thesis 2.1.4 a): smooth Cartesian paths sampled at the
physics rate and turned into joint set-points by the closed-form inverse once,
before the motion starts, so the control loop only reads arrays.

Every trajectory starts and ends with the hand moving vertically (5.1.7): the
horizontal part of the path is flat at both ends while the height rises over
the start and falls onto the goal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from planexec.hw.sim.kinematics import ArmGeometry, inverse
from planexec.units import INCH

Array = npt.NDArray[np.float64]

MAX_DURATION = 3.8
"""Trajectories take less than 4 s (2.1.4)."""
CLEARANCE = 1.0 * INCH
"""How far the hand rises above the higher end of a move_to."""


@dataclass(frozen=True, slots=True)
class JointTrajectory:
    """Joint set-points q (N, 6) and velocities qd (N, 6) at every physics step."""

    q: Array
    qd: Array
    dt: float

    @property
    def duration(self) -> float:
        return len(self.q) * self.dt


def quintic(s: Array) -> Array:
    """Minimum-jerk time scaling: 0 -> 1 with zero velocity and acceleration at the ends."""
    s = np.minimum(np.maximum(s, 0.0), 1.0)  # = np.clip, without its wrapper's cost
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


def transfer_path(start: Array, goal: Array, u: Array, clearance: float = CLEARANCE) -> Array:
    """Poses (N, 4) of x, y, z, yaw along a move_to from ``start`` to ``goal``.

    ``u`` in [0, 1] is the path parameter. The horizontal motion and the yaw use
    the middle 60 % of the path, so the first and last 20 % are vertical.
    """
    g = quintic((u - 0.2) / 0.6)
    z0, z1 = float(start[2]), float(goal[2])
    horizontal = float(np.hypot(*(goal[:2] - start[:2])))
    hump = clearance if horizontal > 1e-4 else 0.0
    peak = max(z0, z1) + hump
    # rise to `peak` during the first half, fall to z1 during the second
    up = quintic(u / 0.5)
    down = quintic((u - 0.5) / 0.5)
    z = np.where(u < 0.5, z0 + (peak - z0) * up, peak + (z1 - peak) * down)
    dyaw = math.remainder(float(goal[3] - start[3]), 2 * math.pi)
    out = np.empty((len(u), 4))
    out[:, 0] = start[0] + (goal[0] - start[0]) * g
    out[:, 1] = start[1] + (goal[1] - start[1]) * g
    out[:, 2] = z
    out[:, 3] = start[3] + dyaw * g
    return out


def straight_path(start: Array, goal: Array, u: Array) -> Array:
    """Poses (N, 4) along the straight line from ``start`` to ``goal`` (minimum jerk)."""
    s = quintic(u)[:, None]
    delta = np.asarray(goal, dtype=np.float64) - start
    delta[3] = math.remainder(float(delta[3]), 2 * math.pi)
    return start + delta * s


def transfer_duration(start: Array, goal: Array) -> float:
    """Seconds for a move_to: longer for longer moves, always under 4 s."""
    dist = float(np.linalg.norm(goal[:3] - start[:3])) + 2 * CLEARANCE
    turn = abs(math.remainder(float(goal[3] - start[3]), 2 * math.pi))
    return min(MAX_DURATION, 1.0 + dist / 0.25 + turn / 2.0)


def straight_duration(start: Array, goal: Array, speed: float) -> float:
    """Seconds for a straight move at about ``speed`` m/s (minimum jerk), at least 0.25 s."""
    dist = float(np.linalg.norm(goal[:3] - start[:3]))
    turn = abs(math.remainder(float(goal[3] - start[3]), 2 * math.pi))
    return min(MAX_DURATION, max(0.25, 1.875 * dist / speed + turn / 1.0))


def sample(geom: ArmGeometry, poses: Array, dt: float) -> JointTrajectory:
    """Joint set-points for poses sampled every ``dt``; raises ``ValueError`` if out of reach."""
    q = inverse(geom, poses[:, 0], poses[:, 1], poses[:, 2], poses[:, 3])
    q[:, 5] = np.unwrap(q[:, 5])
    qd = np.gradient(q, dt, axis=0) if len(q) > 1 else np.zeros_like(q)
    return JointTrajectory(q, qd, dt)


def steps(duration: float, dt: float) -> Array:
    """The path parameter at each physics step of a motion of ``duration`` s (ends at 1)."""
    n = max(1, int(math.ceil(duration / dt)))
    return np.arange(1, n + 1, dtype=np.float64) / n
