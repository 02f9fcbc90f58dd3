"""The stepping loop's own checks give what a check after every step in Python gives:
the same step stopped at, the same world after it (the physics does not change when
the loop is made cheaper)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from sim_scenes import exact_sim

from planexec.geometry.frames import HandPose
from planexec.hw.sim import trajectory as tr
from planexec.hw.sim.kinematics import ArmGeometry, forward
from planexec.hw.sim.rig import Watch
from planexec.units import INCH


def _state(sim) -> np.ndarray:
    world = sim.physics.world
    skels = [world.getSkeleton(k) for k in range(world.getNumSkeletons())]
    return np.concatenate([s.getPositions() for s in skels] + [s.getVelocities() for s in skels])


def _descent(sim) -> tr.JointTrajectory:
    """Set-points straight down 2 in from where the hand is (1 in into the table)."""
    rig = sim.physics
    geometry = replace(ArmGeometry(), floor=-2 * INCH)
    start = np.array(forward(geometry, rig.hold_q))
    goal = start - np.array([0.0, 0.0, 2 * INCH, 0.0])
    u = tr.steps(tr.straight_duration(start, goal, 1.5 * INCH), rig.dt)
    return tr.sample(geometry, tr.straight_path(start, goal, u), rig.dt)


def _pair():
    sims = [exact_sim(seed=4), exact_sim(seed=4)]
    for sim in sims:
        sim.arm.move_to(HandPose(-5 * INCH, 5 * INCH, 1.0 * INCH, 0.3))
    return sims


def test_a_force_stop_in_the_loop_stops_where_a_monitor_would() -> None:
    a, b = _pair()
    tare = a.physics.slide()
    assert tare == b.physics.slide()
    traj = _descent(a)
    watch = Watch(force_above=4.0, tare=tare)
    steps_a = a.physics.run(len(traj.q), traj, watch=watch)
    rig_b = b.physics
    steps_b = rig_b.run(len(traj.q), _descent(b),
                        monitor=lambda i: rig_b.slide_force(tare) > 4.0)
    assert steps_a == steps_b < len(traj.q)  # the fingertips met the table
    assert watch.force is not None and watch.force > 4.0
    assert np.array_equal(_state(a), _state(b))


def test_a_stop_at_a_step_and_an_event_happen_at_their_steps() -> None:
    a, b = _pair()
    traj = _descent(a)
    world = a.physics.world
    t0, dt = world.getTime(), a.physics.dt
    seen: list[float] = []
    watch = Watch(stop_at=40, event_at=10, event=lambda: seen.append(world.getTime()))
    assert a.physics.run(len(traj.q), traj, watch=watch) == 41
    assert watch.stopped and len(seen) == 1
    assert math.isclose(seen[0] - t0, 11 * dt)  # once, after the 11th step
    assert b.physics.run(len(traj.q), _descent(b), monitor=lambda i: i == 40) == 41
    assert np.array_equal(_state(a), _state(b))


def test_cushion_forces_are_the_same_with_the_fingers_free_or_touching() -> None:
    sim = exact_sim()
    rig = sim.physics

    def full_scan() -> tuple[float, float, set[str], set[str]]:
        f, other = [0.0, 0.0], [set(), set()]
        for x, y, force in rig.contacts():
            for k, pad in enumerate(("pad1", "pad2")):
                if pad in (x, y):
                    f[k] += force
                    other[k].add(y if x == pad else x)
        return f[0], f[1], other[0], other[1]

    p = sim.truth.cube_poses()["B"]
    sim.arm.move_to(HandPose(p.centre[0], p.centre[1], 0.75 * 1.5 * INCH, p.yaw))
    assert not rig.fingers_in_collision()
    assert rig.pad_contacts() == full_scan() == (0.0, 0.0, set(), set())
    sim.hand.grip(5.0)
    assert rig.fingers_in_collision()
    got = rig.pad_contacts()
    assert got == full_scan()
    assert got[0] > 5.0 and got[1] > 5.0 and got[2] == got[3] == {"cube_B"}
    assert math.isfinite(got[0])
