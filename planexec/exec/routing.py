"""Failure-routing rules: matching a failure against a route, and the default policy.

A route matches when every key it gives matches (thesis 7.2.5 handled
declaratively): ``failure`` by code family (a parent code matches its children),
``skill`` by name, ``rule`` by the broken guard rule, ``attempt`` by count, and
``stack`` by a glob over the call stack (plan names, then the skill).

Stack globs: elements are separated by "/", ``*`` (and any fnmatch pattern such
as ``FIND_*``) matches one element, ``**`` any run of elements (also none). A
pattern matches the *end* of the stack, so ``GRASP/FIND_HAND`` matches a
FIND_HAND called by GRASP wherever GRASP itself was called from; a pattern that
starts with "/" is anchored at the top plan as well.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from fnmatch import fnmatchcase
from functools import cache
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from planexec.errors import PlanError, RobotFailure
from planexec.plan.compiled import CompiledPlan, CompiledRoute, expand_route
from planexec.plan.expressions import embedded
from planexec.plan.link import failure_codes
from planexec.plan.models import AttemptRange, Route, RouteMatch, Source
from planexec.plan.resolve import PlanLibrary
from planexec.yamlio import Marks, load_yaml, validation_error


@dataclass(frozen=True, slots=True)
class FailureView:
    """The facts of one failure that routes match on."""

    codes: tuple[str, ...]
    """The failure's code and its parents' (``RobotFailure.family()``)."""
    skill: str | None
    stack: tuple[str, ...]
    attempt: int
    rule: str | None = None

    @classmethod
    def of(cls, failure: RobotFailure, *, skill: str | None, stack: tuple[str, ...],
           attempt: int) -> FailureView:
        rule = failure.details.get("rule")
        return cls(tuple(type(failure).family()), skill, stack, attempt,
                   str(rule) if rule is not None else None)


@cache
def _split(pattern: str) -> tuple[bool, tuple[str, ...]]:
    anchored = pattern.startswith("/")
    parts = tuple(p for p in pattern.strip("/").split("/") if p)
    return anchored, parts


def _glob(parts: tuple[str, ...], stack: tuple[str, ...]) -> bool:
    if not parts:
        return not stack
    head, rest = parts[0], parts[1:]
    if head == "**":
        return any(_glob(rest, stack[i:]) for i in range(len(stack) + 1))
    return bool(stack) and fnmatchcase(stack[0], head) and _glob(rest, stack[1:])


def stack_matches(pattern: str, stack: tuple[str, ...]) -> bool:
    """Whether the call-stack glob ``pattern`` matches ``stack`` (see module doc)."""
    anchored, parts = _split(pattern)
    if not anchored:
        parts = ("**", *parts)
    return _glob(parts, stack)


def attempt_matches(spec: int | AttemptRange | None, attempt: int) -> bool:
    if spec is None:
        return True
    if isinstance(spec, int):
        return attempt >= spec
    return attempt >= spec.min and (spec.max is None or attempt <= spec.max)


def route_matches(match: RouteMatch, view: FailureView) -> bool:
    """Whether every key ``match`` gives holds for the failure ``view``."""
    if match.failure is not None and match.failure not in view.codes:
        return False
    if match.skill is not None and match.skill != view.skill:
        return False
    if match.rule is not None and match.rule != view.rule:
        return False
    if not attempt_matches(match.attempt, view.attempt):
        return False
    return match.stack is None or stack_matches(match.stack, view.stack)


def route_source(route: CompiledRoute) -> str:
    """``file:line:column`` of a route, for traces and explanations."""
    return route.where


# ------------------------------------------------------------------------ the policy


class Budgets(BaseModel):
    """Retry budgets that stop retry storms: per run, and per skill over the run."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    run: int = Field(20, ge=0)
    skill: int = Field(8, ge=0)
    default_max: int = Field(3, ge=1)
    """Retries a route allows when it gives no ``max``."""


class PolicyFile(BaseModel):
    """A policy file as written."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    policy: str
    doc: str | None = None
    budgets: Budgets = Field(default_factory=Budgets)
    on_failure: tuple[Route, ...] = ()


@dataclass(frozen=True, slots=True)
class Policy:
    """The default routing policy, compiled: routes tried after every plan's own."""

    spec: PolicyFile
    on_failure: tuple[CompiledRoute, ...]

    @property
    def name(self) -> str:
        return self.spec.policy

    @property
    def budgets(self) -> Budgets:
        return self.spec.budgets


DEFAULT_POLICY = "policy.yaml"


def load_policy(path: str | Path | None = None) -> Policy:
    """The policy file at ``path``, or the packaged default (planexec/data/policy.yaml)."""
    if path is None:
        return _default_policy()
    return _load_policy(str(path), None, Path(path).resolve().parent)


@cache
def _default_policy() -> Policy:
    path = Path(__file__).resolve().parent.parent / "data" / DEFAULT_POLICY
    return _load_policy(f"planexec/data/{DEFAULT_POLICY}", path.read_text(encoding="utf-8"),
                        None, resolve_later=True)


def _recovery(route: Route, marks: Marks, at: tuple[str | int, ...],
              base: Path | None) -> Callable[[], CompiledPlan]:
    """What resolves a policy's recovery plan, looked up next to the policy and among the
    built-in plans (thesis 5.1.6: a missing rule III correction is found, then the step
    retried); its arguments are checked now."""
    if route.plan is None:
        raise marks.error(PlanError, "a recover route needs a 'plan'", at)
    for key, value in route.args.items():
        if embedded(value) is not None:
            raise marks.error(PlanError, "policy routes take literal recovery arguments "
                              "only (there is no plan scope to evaluate in)",
                              (*at, "args", key))
    plan = route.plan
    return cache(lambda: PlanLibrary().resolve_call(plan, base, marks, (*at, "plan")))


def _load_policy(name: str, text: str | None, base: Path | None, *,
                 resolve_later: bool = False) -> Policy:
    """A policy compiled. A policy file's recovery plans are resolved now (bad input found
    before anything moves); ``resolve_later`` (the packaged policy, its recovery plans
    tested) on first use, so a run that never recovers imports none of their skills."""
    data, marks = load_yaml(name, text=text, error_cls=PlanError)
    if not isinstance(data, dict):
        raise marks.error(PlanError, "a policy file is a mapping with 'policy' and 'on_failure'")
    try:
        spec = PolicyFile.model_validate(data)
    except ValidationError as exc:
        raise validation_error(exc, marks, PlanError) from None
    known = failure_codes()
    routes: list[CompiledRoute] = []
    for i, route in enumerate(spec.on_failure):
        at = ("on_failure", i)
        pos = marks.find(at) or (None, None)
        resolve = _recovery(route, marks, at, base) if route.action == "recover" else None
        recovery = resolve() if resolve is not None and not resolve_later else None
        code = route.match.failure
        for j, c in enumerate((code,) if isinstance(code, str) else code or ()):
            if c not in known:
                where = (*at, "match", "failure", *(() if isinstance(code, str) else (j,)))
                raise marks.error(PlanError, f"unknown failure code {c!r}; known: "
                                  f"{', '.join(sorted(known))}", where)
        if code == ():
            raise marks.error(PlanError, "an empty failure list matches nothing",
                              (*at, "match", "failure"))
        routes.extend(expand_route(route, source=Source(file=name, line=pos[0],
                                                        column=pos[1]), recovery=recovery,
                                   resolve=None if recovery is not None else resolve))
    return Policy(spec, tuple(routes))


def describe_route(route: CompiledRoute) -> dict[str, Any]:
    """A route as JSON for the trace: what it matched on and what it said."""
    out: dict[str, Any] = {"action": route.action, "source": route_source(route),
                           "match": route.match.model_dump(exclude_none=True, mode="json")}
    for key in ("max", "plan", "then", "message"):
        value = getattr(route, key)
        if value is not None:
            out[key] = value
    for key in ("backoff", "growth", "backoff_max"):
        value = getattr(route, key)
        if value is not None:
            out[key] = value
    return out
