"""State shared by the simulated arm, hand and camera port: the physics rig, the
coordination error in force, the touch-sensor overrides and the fault injector.

This object is simulator-internal (it holds truth). The robot-side objects keep
it in a private attribute and expose only the hardware protocols.
"""

from __future__ import annotations

import logging
from typing import Any

import numpy as np

from planexec.hw.sim.field import CoordinationField
from planexec.hw.sim.injector import FaultInjector
from planexec.hw.sim.kinematics import ArmGeometry, forward
from planexec.hw.sim.rig import PhysicsLoop

log = logging.getLogger(__name__)

GLOBAL_KINDS = ("touch_dead", "touch_stuck", "lighting", "pot_drift", "window_fail",
                "pot_noise")
"""Faults applied as soon as they fire, whatever the command."""


class SimMachine:
    """The simulated machine behind the protocol objects."""

    def __init__(self, rig: PhysicsLoop, geometry: ArmGeometry, field: CoordinationField,
                 repeatability: float, rng: np.random.Generator,
                 injector: FaultInjector) -> None:
        self.rig = rig
        self.geometry = geometry
        self.field = field
        self.repeatability = repeatability
        self.rng = rng
        self.injector = injector
        self.camera: Any = None
        self.offset = np.zeros(3)
        """The coordination error in force: true hand position minus the arm model's."""
        self.touch_override: list[bool | None] = [None, None]
        self._override_until: list[float | None] = [None, None]
        self._pot_noise: list[tuple[float, float]] = []
        """Bursts of pot noise in force: (until, scale)."""
        self._lights: list[tuple[float | None, float]] = []
        """Lighting changes in force: (until or None for ever, factor)."""
        self._base_lighting: float | None = None
        self._window_fails: list[list[Any]] = []
        """window_fail entries whose reads are not used up: [entry, reads left]."""

    # ------------------------------------------------------------ arm errors
    def draw_offset(self, x: float, y: float) -> np.ndarray:
        """A new move's error: the systematic field there plus repeatability noise."""
        sigma = self.repeatability / np.sqrt(3.0)
        return self.field(x, y) + self.rng.normal(0.0, sigma, size=3)

    def model_pose(self, offset: np.ndarray | None = None) -> tuple[float, float, float, float]:
        """What the arm model computes from the joint readings (h.t.c.)."""
        x, y, z, yaw = forward(self.geometry, self.rig.joints())
        e = self.offset if offset is None else offset
        return x - e[0], y - e[1], z - e[2], yaw

    # ---------------------------------------------------------------- faults
    def begin(self, command: str, applicable: Any = None) -> list[Any]:
        """Start a hardware command: expire old effects, apply faults that fire and
        are global, return those the command itself must act out."""
        self.expire()
        now = self.rig.clock.now
        rest = []
        for f in self.injector.fire(command, applicable):
            if f.kind not in GLOBAL_KINDS:
                rest.append(f)
                continue
            self._apply_global(f, command, now)
        return rest

    def expire(self) -> None:
        """End the transient effects whose time is over (and announce their end)."""
        now = self.rig.clock.now
        for k in (0, 1):
            until = self._override_until[k]
            if until is not None and now >= until:
                self.touch_override[k] = None
                self._override_until[k] = None
        self._pot_noise = [(u, s) for u, s in self._pot_noise if now < u]
        self.camera.pot_noise_scale = max((s for _u, s in self._pot_noise), default=1.0)
        lights = [(u, f) for u, f in self._lights if u is None or now < u]
        if len(lights) != len(self._lights):
            self._lights = lights
            self._light()
        self.injector.expire()

    def window_read_failed(self) -> None:
        """An injected window-read failure happened: it uses up a read of the oldest
        window_fail in force, which ends with its last read."""
        if not self._window_fails:
            return
        item = self._window_fails[0]
        item[1] -= 1
        item[0]["reads_failed"] = item[0].get("reads_failed", 0) + 1
        if item[1] <= 0:
            self._window_fails.pop(0)
            self.injector.close(item[0])

    def _light(self) -> None:
        base = 1.0 if self._base_lighting is None else self._base_lighting
        self.camera.lighting = base * float(np.prod([f for _u, f in self._lights]))

    def _apply_global(self, f: Any, command: str, now: float) -> None:
        if f.kind in ("touch_dead", "touch_stuck"):
            k = f.finger - 1
            self.touch_override[k] = f.kind == "touch_stuck"
            self._override_until[k] = None if f.duration is None else now + f.duration
            self.injector.record(f, command, finger=f.finger, duration=f.duration)
        elif f.kind == "lighting":
            if self._base_lighting is None:
                self._base_lighting = self.camera.lighting
            self._lights.append((None if f.duration is None else now + f.duration, f.factor))
            self._light()
            self.injector.record(f, command, factor=f.factor, duration=f.duration,
                                 level=round(float(self.camera.lighting), 6))
        elif f.kind == "pot_drift":
            self.camera.drift_pots(f.pan, f.tilt, f.focus)
            self.injector.record(f, command, pan=f.pan, tilt=f.tilt, focus=f.focus)
        elif f.kind == "window_fail":
            self.camera.fail_next_window_reads(f.reads)
            entry = self.injector.record(f, command, reads=f.reads, reads_failed=0)
            self._window_fails.append([entry, f.reads])
        elif f.kind == "pot_noise":
            self._pot_noise.append((now + f.duration, f.scale))
            self.camera.pot_noise_scale = max(s for _u, s in self._pot_noise)
            self.injector.record(f, command, scale=f.scale, duration=f.duration)

    # ---------------------------------------------------------------- touch
    def touch(self) -> tuple[bool, bool]:
        """The touch sensors as the hardware reports them (faults applied)."""
        raw = self.rig.pads_touching()
        o1, o2 = self.touch_override
        return (raw[0] if o1 is None else bool(o1), raw[1] if o2 is None else bool(o2))
