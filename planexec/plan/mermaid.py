"""A Mermaid flowchart of a plan: steps in order, loops with their condition and
bound, called plans, and the failure routes (dotted edges) - ``planexec graph``."""

from __future__ import annotations

from typing import Any

from planexec.plan.models import LoopStep, Plan, PlanCallStep, Route, SkillStep


def _esc(text: str) -> str:
    return (text.replace("&", "#amp;").replace('"', "#quot;").replace("<", "#lt;")
            .replace(">", "#gt;").replace("\n", " "))


def _route_label(r: Route) -> str:
    m = r.match
    parts = [p for p in (m.failure, m.skill and f"skill {m.skill}",
                         m.stack and f"stack {m.stack}", m.rule and f"rule {m.rule}",
                         m.attempt is not None and f"attempt {_attempt(m.attempt)}") if p]
    return ", ".join(parts) or "any failure"


def _attempt(a: Any) -> str:
    if isinstance(a, int):
        return f">= {a}"
    return f"{a.min}..{a.max}" if a.max is not None else f">= {a.min}"


def _action_label(r: Route) -> str:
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


class _Graph:
    def __init__(self) -> None:
        self.lines: list[str] = ["flowchart TD"]
        self.n = 0

    def node(self, label: str, shape: str = "box", indent: int = 1) -> str:
        self.n += 1
        nid = f"n{self.n}"
        open_, close = {"box": ("[", "]"), "sub": ("[[", "]]"), "cond": ("{{", "}}"),
                        "term": ("([", "])"), "route": ("[/", "/]")}[shape]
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

    def routes(self, src: str, routes: list[Route], indent: int = 1) -> None:
        for r in routes:
            dst = self.node(_action_label(r), "route", indent)
            self.edge(src, dst, _route_label(r), dotted=True, indent=indent)

    def steps(self, steps: list[Any], indent: int = 1) -> tuple[str, str]:
        """Render ``steps``; return (first node, last node)."""
        first = last = ""
        after_loop = False
        for s in steps:
            head, tail = self.step(s, indent)
            if last:
                self.edge(last, head, "yes" if after_loop else None, indent=indent)
            first = first or head
            last = tail
            after_loop = isinstance(s, LoopStep)
        return first, last

    def step(self, s: Any, indent: int) -> tuple[str, str]:
        guards = f" / guards {', '.join(s.guards)}" if s.guards else ""
        if isinstance(s, SkillStep):
            save = f" / save {s.save}" if s.save else ""
            nid = self.node(f"{s.id}: {s.skill}{guards}{save}", "box", indent)
            self.routes(nid, s.on_failure, indent)
            return nid, nid
        if isinstance(s, PlanCallStep):
            nid = self.node(f"{s.id}: plan {s.plan}{guards}", "sub", indent)
            self.routes(nid, s.on_failure, indent)
            return nid, nid
        assert isinstance(s, LoopStep)
        self.lines.append(f"{'  ' * indent}subgraph sg{self.n + 1}[\"{_esc(s.id or 'loop')}"
                          f" (max {s.loop.max})\"]")
        self.n += 1
        first, last = self.steps(s.loop.steps, indent + 1)
        cond = self.node(f"until {s.loop.until}", "cond", indent + 1)
        self.edge(last, cond, indent=indent + 1)
        self.edge(cond, first, "no", indent=indent + 1)
        self.lines.append(f"{'  ' * indent}end")
        self.routes(cond, s.on_failure, indent)
        return first, cond


def plan_to_mermaid(plan: Plan) -> str:
    """The Mermaid ``flowchart`` source of ``plan`` (called plans as subroutine nodes)."""
    g = _Graph()
    start = g.node(f"plan {plan.plan}", "term")
    g.routes(start, plan.on_failure)
    first, last = g.steps(plan.steps)
    g.lines.append(f"  {start} --> {first}")
    done = g.node("done", "term")
    g.edge(last, done, "yes" if isinstance(plan.steps[-1], LoopStep) else None)
    return "\n".join(g.lines) + "\n"
