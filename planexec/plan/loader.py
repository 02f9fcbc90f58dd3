"""Reading one plan file: YAML with positions, key checks, pydantic validation.

The result is the frozen models of :mod:`planexec.plan.models`. Semantic checks that
need the skill registry or other plans (skills, arguments, names, lets, sub-plans,
routes) are the linker's, which compiles the models into the runnable form
(:mod:`planexec.plan.link`); finding, loading and caching plan files is the library's
(:mod:`planexec.plan.resolve`, ``load_plan``). Every error is a PlanError naming file,
line and column, and what was expected.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from planexec.errors import PlanError, did_you_mean
from planexec.plan.goal import Goal
from planexec.plan.models import (
    STEP_TAGS,
    Limits,
    Loop,
    LoopStep,
    ParamSpec,
    Plan,
    PlanCallStep,
    Route,
    RouteMatch,
    SkillStep,
)
from planexec.yamlio import Marks, load_yaml, validation_error

Path_ = tuple[str | int, ...]

_STEP_MODELS: dict[str, type[BaseModel]] = {
    "skill": SkillStep, "plan": PlanCallStep, "loop": LoopStep,
}


def _keys(model: type[BaseModel]) -> list[str]:
    return list(model.model_fields)


def _unknown_key(marks: Marks, path: Path_, key: Any, allowed: Sequence[str],
                 what: str) -> PlanError:
    hint = did_you_mean(str(key), allowed)
    return marks.error(PlanError, f"unknown key {key!r} in {what}{hint}; expected one of: "
                       f"{', '.join(allowed)}", (*path, key), key=True)


def _check_mapping(data: Any, marks: Marks, path: Path_, model: type[BaseModel],
                   what: str) -> bool:
    """Unknown keys of a mapping that should be ``model``; False if not a mapping."""
    if not isinstance(data, dict):
        return False
    allowed = _keys(model)
    for k in data:
        if k not in allowed:
            raise _unknown_key(marks, path, k, allowed, what)
    return True


def _check_routes(data: Any, marks: Marks, path: Path_) -> None:
    if not isinstance(data, list):
        return
    for i, r in enumerate(data):
        if _check_mapping(r, marks, (*path, i), Route, "a failure route") and isinstance(
                r.get("match"), dict):
            _check_mapping(r["match"], marks, (*path, i, "match"), RouteMatch, "a route match")


def _check_steps(data: Any, marks: Marks, path: Path_) -> None:
    """Step kinds, unknown keys and loops without ``max``, with precise messages."""
    if not isinstance(data, list):
        return
    for i, step in enumerate(data):
        p = (*path, i)
        if not isinstance(step, dict):
            raise marks.error(PlanError, "a step must be a mapping with a 'skill', 'plan' or "
                              "'loop' key", p)
        kinds = [k for k in _STEP_MODELS if k in step]
        if len(kinds) != 1:
            msg = (f"a step has exactly one of 'skill', 'plan' or 'loop', this one has "
                   f"{' and '.join(repr(k) for k in kinds)}" if kinds else
                   "a step needs one of the keys 'skill' (call a skill), 'plan' (call a plan) "
                   "or 'loop' (repeat steps until a condition)")
            raise marks.error(PlanError, msg, p)
        kind = kinds[0]
        _check_mapping(step, marks, p, _STEP_MODELS[kind], f"a {kind} step")
        _check_routes(step.get("on_failure"), marks, (*p, "on_failure"))
        if kind == "loop":
            loop = step["loop"]
            if _check_mapping(loop, marks, (*p, "loop"), Loop, "a loop"):
                if "max" not in loop:
                    raise marks.error(PlanError, "a loop needs 'max' (the most iterations "
                                      "before it fails with 'tolerance'); e.g. max: 5",
                                      (*p, "loop"), key=True)
                if "until" not in loop:
                    raise marks.error(PlanError, "a loop needs 'until' (the condition that "
                                      "ends it, checked after each iteration)", (*p, "loop"),
                                      key=True)
                _check_steps(loop.get("steps"), marks, (*p, "loop", "steps"))


def _check_goal(goal: Any, marks: Marks, path: Path_ = ("goal",)) -> None:
    """Unknown goal keys (of each goal of a list); YAML 1.1 reads a bare ``on:`` key as
    true: map it back."""
    if isinstance(goal, list):
        for i, one in enumerate(goal):
            _check_goal(one, marks, (*path, i))
        return
    if not isinstance(goal, dict):
        return
    if True in goal and "on" not in goal:
        goal["on"] = goal.pop(True)
        for table in (marks.values, marks.keys):
            if (*path, True) in table:
                table[(*path, "on")] = table[(*path, True)]
    _check_mapping(goal, marks, path, Goal, "a goal")


def parse_plan(source: str | Path, *, text: str | None = None) -> tuple[Plan, Marks]:
    """One plan file, validated against the schema (no registry or sub-plan checks)."""
    data, marks = load_yaml(source, text=text, error_cls=PlanError)
    if not isinstance(data, dict):
        raise marks.error(PlanError, "a plan file is a mapping with 'plan:' and 'steps:'", ())
    _check_mapping(data, marks, (), Plan, "a plan")
    if "plan" not in data:
        raise marks.error(PlanError, "missing required key 'plan' (the plan's name)", ())
    if "steps" not in data:
        raise marks.error(PlanError, "missing required key 'steps' (the list of steps)", ())
    params = data.get("params")
    if isinstance(params, dict):
        for name, spec in params.items():
            if not isinstance(name, str) or not name.isidentifier():
                raise marks.error(PlanError, f"parameter name {name!r} must be an identifier",
                                  ("params", name), key=True)
            _check_mapping(spec, marks, ("params", name), ParamSpec, "a parameter")
    _check_steps(data.get("steps"), marks, ("steps",))
    _check_routes(data.get("on_failure"), marks, ("on_failure",))
    _check_goal(data.get("goal"), marks)
    _check_mapping(data.get("limits"), marks, ("limits",), Limits, "limits")
    try:
        plan = Plan.model_validate(data)
    except ValidationError as exc:
        raise validation_error(_Untagged(exc), marks, PlanError) from None  # type: ignore
    return plan, marks


class _Untagged:
    """A ValidationError's errors without the step-union tags in their locations."""

    def __init__(self, exc: ValidationError) -> None:
        self._exc = exc

    def errors(self) -> list[Any]:
        tags = set(STEP_TAGS.values())
        return [{**e, "loc": tuple(p for p in e.get("loc", ()) if p not in tags)}
                for e in self._exc.errors()]
