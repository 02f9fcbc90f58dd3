"""A Mermaid flowchart of a plan: its lets, steps in order with their ``when:``
conditions, loops with their condition and bound, called plans (as subroutine nodes, or
inlined with ``expand``), the failure routes (dotted edges) and, when given, the routing
policy's routes, marked as the policy's - ``planexec graph``.

Drawn by a :class:`~planexec.plan.compiled.PlanVisitor` over the compiled plan; the
labels of routes are shared with the replay page (``route_label``, ``action_label``).
"""

from __future__ import annotations

from typing import Any

from planexec.plan.compiled import (
    CallNode,
    CompiledPlan,
    CompiledRoute,
    LoopNode,
    Node,
    PlanVisitor,
    SkillNode,
)


def _esc(text: str) -> str:
    return (text.replace("&", "#amp;").replace('"', "#quot;").replace("<", "#lt;")
            .replace(">", "#gt;").replace("\n", " "))


def route_label(r: CompiledRoute) -> str:
    """What a route matches, for a person (``hardware.arm_stopped, skill MOVETO``)."""
    m = r.match
    parts = [p for p in (r.failure, m.skill and f"skill {m.skill}",
                         m.stack and f"stack {m.stack}", m.rule and f"rule {m.rule}",
                         m.attempt is not None and f"attempt {_attempt(m.attempt)}") if p]
    return ", ".join(parts) or "any failure"


def _attempt(a: Any) -> str:
    if isinstance(a, int):
        return f">= {a}"
    return f"{a.min}..{a.max}" if a.max is not None else f">= {a.min}"


def action_label(r: CompiledRoute) -> str:
    """What a route does, for a person (``retry (max 2, backoff 0.5 s)``)."""
    if r.action == "retry":
        extra = [f"max {r.max}"] if r.max else []
        if r.backoff:
            extra.append(f"backoff {r.backoff:g} s")
        if (r.growth or 1.0) > 1.0:
            extra.append(f"x{r.growth:g} up to {r.backoff_max:g} s")
        return "retry" + (f" ({', '.join(extra)})" if extra else "")
    if r.action == "recover":
        return f"recover: {r.plan}, then {r.then}"
    if r.action == "answer":
        return f"answer {r.value!r}" if r.value is not None else "answer"
    return r.action


class _Graph(PlanVisitor):
    """The flowchart's lines; ``visit_*`` of a step return its (first, last) node."""

    def __init__(self, expand: bool = False) -> None:
        self.lines: list[str] = ["flowchart TD"]
        self.n = 0
        self.expand = expand
        self.calls: list[str] = []
        """The plans being inlined, outermost first (``expand``)."""

    def node(self, label: str, shape: str = "box", indent: int = 1) -> str:
        self.n += 1
        nid = f"n{self.n}"
        open_, close = {"box": ("[", "]"), "sub": ("[[", "]]"), "cond": ("{{", "}}"),
                        "term": ("([", "])"), "route": ("[/", "/]"), "note": (">", "]")}[shape]
        self.lines.append(f"{'  ' * indent}{nid}{open_}\"{_esc(label)}\"{close}")
        return nid

    def edge(self, a: str, b: str, label: str | None = None, dotted: bool = False,
             indent: int = 1) -> None:
        pad = "  " * indent
        if dotted:
            arrow = f' -. "{_esc(label)}" .-> ' if label else " -.-> "
        else:
            arrow = f' -->|"{_esc(label)}"| ' if label else " --> "
        self.lines.append(f"{pad}{a}{arrow}{b}")

    def routes(self, src: str, routes: tuple[CompiledRoute, ...], indent: int = 1) -> None:
        for r in routes:
            r.accept(self, src, indent)

    def steps(self, steps: tuple[Node, ...], indent: int = 1) -> tuple[str, str]:
        """Render ``steps``; return (first node, last node)."""
        first = last = ""
        after_loop = False
        for s in steps:
            head, tail = s.accept(self, indent)
            if last:
                self.edge(last, head, "yes" if after_loop else None, indent=indent)
            first = first or head
            last = tail
            after_loop = isinstance(s, LoopNode)
        return first, last

    def visit_plan(self, plan: CompiledPlan, *args: Any) -> None:
        start = self.node(f"plan {plan.name}", "term")
        if plan.lets:  # the names the conditions below use, with what they stand for
            lets = self.node("let " + "; ".join(f"{let.name} = {let.text}"
                                                for let in plan.lets.values()), "note")
            self.lines.append(f"  {start} -.- {lets}")
        self.routes(start, plan.on_failure)
        first, last = self.steps(plan.steps)
        self.lines.append(f"  {start} --> {first}")
        done = self.node("done", "term")
        self.edge(last, done, "yes" if isinstance(plan.steps[-1], LoopNode) else None)

    def visit_route(self, route: CompiledRoute, src: str, indent: int = 1) -> None:
        dst = self.node(action_label(route), "route", indent)
        self.edge(src, dst, route_label(route), dotted=True, indent=indent)

    def visit_skill(self, s: SkillNode, indent: int = 1) -> tuple[str, str]:
        save = f" / save {s.save}" if s.save else ""
        nid = self.node(f"{s.id}: {s.skill}{_guards(s)}{save}{_when(s)}", "box", indent)
        self.routes(nid, s.on_failure, indent)
        return nid, nid

    def visit_call(self, s: CallNode, indent: int = 1) -> tuple[str, str]:
        if not self.expand or s.target.name in self.calls:
            nid = self.node(f"{s.id}: plan {s.plan}{_guards(s)}{_when(s)}", "sub", indent)
            self.routes(nid, s.on_failure, indent)
            return nid, nid
        self.n += 1
        args = ", ".join(f"{k}={v}" for k, v in s.args.items())
        self.lines.append(f"{'  ' * indent}subgraph sg{self.n}[\"{_esc(s.id)}: plan "
                          f"{_esc(s.target.name)}{_esc(_when(s))}\"]")
        self.calls.append(s.target.name)
        head = self.node(f"{s.target.name}({args})", "term", indent + 1)
        self.routes(head, s.target.on_failure, indent + 1)
        first, last = self.steps(s.target.steps, indent + 1)
        self.edge(head, first, indent=indent + 1)
        self.calls.pop()
        self.lines.append(f"{'  ' * indent}end")
        self.routes(head, s.on_failure, indent)
        return head, last

    def visit_loop(self, s: LoopNode, indent: int = 1) -> tuple[str, str]:
        self.lines.append(f"{'  ' * indent}subgraph sg{self.n + 1}[\"{_esc(s.id)}"
                          f" (max {s.loop.max}){_esc(_when(s))}\"]")
        self.n += 1
        first, last = self.steps(s.loop.steps, indent + 1)
        cond = self.node(f"until {s.loop.until}", "cond", indent + 1)
        self.edge(last, cond, indent=indent + 1)
        self.edge(cond, first, "no", indent=indent + 1)
        self.lines.append(f"{'  ' * indent}end")
        self.routes(cond, s.on_failure, indent)
        return first, cond


def _guards(s: Node) -> str:
    return f" / guards {', '.join(s.guards)}" if s.guards else ""


def _when(s: Node) -> str:
    """`` / when COND`` for a step that runs only while its condition holds."""
    return f" / when {s.spec.when}" if s.spec.when else ""


def plan_to_mermaid(plan: CompiledPlan, *, policy: tuple[CompiledRoute, ...] = (),
                    policy_name: str = "policy", expand: bool = False) -> str:
    """The Mermaid ``flowchart`` source of ``plan``: called plans as subroutine nodes, or
    inlined (``expand``); ``policy``: the routing policy's routes, tried after the plan's
    for a failing skill step, drawn from one node marked as the policy's."""
    g = _Graph(expand)
    plan.accept(g)
    if policy:
        src = g.node(f"{policy_name} (after the plan's routes, any skill step)", "note")
        for r in policy:
            dst = g.node(f"policy: {action_label(r)}", "route")
            g.edge(src, dst, route_label(r), dotted=True)
    return "\n".join(g.lines) + "\n"
