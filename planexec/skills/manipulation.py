"""Manipulations not under visual feedback (thesis 5.1.7) and GRASP's hand commands (5.2).

Each skill makes its world-model updates at the thesis' times (5.1.6-5.1.7, the table
below): the *before* updates stay even if the command fails, the
*after-success* ones only follow a command that succeeded.

- UNGRASP(opening): rule II; WM12 := not firmly held; open; WM8 := h.t.c., WM1 cleared.
- LIFT(height): held cube unsupported, unstable, c.t.c. stale; lift (resumed to the same
  height after an arm stop), the grip checked; support's WM9 cleared.
- PUTDOWN(onto, force, max_travel, hole_depth): WM9 of ``onto`` := held; down until force
  (a stop far below the last one of the grip: the cube is gone); WM10 := onto, WM11 :=
  stable on the table.
- MOVETO(object | x, y; z, above, yaw): held cube unstable, c.t.c. unknown, WM10
  cleared; planned move; the former support's WM9 cleared.
- CLOSE_TOUCH(speed): 5.2 b, close with the touch sensors until one touches (a touch
  before the fingers moved is a stuck sensor).
- GRIP(object, force): 5.2 f, WM1 before the close-hand command (kept on failure);
  WM12 and WM4 after success.
- CORRECT(dx, dy, dz): the incremental move of the "wait" segment: NOT idempotent.
"""

from __future__ import annotations

import logging
import math
from typing import Any

from pydantic import BaseModel, ConfigDict, Field

from planexec.errors import (
    ArmBlocked,
    ArmStopped,
    GripFailed,
    GripSlipped,
    HardwareFault,
    IllegalCommand,
    RobotFailure,
    SkillError,
    TouchStuck,
    TouchTripped,
)
from planexec.geometry.frames import HandPose
from planexec.geometry.hand import HandGeometry
from planexec.perception.predict import yaw_facing
from planexec.skills.base import Skill, SkillContext
from planexec.skills.grasp_geometry import grasp_offset, grasp_yaw
from planexec.skills.services import services
from planexec.units import INCH, Angle, Force, Length
from planexec.world import TABLE, GuardSubject, InHand, Pose, WorldModel

log = logging.getLogger(__name__)

FULL_OPENING = 2.4 * INCH
"""The hand's largest opening between the touch-sensor tips (5.2 a)."""
GRIP_FORCE = 5.0
"""N of opposing force that makes a firm grip."""
REGRIP_FACTOR = 2.0
"""A grip whose force was not reached on both cushions with the fingers on the cube
is tried once more with this much more force (the support's friction, up to about
3 N for a 1.5 in cube, can hold one cushion under the threshold)."""
PUTDOWN_FORCE = 4.0
"""N of opposing force that ends a PUTDOWN (the cube rests on its support)."""
TOUCH_SPEED = 1.0 * INCH
"""5.2 b: about 1/4 of the usual speed, about 1 in/s."""


class _Args(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


def _cube_moves_with_hand(world: WorldModel) -> str | None:
    """The cube pointed to by WM1 if it is firmly held (WM12): it moves with the arm."""
    held = world.held
    if held is not None and world.has_object(held) and world.object(held).firmly_held:
        return held
    return None


TRANSFER_MARGIN = 0.5 * INCH
"""How far whatever hangs below the hand passes over the tallest known object."""


def transfer_height(world: WorldModel, hand: HandGeometry) -> float | None:
    """The lowest height of the hand's reference point for a transfer that passes over
    every object the world model knows of (their c.t.c. tops), the held cube's bottom
    (or the fingertips) ``TRANSFER_MARGIN`` above the tallest; None when none is known.
    The arm's planner checks only the table (2.1.4 a): the world model is what knows
    where the cubes stand."""
    held = _cube_moves_with_hand(world)
    tops = [o.ctc.z + o.size / 2 for o in world.state.objects.values()
            if o.name != held and o.ctc is not None and o.size]
    if not tops:
        return None
    if held is not None:
        size = world.object(held).size
        below = grasp_offset(size) + size / 2
    else:
        below = hand.sensor_height
    return max(tops) + TRANSFER_MARGIN + below


def _grip_gone(failure: RobotFailure, world: WorldModel) -> None:
    """After a slip the cube is no longer firmly held (WM12 cleared, 5.1.6); WM1 stays: it
    may still be between the fingers until it is found again."""
    held = _cube_moves_with_hand(world)
    if isinstance(failure, GripSlipped) and held is not None:
        world.set_firmly_held(held, False)


def _clear_supporter(world: WorldModel, name: str) -> None:
    """Delete the pointer to ``name`` from WM9 of whatever supported it."""
    for other in list(world.state.objects.values()):
        if other.supports == name:
            world.set_supported(other.name, None)


# ------------------------------------------------------------------------ UNGRASP


class UngraspArgs(_Args):
    opening: Length = Field(FULL_OPENING, gt=0, description=(
        "Distance between the touch-sensor tips to open to (at most 2.4 in) (a length, e.g. "
        "\"1.5 in\")."))


class UNGRASP(Skill[UngraspArgs, None]):
    """Open the hand (5.1.7 UNGRASP). Rule II first: an unstable cube is never released.
    Before: WM12 of the held cube := not firmly gripped. After success: WM8 := its h.t.c.
    (the arm model's hand pose minus the grasp offset and WM4: the cube's centre) if the
    cube was firmly gripped, WM4 and WM1 cleared (5.1.5 a). A failed open leaves WM1
    (the cube may still be held). Idempotent (opening to a distance twice is harmless)."""

    name = "UNGRASP"
    guards = ("II",)
    failure_codes = (HardwareFault,)

    def guard_subject(self, args: UngraspArgs, ctx: SkillContext) -> GuardSubject:
        return GuardSubject(object=ctx.world.held if ctx.world is not None else None)

    def __init__(self) -> None:
        self._gripped: dict[str, str] = {}
        """Step -> the cube that was firmly held when that step's release began."""

    def before(self, args: UngraspArgs, world: WorldModel, ctx: SkillContext) -> None:
        held = world.held
        self._gripped.pop(ctx.step, None)
        if held is not None and world.object(held).firmly_held:
            self._gripped[ctx.step] = held
            world.set_firmly_held(held, False)

    def command(self, args: UngraspArgs, ctx: SkillContext) -> None:
        if args.opening > ctx.hand.max_opening + 1e-9:
            raise IllegalCommand(f"UNGRASP to {args.opening / INCH:.2f} in: the hand opens "
                                 f"at most {ctx.hand.max_opening / INCH:.2f} in",
                                 opening=args.opening)
        ctx.hand.open_to(args.opening)

    def after_success(self, args: UngraspArgs, result: None, world: WorldModel,
                      ctx: SkillContext) -> None:
        held = world.held
        if held is None:
            return
        obj = world.object(held)
        if self._gripped.pop(ctx.step, None) != held:
            # a grip that failed (WM1 only): the cube was never held where the hand is
            world.set_in_hand(held, None)
            world.clear_held()
            return
        pose = ctx.arm.hand_pose()
        along = obj.in_hand or InHand(along_x=0.0, along_y=0.0)
        # the cube's centre in h.c.s. is -WM4 along x, y and the grasp offset below
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        x = pose.x - c * along.along_x + s * along.along_y
        y = pose.y - s * along.along_x - c * along.along_y
        world.set_htc(held, Pose(x=x, y=y, z=pose.z - grasp_offset(obj.size),
                                 yaw=obj.ctc.yaw if obj.ctc is not None else 0.0))
        world.set_in_hand(held, None)
        world.clear_held()


# --------------------------------------------------------------------------- LIFT


class LiftArgs(_Args):
    height: Length = Field(0.5 * INCH, gt=0, description=(
        "How far to lift above the support (5.1.7: about 0.5 in) (a length, e.g. \"1.5 in\")."))


GRIP_OPENING_CHANGE = 0.3e-3
"""A held cube's grip is lost when the opening between the touch sensors changes by more
than this during a lift (m): a firm grip moves it by at most 0.18 mm, a cube that slipped
lets the cushions spring back by up to 0.6 mm (docs/tuning.md, "Grip checks")."""
LIFT_DONE = 0.1e-3
"""A lift resumed within this of its target height has nothing left to do (m)."""


def _grip_reading(hand: Any) -> tuple[float, tuple[bool, bool]]:
    """The hand's own signals of a grip: the opening and the touch sensors."""
    return hand.opening(), tuple(hand.touch_sensors())


def check_grip(ctx: SkillContext, held: str, before: tuple[float, tuple[bool, bool]],
               during: str) -> None:
    """Raise ``GripSlipped`` if the hand's signals say the held cube slipped out during
    ``during`` (the hand protocol only, never where the cube truly is): the opening
    changed by more than ``GRIP_OPENING_CHANGE`` (the fingers closed on nothing, or the
    cushions sprang back off a cube left on its support), or both touch sensors pressed
    the cube before and neither does now (one sensor alone flickers off a firm grip, and
    a dead one never reads)."""
    opening, touch = _grip_reading(ctx.hand)
    was_open, was_touching = before
    let_go = all(was_touching) and not any(touch)
    if abs(opening - was_open) <= GRIP_OPENING_CHANGE and not let_go:
        return
    raise GripSlipped(f"{held} slipped out of the hand during {during}: the opening went "
                      f"from {was_open / INCH:.3f} to {opening / INCH:.3f} in, touch "
                      f"{was_touching} -> {touch}", command=during, object=held,
                      opening=opening, touch=list(touch))


class LIFT(Skill[LiftArgs, None]):
    """Lift straight up (5.1.7 LIFT). Before: the held cube is unsupported (WM10),
    unstable (WM11) and its c.t.c. stale (WM7). After success: WM9 of the former support
    cleared. Not idempotent (a second lift goes higher), but it resumes after an arm
    stop (5.1.6, a transient): the height it goes to is fixed when the step begins, so
    a retry lifts from where the arm stopped to that height, never higher. With a cube
    held it checks the grip after the lift (the opening and touch sensors,
    :func:`check_grip`): a slip is ``hardware.grip_slipped`` here, not a surprise at the
    next PUTDOWN."""

    name = "LIFT"
    idempotent = False
    resumes_after = (ArmStopped,)
    failure_codes = (ArmStopped, GripSlipped, IllegalCommand)

    def __init__(self) -> None:
        self._target: dict[str, float] = {}
        """Step -> the arm model's height (h.t.c. z) its lift goes to, kept after an arm
        stop for the retry that resumes it."""

    def before(self, args: LiftArgs, world: WorldModel, ctx: SkillContext) -> None:
        held = _cube_moves_with_hand(world)
        if held is not None:
            world.set_support(held, None)
            world.set_stable(held, False)
            if world.object(held).ctc_status != "unknown":  # carried away: stays unknown
                world.mark_ctc_stale(held)

    def command(self, args: LiftArgs, ctx: SkillContext) -> None:
        z = ctx.arm.hand_pose().z
        target = self._target.get(ctx.step) if ctx.attempt > 1 else None
        if target is None:
            target = z + args.height
        self._target[ctx.step] = target
        held = _cube_moves_with_hand(ctx.world) if ctx.world is not None else None
        grip = _grip_reading(ctx.hand) if held is not None else None
        if target - z > LIFT_DONE:
            if target != z + args.height:
                ctx.record("resume", what="lift", from_z=z, to_z=target)
            ctx.arm.lift(target - z)
        if held is not None and grip is not None:
            check_grip(ctx, held, grip, "arm.lift")

    def after_success(self, args: LiftArgs, result: None, world: WorldModel,
                      ctx: SkillContext) -> None:
        self._target.pop(ctx.step, None)
        held = _cube_moves_with_hand(world)
        if held is not None:
            _clear_supporter(world, held)

    def after_failure(self, args: LiftArgs, failure: RobotFailure, world: WorldModel,
                      ctx: SkillContext) -> None:
        if type(failure) not in self.resumes_after:
            self._target.pop(ctx.step, None)
        _grip_gone(failure, world)


# ------------------------------------------------------------------------ PUTDOWN


class PutdownArgs(_Args):
    onto: str = Field(TABLE, description="The support: table or the name of the cube placed upon.")
    force: Force = Field(PUTDOWN_FORCE, gt=0, description=(
        "Opposing force (N) that stops the downward move."))
    max_travel: Length = Field(1.0 * INCH, gt=0, description=(
        "The longest way down before the move gives up (a length, e.g. \"1.5 in\")."))
    hole_depth: Length = Field(0.0, ge=0, description=(
        "The support has a hole this deep that the cube may go into (inserting): a stop up to "
        "that much lower than the last one is the cube going in, not a cube lost (a length, "
        "e.g. \"1.5 in\")."))


PUTDOWN_TOO_LOW = 0.25 * INCH
"""A force-stopped descent that ends this much lower than the last PUTDOWN of the same
grip on the same support was not stopped by the held cube: it is no longer in the hand.
A redown with the cube held stops at most 0.11 in lower than the down before, one after a
slip 0.41-0.50 in lower (docs/tuning.md, "Grip checks")."""


class PUTDOWN(Skill[PutdownArgs, None]):
    """Place the held cube on its support by force feedback (5.1.7 PUTDOWN). Before:
    WM9 of the cube placed upon := the held cube. After success: WM10 := the support,
    WM11 := stable if the support is the table (on a cube, stability needs the visual
    check, rule II). Fails ``hardware.grip_failed`` if nothing stopped the descent, and
    ``hardware.grip_slipped`` if, with a cube firmly held, the descent ended well below
    where the last PUTDOWN of the same grip on the same support did
    (:data:`PUTDOWN_TOO_LOW`): PUTDOWN justifies the support hypothesis (5.1.7), so a
    stop the held cube cannot have made means it is not in the hand (WM12 cleared).
    Idempotent (a second force-stopped descent stops at once)."""

    name = "PUTDOWN"
    failure_codes = (ArmStopped, GripFailed, GripSlipped, IllegalCommand)

    def guard_subject(self, args: PutdownArgs, ctx: SkillContext) -> GuardSubject:
        pose = ctx.arm.hand_pose()
        held = ctx.world.held if ctx.world is not None else None
        return GuardSubject(object=held, target=None if args.onto == TABLE else args.onto,
                            position=(pose.x, pose.y))

    def before(self, args: PutdownArgs, world: WorldModel, ctx: SkillContext) -> None:
        if args.onto != TABLE:
            world.object(args.onto)
        held = world.held
        if held is not None and args.onto != TABLE:
            world.set_supported(args.onto, held)

    def command(self, args: PutdownArgs, ctx: SkillContext) -> None:
        res = ctx.arm.move_down_until_force(args.force, args.max_travel)
        if not res.stopped_by_force:
            raise GripFailed(f"PUTDOWN: nothing stopped the hand within "
                             f"{args.max_travel / INCH:.2f} in (no support felt)",
                             reason="no_support", travel=args.max_travel)
        held = _cube_moves_with_hand(ctx.world) if ctx.world is not None else None
        if held is None:
            return
        seated = services(ctx).seated
        last = seated.get(held)
        if last is not None and last[0] == args.onto \
                and last[1] - res.pose.z > PUTDOWN_TOO_LOW + args.hole_depth:
            low = last[1] - res.pose.z
            raise GripSlipped(f"PUTDOWN: the hand stopped {low / INCH:.2f} in below where "
                              f"it set {held} on {args.onto} before: {held} is not in the "
                              "hand", command="arm.move_down_until_force", object=held,
                              below=low)
        seated[held] = (args.onto, res.pose.z)

    def after_success(self, args: PutdownArgs, result: None, world: WorldModel,
                      ctx: SkillContext) -> None:
        held = world.held
        if held is not None:
            world.set_support(held, args.onto)
            if args.onto == TABLE:
                world.set_stable(held, True)

    def after_failure(self, args: PutdownArgs, failure: RobotFailure, world: WorldModel,
                      ctx: SkillContext) -> None:
        _grip_gone(failure, world)


# ------------------------------------------------------------------------- MOVETO


class MovetoArgs(_Args):
    object: str | None = Field(None, description=(
        "Move over this object (its WM8 h.t.c. if known, else its WM6 c.t.c., 5.1.5 a)."))
    x: Length | None = Field(None, description=(
        "Table x of the hand reference point's target (omitted: stay at the current x) (a "
        "length, e.g. \"1.5 in\")."))
    y: Length | None = Field(None, description=(
        "Table y of the hand reference point's target (omitted: stay at the current y) (a "
        "length, e.g. \"1.5 in\")."))
    z: Length | None = Field(None, description=(
        "Height of the reference point; default: the grasp height over object (half way above "
        "its centre, 5.2), else the current height (a length, e.g. \"1.5 in\")."))
    above: Length = Field(0.0, description=(
        "Extra height above that (FIND_HAND over a cube looks from high enough, 5.1.5 b) (a "
        "length, e.g. \"1.5 in\")."))
    yaw: Angle | None = Field(None, description=(
        "Hand yaw; default: fingers parallel to the object's MVVF (5.2 a), else unchanged (an "
        "angle, e.g. \"5 deg\")."))
    here: bool = Field(False, description=(
        "With object: stay over the hand's current point (centred by vision) and only go to the "
        "grasp height over the object (+ above): a vertical, absolute move."))
    face_camera: bool = Field(False, description=(
        "Over a table point: turn finger 2's hand-mark straight to the camera (fig. 28 a)."))
    mvvf: bool = Field(False, description=(
        "Over a table point: fingers parallel to the held cube's MVVF there, as GRASP held "
        "it (5.2 a, 5.4 c): the hand turned by a multiple of 90 deg, so its hand-mark faces "
        "the camera within 45 deg and the cube's yaw is unchanged modulo 90 deg."))


class MOVETO(Skill[MovetoArgs, None]):
    """A planned move (5.1.7 MOVETO), vertical at both ends. Before: the cube in the hand
    (WM1 and firmly held) := unstable, c.t.c. unknown, unsupported. After success: WM9
    of the cube that supported it cleared. Idempotent (an absolute target)."""

    name = "MOVETO"
    failure_codes = (ArmStopped, ArmBlocked, GripSlipped, IllegalCommand)

    def target(self, args: MovetoArgs, ctx: SkillContext) -> HandPose:
        """The hand pose (h.t.c.) this call moves to."""
        now = ctx.arm.hand_pose()
        if args.object is not None:
            world = ctx.world
            if world is None:
                raise SkillError("MOVETO over an object needs a world model")
            obj = world.object(args.object)
            pose = obj.htc if obj.htc_known and obj.htc is not None else obj.ctc
            if pose is None:
                raise SkillError(f"MOVETO: no position known for {args.object}")
            x, y = (now.x, now.y) if args.here else (pose.x, pose.y)
            z = pose.z + grasp_offset(obj.size) if args.z is None else args.z
            if args.yaw is not None:
                yaw = args.yaw
            elif args.here:
                yaw = now.yaw
            else:
                yaw = grasp_yaw(x, y, pose.yaw, services(ctx).camera_position())
        else:
            if args.x is None or args.y is None:
                raise SkillError("MOVETO needs an object or both x and y")
            x, y = args.x, args.y
            z = now.z if args.z is None else args.z
            if args.yaw is not None:
                yaw = args.yaw
            elif args.face_camera:
                yaw = yaw_facing(x, y, services(ctx).camera_position())
            elif args.mvvf:  # carried with the grasp yaw the mark may face away there
                yaw = grasp_yaw(x, y, now.yaw, services(ctx).camera_position())
            else:
                yaw = now.yaw
        return HandPose(x, y, z + args.above, yaw)

    def guard_subject(self, args: MovetoArgs, ctx: SkillContext) -> GuardSubject:
        if args.here:
            pose = ctx.arm.hand_pose()
            return GuardSubject(object=args.object, position=(pose.x, pose.y))
        if args.object is not None and ctx.world is not None \
                and ctx.world.has_object(args.object):
            obj = ctx.world.object(args.object)
            known = obj.htc if obj.htc_known and obj.htc is not None else obj.ctc
            position = (known.x, known.y) if known is not None else None
        elif args.x is not None and args.y is not None:
            position = (args.x, args.y)
        else:
            position = None
        return GuardSubject(object=args.object, position=position)

    def before(self, args: MovetoArgs, world: WorldModel, ctx: SkillContext) -> None:
        held = _cube_moves_with_hand(world)
        if held is not None:
            world.set_stable(held, False)
            world.mark_ctc_unknown(held)
            world.set_support(held, None)

    def command(self, args: MovetoArgs, ctx: SkillContext) -> None:
        pose = self.target(args, ctx)
        clear = transfer_height(ctx.world, services(ctx).hand) if ctx.world is not None else None
        ctx.record("moveto", x=pose.x, y=pose.y, z=pose.z, yaw=pose.yaw, clear_height=clear)
        ctx.arm.move_to(pose, clear_height=clear)

    def after_success(self, args: MovetoArgs, result: None, world: WorldModel,
                      ctx: SkillContext) -> None:
        held = _cube_moves_with_hand(world)
        if held is not None:
            _clear_supporter(world, held)

    def after_failure(self, args: MovetoArgs, failure: RobotFailure, world: WorldModel,
                      ctx: SkillContext) -> None:
        _grip_gone(failure, world)


# --------------------------------------------------------------------- CLOSE_TOUCH


class CloseTouchArgs(_Args):
    speed: Length = Field(TOUCH_SPEED, gt=0, description=(
        "Closing speed, as opening per second (5.2 b: about 1 in/s; a length per second, e.g. "
        "\"1 in\")."))


class TouchResultModel(BaseModel):
    """What the touch close found."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    finger1: bool
    finger2: bool
    opening: float
    """Distance between the touch-sensor tips when the motion stopped (m)."""


TOUCH_AT_ONCE = 0.05 * INCH
"""A touch reported before the fingers closed this far is not the cube's face: the hand
opened to its full width stands well clear of the cube it is centred over (5.2 a)."""


class CLOSE_TOUCH(Skill[CloseTouchArgs, TouchResultModel]):
    """5.2 b: close slowly with the touch sensors enabled until a finger touches the
    cube's face (lightly: the cube does not move). Fails ``hardware.touch`` if the hand
    closed without a touch (nothing between the fingers), ``hardware.touch.stuck`` if a
    sensor read a touch before the fingers moved (a stuck sensor: a transient may pass,
    so the policy waits and closes again). Idempotent."""

    name = "CLOSE_TOUCH"
    failure_codes = (TouchTripped, IllegalCommand)

    def command(self, args: CloseTouchArgs, ctx: SkillContext) -> TouchResultModel:
        start = ctx.hand.opening()
        res = ctx.hand.close_until_touch(args.speed)
        svc = services(ctx)
        svc.last_touch = res
        if not res.touched:
            raise TouchTripped("CLOSE_TOUCH: the hand closed without touching anything",
                               reason="no_touch", opening=res.opening)
        if start - res.opening < TOUCH_AT_ONCE:
            svc.last_touch = None  # it says nothing of where the cube's face is
            raise TouchStuck(f"CLOSE_TOUCH: touch sensors {res.sensors} read a touch before "
                             f"the fingers moved (opening {res.opening / INCH:.2f} in): "
                             "stuck", reason="stuck", opening=res.opening,
                             sensors=list(res.sensors))
        return TouchResultModel(finger1=res.sensors[0], finger2=res.sensors[1],
                                opening=res.opening)


# --------------------------------------------------------------------------- GRIP


class GripArgs(_Args):
    object: str = Field(description="The cube gripped.")
    force: Force = Field(GRIP_FORCE, gt=0, description="Opposing force (N) that makes a firm grip.")


class GRIP(Skill[GripArgs, None]):
    """5.2 f: WM1 := the cube before the close-hand command (kept if the grip fails: it
    may have moved the cube); after success WM12 := firmly gripped and WM4 := the
    remaining errors along the hand-mark's edges (from the last GRASP_ERROR). Rules I
    and IV first (its c.t.c. known; it supports nothing). Fails
    ``hardware.grip_failed`` when the force is not reached (also after one harder
    squeeze with the fingers on the cube) or the fingers close far past the cube's size
    (nothing gripped). Idempotent (closing to force again holds)."""

    name = "GRIP"
    guards = ("I", "IV")  # 5.1.6: c.t.c. known; a cube supporting another is not grasped
    failure_codes = (GripFailed, IllegalCommand)

    def before(self, args: GripArgs, world: WorldModel, ctx: SkillContext) -> None:
        world.set_held(args.object)

    def command(self, args: GripArgs, ctx: SkillContext) -> None:
        res = ctx.hand.grip(args.force)
        size = ctx.world.object(args.object).size if ctx.world is not None else 0.0
        if not res.force_reached and res.opening >= size - 0.25 * INCH:
            # the fingers are on the cube but one cushion stays under the force: the
            # cube's friction on its support takes part of the push; squeeze harder once
            ctx.record("regrip", object=args.object, force=args.force * REGRIP_FACTOR,
                       opening=res.opening)
            res = ctx.hand.grip(args.force * REGRIP_FACTOR)
        if not res.force_reached or res.opening < size - 0.25 * INCH:
            raise GripFailed(f"GRIP on {args.object}: force reached {res.force_reached}, "
                             f"opening {res.opening / INCH:.2f} in",
                             object=args.object, opening=res.opening,
                             force_reached=res.force_reached)

    def after_success(self, args: GripArgs, result: None, world: WorldModel,
                      ctx: SkillContext) -> None:
        world.set_firmly_held(args.object, True)
        services(ctx).seated.pop(args.object, None)  # a new grip: PUTDOWN's height anew
        err = services(ctx).last_grasp_error.get(args.object)
        # the grip centres the cube along the closing axis (fig. 30); along the
        # hand-mark's horizontal edge the last measured error remains
        world.set_in_hand(args.object, InHand(along_x=0.0,
                                              along_y=err.along_y if err else 0.0))


# ------------------------------------------------------------------------ CORRECT


class CorrectArgs(_Args):
    dx: Length = Field(0.0, description=(
        "Move of the hand along the table x axis (a length, e.g. \"1.5 in\")."))
    dy: Length = Field(0.0, description=(
        "Move of the hand along the table y axis (a length, e.g. \"1.5 in\")."))
    dz: Length = Field(0.0, description=(
        "The correcting move in t.c.s. (the negated measured error) (a length, e.g. \"1.5 "
        "in\")."))
    grip_push_of: str = Field("", description=(
        "A cube just gripped (GRASP): also undo the push the grip gave it, centring it "
        "along the closing axis by the hand's error GRASP_ERROR measured there (along_x, "
        "turned by the hand's yaw), so a move by an error measured before the grasp "
        "lands where that error said (empty: none)."))


def grip_push(name: str, ctx: SkillContext) -> tuple[float, float]:
    """How far (t.c.s. x, y) the grip moved cube ``name`` (5.2 f, fig. 30: the fingers
    centre it along the closing axis): the hand's last measured error along that axis
    (GRASP_ERROR's along_x, hand minus cube) turned by the hand's yaw; none measured,
    no push known."""
    err = services(ctx).last_grasp_error.get(name)
    if err is None:
        return 0.0, 0.0
    yaw = ctx.arm.hand_pose().yaw
    return math.cos(yaw) * err.along_x, math.sin(yaw) * err.along_x


class CORRECT(Skill[CorrectArgs, None]):
    """The correcting move of a feedback loop (5.2 e, 2.1.4 "wait" segment): an
    incremental move, NOT idempotent (repeating it moves the hand again), so a failed
    CORRECT is never blindly retried: the loop measures again."""

    name = "CORRECT"
    idempotent = False
    failure_codes = (ArmStopped, ArmBlocked, IllegalCommand)

    def command(self, args: CorrectArgs, ctx: SkillContext) -> None:
        px, py = 0.0, 0.0
        if args.grip_push_of:
            px, py = grip_push(args.grip_push_of, ctx)
            ctx.record("grip_push", object=args.grip_push_of, push=[px, py])
        ctx.arm.move_incremental(args.dx - px, args.dy - py, args.dz)

    def after_failure(self, args: CorrectArgs, failure: RobotFailure, world: WorldModel,
                      ctx: SkillContext) -> None:
        services(ctx).last_hand = None  # the hand moved an unknown part of the way
