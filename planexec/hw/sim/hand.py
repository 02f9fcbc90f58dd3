"""The simulated two-finger hand (thesis 2.1.4, fig. 6): coupled fingers with rubber
cushions and touch sensors; open, close slowly until touch (5.2 b), grip until
the opposing force exceeds a threshold (2.1.4 a).

A firm grip is modelled by a weld between palm and cube, made only once both
cushions press the same cube with the threshold force, and removed on release
or slip (a grip without force never welds). Fingers closing on an off-centre
cube push it along (fig. 30): that is plain contact physics. Each touch sensor is
a 0.4 x 0.4 in contact in the middle of its cushion, so a cube held near the
cushion's edge can be gripped without a touch (fig. 38 c).
"""

from __future__ import annotations

import logging

from planexec.errors import IllegalCommand, SimulationError
from planexec.geometry.hand import HAND
from planexec.hw.protocols import GripResult, TouchResult
from planexec.hw.sim.core import SimMachine
from planexec.units import INCH

log = logging.getLogger(__name__)

USUAL_SPEED = 4.0 * INCH
"""Opening speed of ordinary finger motions (m/s); the touch close is about 1/4 of it (5.2 b)."""
OPEN_FORCE = 15.0
"""Force limit of the finger servo while opening."""
TOUCH_CLOSE_FORCE = 1.0
"""Force limit while closing with the touch sensors enabled: too weak to push a heavy cube."""
TOLERANCE = 0.05e-3


class SimHand:
    """Implements :class:`planexec.hw.protocols.Hand` on the DART world."""

    __slots__ = ("_hw",)

    max_opening: float = HAND.max_opening

    def __init__(self, hw: SimMachine) -> None:
        self._hw = hw

    def opening(self) -> float:
        """Distance between the touch-sensor tips."""
        return round(min(self.max_opening, max(0.0, self._hw.rig.half_opening() * 2)), 6)

    def touch_sensors(self) -> tuple[bool, bool]:
        return self._hw.touch()

    def open_to(self, distance: float) -> float:
        """Release whatever is held and move the fingers to ``distance`` apart."""
        if not 0.0 <= distance <= self.max_opening + 1e-9:
            raise IllegalCommand(f"cannot open the hand to {distance / INCH:.2f} in "
                                 f"(0 to {self.max_opening / INCH:.2f} in)", distance=distance)
        hw = self._hw
        rig = hw.rig
        hw.begin("hand.open_to")
        rig.release_weld()
        target = min(distance, self.max_opening) / 2
        rig.set_finger(target, USUAL_SPEED / 2, OPEN_FORCE)
        travel = abs(target - rig.half_opening())
        limit = int((travel / (USUAL_SPEED / 2) + 0.3) / rig.dt)

        def arrived(i: int) -> bool:
            return abs(rig.half_opening() - target) < TOLERANCE

        before = rig.half_opening()
        rig.run(limit, monitor=arrived)
        self._check_moved(before, target)
        rig.settle(0.02)
        return self.opening()

    def close_until_touch(self, speed: float = 0.0254) -> TouchResult:
        """Close at ``speed`` (opening per second) until a touch sensor activates."""
        if not 0.001 <= speed <= USUAL_SPEED:
            raise IllegalCommand(f"closing speed {speed} m/s refused", speed=speed)
        hw = self._hw
        rig = hw.rig
        hw.begin("hand.close_until_touch")
        rig.set_finger(0.0, speed / 2, TOUCH_CLOSE_FORCE)
        limit = int((rig.half_opening() / (speed / 2) + 0.5) / rig.dt)
        state: list[tuple[bool, bool]] = []

        def touched(i: int) -> bool:
            s = hw.touch()
            if any(s):
                state.append(s)
                return True
            return False

        if any(hw.touch()):
            state.append(hw.touch())
        else:
            before = rig.half_opening()
            rig.run(limit, monitor=touched)
            if not state:
                self._check_moved(before, 0.0)
        # the reflex stops the fingers at once; they stay lightly against the object
        rig.set_finger(max(0.0, rig.half_opening() - 0.02e-3), 0.002, TOUCH_CLOSE_FORCE)
        rig.settle(0.02)
        sensors = state[-1] if state else hw.touch()
        return TouchResult(touched=bool(state), sensors=sensors, opening=self.opening())

    def grip(self, force_threshold: float) -> GripResult:
        """Close until the opposing force on both cushions exceeds ``force_threshold`` N."""
        if not 0.1 <= force_threshold <= 100.0:
            raise IllegalCommand(f"grip force {force_threshold} N refused (0.1 to 100 N)",
                                 force=force_threshold)
        hw = self._hw
        rig = hw.rig
        hw.begin("hand.grip")
        limit_force = force_threshold * 1.3 + 0.5
        rig.set_finger(0.0, USUAL_SPEED / 4, limit_force)
        limit = int((rig.half_opening() / (USUAL_SPEED / 4) + 0.5) / rig.dt)
        held: list[str] = []
        reached: list[bool] = []

        def squeezed(i: int) -> bool:
            f1, f2, o1, o2 = rig.pad_contacts()
            if f1 > force_threshold and f2 > force_threshold:
                reached.append(True)
                common = sorted(n for n in o1 & o2 if n.startswith("cube_"))
                if common:
                    held.append(common[0][len("cube_"):])
                return True
            return False

        before = rig.half_opening()
        rig.run(limit, monitor=squeezed)
        if not reached:
            self._check_moved(before, 0.0)
        if held:
            rig.weld_to(held[0])
        rig.settle(0.02)
        return GripResult(force_reached=bool(reached), opening=self.opening())

    def _check_moved(self, before: float, target: float) -> None:
        """A finger servo that did not move at all with nothing touching the fingers is a
        simulator failure, not a hardware outcome: say so instead of reporting a result."""
        rig = self._hw.rig
        now = rig.half_opening()
        if abs(now - before) > 0.1e-3 or abs(now - target) < 0.5e-3:
            return
        names = ("finger1", "finger2", "pad1", "pad2")
        if any(a in names or b in names for a, b, _f in rig.contacts()):
            return  # held back by something it touches: physics
        raise SimulationError(f"the finger servo did not move (opening {2 * now:.5f} m, "
                              f"target {2 * target:.5f} m) with nothing in the way")
