"""The executor: walks a compiled plan (a visitor over its nodes), runs each skill call
through its phases, and sends every failure to the central handler (thesis 5.1.6-5.1.7,
7.2.5).

Per skill call: guard rules -> ``before`` (one world transaction, committed before
the command and kept if it fails) -> ``command`` -> ``after_success`` (one
transaction), or ``after_failure`` (one transaction) -> the failure handler.
"""

from __future__ import annotations

import copy
import functools
import logging
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from pydantic import BaseModel

from planexec.errors import (
    BudgetExceeded,
    GuardViolation,
    PlanError,
    RobotFailure,
    SkillError,
    ToleranceNotReached,
)
from planexec.exec.budget import RunBudget, merged
from planexec.exec.handler import TOP, Decision, FailureHandler, Level
from planexec.exec.phases import RunLifecycle, after_fail, call_path
from planexec.exec.proxy import record_hardware
from planexec.exec.report import RunReport, Status, failure_chain
from planexec.exec.routing import Budgets, Policy, describe_route, load_policy
from planexec.exec.safety import safe_stop
from planexec.exec.trace import Trace
from planexec.plan.compiled import (
    CallNode,
    CompiledPlan,
    CompiledRoute,
    LoopNode,
    Node,
    PlanVisitor,
    SkillNode,
)
from planexec.plan.models import Limits
from planexec.skills.base import Hardware, Skill, SkillContext
from planexec.skills.run_state import RunState
from planexec.world import GuardSubject, WorldModel, check_rule

log = logging.getLogger(__name__)


class AbortRun(Exception):
    """Raised through the steps when the handler decides to abort (not a RobotFailure)."""

    def __init__(self, failure: RobotFailure, decision: Decision) -> None:
        super().__init__(failure.message)
        self.failure = failure
        self.decision = decision


class _Escalation(Exception):
    """Carries a failure out to the level the handler's decision applies to."""

    def __init__(self, failure: RobotFailure, decision: Decision) -> None:
        super().__init__(failure.message)
        self.failure = failure
        self.decision = decision


@dataclass
class Frame:
    """One running plan: its names (parameters and saved results) and call stack."""

    plan: CompiledPlan
    names: dict[str, Any]
    stack: tuple[str, ...]
    path: str
    saved: dict[str, Any] = field(default_factory=dict)


def clock_reader(hw: Hardware) -> Callable[[], float]:
    """A function giving ``hw.now`` (simulated seconds) at one Python call a read: the
    trace stamps every record with it and the budget reads it before every step."""
    clock = hw.clock
    if clock is None:
        return lambda: 0.0
    prop = getattr(type(clock), "now", None)
    if isinstance(prop, property) and prop.fget is not None:
        return functools.partial(prop.fget, clock)
    return lambda: clock.now


def chained(failure: RobotFailure, message: str, **details: Any) -> RobotFailure:
    """A copy of ``failure`` (same class, so the same code) saying where it escalated
    to, with the original chained as its cause."""
    out = copy.copy(failure)
    out.message = message
    out.args = (message,)
    out.details = {**failure.details, **details}
    out.__cause__ = failure
    out.__context__ = None
    out.__traceback__ = None
    return out


class Executor(PlanVisitor):
    """Runs plans against one world model and one set of hardware: a visitor that runs
    each step node it visits.

    ``seed`` seeds the numpy Generator skills get through their context; the same
    plan, world, hardware and seed give the same trace. ``limits`` (the command
    line's) win over the plan's ``limits:``; unset ones take the defaults of
    :mod:`planexec.exec.budget`.
    """

    def __init__(self, *, hardware: Hardware | None = None, world: WorldModel | None = None,
                 seed: int = 0, trace: Trace | None = None, policy: Policy | None = None,
                 budgets: Budgets | None = None, believed: Any = None,
                 limits: Limits | None = None, run_state: RunState | None = None) -> None:
        self.world = world if world is not None else WorldModel.empty()
        self.seed = seed
        hw = hardware or Hardware()
        self.trace = trace or Trace()
        self.trace.now = clock_reader(hw)
        self.hardware = record_hardware(hw, lambda kind, **data: self._record(kind, **data))
        self.policy = policy or load_policy()
        self.handler = FailureHandler(self.policy, budgets)
        self.ctx = SkillContext(hardware=self.hardware, seed=seed,
                                world=self.world, recorder=self._record, believed=believed,
                                run=run_state if run_state is not None else RunState())
        self.levels: list[Level] = []
        self._skills: dict[type[Skill], Skill] = {}
        self.steps_run = 0
        self.limits = limits
        self.budget = RunBudget.start(limits, self.trace.now)
        self.lifecycle = RunLifecycle()
        self._call_path = call_path()
        """guards, before, command, after_success: the phases of a call that succeeds."""

    # ------------------------------------------------------------------ the run

    def run(self, plan: CompiledPlan) -> RunReport:
        """Run ``plan`` (loaded by ``load_plan``) to success, failure or abort."""
        emit = self.trace.emit
        if self.lifecycle.state != "loaded":
            raise RuntimeError("an Executor runs one plan once; make a new one per run")
        self.lifecycle.start()
        params = dict(plan.param_values)
        self.budget = RunBudget.start(merged(self.limits, plan.limits), self.trace.now)
        emit("run_start", plan=plan.name, file=str(plan.source) if plan.source else None,
             seed=self.seed, params=params)
        frame = Frame(plan, dict(params), (plan.name,), plan.name)
        failure: RobotFailure | None = None
        decision: Decision | None = None
        try:
            self._run_steps(frame, plan.steps, frame.path)
            self.lifecycle.succeed()
        except AbortRun as ab:
            failure, decision = ab.failure, ab.decision
            self.lifecycle.abort()
        except _Escalation as esc:
            failure, decision = esc.failure, esc.decision
            self.lifecycle.fail()
        except RobotFailure as exc:  # raised outside any step's handling (a recovery's setup)
            failure = exc
            self.lifecycle.fail()
        chain = failure_chain(failure) if failure is not None else []
        report = RunReport(status=Status(self.lifecycle.state), plan=plan.name, seed=self.seed,
                           steps=self.steps_run, sim_time=self.hardware.now,
                           failure=failure.to_json() if failure is not None else None,
                           chain=chain, saved=frame.saved,
                           decision=decision.reason if decision is not None else None,
                           decided_by=(describe_route(decision.route) if decision is not None
                                       and decision.route is not None else None))
        emit("run_end", status=str(report.status), steps=report.steps, failure=report.failure,
             chain=chain)
        return report

    def _record(self, kind: str, **data: Any) -> None:
        self.trace.emit(kind, step=self.ctx.step, **data)

    # ------------------------------------------------------------------ steps

    def _run_steps(self, frame: Frame, steps: tuple[Node, ...], path: str,
                   top: bool = True) -> None:
        for step in steps:
            if step.when is not None and not self._holds(frame, step):
                self.trace.emit("step_skipped", step=f"{path}/{step.id}", when=step.when.shown)
                continue
            self._run_step(frame, step, f"{path}/{step.id}", top)

    def _holds(self, frame: Frame, step: Node) -> bool:
        assert step.when is not None
        try:
            return bool(step.when.evaluate(self._names(frame, 1)))
        except PlanError as exc:
            raise SkillError(f"step {step.id!r}: {exc}") from exc

    def _run_step(self, frame: Frame, step: Node, path: str, top: bool) -> None:
        level = Level(step, path, frame.plan.on_failure if top else None, step.unit,
                      step.idempotent, frame)
        levels = self.levels
        levels.append(level)
        index = len(levels) - 1
        try:
            while True:
                try:
                    step.accept(self, frame, level)
                    return
                except _Escalation as esc:
                    if esc.decision.unit != index:
                        raise
                    failure, decision = esc.failure, esc.decision
                except RobotFailure as exc:
                    failure = exc
                    decision = self._decide(frame, step, level, index, failure)
                while decision.action == "recover":
                    route = decision.route
                    assert route is not None, "the handler decides a recovery by its route"
                    owner = levels[decision.owner].frame if decision.owner >= 0 else frame
                    try:
                        self._recover(frame, owner, level, route, failure)
                    except _Escalation as esc:
                        if esc.decision.unit != index:
                            raise
                        # a failure inside the recovery that a route of this very unit
                        # decided (e.g. its retry route): apply that decision here
                        failure, decision = esc.failure, esc.decision
                        continue
                    if route.then == "resume":
                        self.trace.emit("step_end", step=path, outcome="resumed")
                        return
                    break
                if decision.action == "recover" or decision.action == "retry":
                    if decision.action == "retry":
                        self._backoff(decision, frame, path)
                    level.attempt += 1
                    continue
                if decision.action == "answer":
                    self._answer(frame, step, path, decision.route)
                    return
                raise RuntimeError(f"unhandled decision {decision.action!r}")  # pragma: no cover
        finally:
            levels.pop()

    def _decide(self, frame: Frame, step: Node, level: Level, index: int,
                failure: RobotFailure) -> Decision:
        skill = step.skill if isinstance(step, SkillNode) else None
        stack = frame.stack + ((skill,) if skill else ())
        decision = self.handler.decide(failure, self.levels, index, skill=skill, stack=stack)
        self.trace.emit("decision", step=level.path, attempt=level.attempt,
                        failure=failure.code, **decision.to_json(self.levels))
        if decision.action == "abort":
            self._abort()
            raise AbortRun(failure, decision) from failure
        if decision.unit != index:
            raise _Escalation(failure, decision) from failure
        return decision

    def _names(self, frame: Frame, attempt: int) -> dict[str, Any]:
        names = dict(frame.names)
        names["world"] = self.world.facts()
        names["attempt"] = attempt
        return names

    # ------------------------------------------------------------ a skill call

    def _args(self, frame: Frame, step: SkillNode, attempt: int) -> BaseModel:
        if step.static_args is not None:  # literal arguments: the instance validated at load
            return step.static_args
        try:
            return step.make_args(self._names(frame, attempt))
        except PlanError as exc:
            raise SkillError(f"arguments of step {step.id!r}: {exc}") from exc

    def visit_skill(self, step: SkillNode, frame: Frame, level: Level) -> None:
        """Run a skill call through its phases (the hot path: a step of the phase
        machine is an index into :func:`call_path`, not a call)."""
        cls = step.skill_class
        skill = self._skills.get(cls)
        if skill is None:
            skill = self._skills[cls] = cls()
        emit = self.trace.emit
        ctx = self.ctx
        path = level.path
        attempt = level.attempt
        spec = step.spec  # its fields read directly: a property per field is a call each
        name = spec.skill
        self._charge(path, frame)
        ctx.stack = frame.stack + (name,)
        ctx.step = path
        ctx.attempt = attempt
        self.steps_run += 1
        world = self.world
        call = self._call_path
        at = 0  # index in call of the phase running: guards, before, command, ...
        result: BaseModel | None = None
        args: BaseModel | None = None
        try:
            try:
                args = step.static_args
                if args is None:
                    args = self._args(frame, step, attempt)
            finally:
                emit("step_start", step=path, skill=name, attempt=attempt,
                     args=step.static_args_json if args is step.static_args else args,
                     src=step.where)
            rules = skill.guards
            if spec.guards:
                rules = self._rules_of(skill, step)
            if rules:
                self._check_guards(skill, args, rules, path)
            at = 1
            entries = world.run_phase(path, "before", skill.before, args, world, ctx)
            if entries:
                self._emit_world(path, "before", entries)
            at = 2
            result = skill.command(args, ctx)
            if cls.Result is not None and not isinstance(result, cls.Result):
                raise SkillError(f"{name}.command returned {type(result).__name__}, "
                                 f"not its Result {cls.Result.__name__}")
            at = 3
            entries = world.run_phase(path, "after_success", skill.after_success, args, result,
                                      world, ctx)
            if entries:
                self._emit_world(path, "after_success", entries)
        except Exception as exc:
            phase = call[at]
            visited = list(call[:at + 1])
            failure = self._as_failure(exc, name, phase)
            declared = cls.failure_codes
            note = {}
            if (phase == "command" and declared and failure is exc
                    and not isinstance(failure, declared)):
                note = {"undeclared": True}  # the skill's failure_codes do not list it
                log.warning("%s raised %s, not among its failure codes", name, failure.code)
            emit("failure", step=path, phase=phase, attempt=attempt,
                 stack=list(ctx.stack), failure=failure.to_json(), **note)
            if phase in ("command", "after_success") and args is not None:
                visited.append(after_fail(phase))
                self._after_failure(skill, args, failure, path)
            emit("step_end", step=path, outcome="failed", phases=visited)
            if failure is exc:
                raise
            raise failure from exc
        save = spec.save
        if save:
            self._save(frame, save, result, path)
        if result is None:
            emit("step_end", step=path, outcome="ok", phases=list(call))
        else:  # the skill's Result, for the viewers (the saved record names it too)
            emit("step_end", step=path, outcome="ok", phases=list(call), result=result)

    @staticmethod
    def _rules_of(skill: Skill, step: SkillNode) -> tuple[str, ...]:
        """The guard rules of a call: the skill's, then the step's own (once each)."""
        own = skill.guards
        return own + tuple(r for r in step.guards if r not in own)

    def _as_failure(self, exc: BaseException, skill: str, phase: str) -> RobotFailure:
        if isinstance(exc, RobotFailure):
            return exc
        failure = SkillError(f"{skill} raised {type(exc).__name__} in {phase}: {exc}",
                             skill=skill, phase=phase, exception=type(exc).__name__)
        failure.__cause__ = exc
        return failure

    def _check_guards(self, skill: Skill, args: BaseModel, rules: tuple[str, ...],
                      path: str) -> None:
        subject: GuardSubject = skill.guard_subject(args, self.ctx)
        for rule in rules:
            violation = check_rule(rule, self.world, subject)
            if violation is not None:
                self.trace.emit("guard", step=path, rule=rule, ok=False,
                                violation=violation.to_json())
                raise GuardViolation(violation.message, rule=rule, facts=violation.facts)
        self.trace.emit("guard", step=path, rules=list(rules), ok=True)

    def _after_failure(self, skill: Skill, args: BaseModel, failure: RobotFailure,
                       path: str) -> None:
        try:
            with self.world.transaction(path, "after_failure") as tx:
                skill.after_failure(args, failure, self.world, self.ctx)
        except Exception as exc:  # the original failure stays the one routed
            log.warning("after_failure of %s raised %r (its updates were undone)", path, exc)
            self.trace.emit("error", step=path, phase="after_failure",
                            message=f"{type(exc).__name__}: {exc}")
            return
        if tx.entries:
            self._emit_world(path, "after_failure", tx.entries)

    def _emit_world(self, path: str, phase: str, entries: list[Any]) -> None:
        self.trace.emit("world", step=path, phase=phase, ops=[e.to_json() for e in entries])

    def _save(self, frame: Frame, name: str, value: Any, path: str) -> None:
        frame.names[name] = value
        frame.saved[name] = value
        self.trace.emit("saved", step=path, name=name, value=value)

    # ------------------------------------------------------------ loops, calls

    def visit_loop(self, step: LoopNode, frame: Frame, level: Level) -> None:
        """Run a feedback loop: its steps, then its condition, at most ``max`` times."""
        loop = step.loop
        until = loop.condition.shown
        emit = self.trace.emit
        emit("step_start", step=level.path, loop=until, max=loop.max,
             attempt=level.attempt, src=step.where)
        for i in range(1, loop.max + 1):
            self._charge(level.path, frame)
            try:
                self._run_steps(frame, loop.steps, level.path, top=False)
            except _Escalation:
                emit("step_end", step=level.path, outcome="failed", iterations=i)
                raise
            try:
                done = bool(loop.condition.evaluate(self._names(frame, level.attempt)))
            except PlanError as exc:
                raise SkillError(f"loop {step.id!r}: {exc}") from exc
            emit("loop", step=level.path, iteration=i, until=until, done=done)
            if done:
                emit("step_end", step=level.path, outcome="ok", iterations=i)
                return
        failure = ToleranceNotReached(
            f"loop {step.id!r} ran its max of {loop.max} iterations without "
            f"reaching: {until}", until=until, max=loop.max)
        emit("failure", step=level.path, phase="loop", attempt=level.attempt,
             stack=list(frame.stack), failure=failure.to_json())
        emit("step_end", step=level.path, outcome="failed", iterations=loop.max)
        raise failure

    def _sub_frame(self, frame: Frame, target: CompiledPlan, values: dict[str, Any],
                   path: str) -> Frame:
        try:
            names = target.bind(values)
        except PlanError as exc:
            raise SkillError(str(exc)) from exc
        return Frame(target, dict(names), frame.stack + (target.name,), f"{path}/{target.name}")

    def visit_call(self, step: CallNode, frame: Frame, level: Level) -> None:
        """Run a called plan's steps in a frame of its own."""
        emit = self.trace.emit
        emit("step_start", step=level.path, plan=step.plan, attempt=level.attempt,
             src=step.where)
        values = dict(step.args)
        if step.expressions:
            names = self._names(frame, level.attempt)
            try:
                for key, expr in step.expressions.items():
                    values[key] = expr.evaluate(names)
            except PlanError as exc:
                raise SkillError(f"arguments of step {step.id!r}: {exc}") from exc
        sub = self._sub_frame(frame, step.target, values, level.path)
        try:
            self._run_steps(sub, step.target.steps, sub.path)
        except _Escalation as esc:
            emit("step_end", step=level.path, outcome="failed")
            esc.failure = chained(esc.failure, f"plan {step.target.name} failed (step "
                                  f"{step.id!r} of {frame.plan.name})",
                                  escalated_from=sub.path)
            raise
        emit("step_end", step=level.path, outcome="ok")

    # ---------------------------------------------------------------- actions

    def _backoff(self, decision: Decision, frame: Frame, path: str) -> None:
        """The retry's wait (the route's backoff, grown for a later retry), charged to the
        run's budget before it is waited."""
        if decision.wait > 0.0:
            self._charge(path, frame, steps=0, wait=decision.wait)
            self.trace.emit("wait", seconds=decision.wait, why="retry backoff")
            self.hardware.wait(decision.wait)

    def _charge(self, path: str, frame: Frame, *, steps: int = 1, wait: float = 0.0) -> None:
        """Count a step (or a wait) against the run's budget; when it is used up, stop
        the run through the abort path (halt, keep an unstable grip), unrouted."""
        try:
            self.budget.charge(steps, wait)
        except BudgetExceeded as failure:
            decision = Decision("abort", TOP, None, f"run budget: {failure.message}")
            emit = self.trace.emit
            emit("failure", step=path, phase="budget", attempt=1, stack=list(frame.stack),
                 failure=failure.to_json())
            emit("budget", step=path, steps=self.budget.steps, **failure.details)
            # checked between skill calls: no skill is in motion, halt the arm itself
            safe_stop(self.world, self.ctx, None, emit)
            raise AbortRun(failure, decision) from None

    def _recover(self, frame: Frame, owner: Frame, level: Level,
                 route: CompiledRoute, failure: RobotFailure) -> None:
        """Run the recovery plan of ``route`` (its arguments evaluated in the plan that
        wrote the route) as a sub-plan of the failed unit's plan."""
        target = route.recovery_plan()
        if target is None:
            raise RuntimeError(f"recover route at {route.where} has no resolved plan")
        values = dict(route.args)
        exprs = route.expressions
        if exprs:
            names = self._names(owner, level.attempt)
            try:
                for key, expr in exprs.items():
                    values[key] = expr.evaluate(names)
            except PlanError as exc:
                raise SkillError(f"arguments of the recovery plan {target.name}: {exc}") from exc
        self.trace.emit("recover", step=level.path, plan=target.name, args=values,
                        source=route.where)
        sub = self._sub_frame(frame, target, values, level.path)
        self.handler.recovering.add(id(route))
        try:
            self._run_steps(sub, target.steps, sub.path)
        except _Escalation as esc:  # say what the recovery was for
            esc.failure = chained(esc.failure, f"recovery plan {target.name} failed "
                                  f"(recovering {level.path} from {failure.code}: "
                                  f"{failure.message})", recovering_from=failure.code)
            raise
        finally:
            self.handler.recovering.discard(id(route))

    def _answer(self, frame: Frame, step: Node, path: str,
                route: CompiledRoute | None) -> None:
        value = route.value if route is not None else None
        if isinstance(step, SkillNode) and step.save:
            result_cls = step.skill_class.Result
            if result_cls is not None and isinstance(value, dict):
                value = result_cls.model_validate(value)
            self._save(frame, step.save, value, path)
        self.trace.emit("step_end", step=path, outcome="answered")

    def _abort(self) -> None:
        skill = None
        for lv in reversed(self.levels):
            if isinstance(lv.step, SkillNode):
                skill = self._skills.get(lv.step.skill_class)
                break
        safe_stop(self.world, self.ctx, skill, self.trace.emit)


def run_plan(plan: CompiledPlan, *, hardware: Hardware | None = None,
             world: WorldModel | None = None, seed: int = 0, trace: Trace | None = None,
             policy: Policy | None = None, budgets: Budgets | None = None,
             believed: Any = None, limits: Limits | None = None) -> RunReport:
    """Run ``plan`` once; see :class:`Executor`."""
    ex = Executor(hardware=hardware, world=world, seed=seed, trace=trace, policy=policy,
                  budgets=budgets, believed=believed, limits=limits)
    return ex.run(plan)


__all__ = ["AbortRun", "Executor", "Frame", "RunReport", "TOP", "chained", "run_plan"]
