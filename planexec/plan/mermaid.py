"""A Mermaid flowchart of a plan: its lets, steps in order, loops with their condition
and bound, called plans, and the failure routes (dotted edges) - ``planexec graph``.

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

    def __init__(self) -> None:
        self.lines: list[str] = ["flowchart TD"]
        self.n = 0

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
        nid = self.node(f"{s.id}: {s.skill}{_guards(s)}{save}", "box", indent)
        self.routes(nid, s.on_failure, indent)
        return nid, nid

    def visit_call(self, s: CallNode, indent: int = 1) -> tuple[str, str]:
        nid = self.node(f"{s.id}: plan {s.plan}{_guards(s)}", "sub", indent)
        self.routes(nid, s.on_failure, indent)
        return nid, nid

    def visit_loop(self, s: LoopNode, indent: int = 1) -> tuple[str, str]:
        self.lines.append(f"{'  ' * indent}subgraph sg{self.n + 1}[\"{_esc(s.id)}"
                          f" (max {s.loop.max})\"]")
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


def plan_to_mermaid(plan: CompiledPlan) -> str:
    """The Mermaid ``flowchart`` source of ``plan`` (called plans as subroutine nodes)."""
    g = _Graph()
    plan.accept(g)
    return "\n".join(g.lines) + "\n"
