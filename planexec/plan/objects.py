"""Object names checked before the arm moves: literal object names in a plan (and in the
plans it calls), and the run's ``object`` parameters, against the objects the robot's
world model starts with (its scene analysis, thesis 5.1.6).

``onto: tabel`` would otherwise validate and fail many skill calls later, deep in a
skill, with "no object 'tabel' in the world model"; here it is a PlanError naming the
step's file and line, with the closest name.
"""

from __future__ import annotations

from collections.abc import Collection, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from planexec.errors import PlanError, did_you_mean
from planexec.plan.compiled import (
    CallNode,
    CompiledPlan,
    CompiledRoute,
    LoopNode,
    PlanVisitor,
    SkillNode,
)
from planexec.plan.models import Source

OBJECT_ARGS = ("object", "onto", "into", "ignore")
"""Skill arguments that name a world-model object (a skill class may say otherwise with
an ``object_args`` tuple)."""
NOT_OBJECTS = frozenset({"table"})
"""Names an object argument may take that are not objects (``onto: table``)."""


@dataclass(frozen=True)
class NamedObject:
    """One literal object name in a plan: the name, where, and what wrote it."""

    name: str
    source: Source | None
    what: str


def _literal(value: Any) -> str | None:
    return value if isinstance(value, str) and "${" not in value else None


class _Names(PlanVisitor):
    """Collects the literal object names of a plan and of every plan it calls."""

    def __init__(self) -> None:
        self.found: list[NamedObject] = []
        self._seen: set[int] = set()

    def plan(self, plan: CompiledPlan) -> None:
        if id(plan) in self._seen:
            return
        self._seen.add(id(plan))
        goal = plan.goal
        if goal is not None:
            for key in ("object", "on", "into"):
                name = _literal(getattr(goal.spec, key))
                if name is not None and key not in goal.expressions:
                    self.found.append(NamedObject(name, plan.source, f"goal {key}"))
        plan.accept(self)

    def _args(self, args: Mapping[str, Any], expressions: Collection[str],
              keys: Collection[str], source: Source | None, what: str) -> None:
        for key in keys:
            name = _literal(args.get(key))
            if name is not None and key not in expressions:
                self.found.append(NamedObject(name, source, f"{what}: {key}"))

    def visit_skill(self, step: SkillNode, *args: Any) -> Any:
        keys = getattr(step.skill_class, "object_args", OBJECT_ARGS)
        self._args(step.args, step.expressions, keys, step.source,
                   f"step {step.id!r} ({step.skill})")
        super().visit_skill(step)

    def visit_call(self, step: CallNode, *args: Any) -> Any:
        self._args(step.args, step.expressions, _object_params(step.target), step.source,
                   f"step {step.id!r} (plan {step.target.name})")
        self.plan(step.target)
        super().visit_call(step)

    def visit_loop(self, step: LoopNode, *args: Any) -> Any:
        super().visit_loop(step)

    def visit_route(self, route: CompiledRoute, *args: Any) -> Any:
        if route.recovery is not None:
            self._args(route.args, route.expressions, _object_params(route.recovery),
                       route.source, f"recovery plan {route.recovery.name}")
            self.plan(route.recovery)


def _object_params(plan: CompiledPlan) -> list[str]:
    return [n for n, spec in plan.params.items() if spec.type == "object"]


def literal_object_names(plan: CompiledPlan) -> Iterator[NamedObject]:
    """Every literal object name in ``plan`` and the plans it calls or recovers with."""
    names = _Names()
    names.plan(plan)
    return iter(names.found)


def _unknown(name: str, known: Collection[str]) -> str:
    everything = sorted({*known, *NOT_OBJECTS})
    same = [n for n in everything if n.lower() == name.lower()]  # 'b' for 'B' first
    hint = f" (did you mean {same[0]!r}?)" if same else did_you_mean(name, everything)
    return (f"{name!r} is not an object in the scene{hint}; its objects: "
            f"{', '.join(sorted(known)) or 'none'}")


def check_object_names(plan: CompiledPlan, known: Collection[str],
                       given: Mapping[str, Any] = {}) -> None:
    """Raise PlanError for the first object name ``plan`` uses that is not in ``known``:
    a value of one of its ``object`` parameters (``given``: the ``-p`` values, for the
    message) or a literal name in it or a plan it calls."""
    allowed = {*known, *NOT_OBJECTS}
    src = plan.source
    for name in _object_params(plan):
        value = plan.param_values.get(name)
        if isinstance(value, str) and value not in allowed:
            line, col = plan.param_lines.get(name, (src.line if src else None,
                                                    src.column if src else None))
            how = f" (given as -p {name}={given[name]})" if name in given else " (its default)"
            raise PlanError(f"parameter {name!r}{how}: {_unknown(value, known)}",
                            file=src.file if src else None, line=line, column=col)
    for found in literal_object_names(plan):
        if found.name not in allowed:
            s = found.source
            raise PlanError(f"{found.what}: {_unknown(found.name, known)}",
                            file=s.file if s else None, line=s.line if s else None,
                            column=s.column if s else None)


__all__ = ["NOT_OBJECTS", "OBJECT_ARGS", "NamedObject", "check_object_names",
           "literal_object_names"]
