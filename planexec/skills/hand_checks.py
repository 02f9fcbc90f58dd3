"""Hand checks (thesis 5.4, rule II): whether the held cube, just put down, may be let go,
read from the arm alone.

- STANDS: the hand's pose puts the held cube's centre inside the bottom cube's top face.
- LOWERED (inserting): the hand went down far enough that the cube is in the hole.
- HELD_ERROR: where the hand-mark puts the held cube against where the stack wants it,
  when no corner of it was found (a coarse correction of a gross carry).
"""

from __future__ import annotations

import logging

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from planexec.errors import (
    SkillError,
    ToleranceNotReached,
)
from planexec.geometry.frames import HandPose
from planexec.geometry.table import fold_yaw
from planexec.perception.edges import (
    CubePlacement,
    corner_towards,
    held_cube,
)
from planexec.perception.predict import (
    image_of,
)
from planexec.skills.base import Skill, SkillArgs, SkillContext
from planexec.skills.grasp_geometry import grasp_offset
from planexec.skills.locate import believed_cube, support_height, to_table_frame
from planexec.skills.placement import PLACE_ERROR, PlaceError, error_of, near_faces
from planexec.skills.services import services
from planexec.units import INCH, Length
from planexec.world import TABLE, ObjectState, Pose, WorldModel

log = logging.getLogger(__name__)


def held_centre(ctx: SkillContext, obj: ObjectState, pose: HandPose, height: float,
                correction: tuple[float, float]) -> tuple[CubePlacement, np.ndarray]:
    """The held cube where the arm model's hand pose and WM4 put it, its centre at
    ``height``, and the table point (x, y, z) where that centre's image, moved by
    ``correction`` (the hand-mark's image error, 5.1.3), looks back onto the plane of its
    height: the hand tells where the cube is without a corner of it."""
    along = obj.in_hand.along_y if obj.in_hand is not None else 0.0
    cube = held_cube(pose, obj.size, height - obj.size / 2, along)
    view = services(ctx).camera.state
    xi, yi = image_of(view, (cube.x, cube.y, height))
    ray = view.back_project(xi + correction[0], yi + correction[1])
    return cube, to_table_frame(ctx, view, ray.intersect_z(height), height)


# ------------------------------------------------------------------------ STANDS


class StandsArgs(SkillArgs):
    object: str = Field(description="The held cube, put down on onto (PUTDOWN: WM10).")
    onto: str = Field(description="The cube the held cube was put down on.")
    margin: Length = Field(default=0.3 * INCH, gt=0.0, description=(
        "Its centre must lie this far inside onto's top face (a length, e.g. \"1.5 in\")."))


class StandsResult(BaseModel):
    """Where the hand puts the held cube's centre in ``onto``'s face frame (metres)."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    along_1: float
    along_2: float
    inside: float
    """The smaller distance of the centre from the top face's edges."""
    x: float
    """The c.t.c. of the held cube's centre so found."""
    y: float
    z: float


class STANDS(Skill[StandsArgs, StandsResult]):
    """STANDS(object, onto, margin=0.3 in) -> along_1, along_2, inside: rule II's
    stability without a corner measurement. When the feedback loop on a stack cannot
    measure the held cube's corner (not found, or measurements that jump about), the
    hand still tells where the cube is: the arm model's hand pose, WM4 and the square's
    image correction (WM2, the hand-mark found over the bottom cube, 5.1.5 b) put its
    centre on the bottom cube's top face to the grasp's and the arm's remaining error
    (~0.1 in). A centre ``margin`` inside the face stands (it cannot fall), so WM11 :=
    stable and the cube may be released; whether it is where the goal wants it is for
    the check after the release (STACK_ERROR, with RESTACK). Fails ``tolerance`` when
    the centre is not that far inside. Idempotent: it only reads the arm."""

    name = "STANDS"
    idempotent = True
    failure_codes = (ToleranceNotReached,)

    def command(self, args: StandsArgs, ctx: SkillContext) -> StandsResult:
        world = ctx.need_world()
        obj, below = world.object(args.object), world.object(args.onto)
        if world.held != args.object or obj.support != args.onto:
            raise SkillError(f"STANDS needs {args.object} held and put down on {args.onto}")
        pose = ctx.arm.hand_pose()
        height = support_height(world, args.onto) + obj.size / 2
        svc = services(ctx)
        correction = svc.correction(world, pose.x, pose.y) or (0.0, 0.0)
        _, at = held_centre(ctx, obj, pose, height, correction)         # 5.3 e
        view = svc.camera.state
        base = believed_cube(below)
        d = np.array([at[0] - base.x, at[1] - base.y])
        a1, a2 = (float(v) for v in near_faces(base, view) @ d)
        inside = below.size / 2 - max(abs(a1), abs(a2))
        ctx.record("measurement", what=f"{args.object} stands on {args.onto}",
                   along=[a1, a2], inside=inside)
        if inside < args.margin:
            raise ToleranceNotReached(
                f"{args.object}'s centre is {inside / INCH:.2f} in inside {args.onto}'s top "
                f"face, under {args.margin / INCH:.2f} in: it may not stand", inside=inside)
        return StandsResult(along_1=a1, along_2=a2, inside=inside, x=float(at[0]),
                            y=float(at[1]), z=height)

    def after_success(self, args: StandsArgs, result: StandsResult, world: WorldModel,
                      ctx: SkillContext) -> None:
        yaw = fold_yaw(ctx.arm.hand_pose().yaw)
        world.set_ctc(args.object, Pose(x=result.x, y=result.y, z=result.z, yaw=yaw))
        world.set_stable(args.object, True)


# ---------------------------------------------------------------------- LOWERED


class LoweredArgs(SkillArgs):
    object: str = Field(description="The held cube, just put down on the holed object.")
    into: str = Field(description="The holed object (its c.t.c. and size: its top).")
    depth: Length = Field(gt=0.0, description=(
        "Depth of the hole (the holed object's prototype, given by the user) (a length, e.g. "
        "\"1.5 in\")."))
    fraction: float = Field(default=0.5, gt=0.0, lt=1.0, description=(
        "Lowered past this share of the depth means in the hole."))


class LoweredResult(BaseModel):
    """How far the cube went below the holed object's top, and whether that is in."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    lowered: float
    inside: bool


class LOWERED(Skill[LoweredArgs, LoweredResult]):
    """LOWERED(object, into, depth, fraction=0.5) -> lowered, inside (5.4, inserting:
    "when the top cube is placed on the bottom object we have to check how much it was
    lowered. If it was lowered past some threshold it means that it is already in the
    hole and can be released").

    From the arm model's hand height after PUTDOWN, the grasp height and the cube size
    (WM5) the cube's bottom; against the holed object's top (its c.t.c. and size).
    After success, when inside: WM6 := the hole's centre at that height (the hole
    holds it there, so its c.t.c. are known) and WM11 := stable, so rule II lets it go.
    Idempotent: it only reads the arm."""

    name = "LOWERED"
    idempotent = True

    def command(self, args: LoweredArgs, ctx: SkillContext) -> LoweredResult:
        world = ctx.need_world()
        obj, block = world.object(args.object), world.object(args.into)
        pose = block.best_pose() or block.ctc
        if pose is None:
            raise SkillError(f"the position of {args.into} is unknown")
        top = pose.z + block.size / 2
        bottom = ctx.arm.hand_pose().z - grasp_offset(obj.size) - obj.size / 2
        lowered = top - bottom
        ctx.record("measurement", what="lowered", object=args.object, lowered=lowered)
        return LoweredResult(lowered=lowered, inside=lowered > args.fraction * args.depth)

    def after_success(self, args: LoweredArgs, result: LoweredResult, world: WorldModel,
                      ctx: SkillContext) -> None:
        obj, block = world.object(args.object), world.object(args.into)
        pose = block.best_pose() or block.ctc
        if not result.inside or pose is None:  # the command found its position
            return
        z = pose.z + block.size / 2 - result.lowered + obj.size / 2
        world.set_ctc(args.object, Pose(x=pose.x, y=pose.y, z=z, yaw=pose.yaw))
        world.set_stable(args.object, True)




# -------------------------------------------------------------------- HELD_ERROR


class HeldErrorArgs(SkillArgs):
    object: str = Field(description="The held cube, carried over onto (not yet put down).")
    onto: str = Field(description="The cube it is to be stacked on (its c.t.c. fresh).")
    offset: tuple[Length, Length] = Field((0.0, 0.0), description=(
        "As PLACE_ERROR's offset: the required near bottom corner, inward from onto's MVVF "
        "and SVVF (two lengths, e.g. [\"0.1 in\", \"0.1 in\"])."))


class HELD_ERROR(Skill[HeldErrorArgs, PlaceError]):
    """HELD_ERROR(object, onto, offset) -> dx, dy, along_1, along_2, max_abs (as
    PLACE_ERROR's): where the hand puts the held cube against the corner the stack asks
    for, without its corner. 5.1.3: the hand-mark found predicts the held object's
    image; here the prediction itself is the measurement: the arm model's hand pose, WM4
    and the cube size give the cube's centre, FIND_HAND's image error at this pose moves
    its image, and the ray back through it is cut with the plane of the centre's height
    (the arm's height error taken as small, as HAND_OFFSET and STANDS do, 5.1.4: good for
    a coarse step only). A carry the coordination error left 0.5-0.9 in off puts the
    cube down hanging over the bottom cube's edge, where the loop's corner-finder finds
    none of its corners; it is still held, and is put over again by this error
    (PUT_OVER, docs/envelope.md item 18). Needs FIND_HAND at the current hand pose.
    Idempotent: it only reads the arm and the sighting."""

    name = "HELD_ERROR"
    idempotent = True
    failure_codes = (SkillError,)

    def command(self, args: HeldErrorArgs, ctx: SkillContext) -> PlaceError:
        world = ctx.need_world()
        if world.held != args.object or args.onto == TABLE:
            raise SkillError(f"HELD_ERROR needs {args.object} held over a cube to stack on")
        svc = services(ctx)
        pose, opening = ctx.arm.hand_pose(), ctx.hand.opening()
        sight = svc.last_hand
        if sight is None or not sight.matches(pose, opening):
            raise SkillError("HELD_ERROR needs FIND_HAND at the current hand pose first")
        obj = world.object(args.object)
        height = pose.z - grasp_offset(obj.size)                         # its centre
        dx, dy = sight.found.error
        cube, at = held_centre(ctx, obj, pose, height, (dx, dy))         # 5.1.3
        view = svc.camera.state
        moved = CubePlacement(float(at[0]), float(at[1]), cube.bottom, cube.size, cube.yaw)
        target = PLACE_ERROR.target_of(args.onto, args.offset, world, view)
        result = error_of(corner_towards(moved, target.inward), (moved.x, moved.y), target)
        ctx.record("measurement", what=f"{args.object} held over {args.onto}",
                   error=[result.dx, result.dy], max_abs=result.max_abs,
                   image_error=[dx, dy])
        return result
