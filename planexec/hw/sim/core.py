"""State shared by the simulated arm, hand and camera port: the physics rig, the
coordination error in force, the touch-sensor overrides and the fault injector.

This object is simulator-internal (it holds truth). The robot-side objects keep
it in a private attribute and expose only the hardware protocols.
"""

from __future__ import annotations

import logging
from typing import Any

import numpy as np

from planexec.hw.sim.faults import FaultInjector
from planexec.hw.sim.field import CoordinationField
from planexec.hw.sim.kinematics import ArmGeometry, forward
from planexec.hw.sim.rig import Rig

log = logging.getLogger(__name__)

GLOBAL_KINDS = ("touch_dead", "touch_stuck", "lighting", "pot_drift", "window_fail",
                "pot_noise")
"""Faults applied as soon as they fire, whatever the command."""


class Hardware:
    """The simulated machine behind the protocol objects."""

    def __init__(self, rig: Rig, geometry: ArmGeometry, field: CoordinationField,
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
        self._pot_noise_until: float | None = None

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
        now = self.rig.clock.now
        for k in (0, 1):
            until = self._override_until[k]
            if until is not None and now >= until:
                self.touch_override[k] = None
                self._override_until[k] = None
        if self._pot_noise_until is not None and now >= self._pot_noise_until:
            self.camera.pot_noise_scale = 1.0
            self._pot_noise_until = None
        rest = []
        for f in self.injector.fire(command, applicable):
            if f.kind not in GLOBAL_KINDS:
                rest.append(f)
                continue
            self._apply_global(f, command, now)
        return rest

    def _apply_global(self, f: Any, command: str, now: float) -> None:
        if f.kind in ("touch_dead", "touch_stuck"):
            k = f.finger - 1
            self.touch_override[k] = f.kind == "touch_stuck"
            self._override_until[k] = None if f.duration is None else now + f.duration
            self.injector.record(f, command, finger=f.finger, duration=f.duration)
        elif f.kind == "lighting":
            self.camera.lighting = f.factor
            self.injector.record(f, command, factor=f.factor)
        elif f.kind == "pot_drift":
            self.camera.drift_pots(f.pan, f.tilt, f.focus)
            self.injector.record(f, command, pan=f.pan, tilt=f.tilt, focus=f.focus)
        elif f.kind == "window_fail":
            self.camera.fail_next_window_reads(f.reads)
            self.injector.record(f, command, reads=f.reads)
        elif f.kind == "pot_noise":
            self.camera.pot_noise_scale = f.scale
            self._pot_noise_until = now + f.duration
            self.injector.record(f, command, scale=f.scale, duration=f.duration)

    # ---------------------------------------------------------------- touch
    def touch(self) -> tuple[bool, bool]:
        """The touch sensors as the hardware reports them (faults applied)."""
        raw = self.rig.pads_touching()
        return tuple(raw[k] if self.touch_override[k] is None else bool(self.touch_override[k])
                     for k in (0, 1))  # type: ignore[return-value]
