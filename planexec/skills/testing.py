"""Test-double skills and hardware, for the executor's tests and for trying plans
without the simulator (``planexec run --hardware none``).

They follow the thesis' update timing (5.1.6-5.1.7) so tests of the executor's
phases mean something: GRIP_TEST points WM1 at the cube *before* closing the
hand and sets WM12 only after the grip succeeded; RELEASE_TEST clears WM12
before opening and WM1 only after.
"""

from __future__ import annotations

from collections.abc import Iterator

from pydantic import BaseModel, ConfigDict, Field

from planexec.errors import (
    ArmStopped,
    FeatureNotFound,
    GripFailed,
    HardwareFault,
    PerceptionFailure,
    RobotFailure,
)
from planexec.geometry.pose import HandPose
from planexec.hw.clock import SimClock
from planexec.hw.protocols import GripResult, MoveResult, TouchResult
from planexec.skills.base import Hardware, NoArgs, Skill, SkillContext
from planexec.units import INCH, Length
from planexec.world import GuardSubject, InHand, WorldModel


def _all_failures(cls: type[RobotFailure] = RobotFailure) -> Iterator[type[RobotFailure]]:
    yield cls
    for sub in cls.__subclasses__():
        yield from _all_failures(sub)


def failure_class(code: str) -> type[RobotFailure]:
    """The RobotFailure class with ``code`` (ValueError naming the known codes)."""
    for cls in _all_failures():
        if cls.__dict__.get("code") == code:
            return cls
    known = ", ".join(sorted({c.code for c in _all_failures()}))
    raise ValueError(f"unknown failure code {code!r}; known: {known}")


class _Args(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


# ------------------------------------------------------------------- hardware doubles


class FakeArm:
    """An arm that goes where it is told, and remembers every command."""

    def __init__(self, clock: SimClock | None = None) -> None:
        self.clock = clock or SimClock()
        self.pose = HandPose(0.0, 0.0, 0.1)
        self.commands: list[str] = []

    def _moved(self, pose: HandPose, seconds: float = 1.0, **flags: bool) -> MoveResult:
        self.pose = pose
        self.clock.advance(seconds)
        return MoveResult(pose, seconds, **flags)

    def move_to(self, pose: HandPose, *, stop_on_touch: bool = False,
                clear_height: float | None = None) -> MoveResult:
        self.commands.append("move_to")
        return self._moved(pose, 2.0)

    def move_incremental(self, dx: float, dy: float, dz: float = 0.0,
                         dyaw: float = 0.0) -> MoveResult:
        self.commands.append("move_incremental")
        return self._moved(self.pose.moved(dx, dy, dz, dyaw), 0.5)

    def move_down_until_force(self, threshold: float, max_travel: float) -> MoveResult:
        self.commands.append("move_down_until_force")
        return self._moved(self.pose.moved(dz=-max_travel), 1.0, stopped_by_force=True)

    def lift(self, height: float) -> MoveResult:
        self.commands.append("lift")
        return self._moved(self.pose.moved(dz=height), 0.5)

    def hand_pose(self) -> HandPose:
        return self.pose

    def halt(self) -> None:
        self.commands.append("halt")


class FakeHand:
    """Two fingers that grip when told there is something between them."""

    max_opening = 2.4 * INCH

    def __init__(self) -> None:
        self._opening = self.max_opening
        self.commands: list[str] = []

    def open_to(self, distance: float) -> float:
        self.commands.append("open_to")
        self._opening = min(distance, self.max_opening)
        return self._opening

    def close_until_touch(self, speed: float = 0.0254) -> TouchResult:
        self.commands.append("close_until_touch")
        return TouchResult(True, (True, True), self._opening)

    def grip(self, force_threshold: float) -> GripResult:
        self.commands.append("grip")
        return GripResult(True, self._opening)

    def opening(self) -> float:
        return self._opening

    def touch_sensors(self) -> tuple[bool, bool]:
        return (False, False)


def fake_hardware() -> Hardware:
    """An arm, a hand and a clock of test doubles (no camera)."""
    clock = SimClock()
    return Hardware(arm=FakeArm(clock), hand=FakeHand(), clock=clock)


# ------------------------------------------------------------------------- skills


class NOOP(Skill[NoArgs, None]):
    """Does nothing (benchmarks, plan skeletons)."""

    name = "NOOP"
    testing = True


class FailArgs(_Args):
    code: str = Field("hardware.arm_stopped", description=(
        "The failure code to raise (skill_error raises a plain Python error instead)."))
    times: int | None = Field(1, ge=0, description=(
        "Fail on the first times calls of this step in a run (None: always)."))
    message: str = Field("", description="The message of the failure raised.")


class FAIL(Skill[FailArgs, None]):
    """Raises the failure ``code`` the first ``times`` calls of a step, then succeeds."""

    name = "FAIL"
    testing = True
    failure_codes = (RobotFailure,)

    def __init__(self) -> None:
        self.calls: dict[str, int] = {}

    def command(self, args: FailArgs, ctx: SkillContext) -> None:
        n = self.calls[ctx.step] = self.calls.get(ctx.step, 0) + 1
        if args.times is not None and n > args.times:
            return None
        if args.code == "skill_error":
            raise ValueError(args.message or "a bug in a skill")
        cls = failure_class(args.code)
        raise cls(args.message or f"injected {args.code} (call {n})", call=n)


class MoveArgs(_Args):
    dx: Length = Field(0.0, description=(
        "Move of the hand along the table x axis (a length, e.g. \"1.5 in\")."))
    dy: Length = Field(0.0, description=(
        "Move of the hand along the table y axis (a length, e.g. \"1.5 in\")."))
    fail: str | None = Field(None, description=(
        "A failure code to raise after the move started (it may have moved)."))


class MOVE_INCREMENTAL_TEST(Skill[MoveArgs, None]):
    """A small correcting move (2.1.4): not idempotent, so never blindly retried."""

    name = "MOVE_INCREMENTAL_TEST"
    testing = True
    idempotent = False
    failure_codes = (ArmStopped,)

    def command(self, args: MoveArgs, ctx: SkillContext) -> None:
        ctx.arm.move_incremental(args.dx, args.dy)
        if args.fail:
            raise failure_class(args.fail)("the arm stopped during the incremental move")


class MoveToArgs(_Args):
    x: Length = Field(0.0, description="Table x of the hand's target (a length, e.g. \"1.5 in\").")
    y: Length = Field(0.0, description="Table y of the hand's target (a length, e.g. \"1.5 in\").")
    z: Length = Field(0.1, description="Height of the hand's target (a length, e.g. \"1.5 in\").")


class MOVETO_TEST(Skill[MoveToArgs, None]):
    """MOVETO (5.1.7) with the thesis' updates, on the hardware doubles."""

    name = "MOVETO_TEST"
    testing = True
    failure_codes = (ArmStopped,)

    def __init__(self) -> None:
        self.former_support: dict[str, str | None] = {}

    def before(self, args: MoveToArgs, world: WorldModel, ctx: SkillContext) -> None:
        held = world.held
        if held is not None and world.object(held).firmly_held:
            self.former_support[ctx.step] = world.object(held).support
            world.set_stable(held, False)
            world.mark_ctc_unknown(held)
            world.set_support(held, None)

    def command(self, args: MoveToArgs, ctx: SkillContext) -> None:
        ctx.arm.move_to(HandPose(args.x, args.y, args.z))

    def after_success(self, args: MoveToArgs, result: None, world: WorldModel,
                      ctx: SkillContext) -> None:
        former = self.former_support.pop(ctx.step, None)
        if former not in (None, "table") and world.has_object(former):
            world.set_supported(former, None)


class ObjectArgs(_Args):
    object: str = Field(description="The cube grasped.")
    fail: bool = Field(False, description=(
        "Make the command fail (the test double's fault injection)."))


class GRIP_TEST(Skill[ObjectArgs, None]):
    """The grip of GRASP (5.1.6): WM1 before the close-hand command, WM12 after success."""

    name = "GRIP_TEST"
    testing = True
    failure_codes = (GripFailed,)

    def before(self, args: ObjectArgs, world: WorldModel, ctx: SkillContext) -> None:
        world.set_held(args.object)  # kept even if the grip fails: it may have moved

    def command(self, args: ObjectArgs, ctx: SkillContext) -> None:
        ctx.hand.grip(5.0)
        if args.fail:
            raise GripFailed(f"no grip on {args.object}", object=args.object)

    def after_success(self, args: ObjectArgs, result: None, world: WorldModel,
                      ctx: SkillContext) -> None:
        world.set_firmly_held(args.object, True)
        world.set_in_hand(args.object, InHand(along_x=0.0, along_y=0.0))


class ReleaseArgs(_Args):
    opening: Length = Field(2.4 * INCH, description=(
        "Finger opening after the release (a length, e.g. \"1.5 in\")."))
    fail: bool = Field(False, description="Fail the release instead (to test recovery).")


class RELEASE_TEST(Skill[ReleaseArgs, None]):
    """UNGRASP (5.1.7): rule II first; WM12 cleared before opening, WM1 after success."""

    name = "RELEASE_TEST"
    testing = True
    guards = ("II",)
    failure_codes = (HardwareFault,)

    def guard_subject(self, args: ReleaseArgs, ctx: SkillContext) -> GuardSubject:
        world = ctx.world
        return GuardSubject(object=world.held if world is not None else None)

    def before(self, args: ReleaseArgs, world: WorldModel, ctx: SkillContext) -> None:
        if world.held is not None:
            world.set_firmly_held(world.held, False)

    def command(self, args: ReleaseArgs, ctx: SkillContext) -> None:
        ctx.hand.open_to(args.opening)
        if args.fail:
            raise HardwareFault("the hand did not open")

    def after_success(self, args: ReleaseArgs, result: None, world: WorldModel,
                      ctx: SkillContext) -> None:
        held = world.held
        if held is not None:
            world.set_in_hand(held, None)
            world.clear_held()


class LIFT_TEST(Skill[NoArgs, None]):
    """LIFT (5.1.7): the held cube becomes unsupported and unstable before the lift."""

    name = "LIFT_TEST"
    testing = True
    failure_codes = (ArmStopped,)

    def before(self, args: NoArgs, world: WorldModel, ctx: SkillContext) -> None:
        held = world.held
        if held is not None:
            world.set_support(held, None)
            world.set_stable(held, False)
            world.mark_ctc_stale(held)

    def command(self, args: NoArgs, ctx: SkillContext) -> None:
        ctx.arm.lift(0.5 * INCH)


class PutdownArgs(_Args):
    onto: str = Field("table", description="The support: table or the cube placed upon.")


class PUTDOWN_TEST(Skill[PutdownArgs, None]):
    """PUTDOWN (5.1.7): WM9 of the cube placed upon before the move down; WM10 and,
    on the table, WM11 after it succeeded."""

    name = "PUTDOWN_TEST"
    testing = True
    failure_codes = (ArmStopped,)

    def before(self, args: PutdownArgs, world: WorldModel, ctx: SkillContext) -> None:
        if world.held is not None and args.onto != "table":
            world.set_supported(args.onto, world.held)

    def command(self, args: PutdownArgs, ctx: SkillContext) -> None:
        ctx.arm.move_down_until_force(5.0, 1.0 * INCH)

    def after_success(self, args: PutdownArgs, result: None, world: WorldModel,
                      ctx: SkillContext) -> None:
        held = world.held
        if held is not None:
            world.set_support(held, args.onto)
            if args.onto == "table":
                world.set_stable(held, True)


class EmptyResult(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    empty: bool
    """Whether the looked-at space is empty of features."""


class CheckArgs(_Args):
    feature: bool = Field(False, description="Whether the (pretend) window holds a feature.")


class CHECK_EMPTY_TEST(Skill[CheckArgs, EmptyResult]):
    """Looks for any feature in a space; finding none raises FeatureNotFound, which a
    caller may route as the answer "empty" (thesis 7.2.5)."""

    name = "CHECK_EMPTY_TEST"
    testing = True
    failure_codes = (FeatureNotFound,)

    def command(self, args: CheckArgs, ctx: SkillContext) -> EmptyResult:
        if not args.feature:
            raise FeatureNotFound("SLICE: the intensity in the window is uniform",
                                  reason="uniform")
        return EmptyResult(empty=False)


class ErrorResult(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    dx: float
    dy: float
    max_abs: float


class MeasureArgs(_Args):
    start: Length = Field(0.5 * INCH, description=(
        "The error of the first measurement (a length, e.g. \"1.5 in\")."))
    factor: float = Field(0.3, ge=0.0, description=(
        "Each measurement's error is the previous one's times this (a converging loop)."))
    noise: Length = Field(0.0, description=(
        "Standard deviation of seeded noise added to each measurement (a length, e.g. \"1.5 "
        "in\")."))


class MEASURE_TEST(Skill[MeasureArgs, ErrorResult]):
    """A feedback measurement whose error shrinks by ``factor`` each call (5.2 loops)."""

    name = "MEASURE_TEST"
    testing = True
    failure_codes = (PerceptionFailure,)

    def __init__(self) -> None:
        self.errors: dict[str, float] = {}

    def command(self, args: MeasureArgs, ctx: SkillContext) -> ErrorResult:
        err = self.errors.get(ctx.step, args.start / args.factor if args.factor else 0.0)
        err *= args.factor
        self.errors[ctx.step] = err
        dx = err + (ctx.rng.normal(0.0, args.noise) if args.noise else 0.0)
        dy = err / 2 + (ctx.rng.normal(0.0, args.noise) if args.noise else 0.0)
        ctx.record("measured", dx=dx, dy=dy)
        return ErrorResult(dx=dx, dy=dy, max_abs=max(abs(dx), abs(dy)))


