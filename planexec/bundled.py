"""The data files that ship with planexec, and how a name finds one.

``stack``, ``stack.yaml`` or ``plans/stack.yaml`` typed anywhere names the bundled
plan when no such file is here; scenes and fault files likewise. The command line,
campaigns, the assembly in :mod:`planexec.session` and the plan library all look
bundled files up here.
"""

from __future__ import annotations

import logging
from pathlib import Path

from planexec.errors import did_you_mean as close_name

log = logging.getLogger(__name__)

DATA = Path(__file__).resolve().parent / "data"
DEFAULT_SCENE = DATA / "scenes" / "default.yaml"
BUILTIN_PLANS = DATA / "plans"
"""The plans shipped with planexec."""
BUILTIN_FAULTS = DATA / "faults"
BELIEVED = DATA / "believed"
"""The robot's believed objects of each bundled scene (--hardware none's world model)."""


def _bundled(ref: str | Path, folder: Path) -> str:
    """``ref`` if such a file exists, else the bundled file of that name in ``folder``
    (``stack.yaml``, ``plans/stack.yaml`` or ``stack``), else ``ref`` unchanged (the
    loader then reports it missing, located)."""
    if Path(ref).exists():
        return str(ref)
    name = Path(ref).name
    for cand in (name, f"{name}.yaml", f"{name}.yml"):
        p = folder / cand
        if p.is_file():
            log.info("%s is not here; using the bundled %s", ref, p)
            return str(p)
    return str(ref)


def find_plan_file(ref: str | Path) -> str:
    """The plan file ``ref`` names: the path as given if it exists, else the bundled
    plan of that name (``stack.yaml``, ``plans/stack.yaml`` or ``stack`` typed anywhere)."""
    return _bundled(ref, BUILTIN_PLANS)


def find_scene_file(ref: str | Path | None) -> str | None:
    """The scene file ``ref`` names (a bundled scene by name when no such file exists)."""
    return None if ref is None else _bundled(ref, DEFAULT_SCENE.parent)


def find_fault_file(ref: str | Path | None) -> str | None:
    """The fault file ``ref`` names (a bundled fault file by name when no such file exists)."""
    return None if ref is None else _bundled(ref, BUILTIN_FAULTS)


def plan_names(folder: Path = BUILTIN_PLANS) -> list[str]:
    """The bundled plans' names (``stack``...)."""
    return sorted(p.stem for p in folder.glob("*.yaml"))


def did_you_mean(word: str, names: list[str]) -> str:
    """`` (did you mean 'x'?)``, else `` (bundled plans: ...)``, for a name not found."""
    hint = close_name(word, names)
    if hint:
        return hint
    return f" (bundled plans: {', '.join(names)})" if names else ""


__all__ = ["BELIEVED", "BUILTIN_FAULTS", "BUILTIN_PLANS", "DATA", "DEFAULT_SCENE", "did_you_mean",
           "find_fault_file", "find_plan_file", "find_scene_file", "plan_names"]
