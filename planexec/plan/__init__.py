"""planexec.plan: the plan language (schema, YAML loading, expressions, resolution)."""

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

__all__ = [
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
