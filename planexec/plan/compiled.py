"""The runnable form of a plan, and the visitor that walks it.

The linker (:mod:`planexec.plan.link`) compiles the frozen models a file was parsed
into (:mod:`planexec.plan.models`) into these nodes, once per file: each keeps the
model it came from (``spec``) and adds what was worked out from it, so a parsed plan
and a runnable plan are never the same object half-changed:

- its id (given, or the default ``<skill>_<n>``) and source position, with the
  ``file:line:column`` text the trace shows;
- its expressions compiled (the plan's lets written out);
- the resolved skill class, called plan and recovery plans;
- its failure routes (a route whose ``failure`` lists codes is one route per code);
- whether repeating it is harmless (every skill in it idempotent, thesis 5.1.6) and
  the skills it may run.

Nodes are immutable. ``accept`` hands a node to a :class:`PlanVisitor` (py_trees'
visitors: one walk over plans, loops, steps and routes that the executor, ``graph``
and the replay page share).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Literal

from pydantic import BaseModel, ValidationError

from planexec.errors import PlanError
from planexec.plan.expressions import Expression, Let
from planexec.plan.goal import Goal, GoalSpec, StartState
from planexec.plan.models import (
    Action,
    Limits,
    Loop,
    LoopStep,
    ParamSpec,
    Plan,
    PlanCallStep,
    Route,
    RouteMatch,
    SkillStep,
    Source,
)
from planexec.plan.params import bind

EMPTY: Mapping[str, Any] = MappingProxyType({})
"""A shared empty, read-only mapping (no expressions, no lets)."""


def _empty() -> Mapping[str, Any]:
    return EMPTY


def _where(source: Source | None) -> str | None:
    return str(source) if source is not None else None


@dataclass(frozen=True, slots=True, eq=False, kw_only=True)
class CompiledRoute:
    """A failure route ready for the handler: one failure code (or none) to match."""

    spec: Route
    """The route as written."""
    match: RouteMatch
    """``spec.match`` with one code of its ``failure`` list."""
    source: Source | None
    recovery: CompiledPlan | None = None
    """A ``recover`` route's plan, resolved (see :meth:`recovery_plan`)."""
    expressions: Mapping[str, Expression] = field(default_factory=_empty)
    """Recovery-plan argument name -> compiled expression."""
    resolve: Callable[[], CompiledPlan] | None = None
    """Resolves ``recovery`` on first use when it was left unresolved (the packaged
    policy's recovery plans: a run that never recovers imports none of their skills)."""
    where: str = field(init=False)
    """``file:line:column`` of the route (``<unknown>`` without a source)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "where", _where(self.source) or "<unknown>")

    @property
    def failure(self) -> str | None:
        """The one failure code the route matches (None: any)."""
        code = self.match.failure
        return code if isinstance(code, str) else None

    @property
    def action(self) -> Action:
        return self.spec.action

    @property
    def max(self) -> int | None:
        return self.spec.max

    @property
    def backoff(self) -> float | None:
        return self.spec.backoff

    @property
    def growth(self) -> float | None:
        return self.spec.growth

    @property
    def backoff_max(self) -> float | None:
        return self.spec.backoff_max

    @property
    def plan(self) -> str | None:
        return self.spec.plan

    @property
    def args(self) -> dict[str, Any]:
        return self.spec.args

    @property
    def then(self) -> Literal["retry", "resume"] | None:
        return self.spec.then

    @property
    def value(self) -> Any:
        return self.spec.value

    @property
    def message(self) -> str | None:
        return self.spec.message

    def recovery_plan(self) -> CompiledPlan | None:
        """The recovery plan, resolved now if it was left for first use."""
        if self.recovery is None and self.resolve is not None:
            object.__setattr__(self, "recovery", self.resolve())
        return self.recovery

    def wait_before(self, retry: int) -> float:
        """Seconds to wait before this route's ``retry``-th retry of a step (1: the
        first): ``backoff`` times ``growth`` to the power ``retry - 1``, at most
        ``backoff_max``."""
        spec = self.spec
        if not spec.backoff:
            return 0.0
        growth = spec.growth or 1.0
        wait = spec.backoff * growth ** min(max(retry - 1, 0), 64)
        return min(wait, spec.backoff_max) if spec.backoff_max is not None else wait

    def accept(self, visitor: PlanVisitor, *args: Any) -> Any:
        return visitor.visit_route(self, *args)


def expand_route(spec: Route, *, source: Source | None, recovery: CompiledPlan | None = None,
                 expressions: Mapping[str, Expression] = EMPTY,
                 resolve: Callable[[], CompiledPlan] | None = None
                 ) -> tuple[CompiledRoute, ...]:
    """The compiled routes of one written route: one per code of a ``failure`` list, in
    its order (each counts its own ``max``), else one. ``resolve`` instead of
    ``recovery``: the recovery plan resolved on first use."""
    codes = spec.match.failure
    if not isinstance(codes, tuple):
        return (CompiledRoute(spec=spec, match=spec.match, source=source, recovery=recovery,
                              expressions=expressions, resolve=resolve),)
    return tuple(CompiledRoute(spec=spec, match=spec.match.model_copy(update={"failure": c}),
                               source=source, recovery=recovery, expressions=expressions,
                               resolve=resolve)
                 for c in codes)


@dataclass(frozen=True, slots=True, eq=False, kw_only=True)
class Node:
    """What every step node has: a skill call, a plan call or a loop."""

    spec: SkillStep | PlanCallStep | LoopStep
    id: str
    source: Source | None
    when: Expression | None = None
    """The step runs only when this holds (None: always)."""
    on_failure: tuple[CompiledRoute, ...] = ()
    where: str | None = field(init=False)
    """``file:line:column`` of the step, for the trace."""
    idempotent: bool = field(init=False)
    """Repeating the step is harmless: every skill it may run is idempotent."""
    skills: frozenset[str] = field(init=False)
    """The skills the step may run (through loops and called plans)."""
    unit: str = field(init=False)
    """What the per-unit retry budget counts: the skill, ``plan:NAME`` or ``loop:ID``."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "where", _where(self.source))

    def _derived(self, idempotent: bool, skills: frozenset[str], unit: str) -> None:
        Node.__post_init__(self)
        object.__setattr__(self, "idempotent", idempotent)
        object.__setattr__(self, "skills", skills)
        object.__setattr__(self, "unit", unit)

    @property
    def guards(self) -> tuple[str, ...]:
        return self.spec.guards

    @property
    def doc(self) -> str | None:
        return self.spec.doc

    def with_routes(self, routes: tuple[CompiledRoute, ...]) -> Node:
        """This node with its failure routes (compiled after it, as they check it)."""
        return dataclasses.replace(self, on_failure=routes)

    def accept(self, visitor: PlanVisitor, *args: Any) -> Any:  # pragma: no cover
        raise NotImplementedError


@dataclass(frozen=True, slots=True, eq=False, kw_only=True)
class SkillNode(Node):
    """A skill call: the skill's class, its literal arguments validated once, and the
    ``"${expr}"`` ones compiled."""

    spec: SkillStep
    skill_class: Any
    """The registered Skill class."""
    expressions: Mapping[str, Expression] = field(default_factory=_empty)
    """Argument name -> compiled expression (empty when every argument is literal)."""
    static_args: BaseModel | None = None
    """The validated Args when every argument is literal (built once, at load)."""
    _args_json: Any = field(default=None, init=False, repr=False)

    @property
    def static_args_json(self) -> Any:
        """``static_args`` as the trace writes them (None without them): dumped on the
        first call and kept when the Args model is frozen, so a step run a thousand
        times is dumped once."""
        cached = self._args_json
        if cached is not None:
            return cached
        args = self.static_args
        if args is None:
            return None
        dumped = args.model_dump(mode="json")
        if args.model_config.get("frozen"):
            object.__setattr__(self, "_args_json", dumped)
        return dumped

    def __post_init__(self) -> None:
        self._derived(bool(self.skill_class.idempotent), frozenset((self.spec.skill,)),
                      self.spec.skill)

    @property
    def skill(self) -> str:
        return self.spec.skill

    @property
    def args(self) -> dict[str, Any]:
        return self.spec.args

    @property
    def save(self) -> str | None:
        return self.spec.save

    def make_args(self, names: Mapping[str, Any] | None = None) -> BaseModel:
        """The skill's validated Args: literal values, with ``"${expr}"`` ones evaluated
        against ``names``. Without expressions the same (load-time) instance is returned.
        A value of the wrong type raises PlanError naming the step."""
        if self.static_args is not None:
            return self.static_args
        values = dict(self.spec.args)
        for key, expr in self.expressions.items():
            values[key] = expr.evaluate(names or {})
        try:
            return self.skill_class.Args.model_validate(values)
        except ValidationError as exc:
            err = exc.errors()[0]
            loc = ".".join(str(p) for p in err.get("loc", ()))
            where = f"{self.where}: " if self.where else ""
            raise PlanError(f"{where}step {self.id!r}: argument {loc} of {self.skill}: "
                            f"{err.get('msg')} (got {err.get('input')!r})") from None

    def accept(self, visitor: PlanVisitor, *args: Any) -> Any:
        return visitor.visit_skill(self, *args)


@dataclass(frozen=True, slots=True, eq=False, kw_only=True)
class CallNode(Node):
    """A call of another plan, resolved."""

    spec: PlanCallStep
    target: CompiledPlan
    expressions: Mapping[str, Expression] = field(default_factory=_empty)
    """Argument name -> compiled expression."""

    def __post_init__(self) -> None:
        self._derived(self.target.idempotent, self.target.skills, f"plan:{self.spec.plan}")

    @property
    def plan(self) -> str:
        """The reference as written (a name or a relative path)."""
        return self.spec.plan

    @property
    def args(self) -> dict[str, Any]:
        return self.spec.args

    def accept(self, visitor: PlanVisitor, *args: Any) -> Any:
        return visitor.visit_call(self, *args)


@dataclass(frozen=True, slots=True, eq=False, kw_only=True)
class LoopBody:
    """A loop's body: its steps and its compiled ``until``."""

    spec: Loop
    condition: Expression
    steps: tuple[Node, ...]

    @property
    def until(self) -> str:
        """The condition as written."""
        return self.spec.until

    @property
    def max(self) -> int:
        return self.spec.max


@dataclass(frozen=True, slots=True, eq=False, kw_only=True)
class LoopNode(Node):
    """A feedback loop (thesis 5.2-5.4)."""

    spec: LoopStep
    loop: LoopBody

    def __post_init__(self) -> None:
        steps = self.loop.steps
        self._derived(all(s.idempotent for s in steps),
                      frozenset().union(*(s.skills for s in steps)), f"loop:{self.id}")

    def accept(self, visitor: PlanVisitor, *args: Any) -> Any:
        return visitor.visit_loop(self, *args)


@dataclass(frozen=True, slots=True, eq=False, kw_only=True)
class CompiledGoal:
    """A plan's goal with its expressions compiled (over the parameters alone)."""

    spec: Goal
    expressions: Mapping[str, Expression] = field(default_factory=_empty)
    """Field path (``at.0``, ``tolerance``) -> compiled expression."""
    more: tuple[CompiledGoal, ...] = ()
    """The plan's further goals (it states several: all must hold)."""

    @property
    def kind(self) -> str:
        return self.spec.kind

    @property
    def reads_start(self) -> bool:
        """Whether a goal's value comes from the scene at the start (``start``)."""
        return any("start" in e.names for g in (self, *self.more)
                   for e in g.expressions.values())

    def resolve(self, names: Mapping[str, Any], start: StartState | None = None) -> GoalSpec:
        """The goals with the run's parameter values ``names`` and the scene at the
        start (see Goal.resolve): the first, with the others as its ``also``."""
        first = self.spec.resolve(self.expressions, names, start)
        if not self.more:
            return first
        return first.with_also(tuple(g.spec.resolve(g.expressions, names, start)
                                     for g in self.more))


@dataclass(frozen=True, slots=True, eq=False, kw_only=True)
class CompiledPlan:
    """A plan ready to run: its steps and routes compiled, its parameters' values."""

    spec: Plan
    source: Source | None
    steps: tuple[Node, ...]
    on_failure: tuple[CompiledRoute, ...] = ()
    goal: CompiledGoal | None = None
    lets: Mapping[str, Let] = field(default_factory=_empty)
    depth: int = 0
    """How deep loops and plan calls nest inside it."""
    param_values: Mapping[str, Any] = field(default_factory=_empty)
    """Parameter values (defaults, then the run's overrides) in SI. Empty for a plan
    with a parameter that has no default (called plans: use bind)."""
    param_lines: Mapping[str, tuple[int, int]] = field(default_factory=_empty)
    """Parameter name -> line and column of its declaration (for override errors)."""
    idempotent: bool = field(init=False)
    skills: frozenset[str] = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "idempotent", all(s.idempotent for s in self.steps))
        object.__setattr__(self, "skills", frozenset().union(*(s.skills for s in self.steps)))

    @property
    def name(self) -> str:
        """The plan's name (shown in the call stack)."""
        return self.spec.plan

    @property
    def doc(self) -> str | None:
        return self.spec.doc

    @property
    def params(self) -> dict[str, ParamSpec]:
        return self.spec.params

    @property
    def limits(self) -> Limits:
        return self.spec.limits

    def with_values(self, values: Mapping[str, Any]) -> CompiledPlan:
        """This plan with the run's parameter values (the cached plan stays as it is)."""
        return dataclasses.replace(self, param_values=values)

    def bind(self, args: Mapping[str, Any]) -> dict[str, Any]:
        """Parameter values for a call with ``args`` (already evaluated), over the
        defaults. Raises PlanError for an unknown, missing or ill-typed argument."""
        try:
            return bind(self.spec.params, args)
        except (KeyError, ValueError) as exc:
            msg = exc.args[0] if exc.args else str(exc)
            where = f"{self.source}: " if self.source else ""
            raise PlanError(f"{where}calling plan {self.name!r}: {msg}") from None

    def accept(self, visitor: PlanVisitor, *args: Any) -> Any:
        return visitor.visit_plan(self, *args)


class PlanVisitor:
    """A walk over a compiled plan, in py_trees' style: ``node.accept(visitor, *args)``
    calls the visitor's method for that kind of node with the same ``args``.

    The methods here walk down and return None: a plan's steps then its routes, a
    loop's body then its routes, a step's routes; a called plan's steps and a recovery
    plan are not entered (override ``visit_call`` / ``visit_route`` to go in). The
    executor overrides the step methods to run them, ``graph`` and the replay page to
    draw them.
    """

    def visit_plan(self, plan: CompiledPlan, *args: Any) -> Any:
        for step in plan.steps:
            step.accept(self, *args)
        for route in plan.on_failure:
            route.accept(self, *args)

    def visit_skill(self, step: SkillNode, *args: Any) -> Any:
        for route in step.on_failure:
            route.accept(self, *args)

    def visit_call(self, step: CallNode, *args: Any) -> Any:
        for route in step.on_failure:
            route.accept(self, *args)

    def visit_loop(self, step: LoopNode, *args: Any) -> Any:
        for inner in step.loop.steps:
            inner.accept(self, *args)
        for route in step.on_failure:
            route.accept(self, *args)

    def visit_route(self, route: CompiledRoute, *args: Any) -> Any:
        return None


class _Steps(PlanVisitor):
    def __init__(self) -> None:
        self.found: list[Node] = []

    def visit_skill(self, step: SkillNode, *args: Any) -> Any:
        self.found.append(step)

    def visit_call(self, step: CallNode, *args: Any) -> Any:
        self.found.append(step)

    def visit_loop(self, step: LoopNode, *args: Any) -> Any:
        self.found.append(step)
        for inner in step.loop.steps:
            inner.accept(self)


def walk_steps(steps: tuple[Node, ...] | list[Node]) -> Iterator[Node]:
    """Every step of ``steps`` and, inside loops, theirs, in order (called plans are
    not entered)."""
    walker = _Steps()
    for step in steps:
        step.accept(walker)
    return iter(walker.found)


__all__ = ["EMPTY", "CallNode", "CompiledGoal", "CompiledPlan", "CompiledRoute", "LoopBody",
           "LoopNode", "Node", "PlanVisitor", "SkillNode", "expand_route", "walk_steps"]
