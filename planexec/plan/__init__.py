"""planexec.plan: the plan language (schema, YAML loading, expressions, resolution)."""

from planexec.plan.expressions import Expression, compile_expression
from planexec.plan.loader import load_plan, parse_plan
from planexec.plan.mermaid import plan_to_mermaid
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
from planexec.plan.schema import plan_json_schema

__all__ = [
    "Expression",
    "PlanLibrary",
    "compile_expression",
    "load_plan",
    "parse_plan",
    "plan_json_schema",
    "plan_to_mermaid",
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
