"""The simulated hand-eye hardware, scriptable from Python:

    sim = Simulator.from_scene("scenes/default.yaml", seed=0, faults=None)
    sim.arm, sim.hand, sim.camera      # the hardware protocols, all the robot gets
    sim.believed                       # what the robot starts with (no truth)
    sim.truth                          # for hw/ and the evaluator only
    sim.step(0.5)                      # let time pass, holding still
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np

from planexec.geometry.hand import HAND
from planexec.geometry.table import fold_yaw
from planexec.hw.clock import SimClock
from planexec.hw.sim.arm import SimArm
from planexec.hw.sim.boxes import scene_boxes
from planexec.hw.sim.core import SimMachine
from planexec.hw.sim.field import CoordinationField
from planexec.hw.sim.hand import SimHand
from planexec.hw.sim.injector import FaultInjector
from planexec.hw.sim.kinematics import ArmGeometry, inverse
from planexec.hw.sim.port import CameraPort
from planexec.hw.sim.render import RenderBox
from planexec.hw.sim.rig import PhysicsLoop
from planexec.hw.sim.scene import Scene, load_scene
from planexec.hw.sim.truth import BelievedModels, ObjectEstimate, Truth
from planexec.hw.sim.world import CubeSpec, PhysicsSpec, build

log = logging.getLogger(__name__)


class Simulator:
    """One fresh DART world built from a scene, with its hardware objects."""

    def __init__(self, scene: Scene, seed: int | None = None,
                 faults: str | Path | dict[str, Any] | None = None) -> None:
        from planexec.hw.sim.camera import SimCamera

        self.scene = scene
        self.seed = scene.spec.seed if seed is None else int(seed)
        seqs = np.random.SeedSequence(self.seed).spawn(4)
        arm_rng, cam_rng, analysis_rng, _spare = (np.random.default_rng(s) for s in seqs)
        spec = scene.spec
        self.clock = SimClock()
        geometry = ArmGeometry()
        fs = spec.arm.error_field
        field = CoordinationField(fs.max, fs.z_max, fs.wavelength,
                                  self.seed if fs.seed is None else fs.seed)
        physics = PhysicsSpec(timestep=spec.physics.timestep,
                              table_friction=spec.physics.table_friction, arm=geometry)
        cubes = [CubeSpec(o.spec.name, o.spec.size, o.spec.kg, o.centre, o.spec.yaw,
                          o.spec.friction, o.spec.hole or 0.0,
                          o.spec.hole_depth if o.spec.hole else 0.0) for o in scene.objects]
        self._holes = {c.name: (c.hole, c.hole_depth) for c in cubes if c.hole > 0.0}
        self._faces = {o.spec.name: o.spec.faces for o in scene.objects}
        self._sizes = {o.spec.name: o.spec.size for o in scene.objects}
        injector = self._injector(faults)
        sx, sy, sz = spec.arm.start
        hw_offset = field(sx, sy) + arm_rng.normal(0.0, spec.arm.repeatability / np.sqrt(3), 3)
        try:
            q0 = inverse(geometry, sx + hw_offset[0], sy + hw_offset[1], sz + hw_offset[2],
                         spec.arm.start_yaw)[0]
        except ValueError as exc:
            from planexec.errors import SceneError

            raise SceneError(f"arm.start is out of reach: {exc}", file=scene.source) from None
        self._handles = build(physics, cubes, q0, HAND.max_opening)
        rig = PhysicsLoop(self._handles, self.clock)
        self._hw = SimMachine(rig, geometry, field, spec.arm.repeatability, arm_rng, injector)
        self._hw.offset = hw_offset
        self._camera = SimCamera(scene.camera_true, self.clock, cam_rng, self.render_boxes,
                                 lambda: rig.version)
        self._camera.lighting = spec.lighting
        self._hw.camera = self._camera
        self.arm = SimArm(self._hw)
        self.hand = SimHand(self._hw)
        self.camera = CameraPort(self._camera, self._hw)
        self.truth = Truth(self)
        self.believed = self._believe(analysis_rng)

    @classmethod
    def from_scene(cls, scene: str | Path | dict[str, Any] | Scene, seed: int | None = None,
                   faults: str | Path | dict[str, Any] | None = None) -> Simulator:
        """Build a fresh world from a scene file, dict or loaded :class:`Scene`."""
        loaded = scene if isinstance(scene, Scene) else load_scene(scene)
        return cls(loaded, seed=seed, faults=faults)

    # --------------------------------------------------------------- public
    @property
    def physics(self) -> PhysicsLoop:
        """The stepping loop over the DART world (simulator-internal: benches time it)."""
        return self._hw.rig

    def render_boxes(self) -> list[RenderBox]:
        """The boxes the eye sees, in their true poses (for the camera's renderer)."""
        return scene_boxes(self._handles, self._faces, self._sizes, HAND,
                           self._hw.geometry.wrist_to_reference, self._holes)

    def step(self, seconds: float) -> None:
        """Let ``seconds`` of simulated time pass with the arm and hand holding."""
        if seconds < 0:
            raise ValueError("cannot step backwards")
        if seconds > 0:
            self._hw.rig.settle(seconds)
        self._hw.expire()

    @property
    def faults_injected(self) -> list[dict[str, Any]]:
        """Every fault that took effect: kind, command, call, start and end (simulated
        s), transient or lasting, what it disables and its details."""
        return list(self._hw.injector.injected)

    def on_fault(self, listener: Any) -> Any:
        """Call ``listener(event, entry)`` when a fault takes effect (``"start"``) and
        when a transient one ends (``"end"``): for the harness's trace, never the robot.
        Returns the function that stops the calls."""
        listeners = self._hw.injector.listeners
        listeners.append(listener)
        return lambda: listeners.remove(listener)

    def expire_faults(self) -> None:
        """End (and announce) the transient faults whose time is over."""
        self._hw.expire()

    # -------------------------------------------------------------- helpers
    def _injector(self, faults: str | Path | dict[str, Any] | None) -> FaultInjector:
        """The fault injector; the fault specs (their pydantic models) are imported and
        built only when there is a fault file to read."""
        def now() -> float:
            return self.clock.now

        if faults is None:
            return FaultInjector((), self.seed, now)
        from planexec.hw.sim.faults import load_faults

        spec = load_faults(faults)
        return FaultInjector(spec.faults, self.seed if spec.seed is None else spec.seed, now)

    def _believe(self, rng: np.random.Generator) -> BelievedModels:
        """The robot's starting knowledge: its camera model and its scene analyser's
        c.t.c. of each cube, i.e. the true cube seen through the TRUE camera and
        interpreted through the BELIEVED one with the support hypothesis (4.1.2)."""
        from planexec.geometry import camera as cm

        cfg = self.scene.camera_true
        lens_f = cfg.lens_focal_lengths[cfg.lens]
        believed = self.scene.camera_believed.with_lens(lens_f)
        true = self._camera.true_params()
        pan, tilt, foc = self._camera.true_head()
        pan_pot, tilt_pot = cm.angles_to_pots(true, pan, tilt)
        focus_pot = cm.foc_to_focus_pot(true, foc)
        bpan, btilt = cm.pots_to_angles(believed, pan_pot, tilt_pot)
        bfoc = cm.focus_pot_to_foc(believed, focus_pot)
        noise = self.scene.spec.scene_analysis.image_noise
        estimates: dict[str, ObjectEstimate] = {}
        for o in self.scene.objects:
            s = o.spec.size
            bottom = np.array([o.centre[0], o.centre[1], o.centre[2] - s / 2])
            xi, yi = cm.project(true, bottom, pan, tilt, foc)
            xi, yi = xi + rng.normal(0.0, noise), yi + rng.normal(0.0, noise)
            if o.support == "table":
                h = 0.0
            else:
                below = estimates[o.support]
                h = below.z + self._sizes[o.support] / 2
            p = cm.image_to_table(believed, xi, yi, bpan, btilt, bfoc, height=h)
            yaw = fold_yaw(o.spec.yaw + rng.normal(0.0, np.radians(0.5)))
            estimates[o.spec.name] = ObjectEstimate(o.spec.name, s, float(p[0]), float(p[1]),
                                                    h + s / 2, float(yaw), o.support)
        return BelievedModels(believed, tuple(estimates.values()), HAND,
                              tuple(cfg.lens_focal_lengths))
