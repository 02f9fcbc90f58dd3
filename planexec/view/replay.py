"""What the replay page is made of: the plan as a tree (with each element's file:line)
and the trace's records, as one JSON document the page's script reads.

The tree comes from the plan file (``run_start`` names it; ``--plan`` overrides): plans,
loops, plan calls and skill steps with their failure routes. Recovery plans are added by
the page itself where the trace shows them running (under the step they recovered), so
a plan file that moved still gives a page (the tree then comes from the trace alone).
"""

from __future__ import annotations

import json
import logging
import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from planexec.errors import InputError
from planexec.plan.compiled import (
    CallNode,
    CompiledPlan,
    CompiledRoute,
    LoopNode,
    Node,
    PlanVisitor,
    SkillNode,
)
from planexec.plan.mermaid import action_label, route_label

log = logging.getLogger(__name__)


def _src(element: Any) -> dict[str, Any]:
    """``{"src": "stack.yaml:30", "path": full file:line:col}`` of a plan element."""
    src = element.source
    if src is None:
        return {}
    short = f"{Path(src.file).name}:{src.line}" if src.line is not None else Path(src.file).name
    return {"src": short, "where": str(src)}


def _file(plan: Any) -> str | None:
    return Path(plan.source.file).name if plan.source is not None else None


class _TreeBuilder(PlanVisitor):
    """The page's tree of a compiled plan: nodes whose ids are the trace's step paths;
    called plans are entered."""

    def routes(self, routes: Sequence[CompiledRoute]) -> list[dict[str, Any]]:
        return [r.accept(self) for r in routes]

    def visit_route(self, route: CompiledRoute, *args: Any) -> dict[str, Any]:
        return {"match": route_label(route), "action": action_label(route), **_src(route)}

    def step(self, step: Node, path: str, **fields: Any) -> dict[str, Any]:
        node: dict[str, Any] = {"id": path, "name": step.id, **_src(step)}
        if step.on_failure:
            node["routes"] = self.routes(step.on_failure)
        if step.when is not None:
            node["when"] = step.when.text
        node.update(fields)
        return node

    def children(self, steps: Sequence[Node], path: str) -> list[dict[str, Any]]:
        return [s.accept(self, f"{path}/{s.id}") for s in steps]

    def visit_skill(self, step: SkillNode, path: str) -> dict[str, Any]:
        return self.step(step, path, kind="skill", label=step.skill)

    def visit_loop(self, step: LoopNode, path: str) -> dict[str, Any]:
        loop = step.loop
        return self.step(step, path, kind="loop", label=f"until {loop.until} (max {loop.max})",
                         children=self.children(loop.steps, path))

    def visit_call(self, step: CallNode, path: str) -> dict[str, Any]:
        target = step.target
        node = self.step(step, path, kind="call", label=f"plan {target.name}",
                         file=_file(target),
                         children=self.children(target.steps, f"{path}/{target.name}"))
        if target.on_failure:
            node["plan_routes"] = self.routes(target.on_failure)
        return node

    def visit_plan(self, plan: CompiledPlan, *args: Any) -> dict[str, Any]:
        node: dict[str, Any] = {"id": plan.name, "name": plan.name, "kind": "plan",
                                "label": plan.doc.split(".")[0].strip() if plan.doc else "",
                                "file": _file(plan), **_src(plan),
                                "children": self.children(plan.steps, plan.name)}
        if plan.on_failure:
            node["routes"] = self.routes(plan.on_failure)
        return node


def plan_tree(plan: CompiledPlan) -> dict[str, Any]:
    """The loaded ``plan`` as a tree of nodes whose ids are the trace's step paths."""
    tree: dict[str, Any] = plan.accept(_TreeBuilder())
    return tree


def run_start(records: Sequence[dict[str, Any]]) -> dict[str, Any]:
    start = next((r for r in records if r.get("kind") == "run_start"), None)
    if start is None:
        raise InputError("the trace has no run_start record: not a planexec run trace")
    return start


def plan_file_of(start: dict[str, Any]) -> str | None:
    """The plan file a ``run_start`` record names (its ``file:line:col`` without the
    position), or None."""
    where = start.get("file")
    if not where:
        return None
    parts = str(where).rsplit(":", 2)
    return parts[0] if len(parts) == 3 and parts[1].isdigit() else str(where)


def load_run_plan(records: Sequence[dict[str, Any]], plan_file: str | None = None,
                  library_dirs: Sequence[str] = ()) -> Any:
    """The plan the trace ran (``plan_file`` or the one ``run_start`` names), or None
    when it cannot be loaded (the page then draws the tree from the trace)."""
    from planexec.plan import load_plan

    path = plan_file or plan_file_of(run_start(records))
    if path is None:
        return None
    if plan_file is None and not Path(path).is_file():
        log.warning("the plan file %s is not there: the tree comes from the trace", path)
        return None
    try:
        return load_plan(path, library_dirs=library_dirs, require_params=False)
    except InputError as exc:
        if plan_file is not None:
            raise
        log.warning("cannot load the plan %s (%s): the tree comes from the trace", path, exc)
        return None


def run_goal(plan: Any, params: dict[str, Any]) -> Any:
    """The plan's goal with the run's parameter values (a GoalSpec), or None."""
    if plan is None or plan.goal is None:
        return None
    try:
        return plan.goal.resolve({**plan.param_values, **params})
    except (ValueError, KeyError) as exc:
        log.warning("the goal cannot be worked out (%s)", exc)
        return None


def page_data(records: Iterable[dict[str, Any]], plan: Any = None, *,
              live: bool = False) -> dict[str, Any]:
    """The page's JSON: the tree, the goal, and every record in order."""
    recs = list(records)
    start = run_start(recs) if recs or not live else {}
    params = start.get("params") or {}
    goal = run_goal(plan, params)
    return {"version": 1, "live": live,
            "title": f"{start.get('plan') or (plan.name if plan else 'run')} "
                     f"(seed {start.get('seed', '?')})",
            "tree": plan_tree(plan) if plan is not None else None,
            "goal": goal.describe() if goal is not None else None,
            "goal_object": getattr(goal, "object", None),
            "goal_on": getattr(goal, "on", None) or getattr(goal, "into", None),
            "records": recs}


def _finite(value: Any) -> Any:
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, list):
        return [_finite(v) for v in value]
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    return value


def to_script_json(data: Any) -> str:
    """JSON safe inside a ``<script>`` element (no ``</`` can close it early)."""
    from planexec.exec.trace import _default

    try:
        text = json.dumps(data, default=_default, separators=(",", ":"), ensure_ascii=False,
                          allow_nan=False)
    except ValueError:  # a NaN or an infinity somewhere: JSON has none, the page shows null
        text = json.dumps(_finite(json.loads(json.dumps(data, default=_default))),
                          separators=(",", ":"), ensure_ascii=False, allow_nan=False)
    return text.replace("</", "<\\/").replace("\u2028", "\\u2028").replace("\u2029", "\\u2029")


__all__ = ["run_goal", "load_run_plan", "page_data", "plan_file_of", "plan_tree",
           "run_start", "to_script_json"]
