"""Guard rules I-V (thesis 5.1.6), checked on the world model before an operation.

Each rule is a pure function of the world model and a :class:`GuardSubject`
(what the step acts on) that returns ``None`` when the rule holds, or a
:class:`Violation` carrying the world-model facts that broke it, so the failure
handler and ``planexec explain`` can say *why*.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from planexec.geometry.table import CUBE_SIZES, table_square
from planexec.units import INCH
from planexec.world.state import TABLE, square_key

if TYPE_CHECKING:
    from planexec.world.model import WorldModel

RULES: tuple[str, ...] = ("I", "II", "III", "IV", "V")

CLEARANCE_MARGIN = 0.5 * INCH
"""Rule V: free space kept between the placed cube and its neighbours' corners."""


@dataclass(frozen=True, slots=True)
class GuardSubject:
    """What a step acts on, as the rules see it.

    ``object``: the object grasped or placed. ``target``: the object stacked
    upon (rules I and IV look at it instead of ``object`` when given).
    ``position``: the table point (x, y, metres) the hand works over (rules III
    and V). ``clearance``: rule V's radius; None means the two cubes' half
    diagonals plus :data:`CLEARANCE_MARGIN`, for each neighbour.
    """

    object: str | None = None
    target: str | None = None
    position: tuple[float, float] | None = None
    clearance: float | None = None


@dataclass(frozen=True, slots=True)
class Violation:
    """A broken guard rule and the facts that broke it."""

    rule: str
    message: str
    facts: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return {"rule": self.rule, "message": self.message, "facts": self.facts}


def _needs(rule: str, what: str) -> Violation:
    return Violation(rule, f"rule {rule} needs {what}, but the step gives none", {})


def _unknown(rule: str, name: str) -> Violation:
    return Violation(rule, f"object {name!r} is not in the world model", {"object": name})


def _acted_on(rule: str, wm: WorldModel, s: GuardSubject) -> tuple[str, Any] | Violation:
    """The object rules I and IV look at (the stack target, else the object)."""
    name = s.target or s.object
    if name is None:
        return _needs(rule, "an object")
    if not wm.has_object(name):
        return _unknown(rule, name)
    return name, wm.object(name)


def rule_i(wm: WorldModel, s: GuardSubject) -> Violation | None:
    """I: the c.t.c. of an object must be known to grasp it or stack on it."""
    found = _acted_on("I", wm, s)
    if isinstance(found, Violation):
        return found
    name, o = found
    if o.ctc is None or o.ctc_status != "fresh":
        return Violation("I", f"the c.t.c. of {name} are not known for its current location",
                         {f"objects.{name}.ctc_status": o.ctc_status,
                          f"objects.{name}.ctc": None if o.ctc is None else o.ctc.model_dump()})
    return None


def rule_ii(wm: WorldModel, s: GuardSubject) -> Violation | None:
    """II: an object is released only if known to be stable; on another object that
    means its c.t.c. are known too."""
    name = wm.held
    if name is None:
        return None
    o = wm.object(name)
    support = o.support
    if o.stable and support is not None and (
            support == TABLE or (o.ctc is not None and o.ctc_status == "fresh")):
        return None  # holds: the facts are gathered only for a violation
    facts: dict[str, Any] = {"held": name, f"objects.{name}.stable": o.stable,
                             f"objects.{name}.support": o.support}
    if not o.stable:
        return Violation("II", f"{name} is not known to be stable; it must not be released",
                         facts)
    if o.support is not None:  # on another object whose c.t.c. are not known
        facts[f"objects.{name}.ctc_status"] = o.ctc_status
        return Violation("II", f"{name} rests on {o.support} but its c.t.c. are not known",
                         facts)
    return Violation("II", f"{name} is not supported; it must not be released", facts)


def rule_iii(wm: WorldModel, s: GuardSubject) -> Violation | None:
    """III: grasp, place or stack only where the image corrections are known."""
    if s.position is None:
        return _needs("III", "a table position")
    x, y = s.position
    i, j = table_square(x, y)
    sq = wm.state.squares[square_key(i, j)]
    if not sq.known:
        return Violation("III", f"the image corrections of table square ({i}, {j}) are not "
                         "known; find the hand-mark there first",
                         {f"squares.{square_key(i, j)}.known": False, "position": [x, y]})
    return None


def rule_iv(wm: WorldModel, s: GuardSubject) -> Violation | None:
    """IV: an object that supports another cannot be grasped or stacked upon."""
    found = _acted_on("IV", wm, s)
    if isinstance(found, Violation):
        return found
    name, o = found
    # the object it already supports set down on it again (a PUTDOWN resumed after an arm
    # stop: its WM9 update was made before the command, 5.1.7) is no second object
    again = s.target is not None and o.supports == s.object
    if o.supports is not None and not again:
        return Violation("IV", f"{name} supports {o.supports}",
                         {f"objects.{name}.supports": o.supports})
    return None


def rule_v(wm: WorldModel, s: GuardSubject) -> Violation | None:
    """V: the vicinity of the place on the table must be empty of other objects."""
    if s.position is None:
        return _needs("V", "a table position")
    x, y = s.position
    moving = s.object or wm.held
    skip = {moving, s.target}
    size = wm.object(moving).size if moving and wm.has_object(moving) else max(CUBE_SIZES)
    for o in wm.state.objects.values():
        if o.name in skip:
            continue
        pose = o.best_pose()
        if pose is None:
            continue
        limit = s.clearance
        if limit is None:
            limit = (size + o.size) / 2 * math.sqrt(2) + CLEARANCE_MARGIN
        d = math.hypot(pose.x - x, pose.y - y)
        if d < limit:
            return Violation("V", f"{o.name} is {d / INCH:.2f} in from the place, closer than "
                             f"{limit / INCH:.2f} in",
                             {f"objects.{o.name}.position": [pose.x, pose.y],
                              "position": [x, y], "distance": d, "clearance": limit})
    return None


CHECKS: dict[str, Callable[[WorldModel, GuardSubject], Violation | None]] = {
    "I": rule_i, "II": rule_ii, "III": rule_iii, "IV": rule_iv, "V": rule_v,
}


def check_rule(rule: str, wm: WorldModel, subject: GuardSubject) -> Violation | None:
    """Check one rule; ``None`` when it holds."""
    try:
        fn = CHECKS[rule]
    except KeyError:
        raise ValueError(f"unknown guard rule {rule!r}; rules are {', '.join(RULES)}") from None
    return fn(wm, subject)


def check_rules(rules: tuple[str, ...] | list[str], wm: WorldModel,
                subject: GuardSubject) -> Violation | None:
    """The first violated rule of ``rules`` (in the given order), or None."""
    for r in rules:
        v = check_rule(r, wm, subject)
        if v is not None:
            return v
    return None
