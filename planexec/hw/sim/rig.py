"""The physics loop shared by the simulated arm and hand: one control step sets the
servo commands (arm joints towards their set-points, the driving finger towards
its target at a limited speed and force) and steps the world.

The loop is lean on purpose (thesis-speed trajectories must simulate faster than
real time): set-points are precomputed arrays; contacts are read only while a
monitor asks for them.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from typing import Any

import numpy as np

from planexec.hw.clock import SimClock
from planexec.hw.sim.trajectory import JointTrajectory
from planexec.hw.sim.world import SLIDE_STIFFNESS, Handles, dart
from planexec.units import INCH

log = logging.getLogger(__name__)

KP_ARM = 60.0
"""1/s: servo position gain of the arm joints (velocity command per radian of error)."""
KP_FINGER = 40.0
TOUCH_FORCE = 0.03
"""Newtons to open a touch-sensor contact: about 0.1 oz (2.1.4)."""
FINGERS_MEET = 0.3e-3
"""Opening (m) at which the two cushions press on each other."""
SENSOR_HALF_WIDTH = 0.2 * INCH
"""The touch sensor's contact area in the cushion: 0.4 x 0.4 in, centred on the
reference point's height (HandGeometry.sensor_height) and the finger's middle."""
SENSOR_REACH = 1.0e-3
"""How far the rubber gives: a face within this distance of the sensor presses it."""


class PhysicsLoop:
    """The stepping loop, the finger servo and the contact sensing of one world."""

    def __init__(self, handles: Handles, clock: SimClock) -> None:
        self.h = handles
        self.clock = clock
        self.world = handles.world
        self.arm = handles.arm
        self.dt = float(self.world.getTimeStep())
        self.arm_idx = np.asarray(handles.arm_dofs)
        q = self.arm.getPositions()
        self.hold_q = q[self.arm_idx].copy()
        self.finger_target = float(q[handles.finger_dof])
        self.finger_speed = 0.05
        self.finger_force = 5.0
        self._cmd = np.zeros(self.arm.getNumDofs())
        self.version = 0
        self.weld: Any = None
        self.welded: str | None = None
        self.pad_names = ("pad1", "pad2")

    # ------------------------------------------------------------------ servo
    def set_finger(self, target_half: float, speed: float, force: float) -> None:
        """Drive finger 1 (finger 2 mimics it) to ``target_half`` (half the opening)."""
        self.finger_target = target_half
        self.finger_speed = speed
        if force != self.finger_force:
            self.finger_force = force
            joint, mimic = self.h.finger_joints
            joint.setForceLowerLimit(0, -force)
            joint.setForceUpperLimit(0, force)
            mimic.setForceLowerLimit(0, -10 * force)
            mimic.setForceUpperLimit(0, 10 * force)

    def run(self, n: int, traj: JointTrajectory | None = None,
            monitor: Callable[[int], bool] | None = None) -> int:
        """Step ``n`` times; stop early when ``monitor(i)`` is true. Returns the steps taken.

        With ``traj`` the arm follows its set-points (the trajectory's last point
        becomes the hold point); without, the arm holds ``hold_q``.
        """
        arm, world, cmd, idx = self.arm, self.world, self._cmd, self.arm_idx
        fdof = self.h.finger_dof
        taken = 0
        for i in range(n):
            q = arm.getPositions()
            if traj is not None and i < len(traj.q):
                cmd[idx] = traj.qd[i] + KP_ARM * (traj.q[i] - q[idx])
            else:
                cmd[idx] = KP_ARM * (self.hold_q - q[idx])
            err = self.finger_target - q[fdof]
            cmd[fdof] = max(-self.finger_speed, min(self.finger_speed, KP_FINGER * err))
            arm.setCommands(cmd)
            world.step()
            taken = i + 1
            if monitor is not None and monitor(i):
                break
        if traj is not None:
            if taken >= len(traj.q):
                self.hold_q = traj.q[-1].copy()
            else:
                self.hold_q = arm.getPositions()[idx].copy()
        self.version += 1
        self.clock.advance(taken * self.dt)
        return taken

    def settle(self, seconds: float) -> None:
        """Hold still for ``seconds`` (the controller nulls the remaining error)."""
        self.run(max(1, int(round(seconds / self.dt))))

    # ---------------------------------------------------------------- readings
    def joints(self) -> np.ndarray:
        return self.arm.getPositions()[self.arm_idx]

    def half_opening(self) -> float:
        return float(self.arm.getPosition(self.h.finger_dof))

    def slide(self) -> float:
        return float(self.arm.getPosition(self.h.slide_dof))

    def slide_force(self, tare: float) -> float:
        """Upward force on the hand measured by the wrist slide against a tare reading."""
        return SLIDE_STIFFNESS * (self.slide() - tare)

    def contacts(self) -> list[tuple[str, str, float]]:
        """(shape name, shape name, |force| N) of the last step's contacts."""
        out = []
        for c in self.world.getLastCollisionResult().getContacts():
            a = c.collisionObject1.getShapeFrame().getName()
            b = c.collisionObject2.getShapeFrame().getName()
            out.append((a, b, float(np.linalg.norm(c.force))))
        return out

    def pad_contacts(self) -> tuple[float, float, set[str], set[str]]:
        """Force on each cushion and the names of what each one touches."""
        f = [0.0, 0.0]
        other: list[set[str]] = [set(), set()]
        for a, b, force in self.contacts():
            for k, pad in enumerate(self.pad_names):
                if a == pad or b == pad:
                    f[k] += force
                    other[k].add(b if a == pad else a)
        return f[0], f[1], other[0], other[1]

    def pads_touching(self) -> tuple[bool, bool]:
        """Raw touch-sensor states: the sensor inside a cushion pressed by more than
        0.1 oz, or the two cushions pressed on each other (fingers closed on nothing).

        The sensor is a contact in the middle of the cushion (fig. 6), smaller than
        the cushion: it activates when the cushion presses a cube whose face covers
        the sensor's place (the rubber gives, so a face a little out of parallel
        still presses it); a cube gripped near the cushion's edge misses it (fig. 38 c).
        """
        if self.half_opening() * 2 <= FINGERS_MEET:
            return True, True
        f1, f2, o1, o2 = self.pad_contacts()
        return (f1 > TOUCH_FORCE and self._sensor_covered(0, o1),
                f2 > TOUCH_FORCE and self._sensor_covered(1, o2))

    def _sensor_covered(self, k: int, touched: set[str]) -> bool:
        m = self.h.fingers[k].getWorldTransform().matrix()
        sensor = m[:3, 3]  # the cushion's surface at the reference point's height
        normal = m[:3, 0] * (1.0 if k == 0 else -1.0)
        for name in touched:
            if not name.startswith("cube_"):
                continue
            cube = name[len("cube_"):]
            t = self.h.cube_bodies[cube].getWorldTransform().matrix()
            r = t[:3, :3]
            local = r.T @ (sensor - t[:3, 3])
            half = self.h.cube_sizes[cube] / 2
            axis = int(np.argmax(np.abs(r.T @ normal)))
            lateral = [j for j in range(3) if j != axis]
            if (abs(local[axis]) - half <= SENSOR_REACH
                    and all(abs(local[j]) <= half + SENSOR_HALF_WIDTH for j in lateral)):
                return True
        return False

    # -------------------------------------------------------------------- grip
    def weld_to(self, cube: str) -> None:
        """Model a firm grip: freeze the cube's pose relative to the palm."""
        self.release_weld()
        body = self.h.cube_bodies[cube]
        self.weld = dart().constraint.WeldJointConstraint(self.h.palm, body)
        self.world.getConstraintSolver().addConstraint(self.weld)
        self.welded = cube
        log.debug("weld: %s held firmly", cube)

    def release_weld(self) -> str | None:
        """Remove the firm-grip constraint (before anything else touches the cube)."""
        cube = self.welded
        if self.weld is not None:
            self.world.getConstraintSolver().removeConstraint(self.weld)
            self.weld = None
            self.welded = None
        return cube
