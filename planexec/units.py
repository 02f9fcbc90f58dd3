"""Quantities in plan and scene files: ``0.1 in``, ``2.5 mm``, ``3 deg``.

Internally everything is SI (m, rad, s); a bare number is taken as SI already.
Reports show inches (the thesis' unit) and millimetres.
"""

from __future__ import annotations

import math
import re
from typing import Annotated

from pydantic import BeforeValidator

INCH = 0.0254
"""Metres per inch."""

LENGTH_UNITS: dict[str, float] = {
    "m": 1.0, "cm": 0.01, "mm": 0.001, "um": 1e-6,
    "in": INCH, "inch": INCH, "inches": INCH, "ft": 12 * INCH,
}
ANGLE_UNITS: dict[str, float] = {
    "rad": 1.0, "mrad": 1e-3, "deg": math.pi / 180.0, "degrees": math.pi / 180.0,
}
TIME_UNITS: dict[str, float] = {"s": 1.0, "ms": 1e-3, "min": 60.0, "h": 3600.0}
FORCE_UNITS: dict[str, float] = {"N": 1.0, "kN": 1e3, "lbf": 4.448222}
MASS_UNITS: dict[str, float] = {"kg": 1.0, "g": 1e-3, "lb": 0.45359237}

DIMENSIONS: dict[str, dict[str, float]] = {
    "length": LENGTH_UNITS,
    "angle": ANGLE_UNITS,
    "time": TIME_UNITS,
    "force": FORCE_UNITS,
    "mass": MASS_UNITS,
}

LIMITS: dict[str, tuple[float, str]] = {
    "length": (3.0, "3 m: the table is 40 in across, the camera stands about 30 in off it"),
    "angle": (2 * math.pi, "360 deg: one turn"),
    "time": (86_400.0, "one day (a run's simulated time is limited to 1 h by default)"),
    "force": (1_000.0, "1 kN: the hand grips with a few newtons"),
    "mass": (100.0, "100 kg: the cubes weigh a pound or so"),
}
"""The largest magnitude of a quantity of each dimension, and why: no value in a plan,
scene, fault or world-state file is physical beyond these (``-p threshold=1e308`` is a
typo, not a threshold)."""

_QUANTITY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z]*)\s*$")


def parse_quantity(value: object, dimension: str) -> float:
    """Return ``value`` in SI units of ``dimension``.

    Accepts numbers (already SI) and strings like ``"0.1 in"``. Raises
    ``ValueError`` with a message naming the accepted units otherwise (callers
    wrap it into an :class:`~planexec.errors.InputError` with the file position).
    """
    units = DIMENSIONS[dimension]
    if isinstance(value, bool):
        raise ValueError(f"expected a {dimension}, got a boolean")
    if isinstance(value, int | float):
        return in_range(value, dimension)
    if not isinstance(value, str):
        raise ValueError(f"expected a {dimension} such as '0.1 in', got {value!r}")
    m = _QUANTITY.match(value)
    if not m:
        raise ValueError(f"expected a {dimension} such as '0.1 in', got {value!r}")
    number, unit = float(m.group(1)), m.group(2)
    if unit and unit not in units:
        raise ValueError(
            f"unknown {dimension} unit {unit!r} in {value!r}; use one of {', '.join(units)}"
        )
    return in_range(number * units[unit] if unit else number, dimension, value)


def in_range(value: float, dimension: str, given: object = None) -> float:
    """``value`` (SI) as a float when it is finite and within :data:`LIMITS` for its
    dimension; ValueError saying so otherwise (``given`` is what the user wrote)."""
    shown = brief(given if given is not None else value)
    try:
        v = float(value)
    except OverflowError:
        v = math.inf
    if not math.isfinite(v):
        raise ValueError(f"{shown} is not a finite {dimension}")
    limit, why = LIMITS[dimension]
    if abs(v) > limit:
        raise ValueError(f"{shown} is not a plausible {dimension}: every {dimension} "
                         f"here is within +-{why}")
    return v


def brief(value: object, width: int = 40) -> str:
    """``repr(value)`` cut to ``width`` characters (a 400-digit number in a message)."""
    text = repr(value)
    return text if len(text) <= width else text[:width - 3] + "..."


def to_inches(metres: float) -> float:
    return metres / INCH


def inches(value: float) -> float:
    """Metres in ``value`` inches (for code that follows the thesis' numbers)."""
    return value * INCH


def _as(dimension: str):
    return BeforeValidator(lambda v: parse_quantity(v, dimension))


Length = Annotated[float, _as("length")]
"""A pydantic field type: metres, accepting ``"0.1 in"``, ``"2.5 mm"`` or a number (m)."""
Angle = Annotated[float, _as("angle")]
"""A pydantic field type: radians, accepting ``"3 deg"`` or a number (rad)."""
Duration = Annotated[float, _as("time")]
"""A pydantic field type: seconds."""
Force = Annotated[float, _as("force")]
"""A pydantic field type: newtons."""
Mass = Annotated[float, _as("mass")]
"""A pydantic field type: kilograms."""
