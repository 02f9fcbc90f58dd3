"""A simulated camera on its own (no arm, no physics): a thesis-like camera model and
cubes as RenderBoxes, for the eye tests and bench/eye.py."""

from __future__ import annotations

import math

import numpy as np

from planexec.geometry import camera as cm
from planexec.hw.clock import SimClock
from planexec.hw.sim.camera import CameraHeadConfig, SimCamera
from planexec.hw.sim.render import RenderBox
from planexec.units import INCH

CUBE_VOLTS = (0.55, 0.45, 0.65, 0.75, 0.9, 0.3)
"""+x, -x, +y, -y (faces the camera), +z (top), -z."""


def make_params(swing: str = "1.5 deg", **changes: object) -> cm.CameraParams:
    """A head like the thesis': off the -y edge, 25 in up, 2 in lens, ~39 in to the centre."""
    fields: dict[str, object] = dict(
        p=("0.5 in", "-30 in", "25 in"), swing=swing, dp=("0.3 in", "-1.5 in", "3 in"),
        pan_pot_offset=-2.0, pan_pot_scale="0.5 mrad", tilt_pot_offset=0.1,
        tilt_pot_scale="0.4 mrad", focus_offset="1.9 in", focus_scale="0.001 in",
        kx="600 / in", ky="590 / in", focal_length="2 in")
    fields.update(changes)
    return cm.CameraParams.model_validate(fields)


def cube(name: str, x: float, y: float, size: float = 1.5 * INCH, z0: float = 0.0,
         yaw: float = 0.3, volts: tuple = CUBE_VOLTS) -> RenderBox:
    c, s = math.cos(yaw), math.sin(yaw)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return RenderBox(name, np.array([x, y, z0 + size / 2]), rot, np.full(3, size / 2), volts)


def head_config(params: cm.CameraParams | None = None, aim: tuple = (0.0, 0.0, 0.02),
                **changes: object) -> CameraHeadConfig:
    """A head centred on ``aim`` and focussed on it, 2 in lens (turret position 1)."""
    params = params or make_params()
    pan, tilt, rng = cm.centre_angles(params.with_lens(2 * INCH), aim)
    fields: dict[str, object] = dict(model=params, pan=pan, tilt=tilt, focus_range=rng, lens=1)
    fields.update(changes)
    return CameraHeadConfig.model_validate(fields)


class Scene:
    """A mutable list of boxes with a version counter, as the simulator provides."""

    def __init__(self, boxes: list[RenderBox]) -> None:
        self.boxes = boxes
        self.version = 0

    def set(self, boxes: list[RenderBox]) -> None:
        self.boxes = boxes
        self.version += 1


def sim_camera(boxes: list[RenderBox], seed: int = 0, config: CameraHeadConfig | None = None,
               ) -> tuple[SimCamera, SimClock, Scene]:
    clock = SimClock()
    scene = Scene(boxes)
    cam = SimCamera(config or head_config(), clock, np.random.default_rng(seed),
                    lambda: scene.boxes, lambda: scene.version)
    return cam, clock, scene
