"""planexec.plan: the plan language (schema, YAML loading, expressions, resolution)."""

from planexec.plan.expressions import Expression, compile_expression
from planexec.plan.loader import load_plan, parse_plan
from planexec.plan.models import (
    AttemptRange,
    Loop,
    LoopStep,
    ParamSpec,
    Plan,
    PlanCallStep,
    Route,
    RouteMatch,
    SkillStep,
    Source,
    Step,
)
from planexec.plan.resolve import PlanLibrary

__all__ = [
    "Expression",
    "PlanLibrary",
    "compile_expression",
    "load_plan",
    "parse_plan",
    "AttemptRange",
    "Loop",
    "LoopStep",
    "ParamSpec",
    "Plan",
    "PlanCallStep",
    "Route",
    "RouteMatch",
    "SkillStep",
    "Source",
    "Step",
]
