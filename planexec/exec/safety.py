"""Safe stop when a run aborts: halt what moves, and never let go of an object
that is not known to be stable (rule II, thesis 5.1.6)."""

from __future__ import annotations

import logging
from collections.abc import Callable

from planexec.skills.base import Skill, SkillContext
from planexec.world import GuardSubject, WorldModel, check_rule

log = logging.getLogger(__name__)


def safe_stop(world: WorldModel, ctx: SkillContext, skill: Skill | None,
              emit: Callable[..., None]) -> None:
    """Run the halt actions of an aborted run.

    The interrupted skill's ``halt`` (by default: halt the arm) runs first. If
    the world model says the hand may hold an object (WM1), the hand is opened
    only when rule II allows releasing it; otherwise the grip is kept, because
    dropping an unstable cube is the one thing worse than stopping.
    """
    try:
        if skill is not None:
            skill.halt(ctx)
        elif ctx.hardware.arm is not None:
            ctx.hardware.arm.halt()
        emit("halt", skill=skill.name if skill is not None else None)
    except Exception as exc:  # a halt that fails must not hide the failure being handled
        log.error("halt failed: %r", exc)
        emit("halt", skill=skill.name if skill is not None else None,
             error=f"{type(exc).__name__}: {exc}")
    held = world.held
    if held is None:
        return
    violation = check_rule("II", world, GuardSubject(object=held))
    if violation is not None:
        emit("halt", action="keep_grip", object=held, violation=violation.to_json())
        return
    hand = ctx.hardware.hand
    if hand is None:
        return
    # the UNGRASP order (5.1.7): WM12 cleared before the open command, WM1 only after it
    with world.transaction("abort", "before"):
        world.set_firmly_held(held, False)
    try:
        hand.open_to(hand.max_opening)
    except Exception as exc:
        emit("halt", action="release_failed", object=held, error=f"{type(exc).__name__}: {exc}")
        return
    with world.transaction("abort", "after_success"):
        world.clear_held()
    emit("halt", action="released", object=held)

