"""The plan-file schema: pydantic models of plans, steps, loops and failure routes.

A plan file is a YAML mapping validated by :class:`Plan`. Steps are one of three
kinds, told apart by the key they carry (``skill:``, ``plan:`` or ``loop:``): a
discriminated union, so a bad step is reported against the kind it claims to be.

The models hold what the user wrote. The loader (``planexec.plan.loader``) adds,
as private attributes, what it worked out: source positions, compiled
expressions, the resolved sub-plans and recovery plans, and the default ids.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    PrivateAttr,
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


_NO_EXPRS: Any = MappingProxyType({})
"""Shared read-only default of the compiled-expression maps (no per-step factory call)."""


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class Source(_Model):
    """Where a plan element was written: for errors and traces."""

    model_config = ConfigDict(extra="forbid", frozen=True)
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
    (``hardware`` matches ``hardware.arm_stopped``). ``skill`` is the failing
    skill's name. ``stack`` is a glob (``*`` any one element, ``**`` any run of
    elements) over the call stack joined with "/" (plan names, then the skill).
    ``attempt: N`` matches attempt N and later; ``attempt: {min, max}`` a range.
    ``rule`` matches the guard rule of a guard violation.
    """

    failure: str | None = None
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
    value: Any = None

    _source: Source | None = PrivateAttr(None)
    _recovery: Plan | None = PrivateAttr(None)
    _exprs: dict[str, Any] | None = PrivateAttr(None)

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
        if a == "recover" and self.then is None:
            self.then = "retry"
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

    def wait_before(self, retry: int) -> float:
        """Seconds to wait before this route's ``retry``-th retry of a step (1: the
        first): ``backoff`` times ``growth`` to the power ``retry - 1``, at most
        ``backoff_max``."""
        if not self.backoff:
            return 0.0
        growth = self.growth or 1.0
        wait = self.backoff * growth ** min(max(retry - 1, 0), 64)
        return min(wait, self.backoff_max) if self.backoff_max is not None else wait

    @property
    def expressions(self) -> dict[str, Any]:
        """Recovery-plan argument name -> compiled Expression."""
        return self._exprs if self._exprs is not None else _NO_EXPRS

    @property
    def source(self) -> Source | None:
        """Where the route was written."""
        return self._source

    @property
    def recovery(self) -> Plan | None:
        """The resolved recovery plan of a ``recover`` route (set by the loader)."""
        return self._recovery


class _StepBase(_Model):
    id: str | None = None
    """Unique in the plan; default ``<skill-or-plan-lowercase>_<n>`` (loader fills it)."""
    doc: str | None = None
    guards: list[RuleName] = Field(default_factory=list)
    """Guard rules checked before this step, added to the skill's own."""
    on_failure: list[Route] = Field(default_factory=list)
    """Step-level routes, tried before the plan's."""
    when: str | None = None
    """A condition: the step runs only when it holds, else it is skipped (a feedback
    loop's correction runs only while the error is above the threshold, 5.2 e)."""

    _source: Source | None = PrivateAttr(None)
    _when: Any = PrivateAttr(None)

    @property
    def when_expression(self) -> Any:
        """The compiled ``when`` expression, or None when the step always runs."""
        return self._when

    @property
    def source(self) -> Source | None:
        """Where the step was written (file, line, column)."""
        return self._source

    @property
    def step_id(self) -> str:
        """The step's id (given or defaulted by the loader)."""
        if self.id is None:
            raise RuntimeError("step id is set by the loader")
        return self.id


class _WithExpressions(_StepBase):
    _exprs: dict[str, Any] | None = PrivateAttr(None)

    @property
    def expressions(self) -> dict[str, Any]:
        """Argument name -> compiled :class:`~planexec.plan.expressions.Expression`
        for the ``"${expr}"`` arguments (empty when all are literal)."""
        return self._exprs if self._exprs is not None else _NO_EXPRS


class SkillStep(_WithExpressions):
    """Call a skill with arguments; ``save`` binds its Result for later conditions."""

    skill: str
    args: dict[str, Any] = Field(default_factory=dict)
    """Literal values (validated at load) or ``"${expr}"`` strings (evaluated at run)."""
    save: str | None = None

    _skill: Any = PrivateAttr(None)
    _static_args: Any = PrivateAttr(None)

    @property
    def skill_class(self) -> Any:
        """The registered Skill class (set by the loader)."""
        if self._skill is None:
            raise RuntimeError(f"skill {self.skill!r} is not resolved; load with load_plan()")
        return self._skill

    def make_args(self, names: dict[str, Any] | None = None) -> BaseModel:
        """The skill's validated Args: literal values, with ``"${expr}"`` ones evaluated
        against ``names``. Without expressions the same (load-time) instance is returned.
        A value of the wrong type raises PlanError naming the step."""
        if self._static_args is not None:
            return self._static_args
        from planexec.plan.loader import build_args

        return build_args(self, names or {})


class PlanCallStep(_WithExpressions):
    """Call another plan, by name (plans folders) or relative path (``./x.yaml``)."""

    plan: str
    args: dict[str, Any] = Field(default_factory=dict)
    """Values for the called plan's params; ``"${expr}"`` allowed."""

    _target: Plan | None = PrivateAttr(None)

    @property
    def target(self) -> Plan:
        """The resolved called plan (set by the loader)."""
        if self._target is None:
            raise RuntimeError(f"plan {self.plan!r} is not resolved; load with load_plan()")
        return self._target


class Loop(_Model):
    """Repeat ``steps`` until ``until`` holds (checked after each iteration), at most
    ``max`` times (the thesis' feedback loops, 5.2-5.4)."""

    until: str
    max: int = Field(ge=1)
    steps: list[Step] = Field(min_length=1)

    _until: Any = PrivateAttr(None)

    @property
    def condition(self) -> Any:
        """The compiled ``until`` :class:`~planexec.plan.expressions.Expression`."""
        return self._until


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
    """A task plan: typed parameters, steps and plan-level failure routes."""

    plan: str
    """The plan's name (shown in the call stack)."""
    doc: str | None = None
    params: dict[str, ParamSpec] = Field(default_factory=dict)
    steps: list[Step] = Field(min_length=1)
    on_failure: list[Route] = Field(default_factory=list)
    goal: Goal | None = None
    """What the plan claims to achieve, for the evaluator (planexec.plan.goal); the
    robot never reads it."""
    limits: Limits = Field(default_factory=Limits)
    """The run's budget when this plan is the one run."""

    _source: Source | None = PrivateAttr(None)
    _depth: int = PrivateAttr(0)
    """How deep loops and plan calls nest inside it (set by the loader)."""
    _values: dict[str, Any] = PrivateAttr(default_factory=dict)
    _param_lines: dict[str, tuple[int, int]] = PrivateAttr(default_factory=dict)

    @property
    def name(self) -> str:
        return self.plan

    @property
    def source(self) -> Source | None:
        """The plan file (line/column of the document start)."""
        return self._source

    @property
    def param_values(self) -> dict[str, Any]:
        """Parameter values (defaults, then overrides) converted to SI, set by the loader.
        Empty for a plan with a parameter that has no default (called plans: use bind)."""
        return self._values

    def bind(self, args: dict[str, Any]) -> dict[str, Any]:
        """Parameter values for a call with ``args`` (already evaluated), over the
        defaults. Raises PlanError for an unknown, missing or ill-typed argument."""
        from planexec.errors import PlanError
        from planexec.plan.params import bind

        try:
            return bind(self.params, args)
        except (KeyError, ValueError) as exc:
            msg = exc.args[0] if exc.args else str(exc)
            where = f"{self._source}: " if self._source else ""
            raise PlanError(f"{where}calling plan {self.plan!r}: {msg}") from None

    @classmethod
    def json_schema(cls) -> dict[str, Any]:
        """JSON Schema of plan files, for editors (``planexec schema``)."""
        from planexec.plan.schema import plan_json_schema

        return plan_json_schema()


Loop.model_rebuild()
SkillStep.model_rebuild()
PlanCallStep.model_rebuild()
LoopStep.model_rebuild()
Route.model_rebuild()
Plan.model_rebuild()
