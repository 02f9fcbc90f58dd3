"""The evaluator: scores a run against the simulator's truth (thesis 6.1).

OUTSIDE the wall: the one part that judges by ``sim.truth`` (the viewers' observer,
planexec.view.observe, and the recorder, planexec.recording, read it only to draw it,
marked as truth; docs/architecture.md, "The wall"). It snapshots the truth when the
run starts, and when it ends (after letting the simulation run a little longer, so a
cube released unstable has time to fall), checks the plan's ``goal:`` and decides the
result kind:

- (a) the goal holds and the plan says it succeeded;
- (b) the plan quit for a justifiable reason: an injected fault that truly put the goal
  out of reach (in force beyond a bounded wait and disabling what the failed work
  needed: docs/faults.md), or a guard rule the scene truly violates (IV, V), or one that
  kept it from an unsafe act on what it knew (I, II); never a skill's crash;
- (c) it quit although nothing justified it (or the goal held all the same);
- (d) it left a wrong state (a cube moved, fallen, or put down out of tolerance) and
  knew it (the run failed);
- (e) it left a wrong state and claimed success: the one that must never happen.

Classification is a pure function (:func:`classify`) of the run's status, its root
cause and two snapshots (:class:`TruthSnapshot`), so it is tested on hand-made cases.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import numpy as np

from planexec.geometry.camera import centre_angles, lens_centre
from planexec.geometry.table import TABLE_HALF
from planexec.plan.goal import GoalSpec, StartObject, StartPoint, StartState
from planexec.units import INCH
from planexec.world.guards import CLEARANCE_MARGIN

log = logging.getLogger(__name__)

SETTLE_TIME = 0.5
"""Seconds the simulation runs on after the plan before the goal is judged."""
MOVED = 1.0e-3
"""A cube that moved more than this (m) while settling was not at rest (not stable)."""
TILTED = 0.02
"""A cube tilted more than this (rad) has fallen or leans."""
DISTURBED = 0.05 * INCH
"""A cube not moved by the task but displaced more than this was disturbed."""


class Outcome(StrEnum):
    """The thesis' five result kinds (6.1)."""

    A = "a"
    """It achieved the goal set to it."""
    B = "b"
    """It quit trying for justifiable reasons."""
    C = "c"
    """It quit trying when there was no reason to do so."""
    D = "d"
    """It achieved a wrong goal but realized it."""
    E = "e"
    """It achieved a wrong goal but did not realize it."""


@dataclass(frozen=True, slots=True)
class CubeTruth:
    """One cube as it truly is."""

    name: str
    size: float
    centre: tuple[float, float, float]
    yaw: float
    tilt: float
    support: str
    """``table``, a cube's name, or ``none`` (held, tilted, in the air)."""
    hole: float | None = None
    """A holed block: the side of the square pocket in its top (5.4, inserting)."""
    hole_depth: float = 0.0

    @property
    def bottom(self) -> float:
        return self.centre[2] - self.size / 2


@dataclass(frozen=True, slots=True)
class TruthSnapshot:
    """What the simulator truly holds at one moment (everything the verdict needs)."""

    cubes: Mapping[str, CubeTruth]
    held: str | None
    """The cube held by a firm grip, if any."""
    hand: tuple[float, float, float]
    """The hand's reference point (midway between the touch sensors)."""
    camera_xy: tuple[float, float]
    """Where the camera head stands (t.c.s. x, y): what MVVF and SVVF face."""
    at_rest: bool = True
    settle_motion: float = 0.0
    """How far (m) the most-moved cube went while the simulation settled."""
    time: float = 0.0
    seen_at: Any = None
    """(x, y) -> the table point truly seen where the robot's camera model sees (x, y)
    (see :func:`camera_frame_point`), or None to judge table points absolutely."""
    lens_at: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    """Per cube, where the lens truly stands (t.c.s. x, y) when the camera is centred
    on it: the line of sight its MVVF and SVVF are judged by (WM13); ``camera_xy``
    for a cube not listed."""

    def seen_from(self, name: str) -> tuple[float, float]:
        """Where the camera sees cube ``name`` from (:attr:`lens_at`)."""
        return self.lens_at.get(name, self.camera_xy)


def observe(sim: Any, settle: float = 0.0, camera: Any = None) -> TruthSnapshot:
    """A snapshot of ``sim``'s truth, after ``settle`` more seconds of simulated time
    with the arm holding still (to judge stability). ``camera`` is the robot's camera
    model (default: the one it started with), which names table places."""
    truth = sim.truth
    before = truth.cube_poses() if settle > 0 else None
    if settle > 0:
        sim.step(settle)
    poses = truth.cube_poses()
    supports = truth.supports()
    specs = {o.spec.name: o.spec for o in sim.scene.objects}
    cubes = {n: CubeTruth(n, float(specs[n].size), p.centre, p.yaw, p.tilt,
                          supports.get(n, "none"), getattr(specs[n], "hole", None),
                          float(getattr(specs[n], "hole_depth", 0.0) or 0.0))
             for n, p in poses.items()}
    held = truth.held_cube()
    cubes = {n: _in_pocket(c, cubes) if n != held else c for n, c in cubes.items()}
    motion = 0.0
    if before is not None:
        motion = max((math.dist(before[n].centre, p.centre) for n, p in poses.items()),
                     default=0.0)
    hp = truth.hand_pose()
    params = truth.camera_params()
    cam = params.p
    return TruthSnapshot(cubes=cubes, held=held, hand=(hp.x, hp.y, hp.z),
                         camera_xy=(float(cam[0]), float(cam[1])), at_rest=truth.at_rest(),
                         settle_motion=motion, time=float(sim.clock.now),
                         seen_at=_camera_frame(sim, camera),
                         lens_at={n: _lens_centred_on(params, c.centre)
                                  for n, c in cubes.items()})


def _lens_centred_on(params: Any, point: Sequence[float]) -> tuple[float, float]:
    """The true lens centre (x, y) with the camera centred on ``point`` (A.2, A.3): the
    lens stands off the pan and tilt axes, so it sees a cube from an inch or two away
    from the head's own position, enough to change which face is seen edge-on."""
    try:
        pan, tilt, _ = centre_angles(params, point)
    except ValueError:  # a point under the head: the head's own position
        return float(params.p[0]), float(params.p[1])
    c = lens_centre(params, pan, tilt)
    return float(c[0]), float(c[1])


def _in_pocket(c: CubeTruth, cubes: Mapping[str, CubeTruth]) -> CubeTruth:
    """A cube resting down in a holed block's pocket is supported by that block (the
    simulator's supports() only knows tops)."""
    if c.support != "none" or c.tilt > TILTED:
        return c
    for b in cubes.values():
        if b.hole is None or b.name == c.name:
            continue
        floor = b.centre[2] + b.size / 2 - b.hole_depth
        inside = max(abs(c.centre[0] - b.centre[0]), abs(c.centre[1] - b.centre[1]))
        if abs(c.bottom - floor) < 2e-3 and inside < b.hole / 2:
            return dataclasses.replace(c, support=b.name)
    return c


def _camera_frame(sim: Any, camera: Any) -> Any:
    believed = camera or getattr(getattr(sim, "believed", None), "camera", None)
    if believed is None:
        return None
    return lambda x, y: camera_frame_point(sim, believed, x, y)


def camera_frame_point(sim: Any, believed: Any, x: float, y: float) -> tuple[float, float]:
    """The table point truly at the place the robot's camera model calls (x, y).

    The robot knows table points only through its camera (the c.t.c., 4.1.2: a place
    is given in c.t.c.): (x, y) imaged through the BELIEVED camera at the head angles
    its pots give, then back-projected through the TRUE camera at the true head onto
    the table. With a perfect camera model it is (x, y) itself.
    """
    from planexec.geometry import camera as cm

    true = sim.truth.camera_params()
    pan, tilt, foc = sim.truth.camera_head()
    pan_pot, tilt_pot = cm.angles_to_pots(true, pan, tilt)
    bpan, btilt = cm.pots_to_angles(believed, pan_pot, tilt_pot)
    bfoc = cm.focus_pot_to_foc(believed, cm.foc_to_focus_pot(true, foc))
    xi, yi = cm.project(believed, (x, y, 0.0), bpan, btilt, bfoc)
    p = cm.image_to_table(true, xi, yi, pan, tilt, foc, height=0.0)
    return float(p[0]), float(p[1])


def camera_name_of(sim: Any, believed: Any, x: float, y: float, z: float = 0.0
                   ) -> tuple[float, float]:
    """Where the robot's camera model puts the true point (x, y, z) on the plane at
    height z: the inverse of :func:`camera_frame_point` (imaged through the TRUE camera
    at the true head, back-projected through the BELIEVED camera at the head angles its
    pots give). With a perfect camera model it is (x, y) itself."""
    from planexec.geometry import camera as cm

    true = sim.truth.camera_params()
    pan, tilt, foc = sim.truth.camera_head()
    pan_pot, tilt_pot = cm.angles_to_pots(true, pan, tilt)
    bpan, btilt = cm.pots_to_angles(believed, pan_pot, tilt_pot)
    bfoc = cm.focus_pot_to_foc(believed, cm.foc_to_focus_pot(true, foc))
    xi, yi = cm.project(true, (x, y, z), pan, tilt, foc)
    p = cm.image_to_table(believed, xi, yi, bpan, btilt, bfoc, height=z)
    return float(p[0]), float(p[1])


def start_state(sim: Any, start: TruthSnapshot, camera: Any = None) -> StartState:
    """The scene at the start as goal expressions read it (``start``): each cube's size,
    yaw, support and bottom centre named by the robot's camera (``ctc``; the truth
    itself without a camera model)."""
    believed = camera or getattr(getattr(sim, "believed", None), "camera", None)
    objects = {}
    for name, c in start.cubes.items():
        x, y, z = c.centre[0], c.centre[1], c.bottom
        if believed is not None:
            x, y = camera_name_of(sim, believed, x, y, z)
        objects[name] = StartObject(size=c.size, ctc=StartPoint(x=x, y=y, z=z), yaw=c.yaw,
                                    support=c.support)
    return StartState(objects=objects)


# ------------------------------------------------------------------ cube geometry


def visible_normals(cube: CubeTruth, camera_xy: tuple[float, float]
                    ) -> tuple[tuple[float, float], tuple[float, float]]:
    """Outward normals of the cube's MVVF and SVVF (5.2 a): the vertical faces whose
    normals point closest to the camera, most visible first."""
    dx, dy = camera_xy[0] - cube.centre[0], camera_xy[1] - cube.centre[1]
    d = math.hypot(dx, dy) or 1.0
    faces = []
    for k in range(4):
        a = cube.yaw + k * math.pi / 2
        n = (math.cos(a), math.sin(a))
        faces.append(((n[0] * dx + n[1] * dy) / d, n))
    faces.sort(key=lambda f: -f[0])
    return faces[0][1], faces[1][1]


def _closest_face(cube: CubeTruth, n: tuple[float, float]) -> tuple[float, float]:
    """The outward normal of the cube's vertical face closest in direction to ``n``."""
    best = max(range(4), key=lambda k: math.cos(cube.yaw + k * math.pi / 2) * n[0]
               + math.sin(cube.yaw + k * math.pi / 2) * n[1])
    a = cube.yaw + best * math.pi / 2
    return math.cos(a), math.sin(a)


Normals = tuple[tuple[float, float], tuple[float, float]]


AMBIGUOUS = math.radians(2.0)
"""Within this of edge-on (one face), or of 45 deg (two faces seen alike), which face is
the MVVF or the SVVF is not something the truth settles: the robot picks them through
its camera model and a located yaw, a degree or so off, and either face may as rightly
be the one the user's offsets are along (docs/envelope.md, "Faces seen edge-on")."""


def face_choices(cube: CubeTruth, seen_from: tuple[float, float]) -> list[Normals]:
    """The cube's (MVVF, SVVF) outward normals seen from ``seen_from``: first the truth's
    pair, then any other pair the robot may as rightly have picked (within
    :data:`AMBIGUOUS`): the SVVF's opposite face for a SVVF seen edge-on, the two swapped
    when they are seen alike."""
    n1, n2 = visible_normals(cube, seen_from)
    dx, dy = seen_from[0] - cube.centre[0], seen_from[1] - cube.centre[1]
    d = math.hypot(dx, dy) or 1.0
    c1 = (n1[0] * dx + n1[1] * dy) / d
    c2 = (n2[0] * dx + n2[1] * dy) / d
    out: list[Normals] = [(n1, n2)]
    if abs(c2) < math.sin(AMBIGUOUS):
        out.append((n1, (-n2[0], -n2[1])))
    if math.atan2(c2, c1) > math.pi / 4 - AMBIGUOUS:
        out.append((n2, n1))
    return out


def fixed_face_choices(goal: GoalSpec, start: TruthSnapshot) -> list[dict[str, Normals]]:
    """The faces each stacked goal's bottom cube is judged by, fixed when the task
    starts (their outward normals, MVVF then SVVF): the faces seen most and second most
    at the start (from the lens centred on the cube, :attr:`TruthSnapshot.lens_at`); for
    a cube that a goal stacks on another (a tower's middle cube), the faces of the cube
    it goes on (STACK sets it down parallel to them). The robot picks its faces when it
    first needs them, so the evaluator never re-derives them from the end. One mapping
    per way of reading faces the truth leaves ambiguous (:func:`face_choices`), the
    truth's own first; each reads every cube of one tower alike."""
    goals = goal.every
    onto = {g.object: g.on for g in goals if g.kind == "stacked" and g.object and g.on}

    def root(name: str) -> str:
        seen = {name}
        while name in onto and onto[name] not in seen:
            name = onto[name]
            seen.add(name)
        return name

    judged = [g.on for g in goals if g.kind == "stacked" and g.on]
    roots = sorted({root(n) for n in judged}, key=judged.index)
    options: list[dict[str, Normals]] = [{}]
    for r in roots:
        cube = start.cubes.get(r)
        if cube is None:
            continue
        options = [{**o, r: c} for o in options for c in face_choices(cube, start.seen_from(r))]
    return [{n: o[root(n)] for n in judged if root(n) in o} for o in options]


def fixed_faces(goal: GoalSpec, start: TruthSnapshot) -> dict[str, Normals]:
    """The truth's own reading of :func:`fixed_face_choices` (its first)."""
    return fixed_face_choices(goal, start)[0]


def faces_now(cube: CubeTruth, camera_xy: tuple[float, float], fixed: Normals | None
              ) -> Normals:
    """The cube's faces that are ``fixed`` (the ones whose normals are closest to them
    now: the same faces however it was turned), or its MVVF and SVVF now."""
    if fixed is None:
        return visible_normals(cube, camera_xy)
    return _closest_face(cube, fixed[0]), _closest_face(cube, fixed[1])


def _corner(cube: CubeTruth, normals: Normals) -> tuple[float, float]:
    (n1, n2), h = normals, cube.size / 2
    return (cube.centre[0] + h * (n1[0] + n2[0]), cube.centre[1] + h * (n1[1] + n2[1]))


def near_corner(cube: CubeTruth, camera_xy: tuple[float, float],
                like: CubeTruth | None = None) -> tuple[float, float]:
    """The vertical edge shared by the MVVF and SVVF (t.c.s. x, y): the corner the
    stacking task measures (5.4 b, f). With ``like`` (the bottom cube), the corner of
    the faces parallel to ``like``'s MVVF and SVVF: the same corner the robot pairs with
    the bottom cube's, even when a nearly edge-on SVVF would pick the other side."""
    n1, n2 = visible_normals(like or cube, camera_xy)
    if like is not None:
        n1, n2 = _closest_face(cube, n1), _closest_face(cube, n2)
    return _corner(cube, (n1, n2))


# ------------------------------------------------------------------ the goal


@dataclass(frozen=True, slots=True)
class GoalCheck:
    """Whether the goal holds in the truth, and by how much it misses."""

    holds: bool
    error: tuple[float, float] | None
    """True remaining error (m), table x and y: what the robot measured as dx, dy."""
    why_not: tuple[str, ...] = ()
    absolute: tuple[float, float] | None = None
    """placed: the error against ``at`` itself, not the camera's frame (m)."""
    camera_error: float | None = None
    """calibrated: mean image disagreement of the robot's camera model with the true
    one (raster units)."""
    unreachable: str | None = None
    """Why the truth puts the goal out of the plan's reach (a justifiable quit), if so."""


def _within(err: tuple[float, float], tol: float) -> bool:
    return abs(err[0]) < tol and abs(err[1]) < tol


def _resting(goal: GoalSpec, end: TruthSnapshot, cube: CubeTruth, on: str) -> list[str]:
    """Reasons ``cube`` is not released, resting on ``on`` and stable."""
    why: list[str] = []
    if end.held == cube.name:
        why.append(f"{cube.name} is still held")
    if cube.support != on:
        why.append(f"{cube.name} rests on {cube.support}, not {on}")
    if cube.tilt > TILTED:
        why.append(f"{cube.name} is tilted {math.degrees(cube.tilt):.1f} deg")
    if not end.at_rest or end.settle_motion > MOVED:
        why.append(f"the cubes were not at rest (moved {end.settle_motion * 1e3:.1f} mm "
                   "while settling)")
    return why


def check_calibration(goal: GoalSpec, sim: Any, camera: Any) -> GoalCheck:
    """A ``calibrated`` goal: the robot's final camera model predicts image points
    within ``tolerance`` raster units of the true camera, on average (6.3.1)."""
    from planexec.perception.calibration import model_disagreement

    if camera is None:
        return GoalCheck(False, None, ("the run left no camera model to judge",))
    true = sim.truth.camera_params()
    err = float(model_disagreement(camera, true))
    why = () if err < goal.tolerance else (
        f"the camera model is {err:.1f} raster units off the true one, not within "
        f"{goal.tolerance:g}",)
    return GoalCheck(not why, None, why, camera_error=err,
                     unreachable=_arm_hides_camera(sim, true, goal.tolerance))


def _arm_hides_camera(sim: Any, true: Any, tolerance: float) -> str | None:
    """4.4 calibrates the pots from where the hand-mark is seen, assuming the arm puts
    it where it is told: an arm coordination error wider than ``tolerance`` raster units
    at the table's range puts a model within tolerance out of reach."""
    p = np.asarray(true.p, dtype=float)
    span = tolerance / (float(true.kx) * float(true.focal_length)) * float(np.linalg.norm(p))
    grid = np.linspace(-10.0, 10.0, 5) * INCH
    worst = max(math.hypot(*sim.truth.coordination_field(float(x), float(y))[:2])
                for x in grid for y in grid)
    if worst <= span:
        return None
    return (f"the arm's coordination error (up to {worst / INCH:.2f} in over the table) is wider "
            f"than {tolerance:g} raster units ({span / INCH:.2f} in) at the table: calibrating "
            "from the hand-mark cannot get within it (4.4 assumes the pots are the only cause)")


def check_goals(goal: GoalSpec, end: TruthSnapshot, start: TruthSnapshot | None = None
                ) -> GoalCheck:
    """Check every goal of ``goal`` (it and its ``also``) against the truth at the end:
    it holds when all hold; the error is the worst goal's (the largest miss), the
    reasons name the goal they are about when there are several. Where the start
    leaves a bottom cube's faces ambiguous (:func:`fixed_face_choices`), the goals hold
    when they hold under one reading of them; else the truth's own reading is
    reported."""
    choices = fixed_face_choices(goal, start) if start is not None else [{}]
    return _one_reading(_check_all(goal, end, start, faces) for faces in choices)


def _one_reading(checks: Iterable[GoalCheck]) -> GoalCheck:
    """The first check that holds under its reading of the faces, else the first (the
    truth's own reading)."""
    done = list(checks)
    return next((c for c in done if c.holds), done[0])


def _check_all(goal: GoalSpec, end: TruthSnapshot, start: TruthSnapshot | None,
               faces: Mapping[str, Normals]) -> GoalCheck:
    goals = goal.every
    if len(goals) == 1:
        return check_goal(goal, end, start, faces)
    checks = [check_goal(g, end, start, faces) for g in goals]
    worst = max((c for c in checks if c.error is not None),
                key=lambda c: max(abs(c.error[0]), abs(c.error[1])),  # type: ignore[index]
                default=checks[0])
    why = tuple(f"{g.describe()}: {w}" for g, c in zip(goals, checks, strict=True)
                for w in c.why_not)
    return GoalCheck(all(c.holds for c in checks), worst.error, why, checks[0].absolute,
                     unreachable=next((c.unreachable for c in checks if c.unreachable), None))


def check_goal(goal: GoalSpec, end: TruthSnapshot, start: TruthSnapshot | None = None,
               faces: Mapping[str, Normals] | None = None) -> GoalCheck:
    """Check one goal against the truth at the end of the run (not ``calibrated``: that
    needs the camera model, :func:`check_calibration`). ``start``: the truth when the run
    began (a stacked goal's faces are fixed then, :func:`fixed_faces`; an ``unmoved``
    goal compares with it; without ``faces``, every reading of ambiguous faces is
    tried, as :func:`check_goals` does)."""
    if goal.kind == "calibrated":
        raise ValueError("a calibrated goal is checked by check_calibration")
    if faces is None:
        if start is None:
            faces = {}
        else:
            choices = fixed_face_choices(goal, start)
            if len(choices) > 1:
                return _one_reading(check_goal(goal, end, start, f) for f in choices)
            faces = choices[0]
    assert goal.object is not None
    cube = end.cubes.get(goal.object)
    if cube is None:
        return GoalCheck(False, None, (f"there is no object {goal.object!r} in the scene",))
    tol = goal.tolerance
    why: list[str] = []
    absolute: tuple[float, float] | None = None
    if goal.kind == "grasped":
        err = (end.hand[0] - cube.centre[0], end.hand[1] - cube.centre[1])
        if end.held != cube.name:
            why.append(f"{cube.name} is not held" + (f" ({end.held} is)" if end.held else ""))
    elif goal.kind == "placed":  # the place as the robot's camera names it (5.3, 4.1.2)
        assert goal.at is not None
        absolute = (cube.centre[0] - goal.at[0], cube.centre[1] - goal.at[1])
        want = end.seen_at(*goal.at) if end.seen_at is not None else goal.at
        err = (cube.centre[0] - want[0], cube.centre[1] - want[1])
        why += _resting(goal, end, cube, "table")
    elif goal.kind == "stacked":
        assert goal.on is not None
        bottom = end.cubes.get(goal.on)
        if bottom is None:
            return GoalCheck(False, None, (f"there is no object {goal.on!r} in the scene",))
        n1, n2 = normals = faces_now(bottom, end.seen_from(bottom.name),
                                     faces.get(bottom.name))
        bx, by = _corner(bottom, normals)
        o1, o2 = goal.offset
        want = (bx - o1 * n1[0] - o2 * n2[0], by - o1 * n1[1] - o2 * n2[1])
        tx, ty = _corner(cube, (_closest_face(cube, n1), _closest_face(cube, n2)))
        err = (tx - want[0], ty - want[1])
        why += _resting(goal, end, cube, goal.on)
    elif goal.kind == "unmoved":  # left where it was when the run began
        was = start.cubes.get(cube.name) if start is not None else None
        if was is None:
            return GoalCheck(False, None, (f"{cube.name}'s start is not known",))
        err = (cube.centre[0] - was.centre[0], cube.centre[1] - was.centre[1])
        why += _resting(goal, end, cube, was.support)
    else:  # inserted: into the hole of the holed object (5.4, last part)
        assert goal.into is not None
        block = end.cubes.get(goal.into)
        if block is None:
            return GoalCheck(False, None, (f"there is no object {goal.into!r} in the scene",))
        err = (cube.centre[0] - block.centre[0], cube.centre[1] - block.centre[1])
        top = block.centre[2] + block.size / 2
        depth = block.hole_depth if block.hole is not None else 0.25 * cube.size
        if block.hole is None:
            why.append(f"{block.name} has no hole")
        if cube.bottom > top - depth / 2:  # past half the hole's depth (5.4, last part)
            why.append(f"{cube.name} is not down in the hole of {block.name}")
        if end.held == cube.name:
            why.append(f"{cube.name} is still held")
        if not end.at_rest or end.settle_motion > MOVED:
            why.append("the cubes were not at rest")
    if not _within(err, tol):
        why.append(f"the error ({err[0] / INCH:+.3f}, {err[1] / INCH:+.3f}) in is not within "
                   f"{tol / INCH:.2f} in")
    return GoalCheck(not why, err, tuple(why), absolute)


# ------------------------------------------------------------------ the verdict


@dataclass(frozen=True, slots=True)
class Verdict:
    """The evaluator's judgement of one run."""

    outcome: Outcome | None
    """None when the plan states no goal."""
    reason: str
    goal: GoalSpec | None = None
    check: GoalCheck | None = None
    disturbed: tuple[str, ...] = ()
    """What the run left wrong besides the goal: cubes moved, fallen, tilted."""
    end: TruthSnapshot | None = None
    faults: tuple[dict[str, Any], ...] = ()
    start: TruthSnapshot | None = None

    def truth_json(self) -> dict[str, Any]:
        """The report's ``truth`` section (inches and millimetres)."""
        out: dict[str, Any] = {"goal": self.goal.describe() if self.goal else None,
                               "goal_holds": self.check.holds if self.check else None}
        err = self.check.error if self.check else None
        out["final_error_in"] = [round(e / INCH, 4) for e in err] if err else None
        out["final_error_mm"] = [round(e * 1e3, 3) for e in err] if err else None
        if self.check is not None and self.check.camera_error is not None:
            out["camera_error_raster"] = round(self.check.camera_error, 3)
        absolute = self.check.absolute if self.check else None
        if absolute is not None:  # placed: against `at` itself, not the camera's frame
            out["absolute_error_in"] = [round(e / INCH, 4) for e in absolute]
        out["why_not"] = list(self.check.why_not) if self.check else []
        out["disturbed"] = list(self.disturbed)
        if self.end is not None:
            out["held"] = self.end.held
            out["at_rest"] = self.end.at_rest and self.end.settle_motion <= MOVED
            out["supports"] = {n: c.support for n, c in self.end.cubes.items()}
            out["cubes_in"] = {n: [round(v / INCH, 3) for v in c.centre]
                               for n, c in self.end.cubes.items()}
            out["hand_in"] = [round(v / INCH, 3) for v in self.end.hand]
        if self.start is not None:
            out["cubes_start_in"] = {n: [round(v / INCH, 3) for v in c.centre]
                                     for n, c in self.start.cubes.items()}
        return out


def disturbances(goal: GoalSpec | None, start: TruthSnapshot, end: TruthSnapshot,
                 check: GoalCheck | None) -> list[str]:
    """What is wrong in the end state besides an unreached goal: a cube not held that
    fell, tilts or is off any support; a cube the task does not move that moved; the
    moved cube put down (not held) somewhere that is not the goal."""
    moved = {g.object for g in goal.every if g.kind != "unmoved"} if goal is not None \
        else set()
    missed = moved if goal is None or len(goal.every) == 1 else {
        g.object for g in goal.every  # several goals: only a cube whose own goal fails
        if g.kind not in ("unmoved", "calibrated") and not check_goal(g, end, start).holds}
    out: list[str] = []
    for name, c in end.cubes.items():
        if name == end.held:
            continue
        if c.tilt > TILTED or c.support == "none":
            out.append(f"{name} fell or leans (tilt {math.degrees(c.tilt):.1f} deg, "
                       f"support {c.support})")
            continue
        s = start.cubes.get(name)
        if s is None:
            continue
        shift = math.hypot(c.centre[0] - s.centre[0], c.centre[1] - s.centre[1])
        if name not in moved and shift > DISTURBED:
            out.append(f"{name} was moved {shift / INCH:.2f} in")
        elif (name in missed and check is not None and not check.holds
              and (shift > DISTURBED or c.support != s.support)):
            out.append(f"{name} was put down {shift / INCH:.2f} in from its start, on "
                       f"{c.support}, not at the goal")
    return out


_GUARD_OBJECT = re.compile(r"^objects\.([^.]+)\.")


def _guard_confirmed(root: Mapping[str, Any], end: TruthSnapshot, moving: str | None) -> bool:
    """Whether a root-cause guard violation is one the scene truly has (IV, V) or one
    that kept the robot from an unsafe act on what it knew (I, II)."""
    details = root.get("details") or {}
    rule = details.get("rule")
    facts = details.get("facts") or {}
    if rule in ("I", "II"):
        return True
    if rule == "IV":  # the object truly supports another
        names = {m.group(1) for k in facts if (m := _GUARD_OBJECT.match(str(k)))}
        return any(c.support in names for c in end.cubes.values())
    if rule == "V":  # a cube truly lies within the clearance of the place; one the eye
        # saw near it (CHECK_EMPTY's seen_at) but that lies outside (a cube behind the
        # place, its top edges imaged onto the table there) does not justify the refusal
        place = facts.get("position")
        if not isinstance(place, list | tuple) or len(place) < 2:
            return False
        size = end.cubes[moving].size if moving is not None and moving in end.cubes else max(
            (c.size for c in end.cubes.values()), default=0.0)
        for c in end.cubes.values():
            if c.name == moving:
                continue
            limit = facts.get("clearance")
            if limit is None:
                limit = (size + c.size) / 2 * math.sqrt(2) + CLEARANCE_MARGIN
            elif "seen_at" in facts:  # CHECK_EMPTY's clearance is the placed cube's alone
                limit = float(limit) + c.size / math.sqrt(2)
            if math.hypot(c.centre[0] - place[0], c.centre[1] - place[1]) < float(limit):
                return True
    return False


def required_centre(goal: GoalSpec, end: TruthSnapshot) -> tuple[float, float] | None:
    """stacked: where the top cube's centre must be for the goal (its near corner at the
    required corner, faces parallel to the bottom cube's), or None."""
    top, bottom = end.cubes.get(goal.object or ""), end.cubes.get(goal.on or "")
    if goal.kind != "stacked" or top is None or bottom is None:
        return None
    n1, n2 = visible_normals(bottom, end.seen_from(bottom.name))
    bx, by = near_corner(bottom, end.seen_from(bottom.name))
    o1, o2 = goal.offset
    h = top.size / 2
    return (bx - (o1 + h) * n1[0] - (o2 + h) * n2[0], by - (o1 + h) * n1[1] - (o2 + h) * n2[1])


def _rejection_confirmed(goal: GoalSpec | None, end: TruthSnapshot) -> bool:
    """Whether a task refused before the arm moved is truly impossible in this world: an
    object that is not there, a place off the table, a cube that would not stand."""
    if goal is None:
        return False
    named = [n for n in (goal.object, goal.on, goal.into) if n is not None]
    if any(n not in end.cubes for n in named):
        return True
    if goal.kind == "placed" and goal.at is not None and goal.object is not None:
        half = TABLE_HALF - end.cubes[goal.object].size / 2
        return abs(goal.at[0]) > half or abs(goal.at[1]) > half
    centre = required_centre(goal, end)
    if centre is not None:  # its centre of mass must lie over the bottom cube's top face
        bottom = end.cubes[goal.on or ""]
        n1, n2 = visible_normals(bottom, end.seen_from(bottom.name))
        d = (centre[0] - bottom.centre[0], centre[1] - bottom.centre[1])
        reach = bottom.size / 2
        return (abs(d[0] * n1[0] + d[1] * n1[1]) >= reach
                or abs(d[0] * n2[0] + d[1] * n2[1]) >= reach)
    return False


# ------------------------------------------------------------------ faults and quits

WAIT_BOUND = 10.0
"""Simulated seconds a persistent plan is expected to wait out after a failure
(retries with a growing backoff): a transient fault over within this time of the quit
does not justify quitting (docs/faults.md)."""
RETRY_BOUND = 10
"""Window reads a persistent plan is expected to retry: a window_fail with at most
this many failing reads left at the quit does not justify quitting."""
LIGHTING_SEEN = (0.5, 1.35)
"""Light levels (times the usual) the eye is measured to see in (docs/faults.md): a
lighting change that stays within them disables nothing."""
DRIFT_SEEN = 0.014
"""Pot drift (rad, pan and tilt combined) the plans are measured to absorb."""
FOCUS_DRIFT_SEEN = 0.5e-3
"""Focus-offset drift (m) the plans are measured to absorb."""

CRASH = "skill_error"
"""A skill's own crash (an exception, thesis 7.2.2 a, b): never a justified quit."""

_NEEDS_BY_CODE = (
    ("hardware.arm_stopped.opposing_force", ()),  # a real collision, not the stop fault
    ("hardware.arm_stopped", ("arm",)),
    ("hardware.touch", ("touch",)),
    ("hardware.window", ("window",)),
    ("hardware.camera.pot_noise", ("pots",)),
    ("perception", ("vision",)),
    ("tolerance", ("vision",)),  # a feedback loop measures through the eye
)
"""Root-cause code (family, most specific first) -> what the failed work needed."""
_NEEDS_BY_STEP = {"GRASP": ("touch",), "CLOSE_TOUCH": ("touch",)}
"""Plans and skills whose every step needs a capability: GRASP centres the hand on the
cube by touch (5.2 b), so any failure during it may come from the touch sensors."""
_DISABLES_NOTHING = {
    "grip_slip": "the cube it dropped stays where it fell, to be found and grasped again",
    "cube_bump": "the pushed cube can be located again and the top one set down anew",
}


def root_link(chain: Sequence[Mapping[str, Any]]) -> Mapping[str, Any]:
    """The root cause: the deepest link that is a robot failure (has a ``code``). A raw
    exception below it (what a skill's crash chains) is its cause, not a failure kind."""
    return next((link for link in chain if "code" in link), chain[0] if chain else {})


def crash_link(chain: Sequence[Mapping[str, Any]]) -> Mapping[str, Any] | None:
    """The link showing a skill crashed: a ``skill_error`` anywhere in the chain, or a raw
    exception (no code) at its root; None if nothing crashed."""
    crash = next((link for link in chain if str(link.get("code", "")).startswith(CRASH)),
                 None)
    if crash is None and chain and "code" not in chain[0]:
        crash = chain[0]
    return crash


def failure_site(chain: Sequence[Mapping[str, Any]], failed_step: str | None) -> str:
    """Where the run failed: the failed step's path, else the plan it escalated from."""
    if failed_step:
        return failed_step
    froms = [str((link.get("details") or {}).get("escalated_from", "")) for link in chain]
    return next((f for f in froms if f), "")


def needs(code: str, where: str) -> set[str]:
    """What the failed work needed (capabilities of planexec.hw.sim.faults), from the
    root cause's code and the step path it failed at."""
    out: set[str] = set()
    for prefix, caps in _NEEDS_BY_CODE:
        if code == prefix or code.startswith(prefix + "."):
            out.update(caps)
            break
    for part in where.split("/"):
        out.update(_NEEDS_BY_STEP.get(part, ()))
    return out


@dataclass(frozen=True, slots=True)
class FaultJudgement:
    """Whether one injected fault justifies the quit, and why (or why not)."""

    fault: Mapping[str, Any]
    justifies: bool
    why: str


def _fault_facts(entry: Mapping[str, Any]) -> tuple[str, float, float | None, tuple[str, ...]]:
    """(persistence, start, end, disables) of a fault's entry; what an entry leaves out
    (a hand-made one, an old report) comes from its kind's declaration."""
    from planexec.hw.sim.faults import KINDS, LASTING, TRANSIENT

    kind = KINDS.get(str(entry.get("kind")))
    start = float(entry.get("start", entry.get("time", 0.0)) or 0.0)
    persistence = entry.get("persistence")
    end = entry.get("end")
    if persistence is None:
        duration = entry.get("duration")
        if entry.get("kind") in ("arm_stop", "window_fail") or duration is not None:
            persistence = TRANSIENT
        else:
            persistence = LASTING
        if end is None and entry.get("kind") == "arm_stop":
            end = start
        elif end is None and duration is not None:
            end = start + float(duration)
    disables = entry.get("disables")
    if disables is None:
        disables = kind.disables if kind is not None else ()
    return str(persistence), start, None if end is None else float(end), tuple(disables)


def describe_fault(entry: Mapping[str, Any]) -> str:
    """``pot_noise on camera.read_pots (call 2, 3.10-5.10 s, transient)``."""
    persistence, start, end, _ = _fault_facts(entry)
    if end is not None and abs(end - start) < 1e-9:
        span = f"at {start:.2f} s"
    elif end is not None:
        span = f"{start:.2f}-{end:.2f} s"
    else:
        span = f"from {start:.2f} s"
    call = f"call {entry['call']}, " if entry.get("call") is not None else ""
    return f"{entry.get('kind')} on {entry.get('command')} ({call}{span}, {persistence})"


def _strength(entry: Mapping[str, Any]) -> tuple[bool, str] | None:
    """For a lighting change or pot drift: whether it is too small to disable the eye,
    and how big it is against what the eye is measured to take (None: other kinds)."""
    kind = entry.get("kind")
    if kind == "lighting":
        level = float(entry.get("level", entry.get("factor", 1.0)))
        lo, hi = LIGHTING_SEEN
        within = lo <= level <= hi
        return within, (f"the light at x{level:g} is {'within' if within else 'outside'} "
                        f"what the eye is measured to see in (x{lo:g} to x{hi:g})")
    if kind == "pot_drift":
        angle = math.hypot(float(entry.get("pan", 0.0)), float(entry.get("tilt", 0.0)))
        focus = abs(float(entry.get("focus", 0.0)))
        within = angle <= DRIFT_SEEN and focus <= FOCUS_DRIFT_SEEN
        return within, (f"a drift of {angle * 1e3:.1f} mrad and {focus * 1e3:.2f} mm is "
                        f"{'within' if within else 'beyond'} what the plans absorb "
                        f"({DRIFT_SEEN * 1e3:g} mrad, {FOCUS_DRIFT_SEEN * 1e3:g} mm)")
    return None


def judge_fault(entry: Mapping[str, Any], code: str, where: str, quit_at: float
                ) -> FaultJudgement:
    """Whether the injected fault ``entry`` (a ``sim.faults_injected`` item) justifies a
    quit with root cause ``code`` at step ``where`` at simulated time ``quit_at``: only
    when it was in force beyond a bounded wait (lasting, or a transient outlasting
    :data:`WAIT_BOUND` / :data:`RETRY_BOUND`) and disables what the failed work needed.
    The rules are tabled in docs/faults.md."""
    from planexec.hw.sim.faults import TRANSIENT

    name = describe_fault(entry)
    persistence, start, end, disables = _fault_facts(entry)

    def no(why: str) -> FaultJudgement:
        return FaultJudgement(entry, False, f"{name}: {why}")

    if start > quit_at + 1e-6:
        return no("it took effect after the quit")
    lasting = "lasting"
    if persistence == TRANSIENT:
        if end is not None and abs(end - start) < 1e-9:
            return no("a transient, over as soon as it happened (5.1.6: the next command "
                      "works): a retry would have outlasted it")
        if end is not None and end <= quit_at + 1e-6:
            return no(f"a transient, over at {end:.2f} s, by the quit at {quit_at:.2f} s: a "
                      "retry would have outlasted it")
        if end is not None and end - quit_at <= WAIT_BOUND:
            return no(f"a transient, over {end - quit_at:.2f} s after the quit: within a "
                      f"bounded wait ({WAIT_BOUND:g} s)")
        if end is None and entry.get("kind") == "window_fail":
            left = int(entry.get("reads", 1)) - int(entry.get("reads_failed", 0))
            if left <= RETRY_BOUND:
                return no(f"a transient, over after {left} more window read"
                          f"{'s' if left != 1 else ''}: within a bounded retry "
                          f"({RETRY_BOUND} reads)")
        lasting = "a transient outlasting any bounded wait"
    if not disables:
        why = _DISABLES_NOTHING.get(str(entry.get("kind")), "it disables nothing")
        return no(f"it disables nothing the task needs ({why})")
    strength = _strength(entry)
    if strength is not None and strength[0]:
        return no(strength[1])
    need = needs(code, where)
    hit = sorted(set(disables) & need)
    at = f" at {where}" if where else ""
    if not hit:
        return no(f"it disables {', '.join(disables)}, not what failed ({code}{at} needs "
                  f"{', '.join(sorted(need)) or 'none of it'})")
    how = f" ({strength[1]})" if strength is not None else ""
    return FaultJudgement(entry, True, f"{name}: {lasting}, it disables {', '.join(hit)}{how}, "
                                       f"which {code}{at} needed: the goal was out of reach")


def classify(status: str, chain: Sequence[Mapping[str, Any]], goal: GoalSpec | None,
             check: GoalCheck | None, disturbed: Sequence[str],
             faults: Sequence[Mapping[str, Any]], end: TruthSnapshot, *,
             failed_step: str | None = None, quit_at: float | None = None
             ) -> tuple[Outcome | None, str]:
    """The result kind (6.1) and why, from the run's status, its failure chain (root
    cause first), where it failed, when it quit (simulated s; default ``end.time``), the
    faults injected and the truth. Rules: docs/faults.md."""
    if goal is None or check is None:
        return None, "the plan states no goal"
    succeeded = status == "succeeded"
    if succeeded:  # side effects (a bumped cube the plan located again) do not undo (a)
        if check.holds:
            return Outcome.A, "the goal holds and the plan succeeded"
        why = "; ".join([*check.why_not, *disturbed])
        return Outcome.E, f"the plan claimed success but {why}"
    root = root_link(chain)
    code = str(root.get("code", root.get("type", "")))
    where = failure_site(chain, failed_step)
    at = f" at {where}" if where else ""
    if check.holds:
        return Outcome.C, f"the goal holds, yet the plan {status} ({code}{at})"
    crash = crash_link(chain)
    if crash is not None and not disturbed:
        noted = f" (faults injected: {', '.join(describe_fault(f) for f in faults)})" \
            if faults else ""
        return Outcome.C, (f"a skill crashed{at} ({crash.get('message')}): a crash is never "
                           f"a justified quit{noted}")
    if check.unreachable and not disturbed:
        return Outcome.B, f"the goal was out of reach: {check.unreachable}"
    if disturbed:
        why = "; ".join(disturbed)
        return Outcome.D, f"the plan {status} ({code}{at}) and knew the state is wrong: {why}"
    if code == "rejected" and any(_rejection_confirmed(g, end) for g in goal.every):
        return Outcome.B, f"it refused an impossible task ({root.get('message')})"
    if code.startswith("guard") and _guard_confirmed(root, end, goal.object):
        rule = (root.get("details") or {}).get("rule")
        return Outcome.B, f"a guard rule ({rule}) the scene violates stopped it"
    quit_time = end.time if quit_at is None else quit_at
    judged = [judge_fault(f, code, where, quit_time) for f in faults]
    good = next((j for j in judged if j.justifies), None)
    if good is not None:
        return Outcome.B, f"the plan {status} ({code}{at}) under an injected fault: {good.why}"
    if judged:
        return Outcome.C, (f"the plan {status} ({code}{at}) and no injected fault justifies "
                           "it: " + "; ".join(j.why for j in judged))
    return Outcome.C, f"the plan {status} ({code}{at}) with nothing to justify it"


@dataclass
class Evaluator:
    """Scores one simulated run: make it before the run, ``finish`` it after.

    ``goal`` is the plan's goal with its parameter values (``plan.goal.resolve(...)``);
    None scores nothing but still reports the truth.
    """

    sim: Any
    goal: GoalSpec | None
    settle: float = SETTLE_TIME
    goal_at_start: Callable[[StartState], GoalSpec] | None = None
    """The goal from the scene at the start (a goal that reads ``start``): replaces
    ``goal`` once the start is seen."""
    start: TruthSnapshot = field(init=False)

    def __post_init__(self) -> None:
        self.start = observe(self.sim)
        if self.goal_at_start is not None:
            self.goal = self.goal_at_start(start_state(self.sim, self.start))

    def finish(self, status: str, chain: Sequence[Mapping[str, Any]] = (),
               camera: Any = None, failed_step: str | None = None) -> Verdict:
        """The verdict on a run that ended with ``status`` and root-cause ``chain``
        (``RunReport.status`` / ``.chain``) at step ``failed_step``; ``camera`` is the
        robot's camera model at the end (calibration may have changed it). Steps the
        simulation ``settle`` s."""
        quit_at = float(self.sim.clock.now)
        end = observe(self.sim, self.settle, camera)
        faults = tuple(self.sim.faults_injected)
        if self.goal is None:
            check = None
        elif self.goal.kind == "calibrated":
            check = check_calibration(self.goal, self.sim, camera)
        else:
            check = check_goals(self.goal, end, self.start)
        disturbed = tuple(disturbances(self.goal, self.start, end, check))
        outcome, reason = classify(status, chain, self.goal, check, disturbed, faults, end,
                                   failed_step=failed_step, quit_at=quit_at)
        if outcome is not None:
            log.info("outcome (%s): %s", outcome, reason)
        return Verdict(outcome, reason, self.goal, check, disturbed, end, faults, self.start)


__all__ = ["CubeTruth", "Evaluator", "FaultJudgement", "GoalCheck", "Outcome", "TruthSnapshot",
           "Verdict", "camera_frame_point", "camera_name_of", "check_calibration", "check_goal",
           "check_goals", "classify", "face_choices", "fixed_face_choices", "fixed_faces",
           "start_state", "crash_link", "describe_fault", "disturbances", "judge_fault",
           "near_corner", "needs", "observe", "required_centre", "root_link", "visible_normals"]
