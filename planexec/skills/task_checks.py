"""Task checks: what is asked is possible, and the place is free, before the arm moves.

- CHECK_TASK: refuse an impossible task (an unknown cube, a point off the table, a
  stacking offset that would let the top cube fall).
- CHECK_EMPTY (rule V): the corner-finder finding nothing at the place is the
  success; plans turn the ``perception.not_found`` failure into ``{empty: true}``
  with an ``answer`` route.
"""

from __future__ import annotations

import logging
import math

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from planexec.errors import (
    CameraFault,
    FeatureNotFound,
    GuardViolation,
    TaskRejected,
    WindowReadError,
)
from planexec.geometry.table import TABLE_HALF
from planexec.hw.window import Window
from planexec.perception.corner.types import FeatureQuery, FindFailure
from planexec.perception.edges import (
    CubePlacement,
)
from planexec.perception.handmark import WINDOW, default_finder, window_at
from planexec.perception.predict import (
    HeadModel,
    image_of,
)
from planexec.skills.base import Skill, SkillArgs, SkillContext
from planexec.skills.locate import believed_cube
from planexec.skills.services import services
from planexec.units import INCH, Length
from planexec.world import TABLE, GuardSubject, ObjectState

log = logging.getLogger(__name__)

EMPTY_REASONS = frozenset({"uniform_window", "one_histogram_peak", "no_boundary"})
"""Corner-finder outcomes that mean nothing is in a window (CHECK_EMPTY); any other
outcome (a feature, a rejected fit, a line where a corner was asked) is an edge there."""
WINDOW_REREADS = 11
"""CHECK_EMPTY reads a window whose read was lost again, this many times: a lost read
saw nothing, neither an edge nor an empty place; eleven outlast ten lost in a row."""

# ------------------------------------------------------------------ CHECK_TASK


STAND_MARGIN = 0.05 * INCH
"""A top cube's centre must lie this far inside the bottom cube's top face to stand."""


class CheckTaskArgs(SkillArgs):
    object: str = Field(description="The cube to be moved.")
    onto: str = Field(TABLE, description="Table (placing) or the cube to stack on.")
    x: Length | None = Field(None, description=(
        "Placing: the table x for the cube's centre (a length, e.g. \"1.5 in\")."))
    y: Length | None = Field(None, description=(
        "Placing: the table y for the cube's centre (a length, e.g. \"1.5 in\")."))
    offset: tuple[Length, Length] = Field((0.0, 0.0), description=(
        "Stacking: as PLACE_ERROR's offset (corner offsets inward from the MVVF, SVVF) (two "
        "lengths, e.g. [\"0.1 in\", \"0.1 in\"])."))
    centred: bool = Field(False, description=(
        "Inserting: the object goes centred into onto's hole, so it must be smaller (offset is "
        "then ignored)."))


class CHECK_TASK(Skill[CheckTaskArgs, None]):
    """CHECK_TASK(object, onto=table, x, y | offset | centred): refuse an impossible task
    before the
    arm moves. The cubes must be in the world model and different; a table point must
    leave the cube on the table; a stacking offset must put the top cube's centre over
    the bottom cube's top face (else it would fall: rule II could never release it).
    Fails with ``rejected`` saying what is wrong. Only reads the world model."""

    name = "CHECK_TASK"
    idempotent = True
    failure_codes = (TaskRejected,)

    def command(self, args: CheckTaskArgs, ctx: SkillContext) -> None:
        world = ctx.need_world()
        for name in (args.object, args.onto):
            if name != TABLE and not world.has_object(name):
                known = ", ".join(sorted(world.state.objects)) or "none"
                raise TaskRejected(f"there is no object {name!r} (known: {known})",
                                   object=name)
        obj = world.object(args.object)
        if args.onto == TABLE:
            if args.x is None or args.y is None:
                raise TaskRejected("placing needs the table point x and y")
            reach = TABLE_HALF - obj.size / math.sqrt(2)
            if max(abs(args.x), abs(args.y)) > reach:
                raise TaskRejected(f"({args.x / INCH:.2f}, {args.y / INCH:.2f}) in would put "
                                   f"{args.object} off the table (|x|, |y| <= "
                                   f"{reach / INCH:.2f} in)", x=args.x, y=args.y)
            return
        if args.onto == args.object:
            raise TaskRejected(f"{args.object} cannot be stacked on itself")
        below = world.object(args.onto)
        offset = args.offset
        if args.centred:
            if obj.size >= below.size:
                raise TaskRejected(f"{args.object} ({obj.size / INCH:.2f} in) cannot go into "
                                   f"{args.onto} ({below.size / INCH:.2f} in)")
            offset = ((below.size - obj.size) / 2,) * 2
        for k, o in enumerate(offset, start=1):
            centre = o + obj.size / 2
            if not STAND_MARGIN <= centre <= below.size - STAND_MARGIN:
                raise TaskRejected(
                    f"offset {k} = {o / INCH:.3f} in puts {args.object}'s centre "
                    f"{centre / INCH:.3f} in from {args.onto}'s face: it stands only between "
                    f"{STAND_MARGIN / INCH:.2f} and {(below.size - STAND_MARGIN) / INCH:.2f} in",
                    offset=list(args.offset))


# ----------------------------------------------------------------- CHECK_EMPTY


class CheckEmptyArgs(SkillArgs):
    x: Length = Field(description=(
        "Table x of the place that must be empty (a length, e.g. \"1.5 in\")."))
    y: Length = Field(description=(
        "Table y of the place that must be empty (a length, e.g. \"1.5 in\")."))
    size: Length = Field(default=1.5 * INCH, gt=0.0, description=(
        "The cube to be placed (its footprint's half diagonal is kept clear) (a length, e.g. "
        "\"1.5 in\")."))
    margin: Length = Field(default=0.5 * INCH, ge=0.0, description=(
        "Free space beyond it (rule V's clearance margin) (a length, e.g. \"1.5 in\")."))
    ignore: str | None = Field(None, description=(
        "The cube about to be moved there: windows that see it are skipped (and rule V ignores "
        "it), so a cube can be placed near where it stands."))


class Emptiness(BaseModel):
    """CHECK_EMPTY's answer: plans give ``{empty: true}`` by an answer route."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    empty: bool
    windows: int = 0


class CHECK_EMPTY(Skill[CheckEmptyArgs, Emptiness]):
    """CHECK_EMPTY(x, y, size=1.5 in, margin=0.5 in, ignore) -> empty (rule V, 5.1.6).

    Centres the camera on the table point and runs the corner-finder over windows
    tiling the image of the vicinity (radius size / sqrt 2 + margin, at table
    height). The corner-finder finding nothing is the success: the command then
    fails with ``perception.not_found`` (reason ``nothing_found``), which the
    plan's ``answer`` route turns into ``{empty: true}``. Anything found -- an edge,
    a corner, a rejected boundary -- fails with ``guard`` (rule V) naming where.
    Idempotent: it only looks.
    """

    name = "CHECK_EMPTY"
    idempotent = True
    failure_codes = (FeatureNotFound, GuardViolation, WindowReadError, CameraFault)

    def guard_subject(self, args: CheckEmptyArgs, ctx: SkillContext) -> GuardSubject:
        return GuardSubject(object=args.ignore, position=(args.x, args.y))

    def command(self, args: CheckEmptyArgs, ctx: SkillContext) -> Emptiness:
        view = services(ctx).camera.center((args.x, args.y, 0.0))
        find = default_finder(ctx.record)
        radius = args.size / math.sqrt(2) + args.margin
        windows = vicinity_windows(view, args.x, args.y, radius, ctx.camera.frame_shape)
        world = ctx.need_world()
        if args.ignore is not None:
            moving = believed_cube(world.object(args.ignore))
            windows = [w for w in windows if not sees_cube(view, w, moving)]
        # rule V is about the place's clearance: a known cube that lies outside it but is
        # seen in a window (a cube behind the place, its top edges imaged onto the table
        # in front of it) is what that window shows, not something at the place
        outside = [believed_cube(o) for o in world.state.objects.values()
                   if o.name != args.ignore and _outside(o, args.x, args.y, radius)]
        windows = [w for w in windows if not any(sees_cube(view, w, c) for c in outside)]
        query = FeatureQuery(kind="line", search=-1)
        for w in windows:
            result = find(ctx.camera, w, query)
            for _ in range(WINDOW_REREADS):
                if result.failure is not FindFailure.WINDOW_READ:
                    break
                result = find(ctx.camera, w, query)
            if result.failure is FindFailure.WINDOW_READ:
                raise WindowReadError(
                    f"the window at ({w.x}, {w.y}) could not be read in "
                    f"{WINDOW_REREADS + 1} tries: the place is not known to be empty",
                    x=w.x, y=w.y)
            reason = result.failure.value if result.failure is not None else None
            if result.found or reason not in EMPTY_REASONS:
                at = view.back_project(w.x, w.y).intersect_z(0.0)
                ctx.record("measurement", what="check_empty", found=[w.x, w.y], reason=reason)
                facts: dict[str, object] = {"position": [args.x, args.y], "seen": [w.x, w.y],
                                            "seen_at": [float(at[0]), float(at[1])],
                                            "clearance": radius}
                for o in world.state.objects.values():
                    pose = o.best_pose()
                    if o.name != args.ignore and pose is not None and math.hypot(
                            pose.x - args.x, pose.y - args.y) < radius + o.size:
                        facts[f"objects.{o.name}.position"] = [pose.x, pose.y]
                raise GuardViolation(
                    f"the place ({args.x / INCH:.2f}, {args.y / INCH:.2f}) in is not empty: "
                    f"something is seen near ({at[0] / INCH:.2f}, {at[1] / INCH:.2f}) in",
                    rule="V", facts=facts)
        ctx.record("measurement", what="check_empty", found=None, windows=len(windows))
        raise FeatureNotFound(f"nothing found in {len(windows)} windows around the place",
                              reason="nothing_found", windows_read=len(windows))


def vicinity_windows(view: HeadModel, x: float, y: float, radius: float,
                     frame_shape: tuple[int, int]) -> list[Window]:
    """Regular windows tiling the image of the square of half side ``radius`` around
    the table point (x, y), at table height."""
    pts = [image_of(view, (x + sx * radius, y + sy * radius, 0.0))
           for sx in (-1, 1) for sy in (-1, 1)]
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    nx = max(1, math.ceil((max(xs) - min(xs)) / WINDOW))
    ny = max(1, math.ceil((max(ys) - min(ys)) / WINDOW))
    cx0 = (min(xs) + max(xs)) / 2 - (nx - 1) * WINDOW / 2
    cy0 = (min(ys) + max(ys)) / 2 - (ny - 1) * WINDOW / 2
    return [window_at(cx0 + i * WINDOW, cy0 + j * WINDOW, frame_shape=frame_shape)
            for j in range(ny) for i in range(nx)]


def _outside(obj: ObjectState, x: float, y: float, radius: float) -> bool:
    """Whether a known cube lies wholly outside the clearance ``radius`` of (x, y)."""
    pose = obj.best_pose()
    return pose is not None and math.hypot(pose.x - x, pose.y - y) >= radius + obj.size / \
        math.sqrt(2)


def sees_cube(view: HeadModel, window: Window, cube: CubePlacement,
              margin: float = 0.15 * INCH) -> bool:
    """Whether a ray through the window's centre or a corner passes through the cube
    (its box grown by ``margin``): that window shows the cube."""
    c, s = math.cos(cube.yaw), math.sin(cube.yaw)
    half = cube.size / 2 + margin
    heights = np.linspace(cube.bottom, cube.bottom + cube.size, 7)
    for xi, yi in ((window.x, window.y), (window.lside, window.fline),
                   (window.rside, window.fline), (window.lside, window.lline),
                   (window.rside, window.lline)):
        ray = view.back_project(xi, yi)  # type: ignore[attr-defined]
        for z in heights:
            p = ray.intersect_z(float(z))
            dx, dy = p[0] - cube.x, p[1] - cube.y
            if abs(c * dx + s * dy) <= half and abs(-s * dx + c * dy) <= half:
                return True
    return False


