"""planexec.plan: the plan language (parsed models, the compiled form, expressions, the
library that loads plans)."""

from planexec.plan.compiled import (
    CallNode,
    CompiledPlan,
    CompiledRoute,
    LoopNode,
    Node,
    PlanVisitor,
    SkillNode,
)
from planexec.plan.expressions import Expression, compile_expression
from planexec.plan.loader import parse_plan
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
from planexec.plan.resolve import PlanLibrary, load_plan
from planexec.plan.schema import plan_json_schema

__all__ = [
    "CallNode",
    "CompiledPlan",
    "CompiledRoute",
    "Expression",
    "LoopNode",
    "Node",
    "PlanLibrary",
    "PlanVisitor",
    "SkillNode",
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
