"""The simulated arm (thesis 2.1.4): planned trajectories, the "wait" segment's
incremental moves, force-stopped placing, lifting, touch-sensor stops.

The coordination error is modelled where the thesis puts it (4.1.2, 5.1.4):
the arm model believes the hand is where it was sent, while the hand really
sits at the commanded pose plus the error field there plus repeatability noise.
``hand_pose()`` is the arm model's reading (h.t.c.), never the true pose.

A planned move that presses on something (a wrist force over 20 N) stops and
raises ``ArmBlocked``; an injected transient raises ``ArmStopped`` (5.1.6).
"""

from __future__ import annotations

import logging
import math
from dataclasses import replace
from typing import Any

import numpy as np

from planexec.errors import ArmBlocked, ArmStopped, GripSlipped, IllegalCommand, SimulationError
from planexec.geometry.frames import HandPose
from planexec.hw.protocols import MoveResult
from planexec.hw.sim import trajectory as tr
from planexec.hw.sim.core import SimMachine
from planexec.hw.sim.kinematics import forward
from planexec.units import INCH

log = logging.getLogger(__name__)

DESCENT_SPEED = 1.5 * INCH
"""m/s of the force-stopped downward move."""
LIFT_SPEED = 3.0 * INCH
INCREMENT_LIMIT = 2.0 * INCH
"""Largest move the "wait" segment accepts: it must not change the arm's position much."""
SETTLE = 0.05
"""Seconds the controller spends nulling the remaining error after a move."""
RESOLUTION = 1e-5
"""Reading resolution of the arm model's pose (m)."""
SLIP_DETECT = 1.0e-3
"""An opening lost by this much during a move means the held object slipped."""
COLLISION_FORCE = 20.0
"""N of vertical opposing force that stops a planned move (the hand pressing on a cube
from above, fig. 38 a): the arm stops and reports it instead of crushing on."""


def _pose(v: tuple[float, float, float, float]) -> HandPose:
    x, y, z = (round(c / RESOLUTION) * RESOLUTION for c in v[:3])
    return HandPose(x, y, z, yaw=round(v[3], 6))


class SimArm:
    """Implements :class:`planexec.hw.protocols.Arm` on the DART world."""

    __slots__ = ("_hw",)

    def __init__(self, hw: SimMachine) -> None:
        self._hw = hw

    # ------------------------------------------------------------- protocol
    def hand_pose(self) -> HandPose:
        """The arm model's hand pose from the joint readings (h.t.c.)."""
        return _pose(self._hw.model_pose())

    def move_to(self, pose: HandPose, *, stop_on_touch: bool = False,
                clear_height: float | None = None) -> MoveResult:
        """A planned trajectory to ``pose`` (vertical at both ends, under 4 s), its
        transfer at least ``clear_height`` high (in the arm model's frame)."""
        hw = self._hw
        faults = hw.begin("arm.move_to", self._applicable)
        offset = hw.draw_offset(pose.x, pose.y)
        goal = np.array([pose.x + offset[0], pose.y + offset[1], pose.z + offset[2], pose.yaw])
        start = np.array(forward(hw.geometry, hw.rig.hold_q))
        clearance = tr.CLEARANCE
        if clear_height is not None:  # the same offset as the goal's: model -> true frame
            clearance = max(clearance, clear_height + offset[2] - max(start[2], goal[2]))
        duration = tr.transfer_duration(start, goal)
        u = tr.steps(duration, hw.rig.dt)
        traj = self._plan(tr.transfer_path(start, goal, u, clearance), pose)
        return self._execute("arm.move_to", traj, u, offset, faults, stop_on_touch)

    def move_incremental(self, dx: float, dy: float, dz: float = 0.0,
                         dyaw: float = 0.0) -> MoveResult:
        """A small correction in the "wait" segment (2.1.4): not idempotent."""
        hw = self._hw
        if math.hypot(dx, dy, dz) > INCREMENT_LIMIT or abs(dyaw) > 0.3:
            raise IllegalCommand(
                f"incremental move of ({dx:.4f}, {dy:.4f}, {dz:.4f}) m, {dyaw:.3f} rad is too "
                "large for the wait segment", dx=dx, dy=dy, dz=dz, dyaw=dyaw)
        faults = hw.begin("arm.move_incremental", self._applicable)
        now = hw.model_pose()
        target = HandPose(now[0] + dx, now[1] + dy, now[2] + dz, now[3] + dyaw)
        offset = hw.draw_offset(target.x, target.y)
        goal = np.array([target.x + offset[0], target.y + offset[1], target.z + offset[2],
                         target.yaw])
        start = np.array(forward(hw.geometry, hw.rig.hold_q))
        duration = tr.straight_duration(start, goal, 2.0 * INCH)
        u = tr.steps(duration, hw.rig.dt)
        traj = self._plan(tr.straight_path(start, goal, u), target)
        return self._execute("arm.move_incremental", traj, u, offset, faults, False)

    def lift(self, height: float) -> MoveResult:
        """Straight up by ``height`` (LIFT, 5.1.7)."""
        hw = self._hw
        if not 0.0 <= height <= 12 * INCH:
            raise IllegalCommand(f"lift of {height} m refused", height=height)
        faults = hw.begin("arm.lift", self._applicable)
        start = np.array(forward(hw.geometry, hw.rig.hold_q))
        goal = start + np.array([0.0, 0.0, height, 0.0])
        u = tr.steps(tr.straight_duration(start, goal, LIFT_SPEED), hw.rig.dt)
        now = hw.model_pose()
        traj = self._plan(tr.straight_path(start, goal, u),
                          HandPose(now[0], now[1], now[2] + height, now[3]))
        return self._execute("arm.lift", traj, u, hw.offset.copy(), faults, False)

    def move_down_until_force(self, threshold: float, max_travel: float) -> MoveResult:
        """Straight down until the wrist's force sensor reads more than ``threshold`` N."""
        hw = self._hw
        rig = hw.rig
        if threshold <= 0.0 or not 0.0 < max_travel <= 12 * INCH:
            raise IllegalCommand("move down needs a positive force threshold and a travel "
                                 "of at most 12 in", threshold=threshold, max_travel=max_travel)
        faults = hw.begin("arm.move_down_until_force", self._applicable)
        rig.settle(0.02)
        tare = rig.slide()
        start = np.array(forward(hw.geometry, rig.hold_q))
        goal = start - np.array([0.0, 0.0, max_travel, 0.0])
        duration = max_travel / DESCENT_SPEED + 0.1
        n = int(math.ceil(duration / rig.dt))
        t = np.arange(1, n + 1) * rig.dt
        ramp = 0.05  # smooth start: constant speed after 50 ms
        s = np.where(t < ramp, t * t / (2 * ramp), t - ramp / 2) * DESCENT_SPEED
        s = np.minimum(s, max_travel)
        poses = start + (goal - start) * (s / max_travel)[:, None]
        now = hw.model_pose()
        # a force-stopped move may aim into the table: the contact ends it (2.1.4 b)
        traj = self._plan(poses, HandPose(now[0], now[1], now[2] - max_travel, now[3]),
                          floor=-max_travel)
        bump = next((f for f in faults if f.kind == "cube_bump"), None)
        bumper = _Bumper(hw, bump) if bump is not None else None
        acts = _MoveFaults(hw, "arm.move_down_until_force", faults, n, s / max_travel)
        opening0 = rig.half_opening() * 2

        def monitor(i: int) -> bool:
            acts.slip_now(i)
            if bumper is not None:
                bumper.check()
            if rig.slide_force(tare) > threshold:
                return True
            return acts.stop_now(i)

        t0 = rig.clock.now
        steps = rig.run(n, traj, monitor)
        forced = not acts.stopped and (steps < n or rig.slide_force(tare) > threshold)
        if forced or acts.stopped:
            rig.hold_q = rig.joints().copy()
        rig.settle(SETTLE)
        if bumper is not None:
            bumper.measure()
        acts.settle_up(self.hand_pose(), opening0)
        return MoveResult(self.hand_pose(), rig.clock.now - t0, stopped_by_force=forced)

    def halt(self) -> None:
        """Stop and hold where the arm is."""
        rig = self._hw.rig
        rig.hold_q = rig.joints().copy()
        rig.settle(0.02)

    # -------------------------------------------------------------- helpers
    def _applicable(self, fault: Any) -> bool:
        rig = self._hw.rig
        if fault.kind == "grip_slip":
            return rig.welded is not None
        if fault.kind == "cube_bump":
            return rig.welded is not None
        return True

    def _plan(self, poses: np.ndarray, target: HandPose,
              floor: float | None = None) -> tr.JointTrajectory:
        geometry = self._hw.geometry
        if floor is not None:
            geometry = replace(geometry, floor=floor)
        try:
            return tr.sample(geometry, poses, self._hw.rig.dt)
        except ValueError as exc:
            raise IllegalCommand(f"cannot move the hand to ({target.x:.4f}, {target.y:.4f}, "
                                 f"{target.z:.4f}) m: {exc}", x=target.x, y=target.y,
                                 z=target.z) from None

    def _execute(self, command: str, traj: tr.JointTrajectory, u: np.ndarray,
                 offset: np.ndarray, faults: list[Any], stop_on_touch: bool) -> MoveResult:
        hw, rig = self._hw, self._hw.rig
        old = hw.offset.copy()
        n = len(traj.q)
        acts = _MoveFaults(hw, command, faults, n)
        opening0 = rig.half_opening() * 2
        touched: list[bool] = []
        pressed: list[float] = []
        tare = rig.slide()

        def monitor(i: int) -> bool:
            acts.slip_now(i)
            force = rig.slide_force(tare)
            if force > COLLISION_FORCE:
                pressed.append(force)
                return True
            if stop_on_touch and any(hw.touch()):
                touched.append(True)
                return True
            return acts.stop_now(i)

        t0 = rig.clock.now
        steps = rig.run(n, traj, monitor)
        progress = tr.quintic((u[steps - 1] - 0.2) / 0.6) if command == "arm.move_to" else \
            float(u[steps - 1])
        if steps < n:
            hw.offset = old + (offset - old) * float(progress)
            rig.hold_q = rig.joints().copy()
        else:
            hw.offset = offset
        rig.settle(SETTLE)
        lag = float(np.max(np.abs(rig.joints() - rig.hold_q)))
        if lag > 2e-3:
            raise SimulationError(f"the arm servo did not follow {command} (joint error "
                                  f"{lag:.4f}); the physics step failed")
        result = MoveResult(self.hand_pose(), rig.clock.now - t0,
                            stopped_by_touch=bool(touched))
        if pressed:
            acts.settle_up(None, None)
            raise ArmBlocked(f"the arm stopped during {command}: an opposing force of "
                             f"{pressed[0]:.0f} N (the hand pressed on something)",
                             command=command, reason="opposing force", force=pressed[0],
                             pose=[result.pose.x, result.pose.y, result.pose.z])
        acts.settle_up(result.pose, opening0)
        return result


class _MoveFaults:
    """The arm_stop and grip_slip faults acting on one arm move of ``n`` planned steps:
    the slip at its fraction of the steps, the stop at its own. A fault the move ends
    before (a force, a touch, the stop itself) is given back to wait for a later call;
    one that happened is recorded, and raises once the arm has settled."""

    def __init__(self, hw: SimMachine, command: str, faults: list[Any], n: int,
                 done: np.ndarray | None = None) -> None:
        self.hw = hw
        self.command = command
        self.stop = next((f for f in faults if f.kind == "arm_stop"), None)
        self.slip = next((f for f in faults if f.kind == "grip_slip"), None)
        # ``done``: the fraction of the move made after each step (default: of the steps)
        done = np.arange(1, n + 1) / n if done is None else done

        def step(f: Any) -> int:
            return int(np.searchsorted(done, f.at_fraction)) if f is not None else n + 1

        self.stop_at = step(self.stop)
        self.slip_at = step(self.slip)
        self.stopped = False
        self.slipped = False

    def slip_now(self, i: int) -> None:
        """At step ``i``: the held cube slips out (the weld goes, the fingers close)."""
        if self.slip is None or self.slipped or i < self.slip_at:
            return
        rig = self.hw.rig
        self.slipped = True
        cube = rig.release_weld()
        rig.set_finger(0.0, 1.0 * INCH, 0.05)
        self.hw.injector.record(self.slip, self.command, cube=cube,
                                fraction=self.slip.at_fraction)

    def stop_now(self, i: int) -> bool:
        """Whether the arm stops with an error at step ``i``."""
        if self.stop is not None and i >= self.stop_at:
            self.stopped = True
        return self.stopped

    def settle_up(self, pose: HandPose | None, opening0: float | None) -> None:
        """After the move: give back what did not happen; raise ArmStopped or
        GripSlipped for what did (``pose`` None: the move already failed otherwise)."""
        injector = self.hw.injector
        if self.stop is not None and not self.stopped:
            injector.unfire(self.stop)
        if self.slip is not None and not self.slipped:
            injector.unfire(self.slip)
        if pose is None or opening0 is None:
            return
        cmd = self.command
        if self.stopped:
            assert self.stop is not None
            injector.record(self.stop, cmd, fraction=self.stop.at_fraction)
            raise ArmStopped(f"the arm stopped with an error during {cmd} "
                             f"({100 * self.stop.at_fraction:.0f} % of the trajectory)",
                             command=cmd, fraction=self.stop.at_fraction,
                             pose=[pose.x, pose.y, pose.z])
        if self.slipped:
            opening = self.hw.rig.half_opening() * 2
            how = (f"the fingers closed from {opening0 / INCH:.2f} in to {opening / INCH:.2f} in"
                   if opening < opening0 - SLIP_DETECT else
                   "the grip lost its force (the cube slid down between the fingers)")
            raise GripSlipped(f"the held object slipped during {cmd}: {how}",
                              command=cmd, opening=opening)


class _Bumper:
    """Acts out the cube_bump fault: when the held cube first touches another cube,
    that cube is kicked sideways so it slides about the fault's distance (6.4)."""

    def __init__(self, hw: SimMachine, fault: Any) -> None:
        self.hw = hw
        self.fault = fault
        self.done = False
        self.held = f"cube_{hw.rig.welded}"
        self.entry: dict[str, Any] | None = None
        self.start = np.zeros(3)
        self.name = ""

    def check(self) -> None:
        if self.done:
            return
        for a, b, _f in self.hw.rig.contacts():
            if self.held in (a, b) and a.startswith("cube_") and b.startswith("cube_"):
                other = (b if a == self.held else a)[len("cube_"):]
                self._kick(other)
                return

    def _kick(self, name: str) -> None:
        self.done = True
        hw = self.hw
        skel = hw.rig.h.cubes[name]
        angle = hw.rng.uniform(0.0, 2 * math.pi)
        mu = 1.0
        speed = math.sqrt(2 * mu * 9.81 * self.fault.distance)
        v = skel.getVelocities()
        v[3:5] = speed * np.array([math.cos(angle), math.sin(angle)])
        skel.setVelocities(v)
        self.name = name
        self.start = skel.getPositions()[3:6].copy()
        self.entry = hw.injector.record(self.fault, "arm.move_down_until_force", cube=name,
                                        direction=round(angle, 4),
                                        distance=self.fault.distance)

    def measure(self) -> None:
        """Add how far the bumped cube actually moved to the fault's record; a bump
        that found no cube to push (set down on the table) waits for a later call."""
        if not self.done:
            self.hw.injector.unfire(self.fault)
        if self.entry is not None:
            now = self.hw.rig.h.cubes[self.name].getPositions()[3:6]
            self.entry["moved"] = round(float(np.linalg.norm(now[:2] - self.start[:2])), 6)
