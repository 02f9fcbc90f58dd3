"""Scene dicts for the simulator tests: the default scene, edited per test."""

from __future__ import annotations

import copy
from functools import cache
from pathlib import Path
from typing import Any

import yaml

from planexec.hw.sim import Simulator

DEFAULT = Path(__file__).resolve().parents[1] / "planexec" / "data" / "scenes" / "default.yaml"


@cache
def _default() -> dict[str, Any]:
    return yaml.safe_load(DEFAULT.read_text(encoding="utf-8"))


def scene(*, exact_arm: bool = False, objects: list[dict[str, Any]] | None = None,
          **top: Any) -> dict[str, Any]:
    """A fresh copy of the default scene; ``exact_arm`` removes the coordination error."""
    data = copy.deepcopy(_default())
    if exact_arm:
        data["arm"]["error_field"] = {"max": 0.0, "z_max": 0.0}
        data["arm"]["repeatability"] = 0.0
    if objects is not None:
        data["objects"] = objects
    data.update(top)
    return data


def cube(name: str, size: str, x: str, y: str, **more: Any) -> dict[str, Any]:
    return {"name": name, "size": size, "position": [x, y], **more}


def exact_sim(seed: int = 0, **kw: Any) -> Simulator:
    """The default scene with an error-free arm (for physics checks)."""
    return Simulator.from_scene(scene(exact_arm=True, **kw), seed=seed)
