"""The linker: compiles a parsed plan into its runnable form, with the load-time checks
that need the registry and other plans.

From the frozen models of :mod:`planexec.plan.models` it builds the nodes of
:mod:`planexec.plan.compiled` (sources, default ids, lets, compiled expressions,
resolved skills and plans, failure routes one per code) and rejects, with
file:line:column: unknown skills, arguments of the wrong type, undefined names in
expressions and lets, let cycles, ``save:`` on a skill without a Result, unknown
failure codes, unknown or cyclic plans, and retry routes that could repeat a
non-idempotent skill (5.1.6).
"""

from __future__ import annotations

import ast
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from planexec.errors import PlanError, RobotFailure, did_you_mean
from planexec.plan.compiled import (
    EMPTY,
    CallNode,
    CompiledGoal,
    CompiledPlan,
    CompiledRoute,
    LoopBody,
    LoopNode,
    Node,
    SkillNode,
    expand_route,
    walk_steps,
)
from planexec.plan.expressions import (
    FUNCTIONS,
    Expression,
    ExpressionSyntaxError,
    Let,
    compile_expression,
    embedded,
    let_cycle,
    parse_let,
)
from planexec.plan.goal import StartState
from planexec.plan.models import LoopStep, Plan, PlanCallStep, Route, SkillStep, Source
from planexec.plan.params import bind, coerce
from planexec.world.state import WorldState
from planexec.yamlio import Marks

PathKey = tuple[str | int, ...]
Scope = dict[str, type[BaseModel] | None]

RESERVED = ("world", "attempt")
"""Names every expression may use besides parameters, lets and saved results."""

MAX_NESTING = 32
"""How deep plan calls (recovery plans included) and loops may nest, counted over all
the plans a run goes through. The bundled STACK nests 5 deep; the limit keeps plans
readable and the executor's (and loader's) stack far from Python's recursion limit."""


def failure_codes() -> dict[str, type[RobotFailure]]:
    """Every RobotFailure code defined (subclasses included), code -> class."""
    out: dict[str, type[RobotFailure]] = {}
    todo: list[type[RobotFailure]] = [RobotFailure]
    while todo:
        cls = todo.pop()
        out.setdefault(cls.code, cls)
        todo.extend(cls.__subclasses__())
    return out


def _skill_steps(steps: tuple[Any, ...]) -> list[SkillStep]:
    """The plan's own skill steps as written (loops included, called plans not)."""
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
        self.saves: Scope = {}
        """Every name the plan's steps save -> the Result it stands for."""
        self.lets: dict[str, Let] = {}
        self.depth = 0
        """How deep loops and plan calls nest inside the plan."""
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
        self.depth = max(self.depth, depth)
        return self.base + depth

    def source(self, path: PathKey) -> Source:
        pos = self.marks.find(path)
        return Source(file=self.marks.file, line=pos[0] if pos else None,
                      column=pos[1] if pos else None)

    def expr(self, text: str, scope: Scope, path: PathKey, *, what: str = "",
             lets: dict[str, Let] | None = None) -> Expression:
        try:
            return compile_expression(text, scope, str(self.source(path)),
                                      self.lets if lets is None else lets)
        except ExpressionSyntaxError as exc:
            at = (f" (at character {exc.column} of the expression)"
                  if exc.column and exc.column > 1 else "")
            if exc.name is not None and exc.name in self.saves:
                at += f"; {exc.name!r} is saved by a later step"
            raise self.err(f"{what}{exc}{at}", path) from None

    def skill(self, name: str, path: PathKey) -> Any:
        try:
            return self.registry.get(name)
        except KeyError:
            names = self.registry.names()
            raise self.err(f"unknown skill {name!r}{did_you_mean(name, names)}; known skills: "
                           f"{', '.join(names) or 'none'}", path) from None

    # -- the plan ---------------------------------------------------------------------

    def run(self) -> CompiledPlan:
        plan, marks = self.plan, self.marks
        source = self.source(())
        param_lines = {n: marks.find(("params", n), key=True) or (0, 0) for n in plan.params}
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
        self.saves = {s.save: self.result_of(s.skill) for s in _skill_steps(plan.steps)
                      if s.save}
        scope: Scope = {n: None for n in plan.params}
        scope.update({"world": WorldState, "attempt": None})
        self.lets = self.compile_lets(scope)
        steps, saved = self.steps(plan.steps, ("steps",), scope)
        route_scope = {**scope, **saved}
        routes = self.routes(plan.on_failure, ("on_failure",), route_scope, steps, "the plan")
        values: dict[str, Any] = {}
        if all(spec.default is not None for spec in plan.params.values()):
            values = bind(plan.params, {})
        goal = self.goal(values) if plan.goal is not None else None
        return CompiledPlan(spec=plan, source=source, steps=steps, on_failure=routes,
                            goal=goal, lets=self.lets, depth=self.depth, param_values=values,
                            param_lines=param_lines)

    def result_of(self, skill: str) -> type[BaseModel] | None:
        """The Result of a registered skill (None: unknown here, reported at its step)."""
        try:
            return self.registry.get(skill).Result
        except KeyError:
            return None

    def compile_lets(self, scope: Scope) -> dict[str, Let]:
        """The plan's lets, each checked where it is defined: over the parameters, every
        name the plan saves, ``world``, ``attempt`` and the other lets (a use checks it
        again with the names bound there)."""
        lets: dict[str, Let] = {}
        for name, text in self.plan.let.items():
            at = ("let", name)
            clash = ("is reserved" if name in RESERVED else
                     "is a function's name" if name in FUNCTIONS else
                     "is already a parameter" if name in self.plan.params else
                     "is already a name a step saves" if name in self.saves else None)
            if not name.isidentifier():
                raise self.err(f"let name {name!r} must be an identifier", at, key=True)
            if clash is not None:
                raise self.err(f"let name {name!r} {clash}; give the expression a name of "
                               "its own", at, key=True)
            try:
                lets[name] = parse_let(name, text)
            except ExpressionSyntaxError as exc:
                hint = (" (a let is an expression written without ${...})"
                        if text.strip().startswith("${") else "")
                raise self.err(f"let {name!r}: {exc}{hint}", at) from None
        cycle = let_cycle(lets)
        if cycle is not None:
            raise self.err(f"let {cycle[0]!r} refers to itself ({' -> '.join(cycle)})",
                           ("let", cycle[0]))
        every = {**scope, **self.saves}
        for name, let in lets.items():
            self.expr(let.text, every, ("let", name), what=f"let {name!r}: ", lets=lets)
        return lets

    def goal(self, values: dict[str, Any]) -> CompiledGoal:
        """Compile the goals' expressions over the parameters and ``start`` (the goal is
        judged after the run, on parameter values and the scene at the start) and check
        them at the defaults."""
        plan = self.plan
        goals = plan.goal if isinstance(plan.goal, tuple) else (plan.goal,)
        scope: Scope = {**{n: None for n in plan.params}, "start": StartState}
        compiled = []
        for i, goal in enumerate(goals):
            assert goal is not None
            base: tuple[Any, ...] = ("goal", i) if isinstance(plan.goal, tuple) else ("goal",)
            exprs: dict[str, Expression] = {}
            for key, text in goal.expression_texts().items():
                path = (*base, *(int(k) if k.isdigit() else k for k in key.split(".")))
                exprs[key] = self.expr(text, scope, path)
            compiled.append(CompiledGoal(spec=goal, expressions=exprs))
        whole = CompiledGoal(spec=compiled[0].spec, expressions=compiled[0].expressions,
                             more=tuple(compiled[1:]))
        if all(spec.default is not None for spec in plan.params.values()):
            try:
                resolved = whole.resolve(values)
            except (ValueError, PlanError) as exc:
                raise self.err(str(exc), ("goal",)) from None
            for spec in resolved.every:
                if spec.object is not None and spec.object in (spec.on, spec.into):
                    raise self.err(f"goal: {spec.object} cannot be {spec.kind} on itself",
                                   ("goal",))
        return whole

    def collect_ids(self, steps: tuple[Any, ...], path: PathKey) -> None:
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

    def steps(self, steps: tuple[Any, ...], path: PathKey, scope: Scope
              ) -> tuple[tuple[Node, ...], Scope]:
        """Compile ``steps`` in order; also returns the names they save (visible
        afterwards)."""
        saved: Scope = {}
        out: list[Node] = []
        for i, step in enumerate(steps):
            p = (*path, i)
            common: dict[str, Any] = {"spec": step, "source": self.source(p),
                                      "id": step.id if step.id is not None
                                      else self.default_id(step)}
            here = {**scope, **saved}
            if step.when is not None:
                common["when"] = self.expr(step.when, here, (*p, "when"))
            node: Node
            if isinstance(step, SkillStep):
                node, names = self.skill_step(step, p, here, common)
                saved.update(names)
            elif isinstance(step, PlanCallStep):
                node = self.call_step(step, p, here, common)
            else:
                node, inner = self.loop_step(step, p, here, common)
                saved.update(inner)
            routes = self.routes(step.on_failure, (*p, "on_failure"), here, [node],
                                 f"step {node.id!r}")
            out.append(node.with_routes(routes) if routes else node)
        return tuple(out), saved

    def loop_step(self, step: LoopStep, p: PathKey, scope: Scope, common: dict[str, Any]
                  ) -> tuple[LoopNode, Scope]:
        self.nest(1, p, "this loop")
        self.loops += 1
        try:
            inner, saved = self.steps(step.loop.steps, (*p, "loop", "steps"), scope)
        finally:
            self.loops -= 1
        until = self.expr(step.loop.until, {**scope, **saved}, (*p, "loop", "until"))
        body = LoopBody(spec=step.loop, condition=until, steps=inner)
        return LoopNode(**common, loop=body), saved

    def skill_step(self, step: SkillStep, p: PathKey, scope: Scope, common: dict[str, Any]
                   ) -> tuple[SkillNode, Scope]:
        cls = self.skill(step.skill, (*p, "skill"))
        fields = cls.Args.model_fields
        literals: dict[str, Any] = {}
        exprs: dict[str, Any] = {}
        for key, value in step.args.items():
            text = embedded(value)
            if key not in fields:
                raise self.err(f"{step.skill} has no argument {key!r}"
                               f"{did_you_mean(key, list(fields))}; its arguments: "
                               f"{', '.join(fields) or 'none'}", (*p, "args", key), key=True)
            if text is None:
                literals[key] = value
            else:
                exprs[key] = self.expr(text, scope, (*p, "args", key))
        samples = self.param_samples(exprs)
        checked = self.validate_args(cls, step.skill, literals, set(exprs), (*p, "args"),
                                     samples)
        node = SkillNode(**common, skill_class=cls, expressions=exprs or EMPTY,
                         static_args=None if exprs else checked)
        if step.save is None:
            return node, {}
        if not step.save.isidentifier():
            raise self.err(f"save name {step.save!r} must be an identifier", (*p, "save"))
        if step.save in RESERVED or step.save in self.plan.params:
            raise self.err(f"save name {step.save!r} is already a parameter or reserved "
                           "name", (*p, "save"))
        if cls.Result is None:
            raise self.err(f"{step.skill} returns no result, so there is nothing to save",
                           (*p, "save"))
        return node, {step.save: cls.Result}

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

    def call_step(self, step: PlanCallStep, p: PathKey, scope: Scope,
                  common: dict[str, Any]) -> CallNode:
        target = self.call(step.plan, (*p, "plan"))
        exprs = self.call_args(target, step.args, (*p, "args"), scope)
        return CallNode(**common, target=target, expressions=exprs or EMPTY)

    def call(self, ref: str, at: PathKey) -> CompiledPlan:
        """The plan ``ref`` names (a call or a recovery), within the nesting limit."""
        level = self.nest(1, at, f"calling {ref!r}")
        target: CompiledPlan = self.library.resolve_call(ref, self.folder, self.marks, at,
                                                         level)
        self.nest(1 + target.depth, at, f"calling {ref!r}")
        return target

    def call_args(self, target: CompiledPlan, args: dict[str, Any], path: PathKey,
                  scope: Scope) -> dict[str, Any]:
        exprs: dict[str, Any] = {}
        for key, value in args.items():
            if key not in target.params:
                names = list(target.params)
                raise self.err(f"plan {target.name!r} has no parameter {key!r}"
                               f"{did_you_mean(key, names)}; its parameters: "
                               f"{', '.join(names) or 'none'}", (*path, key), key=True)
            text = embedded(value)
            if text is not None:
                exprs[key] = self.expr(text, scope, (*path, key))
                continue
            try:
                coerce(value, target.params[key].type)
            except ValueError as exc:
                raise self.err(f"parameter {key!r} of plan {target.name!r}: {exc}",
                               (*path, key)) from None
        missing = [n for n, s in target.params.items() if s.default is None and n not in args]
        if missing:
            raise self.err(f"plan {target.name!r} needs parameter {missing[0]!r}", path)
        return exprs

    # -- routes ---------------------------------------------------------------------

    def routes(self, routes: tuple[Route, ...], path: PathKey, scope: Scope,
               covered: list[Node] | tuple[Node, ...], owner: str
               ) -> tuple[CompiledRoute, ...]:
        out: list[CompiledRoute] = []
        for i, r in enumerate(routes):
            p = (*path, i)
            m = r.match
            codes = self.route_codes(m.failure, (*p, "match", "failure"))
            if m.skill is not None:
                self.skill(m.skill, (*p, "match", "skill"))
            if m.rule is not None and any(c not in (None, "guard") for c in codes):
                raise self.err("`rule:` matches guard violations; use failure: guard",
                               (*p, "match", "rule"))
            recovery, exprs = None, {}
            if r.action == "recover":
                assert r.plan is not None
                recovery = self.call(r.plan, (*p, "plan"))
                exprs = self.call_args(recovery, r.args, (*p, "args"), scope)
            compiled = expand_route(r, source=self.source(p), recovery=recovery,
                                    expressions=exprs or EMPTY)
            for route in compiled:
                if r.action == "retry":
                    self.check_retry(route, p, covered, owner)
                if r.action == "answer":
                    self.check_answer(route, p, covered)
            out.extend(compiled)
        return tuple(out)

    def route_codes(self, failure: str | tuple[str, ...] | None, at: PathKey
                      ) -> tuple[str | None, ...]:
        """The codes a route's ``failure`` names (a list: each checked at its line)."""
        if failure is None:
            return (None,)
        codes = (failure,) if isinstance(failure, str) else failure
        if not codes:
            raise self.err("an empty failure list matches nothing: name at least one failure "
                           "code (leave out `failure:` to match any failure)", at)
        for j, code in enumerate(codes):
            where = at if isinstance(failure, str) else (*at, j)
            if code not in self.codes:
                known = sorted(self.codes)
                raise self.err(f"unknown failure code {code!r}{did_you_mean(code, known)}; codes: "
                               f"{', '.join(known)}", where)
            if code == "budget":
                raise self.err("a budget failure is never routed: the run stops safely when "
                               "its budget is used up (raise it with limits: or --max-steps)",
                               where)
            if code in codes[:j]:
                raise self.err(f"failure code {code!r} is listed twice", where)
        return codes

    def check_answer(self, r: CompiledRoute, p: PathKey, covered: Any) -> None:
        """An answer's value must be a valid Result of the skill it answers for (7.2.5)."""
        name = r.match.skill
        if name is None and len(covered) == 1 and isinstance(covered[0], SkillNode):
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

    def check_retry(self, r: CompiledRoute, p: PathKey, covered: Any, owner: str) -> None:
        """A retry may repeat any unit the route can apply to: a skill step, or (after an
        escalation) a loop or plan call with all it contains. Each such unit the route
        can match must repeat only idempotent skills (5.1.6)."""
        fam = r.failure
        guard_only = fam is not None and (fam == "guard" or fam.startswith("guard."))
        for unit in walk_steps(covered):
            names = unit.skills
            if r.match.skill is not None and r.match.skill not in names:
                continue
            if guard_only and isinstance(unit, SkillNode):
                continue  # a guard fails before the command: repeating it repeats nothing
            for name in sorted(names):
                skill = self.registry.get(name)
                if skill.idempotent or (isinstance(unit, SkillNode) and fam is not None
                                        and skill.resumes(fam)):
                    continue  # a retry of this very step after that failure resumes it
                what = ("" if isinstance(unit, SkillNode) else
                        f" (inside step {unit.id!r}, which a retry would run again)")
                how = ("; narrow the route with match.skill, or use "
                       "action: recover" if len(covered) > 1 or what else "")
                raise self.err(f"a retry route of {owner} could repeat {name}{what}, which "
                               "is not idempotent (an incremental move must not be repeated "
                               f"blindly, thesis 5.1.6){how}", (*p, "action"))


def link(plan: Plan, marks: Marks, path: Path, library: Any) -> CompiledPlan:
    """Check ``plan`` (parsed from ``path``) and compile it into its runnable form."""
    return _Linker(plan, marks, path, library).run()
