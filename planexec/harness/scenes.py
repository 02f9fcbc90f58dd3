"""Variants of the bundled default scene that tests and benchmarks run on."""

from __future__ import annotations

import copy
from functools import cache
from typing import Any

import yaml

from planexec.bundled import DEFAULT_SCENE


@cache
def _default() -> dict[str, Any]:
    return yaml.safe_load(DEFAULT_SCENE.read_text(encoding="utf-8"))


def memory_scene(field_seed: int, field_max: str = "0.6 in") -> dict[str, Any]:
    """The default scene with a coordination error of up to ``field_max`` (6.4: the most
    visual feedback corrected) whose shape is fixed by ``field_seed``, whatever the
    simulator's seed: the same arm on every run."""
    data = copy.deepcopy(_default())
    data["arm"]["error_field"] = {**data["arm"]["error_field"], "max": field_max,
                                  "seed": field_seed}
    return data


def calibration_scene(field: bool = False) -> dict[str, Any]:
    """The default scene with the table cleared (4.4: nothing else on the table),
    the pot constants drifted by 12 and -10 mrad (about 20 raster units), the
    arm's repeatability as built and, unless ``field``, no coordination error field."""
    data = copy.deepcopy(_default())
    data["objects"] = []
    data["camera"]["drift"] = {"pan_pot_offset": "12 mrad", "tilt_pot_offset": "-10 mrad"}
    if not field:
        data["arm"]["error_field"] = {"max": 0.0, "z_max": 0.0}
    return data
