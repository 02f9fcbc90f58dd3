"""The two kinds of knowledge about a simulated world, kept apart by type.

:class:`BelievedModels` is what the robot starts with (its camera model, its
scene analyser's object estimates, the hand's design data): no truth.
:class:`Truth` reads the simulator's state for ``hw/``, the evaluator and the harness'
records marked as truth (``truth`` and ``frame`` records, ``--record``); the robot side
is never given it (the wall: docs/architecture.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from planexec.geometry.camera import TURRET_FOCAL_LENGTHS
from planexec.geometry.frames import HandPose
from planexec.geometry.hand import HandGeometry
from planexec.hw.sim.world import yaw_of


@dataclass(frozen=True, slots=True)
class ObjectEstimate:
    """The robot's initial estimate of one cube (c.t.c. from its scene analysis)."""

    name: str
    size: float
    x: float
    y: float
    z: float
    """Height of the cube's centre."""
    yaw: float
    support: str
    """``table`` or the name of the supporting cube."""


@dataclass(frozen=True, slots=True)
class BelievedModels:
    """Robot-side knowledge at the start of a run."""

    camera: Any
    """planexec.geometry.camera.CameraParams for the lens in use."""
    objects: tuple[ObjectEstimate, ...]
    hand: HandGeometry
    lenses: tuple[float, float, float, float] = TURRET_FOCAL_LENGTHS
    """Focal lengths of the turret's lenses (design data): ``camera.with_lens(lenses[n])``."""

    def object(self, name: str) -> ObjectEstimate:
        for o in self.objects:
            if o.name == name:
                return o
        raise KeyError(name)


@dataclass(frozen=True, slots=True)
class CubePose:
    """A cube's true pose."""

    centre: tuple[float, float, float]
    rotation: tuple[tuple[float, ...], ...]
    yaw: float
    """Yaw of the cube's faces, folded into [-45, 45) degrees."""
    tilt: float
    """Angle between the cube's nearest-to-vertical axis and the vertical (rad)."""


class Truth:
    """The simulator's truth, for hw/ and the evaluator ONLY."""

    def __init__(self, sim: Any) -> None:
        self._sim = sim

    def cube_poses(self) -> dict[str, CubePose]:
        out = {}
        for name, body in self._sim._handles.cube_bodies.items():
            m = body.getWorldTransform().matrix()
            r = m[:3, :3]
            tilt = math.acos(min(1.0, float(np.max(np.abs(r[2, :])))))
            out[name] = CubePose((float(m[0, 3]), float(m[1, 3]), float(m[2, 3])),
                                 tuple(tuple(float(v) for v in row) for row in r),
                                 yaw_of(r), tilt)
        return out

    def supports(self, tolerance: float = 1e-3) -> dict[str, str]:
        """What each cube truly rests on: ``table``, another cube's name, or ``none``
        (held, tilted, leaning or in the air): for scoring a run (6.1)."""
        poses = self.cube_poses()
        sizes = self._sim._sizes
        held = self.held_cube()
        out: dict[str, str] = {}
        for name, p in poses.items():
            bottom = p.centre[2] - sizes[name] / 2
            if name == held or p.tilt > 0.02:
                out[name] = "none"
            elif abs(bottom) < tolerance:
                out[name] = "table"
            else:
                out[name] = next(
                    (o for o, q in poses.items() if o != name
                     and abs(q.centre[2] + sizes[o] / 2 - bottom) < tolerance
                     and max(abs(q.centre[0] - p.centre[0]), abs(q.centre[1] - p.centre[1]))
                     < (sizes[o] + sizes[name]) / 2), "none")
        return out

    def at_rest(self, speed: float = 1e-3) -> bool:
        """Whether every cube is still (m/s, rad/s): a stack is judged only at rest."""
        return all(float(np.max(np.abs(s.getVelocities()))) < speed
                   for s in self._sim._handles.cubes.values())

    def hand_pose(self) -> HandPose:
        """Where the hand's reference point really is."""
        m = self._sim._handles.palm.getWorldTransform().matrix()
        return HandPose(float(m[0, 3]), float(m[1, 3]), float(m[2, 3]),
                        math.atan2(m[1, 0], m[0, 0]))

    def held_cube(self) -> str | None:
        """The cube held by a firm grip (the weld), if any."""
        return self._sim._hw.rig.welded

    def arm_error(self) -> tuple[float, float, float]:
        """The coordination error in force: true minus the arm model's hand position."""
        return tuple(float(v) for v in self._sim._hw.offset)  # type: ignore[return-value]

    def coordination_field(self, x: float, y: float) -> tuple[float, float, float]:
        """The systematic part of the coordination error at table point (x, y)."""
        return tuple(float(v) for v in self._sim._hw.field(x, y))  # type: ignore[return-value]

    def camera_params(self) -> Any:
        """The true camera model of the lens in use."""
        return self._sim._camera.true_params()

    def camera_head(self) -> tuple[float, float, float]:
        """True (pan, tilt, foc) of the camera head."""
        return self._sim._camera.true_head()

    def frame(self) -> np.ndarray:
        """The current noiseless frame of video volts."""
        return self._sim._camera.frame()

    @property
    def faults_injected(self) -> list[dict[str, Any]]:
        return list(self._sim._hw.injector.injected)
