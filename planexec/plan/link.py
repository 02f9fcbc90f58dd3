"""Load-time checks of a parsed plan that need the registry and other plans.

Fills the private parts of the models (sources, default ids, compiled
expressions, resolved skills and plans) and rejects, with file:line:column:
unknown skills, arguments of the wrong type, undefined names in expressions,
``save:`` on a skill without a Result, unknown failure codes, unknown or cyclic
plans, and retry routes that could repeat a non-idempotent skill (5.1.6).
"""

from __future__ import annotations

import ast
import difflib
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from planexec.errors import PlanError, RobotFailure
from planexec.plan.expressions import ExpressionSyntaxError, compile_expression, embedded
from planexec.plan.models import LoopStep, Plan, PlanCallStep, Route, SkillStep, Source
from planexec.plan.params import bind, coerce
from planexec.plan.resolve import MAX_NESTING
from planexec.world.state import WorldState
from planexec.yamlio import Marks

PathKey = tuple[str | int, ...]
Scope = dict[str, type[BaseModel] | None]

RESERVED = ("world", "attempt")
"""Names every expression may use besides parameters and saved results."""


def failure_codes() -> dict[str, type[RobotFailure]]:
    """Every RobotFailure code defined (subclasses included), code -> class."""
    out: dict[str, type[RobotFailure]] = {}
    todo: list[type[RobotFailure]] = [RobotFailure]
    while todo:
        cls = todo.pop()
        out.setdefault(cls.code, cls)
        todo.extend(cls.__subclasses__())
    return out


def _suggest(name: str, options: list[str]) -> str:
    close = difflib.get_close_matches(name, options, n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _skills_under(steps: list[Any], seen: set[int] | None = None) -> list[SkillStep]:
    """Skill steps reachable from ``steps`` (loops and called plans included)."""
    seen = set() if seen is None else seen
    out: list[SkillStep] = []
    for s in steps:
        if isinstance(s, SkillStep):
            out.append(s)
        elif isinstance(s, LoopStep):
            out.extend(_skills_under(s.loop.steps, seen))
        elif isinstance(s, PlanCallStep) and s._target is not None and id(s._target) not in seen:
            seen.add(id(s._target))
            out.extend(_skills_under(s._target.steps, seen))
    return out


def _skill_steps(steps: list[Any]) -> list[SkillStep]:
    """The plan's own skill steps (loops included, called plans not)."""
    out: list[SkillStep] = []
    for s in steps:
        if isinstance(s, SkillStep):
            out.append(s)
        elif isinstance(s, LoopStep):
            out.extend(_skill_steps(s.loop.steps))
    return out


class _Linker:
    def __init__(self, plan: Plan, marks: Marks, path: Path, library: Any) -> None:
        self.plan = plan
        self.marks = marks
        self.path = path
        self.folder = path.parent
        self.library = library
        self.registry = library.registry
        self.codes = failure_codes()
        self.ids: set[str] = set()
        self.counters: dict[str, int] = {}
        self.saves: set[str] = set()
        self.base = library.level
        """The nesting level this plan is linked at (0 for the plan run)."""
        self.loops = 0
        """Loops around the step being linked."""

    # -- helpers ----------------------------------------------------------------------

    def err(self, message: str, path: PathKey, *, key: bool = False) -> PlanError:
        return self.marks.error(PlanError, message, path, key=key)

    def nest(self, extra: int, path: PathKey, what: str) -> int:
        """The nesting level ``extra`` levels inside the current step (a loop: 1; a
        called plan: 1 + its own depth); PlanError past MAX_NESTING. The plan's depth
        grows to it."""
        depth = self.loops + extra
        if self.base + depth > MAX_NESTING:
            chain = self.library.chain()
            raise self.err(f"{what} nests plan calls and loops more than {MAX_NESTING} deep "
                           f"({chain}{' -> ...' if extra > 1 else ''}); flatten the plans "
                           "(the limit keeps plans readable and the run's stack bounded)",
                           path)
        self.plan._depth = max(self.plan._depth, depth)
        return self.base + depth

    def source(self, path: PathKey) -> Source:
        pos = self.marks.find(path)
        return Source(file=self.marks.file, line=pos[0] if pos else None,
                      column=pos[1] if pos else None)

    def expr(self, text: str, scope: Scope, path: PathKey) -> Any:
        try:
            return compile_expression(text, scope, str(self.source(path)))
        except ExpressionSyntaxError as exc:
            at = (f" (at character {exc.column} of the expression)"
                  if exc.column and exc.column > 1 else "")
            if exc.name is not None and exc.name in self.saves:
                at += f"; {exc.name!r} is saved by a later step"
            raise self.err(f"{exc}{at}", path) from None

    def skill(self, name: str, path: PathKey) -> Any:
        try:
            return self.registry.get(name)
        except KeyError:
            names = self.registry.names()
            raise self.err(f"unknown skill {name!r}{_suggest(name, names)}; known skills: "
                           f"{', '.join(names) or 'none'}", path) from None

    # -- the plan ---------------------------------------------------------------------

    def run(self) -> None:
        plan, marks = self.plan, self.marks
        plan._source = self.source(())
        plan._param_lines = {n: marks.find(("params", n), key=True) or (0, 0)
                             for n in plan.params}
        for name, spec in plan.params.items():
            if name in RESERVED:
                raise self.err(f"parameter name {name!r} is reserved", ("params", name),
                               key=True)
            if spec.default is not None:
                try:
                    coerce(spec.default, spec.type)
                except ValueError as exc:
                    raise self.err(f"default of parameter {name!r}: {exc}",
                                   ("params", name, "default")) from None
        self.collect_ids(plan.steps, ("steps",))
        self.saves = {s.save for s in _skill_steps(plan.steps) if s.save}
        scope: Scope = {n: None for n in plan.params}
        scope.update({"world": WorldState, "attempt": None})
        saved = self.steps(plan.steps, ("steps",), scope)
        route_scope = {**scope, **saved}
        self.routes(plan.on_failure, ("on_failure",), route_scope, plan.steps, "the plan")
        if all(spec.default is not None for spec in plan.params.values()):
            plan._values = bind(plan.params, {})
        if plan.goal is not None:
            self.goal(plan)

    def goal(self, plan: Plan) -> None:
        """Compile the goal's expressions over the parameters alone (the goal is judged
        after the run, on parameter values) and check it at the defaults."""
        goal = plan.goal
        assert goal is not None
        scope: Scope = {n: None for n in plan.params}
        for key, text in goal.expression_texts().items():
            path = ("goal", *(int(k) if k.isdigit() else k for k in key.split(".")))
            goal._exprs[key] = self.expr(text, scope, path)
        if all(spec.default is not None for spec in plan.params.values()):
            try:
                spec = goal.resolve(plan._values)
            except (ValueError, PlanError) as exc:
                raise self.err(str(exc), ("goal",)) from None
            if spec.object is not None and spec.object in (spec.on, spec.into):
                raise self.err(f"goal: {spec.object} cannot be {goal.kind} on itself",
                               ("goal",))

    def collect_ids(self, steps: list[Any], path: PathKey) -> None:
        for i, s in enumerate(steps):
            if s.id is not None:
                if s.id in self.ids:
                    raise self.err(f"duplicate step id {s.id!r}; ids are unique in a plan",
                                   (*path, i, "id"))
                self.ids.add(s.id)
            if isinstance(s, LoopStep):
                self.collect_ids(s.loop.steps, (*path, i, "loop", "steps"))

    def default_id(self, step: Any) -> str:
        if isinstance(step, SkillStep):
            base = step.skill.lower()
        elif isinstance(step, PlanCallStep):
            base = Path(step.plan).stem.lower() if "/" in step.plan else step.plan.lower()
        else:
            base = "loop"
        n = self.counters.get(base, 0)
        while True:
            n += 1
            cand = f"{base}_{n}"
            if cand not in self.ids:
                break
        self.counters[base] = n
        self.ids.add(cand)
        return cand

    # -- steps --------------------------------------------------------------------

    def steps(self, steps: list[Any], path: PathKey, scope: Scope) -> Scope:
        """Link ``steps`` in order; returns the names they save (visible afterwards)."""
        saved: Scope = {}
        for i, step in enumerate(steps):
            p = (*path, i)
            step._source = self.source(p)
            if step.id is None:
                step.id = self.default_id(step)
            here = {**scope, **saved}
            if step.when is not None:
                step._when = self.expr(step.when, here, (*p, "when"))
            if isinstance(step, SkillStep):
                saved.update(self.skill_step(step, p, here))
            elif isinstance(step, PlanCallStep):
                self.call_step(step, p, here)
            else:
                self.nest(1, p, "this loop")
                self.loops += 1
                try:
                    inner = self.steps(step.loop.steps, (*p, "loop", "steps"), here)
                finally:
                    self.loops -= 1
                step.loop._until = self.expr(step.loop.until, {**here, **inner},
                                             (*p, "loop", "until"))
                saved.update(inner)
            self.routes(step.on_failure, (*p, "on_failure"), here, [step], f"step {step.id!r}")
        return saved

    def skill_step(self, step: SkillStep, p: PathKey, scope: Scope) -> Scope:
        cls = self.skill(step.skill, (*p, "skill"))
        step._skill = cls
        fields = cls.Args.model_fields
        literals: dict[str, Any] = {}
        exprs: dict[str, Any] = {}
        for key, value in step.args.items():
            text = embedded(value)
            if key not in fields:
                raise self.err(f"{step.skill} has no argument {key!r}"
                               f"{_suggest(key, list(fields))}; its arguments: "
                               f"{', '.join(fields) or 'none'}", (*p, "args", key), key=True)
            if text is None:
                literals[key] = value
            else:
                exprs[key] = self.expr(text, scope, (*p, "args", key))
        samples = self.param_samples(exprs)
        checked = self.validate_args(cls, step.skill, literals, set(exprs), (*p, "args"),
                                     samples)
        if exprs:
            step._exprs = exprs
        else:
            step._static_args = checked
        if step.save is None:
            return {}
        if not step.save.isidentifier():
            raise self.err(f"save name {step.save!r} must be an identifier", (*p, "save"))
        if step.save in RESERVED or step.save in self.plan.params:
            raise self.err(f"save name {step.save!r} is already a parameter or reserved "
                           "name", (*p, "save"))
        if cls.Result is None:
            raise self.err(f"{step.skill} returns no result, so there is nothing to save",
                           (*p, "save"))
        return {step.save: cls.Result}

    def param_samples(self, exprs: dict[str, Any]) -> dict[str, tuple[Any, str]]:
        """For ``"${name}"`` arguments naming a parameter with a default: that value, so
        a parameter of the wrong type (an object name for a length) fails at load."""
        out: dict[str, tuple[Any, str]] = {}
        for key, expr in exprs.items():
            spec = self.plan.params.get(expr.text)
            if isinstance(expr.tree, ast.Name) and spec is not None and spec.default is not None:
                out[key] = (coerce(spec.default, spec.type), expr.text)
        return out

    def validate_args(self, cls: Any, skill: str, literals: dict[str, Any], exprs: set[str],
                      path: PathKey, samples: dict[str, tuple[Any, str]] | None = None
                      ) -> BaseModel | None:
        """The validated Args when every value is literal; errors for bad literals (and
        for parameters, at their defaults, passed whole as ``"${name}"``)."""
        samples = samples or {}
        values = {**literals, **{k: v for k, (v, _) in samples.items()}}
        try:
            checked = cls.Args.model_validate(values)
            return None if samples else checked
        except ValidationError as exc:
            for e in exc.errors():
                loc = e.get("loc", ())
                if e.get("type") == "missing" and loc and loc[0] in exprs:
                    continue
                key = loc[0] if loc else None
                if e.get("type") == "missing":
                    raise self.err(f"{skill} needs argument {key!r}", path) from None
                where = (*path, key) if key is not None and key in values else path
                msg = str(e.get("msg", "invalid value")).removeprefix("Value error, ")
                sub = ".".join(str(x) for x in loc)
                if key in samples:
                    name = samples[key][1]
                    spec = self.plan.params[name]
                    msg += (f" (it is parameter {name!r}, of type {spec.type}, default "
                            f"{spec.default!r})")
                raise self.err(f"argument {sub!r} of {skill}: {msg}", where) from None
        return None

    def call_step(self, step: PlanCallStep, p: PathKey, scope: Scope) -> None:
        target = self.call(step.plan, (*p, "plan"))
        step._target = target
        exprs = self.call_args(target, step.args, (*p, "args"), scope)
        if exprs:
            step._exprs = exprs

    def call(self, ref: str, at: PathKey) -> Plan:
        """The plan ``ref`` names (a call or a recovery), within the nesting limit."""
        level = self.nest(1, at, f"calling {ref!r}")
        target = self.library.resolve_call(ref, self.folder, self.marks, at, level)
        self.nest(1 + target._depth, at, f"calling {ref!r}")
        return target

    def call_args(self, target: Plan, args: dict[str, Any], path: PathKey,
                  scope: Scope) -> dict[str, Any]:
        exprs: dict[str, Any] = {}
        for key, value in args.items():
            if key not in target.params:
                names = list(target.params)
                raise self.err(f"plan {target.plan!r} has no parameter {key!r}"
                               f"{_suggest(key, names)}; its parameters: "
                               f"{', '.join(names) or 'none'}", (*path, key), key=True)
            text = embedded(value)
            if text is not None:
                exprs[key] = self.expr(text, scope, (*path, key))
                continue
            try:
                coerce(value, target.params[key].type)
            except ValueError as exc:
                raise self.err(f"parameter {key!r} of plan {target.plan!r}: {exc}",
                               (*path, key)) from None
        missing = [n for n, s in target.params.items() if s.default is None and n not in args]
        if missing:
            raise self.err(f"plan {target.plan!r} needs parameter {missing[0]!r}", path)
        return exprs

    # -- routes ---------------------------------------------------------------------

    def routes(self, routes: list[Route], path: PathKey, scope: Scope, covered: list[Any],
               owner: str) -> None:
        for i, r in enumerate(routes):
            p = (*path, i)
            r._source = self.source(p)
            m = r.match
            if m.failure is not None and m.failure not in self.codes:
                codes = sorted(self.codes)
                raise self.err(f"unknown failure code {m.failure!r}{_suggest(m.failure, codes)};"
                               f" codes: {', '.join(codes)}", (*p, "match", "failure"))
            if m.failure == "budget":
                raise self.err("a budget failure is never routed: the run stops safely when "
                               "its budget is used up (raise it with limits: or --max-steps)",
                               (*p, "match", "failure"))
            if m.skill is not None:
                self.skill(m.skill, (*p, "match", "skill"))
            if m.rule is not None and m.failure not in (None, "guard"):
                raise self.err("`rule:` matches guard violations; use failure: guard",
                               (*p, "match", "rule"))
            if r.action == "retry":
                self.check_retry(r, p, covered, owner)
            if r.action == "answer":
                self.check_answer(r, p, covered)
            if r.action == "recover":
                assert r.plan is not None
                rec = self.call(r.plan, (*p, "plan"))
                r._recovery = rec
                exprs = self.call_args(rec, r.args, (*p, "args"), scope)
                if exprs:
                    r._exprs = exprs

    def check_answer(self, r: Route, p: PathKey, covered: list[Any]) -> None:
        """An answer's value must be a valid Result of the skill it answers for (7.2.5)."""
        name = r.match.skill
        if name is None and len(covered) == 1 and isinstance(covered[0], SkillStep):
            name = covered[0].skill
        if name is None or not isinstance(r.value, dict):
            return
        result = self.registry.get(name).Result
        if result is None:
            return
        try:
            result.model_validate(r.value)
        except ValidationError as exc:
            e = exc.errors()[0]
            loc = ".".join(str(x) for x in e.get("loc", ()))
            raise self.err(f"the answer is not a valid {result.__name__} of {name}: "
                           f"{loc}: {e.get('msg')}", (*p, "value")) from None

    def check_retry(self, r: Route, p: PathKey, covered: list[Any], owner: str) -> None:
        """A retry may repeat any unit the route can apply to: a skill step, or (after an
        escalation) a loop or plan call with all it contains. Each such unit the route
        can match must repeat only idempotent skills (5.1.6)."""
        fam = r.match.failure
        guard_only = fam is not None and (fam == "guard" or fam.startswith("guard."))
        for unit in _units(covered):
            inside = _skills_under([unit])
            names = {s.skill for s in inside}
            if r.match.skill is not None and r.match.skill not in names:
                continue
            if guard_only and isinstance(unit, SkillStep):
                continue  # a guard fails before the command: repeating it repeats nothing
            for name in sorted(names):
                skill = self.registry.get(name)
                if skill.idempotent or (isinstance(unit, SkillStep) and fam is not None
                                        and skill.resumes(fam)):
                    continue  # a retry of this very step after that failure resumes it
                what = ("" if isinstance(unit, SkillStep) else
                        f" (inside step {unit.id!r}, which a retry would run again)")
                how = ("; narrow the route with match.skill, or use "
                       "action: recover" if len(covered) > 1 or what else "")
                raise self.err(f"a retry route of {owner} could repeat {name}{what}, which "
                               "is not idempotent (an incremental move must not be repeated "
                               f"blindly, thesis 5.1.6){how}", (*p, "action"))


def _units(steps: list[Any]) -> list[Any]:
    """Every step a route over ``steps`` may act on: the steps and, in loops, theirs."""
    out: list[Any] = []
    for s in steps:
        out.append(s)
        if isinstance(s, LoopStep):
            out.extend(_units(s.loop.steps))
    return out


def link(plan: Plan, marks: Marks, path: Path, library: Any) -> None:
    """Check ``plan`` (parsed from ``path``) and fill its resolved parts in place."""
    _Linker(plan, marks, path, library).run()
