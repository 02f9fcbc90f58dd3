"""The one central failure handler (thesis 7.2.5), deciding by declarative routes.

Every failure of a run comes here, with the failing step (the *unit*), the
call stack, the attempt count and the world model. The handler walks the
routes in a fixed order and the first one that matches and applies decides:

1. routes with a ``stack:`` pattern, from every level of the call stack,
   innermost first (a caller naming the exact call path knows best what a deep
   failure means: the R4/R5 problem of 7.2.5);
2. routes without ``stack:``, innermost first: the failing step's own, then the
   enclosing steps' (loops, plan calls), each plan's after its top-level step;
3. the default policy (planexec/data/policy.yaml), for failures of a skill step.

Actions apply to a *unit*: a step's own route acts on that step (a route on a
``plan:`` step retries the whole call); a plan's route and the policy act on the
failed step itself (or, after an escalation, on the step it escalated to).
``retry`` the unit (idempotent units only, within the route's ``max`` and the
run's budgets), ``recover`` (run a recovery plan, then ``retry`` or ``resume``
after the unit), ``answer`` (the failure is the unit's result), ``abort`` the
run, or ``escalate``: the step enclosing the route's owner becomes the failed
unit and the walk goes on outward. Each route decides at most once per
failure. When no route decides, the failure escalates to the top and fails
the run.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

from planexec.errors import RobotFailure
from planexec.exec.routing import Budgets, FailureView, Policy, describe_route, route_matches
from planexec.plan.compiled import CompiledRoute, Node, SkillNode

TOP = -1
"""Unit index meaning "the run itself": the failure fails the run."""


@dataclass(slots=True)
class Level:
    """One active step of the run: what the handler may retry or answer for."""

    step: Node
    """The compiled plan step (a skill call, a plan call or a loop)."""
    path: str
    """Plan names and step ids joined by "/" (``STACK/grasp_1/GRASP/look``)."""
    plan_routes: tuple[CompiledRoute, ...] | None
    """The plan's own routes when this is a top-level step of its plan, else None."""
    unit_name: str
    """What the per-skill retry budget counts: the skill name, ``plan:NAME`` or ``loop:ID``."""
    idempotent: bool
    frame: Any = None
    """The running plan the step belongs to (recovery arguments are evaluated there)."""
    attempt: int = 1
    uses: dict[int, int] = field(default_factory=dict)
    """Route id -> how often it retried/recovered this unit in this invocation."""


@dataclass(frozen=True, slots=True)
class Decision:
    """What the handler decided for one failure."""

    action: Literal["retry", "recover", "answer", "escalate", "abort", "resume"]
    unit: int
    """Index of the level the action applies to (TOP: the run fails)."""
    route: CompiledRoute | None
    reason: str
    skipped: tuple[dict[str, Any], ...] = ()
    """Routes that matched but could not apply, with why (for the trace)."""
    owner: int = TOP
    """Index of the level whose step (or plan) wrote the route."""
    escalated_by: tuple[str, ...] = ()
    """Sources of the ``escalate`` routes the walk went through before deciding."""
    wait: float = 0.0
    """Seconds to wait before a retry: the route's backoff for this retry of the unit
    (it grows with each retry by the same route, bounded)."""

    def to_json(self, levels: list[Level]) -> dict[str, Any]:
        out: dict[str, Any] = {
            "action": self.action,
            "unit": levels[self.unit].path if self.unit != TOP else None,
            "reason": self.reason,
            "route": describe_route(self.route) if self.route is not None else None,
        }
        if self.skipped:
            out["skipped"] = list(self.skipped)
        if self.escalated_by:
            out["escalated_by"] = list(self.escalated_by)
        if self.wait:
            out["wait"] = round(self.wait, 6)
        return out


class FailureHandler:
    """Decides retry / recover / answer / escalate / abort for every failure of a run."""

    def __init__(self, policy: Policy, budgets: Budgets | None = None) -> None:
        self.policy = policy
        self.budgets = budgets or policy.budgets
        self.retries = 0
        self.retries_by_unit: dict[str, int] = {}
        self.recovering: set[int] = set()
        """Ids of recover routes whose recovery plan is running (no recursion)."""

    def candidates(self, levels: list[Level], origin: int,
                   policy: bool) -> list[tuple[CompiledRoute, int, bool]]:
        """Routes in the order the handler tries them, each with its owner's level and
        whether it is that step's own route (True) or a plan's / the policy's."""
        ordered: list[tuple[CompiledRoute, int, bool]] = []
        for j in range(origin, TOP, -1):
            lv = levels[j]
            ordered.extend((r, j, True) for r in lv.step.on_failure)
            if lv.plan_routes:
                ordered.extend((r, j, False) for r in lv.plan_routes)
        out = [c for c in ordered if c[0].match.stack is not None]
        out += [c for c in ordered if c[0].match.stack is None]
        if policy:
            out += [(r, origin, False) for r in self.policy.on_failure]
        return out

    def decide(self, failure: RobotFailure, levels: list[Level], origin: int, *,
               skill: str | None, stack: tuple[str, ...]) -> Decision:
        """Walk the routes for ``failure`` raised by ``levels[origin]``."""
        unit = origin
        codes = tuple(type(failure).family())
        rule = failure.details.get("rule")
        skipped: list[dict[str, Any]] = []
        escalated: list[str] = []
        for route, level, own in self.candidates(levels, origin, policy=skill is not None):
            if level > unit:
                continue  # its owner is inside the unit that failed by now
            target = level if own else unit
            view = FailureView(codes, skill, stack, levels[target].attempt,
                               str(rule) if rule is not None else None)
            if not route_matches(route.match, view):
                continue
            action = route.action
            if action == "escalate":
                unit = level - 1
                escalated.append(describe_route(route)["source"])
                if unit == TOP:
                    return Decision("escalate", TOP, route, "the route escalates to the top",
                                    tuple(skipped), level, tuple(escalated))
                continue
            why = self._refusal(route, levels[target],
                                guard_only=target == origin and "guard" in codes,
                                resumes=target == origin and _resumes(levels[target], codes))
            if why is not None:
                skipped.append({"source": describe_route(route)["source"], "why": why})
                continue
            wait = 0.0
            if action in ("retry", "recover"):
                self._count(route, levels[target], action)
                if action == "retry":
                    wait = route.wait_before(levels[target].uses[id(route)])
            if action == "recover" and route.then == "resume":
                reason = f"recover with plan {route.plan}, then resume"
            elif action == "recover":
                reason = f"recover with plan {route.plan}, then retry"
            else:
                reason = f"route says {action}"
            return Decision(action, target, route, reason, tuple(skipped), level,
                            tuple(escalated), wait)
        why = "no further route matched" if escalated else "no route matched"
        return Decision("escalate", TOP, None, f"{why}: the run fails", tuple(skipped),
                        TOP, tuple(escalated))

    def _refusal(self, route: CompiledRoute, lv: Level, *, guard_only: bool,
                 resumes: bool = False) -> str | None:
        """Why ``route`` cannot apply to ``lv`` now (None: it can).

        ``guard_only``: the unit failed its guards, so no command was sent and
        repeating it repeats nothing, idempotent or not. ``resumes``: the failed skill
        resumes after this failure (an arm stop during LIFT), so a retry continues its
        move instead of repeating it.
        """
        action = route.action
        retrying = action == "retry" or (action == "recover" and route.then != "resume")
        if retrying and not lv.idempotent and not guard_only and not resumes:
            return f"{lv.unit_name} is not idempotent: it is never blindly repeated (5.1.6)"
        if action not in ("retry", "recover"):
            return None
        limit = route.max or self.budgets.default_max
        if lv.uses.get(id(route), 0) >= limit:
            return f"the route's max of {limit} is used up"
        if action == "recover" and id(route) in self.recovering:
            return "its recovery plan is already running"
        if retrying:
            if self.retries >= self.budgets.run:
                return f"the run's retry budget of {self.budgets.run} is used up"
            if self.retries_by_unit.get(lv.unit_name, 0) >= self.budgets.skill:
                return (f"the retry budget of {self.budgets.skill} for {lv.unit_name} "
                        "is used up")
        return None

    def _count(self, route: CompiledRoute, lv: Level, action: str) -> None:
        lv.uses[id(route)] = lv.uses.get(id(route), 0) + 1
        if action == "retry" or route.then != "resume":
            self.retries += 1
            self.retries_by_unit[lv.unit_name] = self.retries_by_unit.get(lv.unit_name, 0) + 1


def _resumes(lv: Level, codes: tuple[str, ...]) -> bool:
    """Whether the skill step ``lv`` resumes after a failure with these codes (the
    failure's own code first): see ``Skill.resumes_after``."""
    return isinstance(lv.step, SkillNode) and bool(codes) \
        and lv.step.skill_class.resumes(codes[0])
