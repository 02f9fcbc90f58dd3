"""Helpers for the executor tests: write plan text to files, run with test doubles."""

from __future__ import annotations

import textwrap
from pathlib import Path
from typing import Any

from planexec.exec import Budgets, MemorySink, Policy, Trace, run_plan
from planexec.exec.report import RunReport
from planexec.plan import Plan, load_plan
from planexec.skills.base import Hardware
from planexec.skills.testing import fake_hardware
from planexec.units import INCH
from planexec.world import WorldModel

CUBE = 1.25 * INCH


def write_plans(folder: Path, **plans: str) -> dict[str, Path]:
    """Write ``name=yaml text`` plan files into ``folder``; return their paths."""
    out = {}
    for name, text in plans.items():
        path = folder / f"{name}.yaml"
        path.write_text(textwrap.dedent(text).lstrip(), encoding="utf-8")
        out[name] = path
    return out


def load(folder: Path, text: str, **others: str) -> Plan:
    """Load plan ``text`` (plus sub-plans ``others`` in the same folder)."""
    paths = write_plans(folder, main=text, **others)
    return load_plan(paths["main"])


def cube(name: str, **fields: Any) -> dict[str, Any]:
    return {"name": name, "size": CUBE, **fields}


def world(*names: str, **fields: Any) -> WorldModel:
    return WorldModel.from_objects([cube(n, **fields) for n in names])


def run(plan: Plan, *, wm: WorldModel | None = None, seed: int = 0,
        hardware: Hardware | None = None, budgets: Budgets | None = None,
        policy: Policy | None = None) -> tuple[RunReport, list[dict[str, Any]], Hardware]:
    """Run ``plan`` on test doubles; return the report, the trace records, the hardware."""
    hw = hardware or fake_hardware()
    sink = MemorySink()
    report = run_plan(plan, hardware=hw, world=wm if wm is not None else world("A", "B"),
                      seed=seed, trace=Trace([sink]), budgets=budgets, policy=policy)
    return report, sink.records, hw


def kinds(records: list[dict[str, Any]], kind: str) -> list[dict[str, Any]]:
    return [r for r in records if r["kind"] == kind]
