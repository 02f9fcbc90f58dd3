"""The physics loop shared by the simulated arm and hand: one control step sets the
servo commands (arm joints towards their set-points, the driving finger towards
its target at a limited speed and force) and steps the world.

The loop is lean on purpose (a trial should cost little more than its physics): the
set-points are precomputed, the servo law runs on plain floats (the same IEEE
operations, in the same order, as on arrays: the physics is bit for bit the same),
the stops a move watches for are checked inside the loop (:class:`Watch`), and
contacts are read only while a monitor asks for them, and only when a finger is in
collision at all.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass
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
ARM_DOFS = 6
"""The arm's joints are the skeleton's first six dofs (the servo law is written out)."""


@dataclass(slots=True)
class Watch:
    """What a run checks after every step without a Python call of its own, in this
    order: ``event()`` once after step ``event_at``; ``each_step()``; the wrist force
    over ``tare`` above ``force_above`` (stops); ``monitor(i)`` (stops when true);
    step ``stop_at`` reached (stops); the finger within ``finger_within`` of its
    target (stops). The run records why it stopped in ``force`` / ``stopped``."""

    force_above: float | None = None
    tare: float = 0.0
    stop_at: int = -1
    event_at: int = -1
    event: Callable[[], None] | None = None
    each_step: Callable[[], None] | None = None
    finger_within: float | None = None
    force: float | None = None
    """The wrist force that stopped the run (None: it did not)."""
    stopped: bool = False
    """Whether the run stopped at ``stop_at``."""


_NO_WATCH = Watch()


def _shape_names(world: Any) -> dict[Any, str]:
    """Every shape node of the world by its name, resolved once. Holding the nodes
    keeps their Python objects alive, so the collision result hands back these same
    objects and a contact's names are dictionary look-ups (a fresh object and
    ``getName`` per contact cost ~7 us)."""
    out: dict[Any, str] = {}
    for k in range(world.getNumSkeletons()):
        skel = world.getSkeleton(k)
        for b in range(skel.getNumBodyNodes()):
            body = skel.getBodyNode(b)
            for s in range(body.getNumShapeNodes()):
                node = body.getShapeNode(s)
                out[node] = node.getName()
    return out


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
        if list(handles.arm_dofs) != list(range(ARM_DOFS)):
            raise ValueError(f"the arm's joints must be its first {ARM_DOFS} dofs, not "
                             f"{handles.arm_dofs}")
        self._cmd = np.zeros(self.arm.getNumDofs())
        self.version = 0
        self.weld: Any = None
        self.welded: str | None = None
        self.pad_names = ("pad1", "pad2")
        self._shape_names = _shape_names(self.world)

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
            monitor: Callable[[int], bool] | None = None, watch: Watch | None = None) -> int:
        """Step ``n`` times; stop early when ``monitor(i)`` is true or ``watch`` says so.
        Returns the steps taken.

        With ``traj`` the arm follows its set-points (the trajectory's last point
        becomes the hold point); without, the arm holds ``hold_q``. Each step's
        command is the arm's velocity set-point plus KP_ARM times its position error,
        and the finger's KP_FINGER times its error within its speed limit.
        """
        arm, cmd = self.arm, self._cmd
        out = cmd.data  # element writes through the buffer: cheaper than ndarray's
        get_positions, set_commands, step = arm.getPositions, arm.setCommands, self.world.step
        fdof, sdof = self.h.finger_dof, self.h.slide_dof
        w = watch if watch is not None else _NO_WATCH
        force_above = w.force_above
        tare = w.tare
        finger_within = w.finger_within
        checks = (w.event is not None or w.each_step is not None or force_above is not None
                  or monitor is not None or w.stop_at >= 0 or finger_within is not None)
        set_q = traj.q.tolist() if traj is not None else []
        set_qd = traj.qd.tolist() if traj is not None else []
        planned = min(n, len(set_q))
        h0, h1, h2, h3, h4, h5 = self.hold_q.tolist()
        q = get_positions().tolist()
        taken = 0
        for i in range(n):
            if i < planned:
                t, d = set_q[i], set_qd[i]
                out[0] = d[0] + KP_ARM * (t[0] - q[0])
                out[1] = d[1] + KP_ARM * (t[1] - q[1])
                out[2] = d[2] + KP_ARM * (t[2] - q[2])
                out[3] = d[3] + KP_ARM * (t[3] - q[3])
                out[4] = d[4] + KP_ARM * (t[4] - q[4])
                out[5] = d[5] + KP_ARM * (t[5] - q[5])
            else:
                out[0] = KP_ARM * (h0 - q[0])
                out[1] = KP_ARM * (h1 - q[1])
                out[2] = KP_ARM * (h2 - q[2])
                out[3] = KP_ARM * (h3 - q[3])
                out[4] = KP_ARM * (h4 - q[4])
                out[5] = KP_ARM * (h5 - q[5])
            speed = self.finger_speed
            out[fdof] = max(-speed, min(speed, KP_FINGER * (self.finger_target - q[fdof])))
            set_commands(cmd)
            step()
            taken = i + 1
            q = get_positions().tolist()
            if not checks:
                continue
            if i == w.event_at and w.event is not None:
                w.event()
            if w.each_step is not None:
                w.each_step()
            if force_above is not None:
                force = SLIDE_STIFFNESS * (q[sdof] - tare)
                if force > force_above:
                    w.force = force
                    break
            if monitor is not None and monitor(i):
                break
            if i == w.stop_at:
                w.stopped = True
                break
            if finger_within is not None and abs(q[fdof] - self.finger_target) < finger_within:
                break
        if traj is not None:
            if taken >= len(traj.q):
                self.hold_q = traj.q[-1].copy()
            else:
                self.hold_q = arm.getPositions()[self.arm_idx].copy()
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
        names = self._shape_names
        for c in self.world.getLastCollisionResult().getContacts():
            fa = c.collisionObject1.getShapeFrame()
            fb = c.collisionObject2.getShapeFrame()
            a = names.get(fa) or fa.getName()
            b = names.get(fb) or fb.getName()
            f = c.force
            out.append((a, b, math.sqrt(f.dot(f))))  # = np.linalg.norm(f), bit for bit
        return out

    def fingers_in_collision(self) -> bool:
        """Whether a finger (its cushion included) touches anything: a cheap test that
        spares reading every contact while the fingers are free."""
        result = self.world.getLastCollisionResult()
        f1, f2 = self.h.fingers
        return bool(result.inCollision(f1) or result.inCollision(f2))

    def pad_contacts(self) -> tuple[float, float, set[str], set[str]]:
        """Force on each cushion and the names of what each one touches."""
        f = [0.0, 0.0]
        other: list[set[str]] = [set(), set()]
        if not self.fingers_in_collision():
            return f[0], f[1], other[0], other[1]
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
