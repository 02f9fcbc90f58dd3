"""The bundled plans as a user browses them: ``planexec plans`` lists each with its goal
and parameters (read from the plan's own ``params:``), ``plans show`` prints one and
``plans copy`` writes one out to edit.

Plans are only parsed here (no linking), so listing all of them stays quick.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from planexec.bundled import BUILTIN_PLANS, did_you_mean, plan_names
from planexec.errors import InputError, PlanError
from planexec.plan.loader import parse_plan
from planexec.plan.models import Plan


@dataclass(frozen=True)
class PlanEntry:
    """One bundled plan: its file name, the plan's name, first doc sentence, goal, params."""

    name: str
    path: Path
    plan: Plan

    @property
    def summary(self) -> str:
        """The doc's first sentence ('' without a doc)."""
        doc = " ".join((self.plan.doc or "").split())
        end = re.search(r"\.\s+(?=[A-Z(])", doc)  # not inside "c.t.c. and"
        head = doc[:end.start()] if end else doc
        return head if not head or head.endswith(".") else head + "."

    @property
    def goal(self) -> str:
        """The goal as written (``stacked: ${top} on ${bottom}``), or '-'."""
        goals = self.plan.goal
        if goals is None:
            return "-"
        if not isinstance(goals, tuple):
            goals = (goals,)
        texts = []
        for g in goals:  # a plan may state several goals (a tower, unstacking)
            parts = [f"{k} {_text(getattr(g, k))}" for k in ("object", "on", "into", "at")
                     if getattr(g, k, None) is not None]
            texts.append(f"{g.kind}" + (f" ({', '.join(parts)})" if parts else ""))
        return "; ".join(texts)

    def params(self) -> list[str]:
        """Each parameter as ``name: type = default``."""
        return [f"{n}: {s.type}" + ("" if s.default is None else f" = {s.default}")
                for n, s in self.plan.params.items()]


def _text(value: Any) -> str:
    if isinstance(value, tuple | list):
        return "(" + ", ".join(str(v) for v in value) + ")"
    return str(value)


def bundled_plans(folder: Path = BUILTIN_PLANS) -> list[PlanEntry]:
    """Every bundled plan: the tasks (plans with a goal) first, then the recovery and
    helper plans they call, each group by name."""
    out = []
    for path in sorted(folder.glob("*.yaml")):
        plan, _ = parse_plan(path)
        out.append(PlanEntry(path.stem, path, plan))
    return sorted(out, key=lambda e: (e.plan.goal is None, e.name))


def bundled_plan(name: str, folder: Path = BUILTIN_PLANS) -> PlanEntry:
    """The bundled plan ``name`` (``stack`` or ``stack.yaml``); InputError with the
    closest names when there is none."""
    stem = Path(name).name.removesuffix(".yaml").removesuffix(".yml")
    path = folder / f"{stem}.yaml"
    if not path.is_file():
        raise PlanError(f"no bundled plan {name!r}{did_you_mean(stem, plan_names(folder))}")
    plan, _ = parse_plan(path)
    return PlanEntry(stem, path, plan)


def copy_plan(name: str, dest: str | Path | None, *, force: bool = False) -> Path:
    """Write the bundled plan ``name`` to ``dest`` (a file, or a folder to put
    ``NAME.yaml`` in; default ``./NAME.yaml``), atomically; never over an existing
    file unless ``force``."""
    from planexec.fileio import write_atomic

    entry = bundled_plan(name)
    target = Path(dest) if dest is not None else Path(f"{entry.name}.yaml")
    if target.is_dir():
        target = target / f"{entry.name}.yaml"
    if target.exists() and not force:
        raise InputError(f"{target} exists; not overwritten (use --force to replace it)")
    write_atomic(target, entry.path.read_text(encoding="utf-8"))
    return target


__all__ = ["PlanEntry", "bundled_plan", "bundled_plans", "copy_plan"]
