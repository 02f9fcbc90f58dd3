"""The plan-file schema: pydantic models of plans, steps, loops and failure routes.

A plan file is a YAML mapping validated by :class:`Plan`. Steps are one of three
kinds, told apart by the key they carry (``skill:``, ``plan:`` or ``loop:``): a
discriminated union, so a bad step is reported against the kind it claims to be.

The models hold what the user wrote, frozen: the loader (``planexec.plan.loader``)
parses a file into them, and the linker (``planexec.plan.link``) compiles them into
the separate runnable form of ``planexec.plan.compiled`` (source positions, default
ids, compiled expressions, resolved skills, sub-plans and recovery plans), never
changing them.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    Tag,
    field_validator,
    model_validator,
)

from planexec.plan.goal import Goal
from planexec.units import Duration

RuleName = Literal["I", "II", "III", "IV", "V"]
"""The guard rules of thesis 5.1.6."""

ParamType = Literal["length", "angle", "number", "int", "bool", "string", "object"]
"""Types a plan parameter may have; ``object`` names a world-model object (a cube)."""

Action = Literal["retry", "recover", "answer", "escalate", "abort"]
"""What the failure handler does when a route matches (thesis 7.2.5)."""


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)


def _some_steps(steps: tuple[Any, ...]) -> tuple[Any, ...]:
    """One step at least (checked after the steps themselves, so that a bad step is the
    one error reported)."""
    if not steps:
        raise ValueError("at least one step is needed")
    return steps



class Source(_Model):
    """Where a plan element was written: for errors and traces."""

    file: str
    line: int | None = None
    column: int | None = None

    def __str__(self) -> str:
        parts = [p for p in (self.file, self.line, self.column) if p is not None]
        return ":".join(str(p) for p in parts)


class ParamSpec(_Model):
    """A typed plan parameter with a default; ``-p name=value`` overrides it."""

    type: ParamType
    default: Any = None
    """Required unless the caller always passes the value (a sub-plan argument)."""
    doc: str | None = None


class AttemptRange(_Model):
    """Attempt numbers ``min <= attempt <= max`` (1 is the first try)."""

    min: int = Field(1, ge=1)
    max: int | None = Field(None, ge=1)


class RouteMatch(_Model):
    """Which failures a route applies to; every given key must match.

    ``failure`` is a failure code; a parent code matches its children
    (``hardware`` matches ``hardware.arm_stopped``); a list of codes is short for the
    same route written once per code, in the order given (each with its own ``max``).
    ``skill`` is the failing skill's name. ``stack`` is a glob (``*`` any one element,
    ``**`` any run of elements) over the call stack joined with "/" (plan names, then the
    skill).
    ``attempt: N`` matches attempt N and later; ``attempt: {min, max}`` a range.
    ``rule`` matches the guard rule of a guard violation.
    """

    failure: str | tuple[str, ...] | None = None
    skill: str | None = None
    stack: str | None = None
    attempt: int | AttemptRange | None = None
    rule: RuleName | None = None

    @field_validator("attempt")
    @classmethod
    def _attempt_positive(cls, v: int | AttemptRange | None) -> int | AttemptRange | None:
        if isinstance(v, int) and v < 1:
            raise ValueError("attempt counts from 1")
        return v


class Route(_Model):
    """A failure-routing rule: when ``match`` holds, take ``action``.

    - ``retry``: repeat the failed skill (idempotent skills only), at most ``max``
      times, waiting ``backoff`` before the first retry and ``growth`` times longer
      before each further one, never longer than ``backoff_max`` (a transient that
      lasts a while, a burst of pot noise, is outlasted by a bounded, growing wait).
    - ``recover``: run the recovery plan ``plan`` (with ``args``), then ``then``:
      ``retry`` the failed step or ``resume`` after it.
    - ``answer``: the failure is the step's result; ``value`` is bound as the
      step's saved result (thesis 7.2.5).
    - ``escalate``: fail the enclosing step, this failure chained as the cause.
    - ``abort``: stop the run safely.
    """

    match: RouteMatch = Field(default_factory=RouteMatch)
    action: Action
    max: int | None = Field(None, ge=1)
    backoff: Duration | None = Field(None, ge=0.0)
    """Seconds to wait before the route's first retry."""
    growth: float | None = Field(None, ge=1.0, le=10.0)
    """Each further retry by the route waits this many times longer (default 1)."""
    backoff_max: Duration | None = Field(None, gt=0.0)
    """The longest wait a growing backoff reaches (required with ``growth`` over 1)."""
    plan: str | None = None
    args: dict[str, Any] = Field(default_factory=dict)
    then: Literal["retry", "resume"] | None = None
    """A recover route's next move; ``retry`` when not written."""
    value: Any = None
    message: str | None = Field(None, min_length=1)
    """Why the plan routes this failure so, in words: shown in the run's summary, its
    report and ``planexec explain`` when the route decides (an ``abort`` the plan
    chose says why)."""

    @model_validator(mode="before")
    @classmethod
    def _then_retry(cls, data: Any) -> Any:
        if isinstance(data, dict) and data.get("action") == "recover" and "then" not in data:
            return {**data, "then": "retry"}
        return data

    @model_validator(mode="after")
    def _fields_fit_action(self) -> Route:
        a = self.action
        if a == "recover" and not self.plan:
            raise ValueError("a recover route needs `plan:` (the recovery plan to run)")
        wrong = [k for k, ok in (("plan", a == "recover"), ("then", a == "recover"),
                                 ("args", a == "recover"), ("value", a == "answer"),
                                 ("backoff", a in ("retry", "recover")),
                                 ("growth", a in ("retry", "recover")),
                                 ("backoff_max", a in ("retry", "recover")),
                                 ("max", a in ("retry", "recover")))
                 if k in self.model_fields_set and not ok]
        if wrong:
            raise ValueError(f"`{wrong[0]}:` does not apply to a {a} route")
        self._check_backoff()
        return self

    def _check_backoff(self) -> None:
        """A growing backoff starts somewhere and is bounded."""
        given = self.model_fields_set
        for key in ("growth", "backoff_max"):
            if key in given and self.backoff is None:
                raise ValueError(f"`{key}:` needs `backoff:` (the first wait)")
        if (self.growth or 1.0) > 1.0 and self.backoff_max is None:
            raise ValueError("a growing backoff needs `backoff_max:` (the longest wait)")
        if self.backoff_max is not None and self.backoff is not None \
                and self.backoff_max < self.backoff:
            raise ValueError(f"`backoff_max:` ({self.backoff_max:g} s) is shorter than "
                             f"`backoff:` ({self.backoff:g} s)")


class _StepBase(_Model):
    id: str | None = None
    """Unique in the plan; default ``<skill-or-plan-lowercase>_<n>`` (the linker's)."""
    doc: str | None = None
    guards: tuple[RuleName, ...] = ()
    """Guard rules checked before this step, added to the skill's own."""
    on_failure: tuple[Route, ...] = ()
    """Step-level routes, tried before the plan's."""
    when: str | None = None
    """A condition: the step runs only when it holds, else it is skipped (a feedback
    loop's correction runs only while the error is above the threshold, 5.2 e)."""


class SkillStep(_StepBase):
    """Call a skill with arguments; ``save`` binds its Result for later conditions."""

    skill: str
    args: dict[str, Any] = Field(default_factory=dict)
    """Literal values (validated at load) or ``"${expr}"`` strings (evaluated at run)."""
    save: str | None = None


class PlanCallStep(_StepBase):
    """Call another plan, by name (plans folders) or relative path (``./x.yaml``)."""

    plan: str
    args: dict[str, Any] = Field(default_factory=dict)
    """Values for the called plan's params; ``"${expr}"`` allowed."""


class Loop(_Model):
    """Repeat ``steps`` until ``until`` holds (checked after each iteration), at most
    ``max`` times (the thesis' feedback loops, 5.2-5.4)."""

    until: str
    max: int = Field(ge=1)
    steps: Annotated[tuple[Step, ...], AfterValidator(_some_steps)] = Field(
        json_schema_extra={"minItems": 1})


class LoopStep(_StepBase):
    """A feedback loop; running out of ``max`` raises ToleranceNotReached."""

    loop: Loop


STEP_TAGS = {"skill": "SkillStep", "plan": "PlanCallStep", "loop": "LoopStep"}
"""The key that tells a step's kind -> its union tag (tags never collide with keys)."""


def _step_kind(v: Any) -> str | None:
    if isinstance(v, dict):
        for key, tag in STEP_TAGS.items():
            if key in v:
                return tag
        return None
    if isinstance(v, _StepBase):
        return type(v).__name__
    return None


Step = Annotated[
    Annotated[SkillStep, Tag("SkillStep")]
    | Annotated[PlanCallStep, Tag("PlanCallStep")]
    | Annotated[LoopStep, Tag("LoopStep")],
    Discriminator(
        _step_kind,
        custom_error_type="step_kind",
        custom_error_message="a step needs one of the keys 'skill', 'plan' or 'loop'",
    ),
]
"""One step: a skill call, a plan call or a loop (told apart by their key)."""


class Limits(_Model):
    """A run's budget (``limits:`` of the plan run, or ``planexec run --max-steps``...):
    when one is used up the run is stopped safely with failure code ``budget``. Unset
    ones take the defaults of :mod:`planexec.exec.budget`, which no real plan reaches;
    the command line's flags win over the plan's values. Only the plan run's own
    ``limits:`` count, not those of plans it calls."""

    max_steps: int | None = Field(None, ge=1)
    """Skill calls and loop iterations."""
    max_sim_time: Duration | None = Field(None, gt=0)
    """Simulated seconds (``"30 min"``)."""
    max_wall_time: Duration | None = Field(None, gt=0)
    """Seconds of real time."""


class Plan(_Model):
    """A task plan: typed parameters, named expressions, steps and plan-level routes."""

    plan: str
    """The plan's name (shown in the call stack)."""
    doc: str | None = None
    params: dict[str, ParamSpec] = Field(default_factory=dict)
    let: dict[str, str] = Field(default_factory=dict)
    """Named expressions: a name here stands for its expression wherever the plan's
    expressions use it (worked out at each use, with the names bound there)."""
    steps: Annotated[tuple[Step, ...], AfterValidator(_some_steps)] = Field(
        json_schema_extra={"minItems": 1})
    on_failure: tuple[Route, ...] = ()
    goal: Goal | Annotated[tuple[Goal, ...], Field(min_length=1)] | None = None
    """What the plan claims to achieve, for the evaluator (planexec.plan.goal): one goal,
    or a list that must all hold; the robot never reads it."""
    limits: Limits = Field(default_factory=Limits)
    """The run's budget when this plan is the one run."""


# Loop and LoopStep (whose steps name Step, defined after them) are left incomplete: Plan
# validates them inline, as part of its own schema, and pydantic builds their own
# validators on first use of their own (a run never makes one: building them here, once
# more over the whole step union, cost every run ~2 ms of import for nothing).
