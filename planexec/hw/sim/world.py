"""Building the DART world: table with its rubber pad, the arm with its hand, cubes.

dartpy is imported here, lazily, and nowhere on the robot's side of the wall.
The arm is a real articulated body driven by SERVO actuators (velocity commands
with force limits: joint positions set kinematically each step let a cube held by
friction slide out of the fingers).
Between the wrist and the palm sits a stiff spring-loaded vertical slide: the
compliant force sensor of "move down until force" (2.1.4 b), read from its
deflection. The two fingers are coupled by a MIMIC actuator (2.1.4: "opened and
closed together so that the midpoint between them remains fixed").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from planexec.geometry.hand import HAND, HandGeometry
from planexec.geometry.table import TABLE_SIZE, fold_yaw
from planexec.hw.sim.kinematics import ArmGeometry
from planexec.units import INCH

TABLE_THICKNESS = 1.0 * INCH
PAD_THICKNESS = 0.10 * INCH
"""Rubber cushion on the inner face of each finger; its surface is the touch-sensor tip."""
PAD_TOP = 0.9 * INCH
"""Upper edge of the cushion above the reference point."""
PALM_THICKNESS = 0.5 * INCH
SLIDE_STIFFNESS = 20000.0
"""N/m of the compliant wrist slide: 5 N is 0.25 mm of deflection."""
SLIDE_DAMPING = 150.0
ARM_FORCE_LIMIT = 3000.0
FINGER_STOP_MARGIN = 1.0e-3
"""How far past the commanded range (0 to max opening) the fingers' hard stops lie."""
HAND_MASS = 0.4
FINGER_MASS = 0.08


def dart() -> Any:
    """dartpy, imported on first use (importing planexec.hw.sim costs nothing)."""
    import dartpy

    return dartpy


@dataclass(frozen=True, slots=True)
class CubeSpec:
    """One cube as the world builder needs it (from the scene)."""

    name: str
    size: float
    mass: float
    centre: tuple[float, float, float]
    yaw: float
    friction: float
    hole: float = 0.0
    """Side of a square pocket centred in the top (0: a plain cube; 5.4 inserting)."""
    hole_depth: float = 0.0


@dataclass(frozen=True, slots=True)
class PhysicsSpec:
    """Physical constants of a world."""

    timestep: float = 0.002
    table_friction: float = 1.0
    pad_friction: float = 1.2
    arm: ArmGeometry = field(default_factory=ArmGeometry)
    hand: HandGeometry = HAND


class Handles:
    """Everything the simulator's parts need from the built DART world."""

    def __init__(self) -> None:
        self.world: Any = None
        self.arm: Any = None
        self.cubes: dict[str, Any] = {}
        self.cube_bodies: dict[str, Any] = {}
        self.cube_sizes: dict[str, float] = {}
        self.palm: Any = None
        self.fingers: tuple[Any, Any] = (None, None)
        self.finger_joints: tuple[Any, Any] = (None, None)
        self.arm_dofs: list[int] = []
        self.slide_dof = -1
        self.finger_dof = -1
        self.mimic_dof = -1
        self.slide_rest = 0.0


def _iso(translation: tuple[float, float, float] = (0.0, 0.0, 0.0),
         rotation: np.ndarray | None = None) -> Any:
    t = dart().math.Isometry3()
    t.set_translation(np.asarray(translation, dtype=np.float64))
    if rotation is not None:
        t.set_rotation(rotation)
    return t


def _box(body: Any, size: tuple[float, float, float], offset: tuple[float, float, float],
         friction: float, name: str, *, collide: bool = True) -> Any:
    d = dart()
    shape = d.dynamics.BoxShape(np.asarray(size, dtype=np.float64))
    if collide:
        node = body.createShapeNode(shape)
        node.createVisualAspect()
        node.createCollisionAspect()
        node.createDynamicsAspect()
        node.getDynamicsAspect().setFrictionCoeff(friction)
        node.getDynamicsAspect().setRestitutionCoeff(0.0)
    else:
        node = body.createShapeNode(shape)
        node.createVisualAspect()
    node.setRelativeTranslation(np.asarray(offset, dtype=np.float64))
    node.setName(name)
    return node


def _mass(body: Any, mass: float, extent: tuple[float, float, float]) -> None:
    d = dart()
    a, b, c = extent
    moi = np.diag([b * b + c * c, a * a + c * c, a * a + b * b]) * mass / 12.0
    body.setInertia(d.dynamics.Inertia(mass, np.zeros(3), moi))


def _revolute(skel: Any, parent: Any, name: str, axis: tuple[float, float, float],
              offset: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> tuple[Any, Any]:
    d = dart()
    props = d.dynamics.RevoluteJointProperties()
    props.mName = name
    props.mAxis = np.asarray(axis, dtype=np.float64)
    props.mT_ParentBodyToJoint = _iso(offset)
    joint, body = skel.createRevoluteJointAndBodyNodePair(parent, props,
                                                          d.dynamics.BodyNodeProperties())
    body.setName(name + "_link")
    return joint, body


def _prismatic(skel: Any, parent: Any, name: str, axis: tuple[float, float, float],
               offset: tuple[float, float, float] = (0.0, 0.0, 0.0),
               mimic_of: Any = None) -> tuple[Any, Any]:
    d = dart()
    props = d.dynamics.PrismaticJointProperties()
    props.mName = name
    props.mAxis = np.asarray(axis, dtype=np.float64)
    props.mT_ParentBodyToJoint = _iso(offset)
    if mimic_of is not None:
        mimic = d.dynamics.MimicDofProperties()
        mimic.mReferenceJoint = mimic_of
        mimic.mReferenceDofIndex = 0
        mimic.mMultiplier = 1.0
        mimic.mOffset = 0.0
        mimic.mConstraintType = d.dynamics.MimicConstraintType.Motor
        props.mActuatorType = d.dynamics.ActuatorType.MIMIC
        props.mMimicDofProps = [mimic]
    joint, body = skel.createPrismaticJointAndBodyNodePair(parent, props,
                                                           d.dynamics.BodyNodeProperties())
    body.setName(name + "_link")
    return joint, body


def _build_table(spec: PhysicsSpec) -> Any:
    d = dart()
    skel = d.dynamics.Skeleton("table")
    joint, body = skel.createWeldJointAndBodyNodePair(None)
    joint.setTransformFromParentBodyNode(_iso((0.0, 0.0, -TABLE_THICKNESS / 2)))
    body.setName("table")
    _box(body, (TABLE_SIZE + 0.1, TABLE_SIZE + 0.1, TABLE_THICKNESS), (0.0, 0.0, 0.0),
         spec.table_friction, "table_top")
    return skel


def _build_arm(spec: PhysicsSpec, h: Handles) -> Any:
    """The R-R-P-R-R-R arm, the wrist slide and the two-finger hand (2.1.4, fig. 6)."""
    d = dart()
    hand = spec.hand
    skel = d.dynamics.Skeleton("arm")
    j1, column = _revolute(skel, None, "j1_swing", (0.0, 0.0, 1.0), spec.arm.base)
    _mass(column, 8.0, (0.2, 0.2, 0.5))
    j2, shoulder = _revolute(skel, column, "j2_pitch", (1.0, 0.0, 0.0))
    _mass(shoulder, 4.0, (0.15, 0.15, 0.15))
    j3, boom = _prismatic(skel, shoulder, "j3_boom", (0.0, -1.0, 0.0))
    _mass(boom, 2.0, (0.06, 0.6, 0.06))
    j4, forearm = _revolute(skel, boom, "j4_roll", (0.0, -1.0, 0.0))
    _mass(forearm, 0.4, (0.05, 0.05, 0.05))
    j5, wrist = _revolute(skel, forearm, "j5_pitch", (1.0, 0.0, 0.0))
    _mass(wrist, 0.3, (0.05, 0.05, 0.05))
    j6, flange = _revolute(skel, wrist, "j6_hand", (0.0, 0.0, 1.0))
    _mass(flange, 0.3, (0.05, 0.05, 0.05))
    # the compliant slide: palm origin at the reference point, spring along z
    slide, palm = _prismatic(skel, flange, "slide", (0.0, 0.0, 1.0),
                             (0.0, 0.0, -spec.arm.wrist_to_reference))
    finger_top = hand.finger_length - hand.sensor_height
    palm_x = hand.max_opening + 2 * hand.finger_thickness + 0.3 * INCH
    palm_size = (palm_x, 1.0 * INCH, PALM_THICKNESS)
    _box(palm, palm_size, (0.0, 0.0, finger_top + PALM_THICKNESS / 2), 0.8, "palm")
    _mass(palm, HAND_MASS, palm_size)
    slide.setSpringStiffness(0, SLIDE_STIFFNESS)
    slide.setDampingCoefficient(0, SLIDE_DAMPING)
    total_below = HAND_MASS + 2 * FINGER_MASS
    h.slide_rest = total_below * 9.81 / SLIDE_STIFFNESS
    slide.setRestPosition(0, h.slide_rest)
    slide.setPositionLowerLimit(0, -0.01)
    slide.setPositionUpperLimit(0, 0.01)
    slide.setLimitEnforcement(True)
    slide.setActuatorType(d.dynamics.ActuatorType.PASSIVE)

    f1, finger1 = _prismatic(skel, palm, "finger1", (-1.0, 0.0, 0.0))
    f2, finger2 = _prismatic(skel, palm, "finger2", (1.0, 0.0, 0.0), mimic_of=f1)
    z_mid = (finger_top - hand.sensor_height) / 2
    rigid = hand.finger_thickness - PAD_THICKNESS
    pad_z0, pad_z1 = -hand.sensor_height, PAD_TOP
    for i, (joint, body) in enumerate(((f1, finger1), (f2, finger2)), start=1):
        sign = -1.0 if i == 1 else 1.0
        _box(body, (rigid, hand.finger_width, hand.finger_length),
             (sign * (PAD_THICKNESS + rigid / 2), 0.0, z_mid), 0.8, f"finger{i}")
        _box(body, (PAD_THICKNESS, hand.finger_width * 0.95, pad_z1 - pad_z0),
             (sign * PAD_THICKNESS / 2, 0.0, (pad_z0 + pad_z1) / 2), spec.pad_friction,
             f"pad{i}")
        _mass(body, FINGER_MASS, (hand.finger_thickness, hand.finger_width, hand.finger_length))
        # the mechanical stops lie just beyond the commanded range: a SERVO joint resting
        # on an enforced limit can stall in DART 6.20 (measured: 16 of 20 seeds)
        joint.setPositionLowerLimit(0, -FINGER_STOP_MARGIN)
        joint.setPositionUpperLimit(0, hand.max_opening / 2 + FINGER_STOP_MARGIN)
        joint.setLimitEnforcement(True)
    f1.setActuatorType(d.dynamics.ActuatorType.SERVO)
    f1.setForceLowerLimit(0, -5.0)
    f1.setForceUpperLimit(0, 5.0)
    f2.setForceLowerLimit(0, -50.0)
    f2.setForceUpperLimit(0, 50.0)

    for joint in (j1, j2, j3, j4, j5, j6):
        joint.setActuatorType(d.dynamics.ActuatorType.SERVO)
        joint.setForceLowerLimit(0, -ARM_FORCE_LIMIT)
        joint.setForceUpperLimit(0, ARM_FORCE_LIMIT)
    h.arm_dofs = [j.getIndexInSkeleton(0) for j in (j1, j2, j3, j4, j5, j6)]
    h.slide_dof = slide.getIndexInSkeleton(0)
    h.finger_dof = f1.getIndexInSkeleton(0)
    h.mimic_dof = f2.getIndexInSkeleton(0)
    h.finger_joints = (f1, f2)
    h.palm = palm
    h.fingers = (finger1, finger2)
    return skel


def _build_cube(spec: CubeSpec) -> Any:
    d = dart()
    skel = d.dynamics.Skeleton(f"cube_{spec.name}")
    _joint, body = skel.createFreeJointAndBodyNodePair(None)
    body.setName(spec.name)
    s = spec.size
    for i, (extent, offset) in enumerate(block_parts(s, spec.hole, spec.hole_depth)):
        _box(body, extent, offset, spec.friction, f"cube_{spec.name}" + (f"_{i}" if i else ""))
    _mass(body, spec.mass, (s, s, s))
    skel.setPositions(np.array([0.0, 0.0, spec.yaw, *spec.centre]))
    return skel


Part = tuple[tuple[float, float, float], tuple[float, float, float]]


def block_parts(size: float, hole: float = 0.0, depth: float = 0.0) -> list[Part]:
    """(extent, centre offset) of the boxes a cube is made of, in its frame: one box, or
    for a holed block the floor under the pocket and the four walls around it."""
    if hole <= 0.0:
        return [((size, size, size), (0.0, 0.0, 0.0))]
    h = size / 2
    floor = size - depth
    wall = (size - hole) / 2
    zc = h - depth / 2
    return [((size, size, floor), (0.0, 0.0, -h + floor / 2)),
            ((size, wall, depth), (0.0, -h + wall / 2, zc)),
            ((size, wall, depth), (0.0, h - wall / 2, zc)),
            ((wall, hole, depth), (-h + wall / 2, 0.0, zc)),
            ((wall, hole, depth), (h - wall / 2, 0.0, zc))]


def build(spec: PhysicsSpec, cubes: list[CubeSpec], arm_q: np.ndarray,
          opening: float) -> Handles:
    """A fresh world: table, arm at joint angles ``arm_q`` with the fingers at
    ``opening``, and the cubes at rest on their supports."""
    d = dart()
    h = Handles()
    world = d.simulation.World()
    world.setTimeStep(spec.timestep)
    world.setGravity(np.array([0.0, 0.0, -9.81]))
    opts = world.getDeactivationOptions()
    opts.mEnabled = False  # sleeping bodies read zero contact force (dartpy notes)
    world.setDeactivationOptions(opts)
    world.addSkeleton(_build_table(spec))
    arm = _build_arm(spec, h)
    q = np.zeros(arm.getNumDofs())
    q[h.arm_dofs] = arm_q
    q[h.slide_dof] = 0.0
    q[h.finger_dof] = q[h.mimic_dof] = opening / 2
    arm.setPositions(q)
    world.addSkeleton(arm)
    for c in cubes:
        skel = _build_cube(c)
        world.addSkeleton(skel)
        h.cubes[c.name] = skel
        h.cube_bodies[c.name] = skel.getBodyNode(0)
        h.cube_sizes[c.name] = c.size
    h.world = world
    h.arm = arm
    return h


def yaw_of(rotation: np.ndarray) -> float:
    """Yaw of a cube's faces, folded into [-pi/4, pi/4): the direction of a body axis
    that lies along the table (not the one nearest the vertical: a cube that rolled
    over in a fall rests on another face, its x axis may stand up)."""
    up = int(np.argmax(np.abs(rotation[2, :])))
    k = 1 if up == 0 else 0
    return fold_yaw(math.atan2(rotation[1, k], rotation[0, k]))
