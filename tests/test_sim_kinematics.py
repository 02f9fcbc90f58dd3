"""Pure parts of the simulated arm: kinematics over the whole table, the error field,
the shape and timing of planned trajectories (2.1.4, 5.1.7)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planexec.geometry.table import TABLE_HALF
from planexec.hw.sim import trajectory as tr
from planexec.hw.sim.field import CoordinationField
from planexec.hw.sim.kinematics import ArmGeometry, forward, inverse
from planexec.units import INCH

GEOM = ArmGeometry()
CORNERS = [(sx * TABLE_HALF, sy * TABLE_HALF) for sx in (-1, 1) for sy in (-1, 1)]


@pytest.mark.parametrize(("x", "y"), CORNERS, ids=["-x-y", "-x+y", "+x-y", "+x+y"])
def test_the_arm_reaches_every_corner_of_the_table(x: float, y: float) -> None:
    for z in (0.5 * INCH, 6 * INCH):
        q = inverse(GEOM, x, y, z, 0.7)[0]
        assert forward(GEOM, q) == pytest.approx((x, y, z, 0.7), abs=1e-9)


def test_inverse_and_forward_agree_on_random_poses() -> None:
    rng = np.random.default_rng(0)
    n = 200
    x = rng.uniform(-TABLE_HALF, TABLE_HALF, n)
    y = rng.uniform(-TABLE_HALF, TABLE_HALF, n)
    z = rng.uniform(0.3 * INCH, 10 * INCH, n)
    yaw = rng.uniform(-math.pi, math.pi, n)
    q = inverse(GEOM, x, y, z, yaw)
    for i in range(n):
        fx, fy, fz, fyaw = forward(GEOM, q[i])
        assert (fx, fy, fz) == pytest.approx((x[i], y[i], z[i]), abs=1e-9)
        assert math.remainder(fyaw - yaw[i], 2 * math.pi) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("pose", [(0.0, -1.2, 0.1), (0.0, 0.0, -0.01), (3.0, 0.0, 0.1)],
                         ids=["too-far", "below-table", "behind"])
def test_unreachable_poses_raise(pose: tuple[float, float, float]) -> None:
    with pytest.raises(ValueError, match="out of the arm's reach"):
        inverse(GEOM, *pose, 0.0)


@pytest.mark.parametrize("max_xy", [0.2 * INCH, 0.6 * INCH])
def test_error_field_is_bounded_and_smooth(max_xy: float) -> None:
    f = CoordinationField(max_xy, 0.05 * INCH, 30 * INCH, seed=3)
    g = np.linspace(-TABLE_HALF, TABLE_HALF, 81)
    gx, gy = np.meshgrid(g, g)
    e = f.grid(gx.ravel(), gy.ravel())
    assert np.hypot(e[:, 0], e[:, 1]).max() == pytest.approx(max_xy, rel=0.02)
    assert np.abs(e[:, 2]).max() <= 0.05 * INCH * 1.02
    # systematic: 0.5 in apart on the table, the error changes by a small fraction
    step = np.abs(np.diff(e.reshape(81, 81, 3), axis=1)).max()
    assert step < 0.15 * max_xy
    assert np.array_equal(f(0.1, 0.2), CoordinationField(max_xy, 0.05 * INCH, 30 * INCH, 3)(
        0.1, 0.2))


def test_transfer_starts_and_ends_vertically_and_takes_under_4_s() -> None:
    start = np.array([-15 * INCH, -15 * INCH, 1 * INCH, 0.0])
    goal = np.array([15 * INCH, 15 * INCH, 2 * INCH, 1.0])
    duration = tr.transfer_duration(start, goal)
    assert duration < 4.0
    u = tr.steps(duration, 0.001)
    path = tr.transfer_path(start, goal, u)
    assert path[-1] == pytest.approx(goal)
    head, tail = path[: len(u) // 6], path[-len(u) // 6:]
    for part, end in ((head, start), (tail, goal)):  # 5.1.7: vertical at both ends
        assert np.abs(part[:, :2] - end[:2]).max() < 0.2e-3
    assert path[:, 2].max() > max(start[2], goal[2]) + 0.9 * INCH  # over the top
    traj = tr.sample(GEOM, path, 0.001)
    assert np.abs(np.diff(traj.qd, axis=0)).max() / 0.001 < 20.0  # smooth: bounded accel
