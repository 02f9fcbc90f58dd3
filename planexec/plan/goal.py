"""The plan's ``goal:``: what it claims to achieve, for the evaluator to check.

The robot never reads the goal: it is the plan author's statement of success
(thesis 6.1: "(a) it achieved the goal set to it"), which the evaluator compares
with the simulator's truth. Values are literals or ``"${expr}"`` over the plan's
parameters, checked at load and evaluated with the run's parameter values:

    goal: {kind: stacked, object: "${top}", on: "${bottom}",
           offset: ["${offset_1}", "${offset_2}"], tolerance: "${threshold}"}

Lengths are SI after evaluation (a ``length`` parameter, or a literal like "0.1 in").
The linker compiles the expressions (``planexec.plan.compiled.CompiledGoal``).

A plan may state several goals (a list): all must hold. A goal's expressions may also
read ``start``, the scene as it was when the run began (:class:`StartState`), and write
quantities with units (``4 in``): ``"${start.objects[cube].ctc.x - 4 in}"`` is 4 in
left of where the cube started, as the robot's camera names table places (docs/plans.md,
"Several goals, goals from the start").
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from planexec.plan.expressions import Expression, embedded
from planexec.units import DIMENSIONS, INCH, parse_quantity

GoalKind = Literal["grasped", "placed", "stacked", "inserted", "calibrated", "unmoved"]
"""The thesis tasks' goals: GRASP (5.2), PLACE (5.3), STACK (5.4), insertion into a
hole (5.4, last part) and calibration updating (4.4); and ``unmoved``, a cube the task
must leave where it was at the start (the cube unstacked from, a tower's base)."""

NEEDS: dict[str, tuple[str, ...]] = {
    "grasped": ("object",), "placed": ("object", "at"), "stacked": ("object", "on"),
    "inserted": ("object", "into"), "calibrated": (), "unmoved": ("object",),
}
"""Fields each kind must give."""
ALLOWED: dict[str, tuple[str, ...]] = {
    "grasped": ("object",), "placed": ("object", "at"),
    "stacked": ("object", "on", "offset"), "inserted": ("object", "into"),
    "calibrated": (), "unmoved": ("object",),
}
"""Fields each kind may give besides ``kind`` and ``tolerance``."""

DEFAULT_TOLERANCE = {"calibrated": 4.0, "unmoved": 0.05 * INCH}
"""Tolerance when the goal gives none: 0.1 in for the feedback tasks (5.2-5.4), 4 raster
units of prediction error for calibration (6.3.1), 0.05 in for a cube left alone (what
the evaluator calls disturbed)."""

_UNITS = "|".join(sorted({u for d in ("length", "angle") for u in DIMENSIONS[d] if u},
                         key=len, reverse=True))
_QUANTITY_LITERAL = re.compile(rf"(?<![\w.])(\d+(?:\.\d*)?|\.\d+)\s*({_UNITS})\b(?!\s*[\[(])")
"""A number written with a unit inside a goal expression (``4 in``, ``0.5in``, ``2 deg``);
not followed by ``[`` or ``(``, so ``x in [..]`` stays a membership test."""


def with_quantities(text: str) -> str:
    """A goal expression with its quantity literals written as SI numbers."""
    def si(m: re.Match[str]) -> str:
        value = parse_quantity(f"{m.group(1)} {m.group(2)}",
                               "length" if m.group(2) in DIMENSIONS["length"] else "angle")
        return f"({float(value)!r})"

    return _QUANTITY_LITERAL.sub(si, text)


class _Frozen(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class StartPoint(_Frozen):
    x: float
    y: float
    z: float


class StartObject(_Frozen):
    """One object as it was when the run began (``start.objects[NAME]``)."""

    size: float
    ctc: StartPoint
    """Its bottom centre as the robot's camera names it (camera table coordinates,
    4.1.2): the place a ``placed`` goal's ``at`` means, on its support's plane."""
    yaw: float
    support: str


class StartState(_Frozen):
    """The scene when the run began, as goal expressions read it (``start``)."""

    objects: dict[str, StartObject]


class _AnyObjects(dict[str, StartObject]):
    """Before the run the start is not known: every name gives a placeholder (only the
    goal's form is checked then)."""

    def __missing__(self, key: str) -> StartObject:
        return StartObject(size=0.0, ctc=StartPoint(x=0.0, y=0.0, z=0.0), yaw=0.0,
                           support="table")


PENDING_START = StartState.model_construct(objects=_AnyObjects())
"""The ``start`` a goal is resolved with before the run (to check its values' kinds)."""


class Goal(BaseModel):
    """A plan's goal as written (``"${expr}"`` values unevaluated)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    kind: GoalKind
    object: str | None = None
    """The cube the task moves."""
    on: str | None = None
    """stacked: the bottom cube (write ``on:``; YAML's bare ``on`` is read as true and
    mapped back by the loader)."""
    into: str | None = None
    """inserted: the object with the square hole."""
    at: tuple[Any, ...] | None = Field(None, min_length=2, max_length=2)
    """placed: table point (x, y) of the cube's centre."""
    offset: tuple[Any, ...] | None = Field(None, min_length=2, max_length=2)
    """stacked: offsets of the top cube's near bottom corner from the bottom cube's near
    top corner, along the inward normals of the bottom cube's MVVF and SVVF (5.4)."""
    tolerance: Any = None
    """Largest true error in each horizontal direction (length); for ``calibrated``,
    raster units. Default 0.1 in (4 raster units for calibrated)."""

    @model_validator(mode="after")
    def _fields_fit_kind(self) -> Goal:
        given = [k for k in ("object", "on", "into", "at", "offset")
                 if getattr(self, k) is not None]
        wrong = [k for k in given if k not in ALLOWED[self.kind]]
        if wrong:
            raise ValueError(f"`{wrong[0]}:` does not apply to a {self.kind} goal "
                             f"(it takes {', '.join(ALLOWED[self.kind] + ('tolerance',))})")
        missing = [k for k in NEEDS[self.kind] if getattr(self, k) is None]
        if missing:
            raise ValueError(f"a {self.kind} goal needs `{missing[0]}:`")
        return self

    def expression_texts(self) -> dict[str, str]:
        """Field path (``at.0``, ``tolerance``) -> the expression inside ``"${...}"``
        (quantity literals written as SI numbers)."""
        out: dict[str, str] = {}
        for key, value in self._values():
            text = embedded(value)
            if text is not None:
                out[key] = with_quantities(text)
        return out

    def _values(self) -> list[tuple[str, Any]]:
        out: list[tuple[str, Any]] = []
        for name in ("object", "on", "into", "tolerance"):
            value = getattr(self, name)
            if value is not None:
                out.append((name, value))
        for name in ("at", "offset"):
            seq = getattr(self, name)
            if seq is not None:
                out.extend((f"{name}.{i}", v) for i, v in enumerate(seq))
        return out

    def resolve(self, exprs: Mapping[str, Expression], names: Mapping[str, Any],
                start: StartState | None = None) -> GoalSpec:
        """The goal with its compiled expressions ``exprs`` (field path -> Expression)
        evaluated against ``names`` (the run's parameter values) and ``start`` (the
        scene when the run began; None before the run: a placeholder, and the goal is
        marked ``pending``), lengths in metres. Raises ValueError for a value of the
        wrong kind."""
        vals: dict[str, Any] = {}
        scope = {**names, "start": start if start is not None else PENDING_START}
        pending = False
        for key, raw in self._values():
            expr = exprs.get(key)
            if expr is not None:
                pending = pending or (start is None and "start" in expr.names)
                vals[key] = expr.evaluate(scope)
            else:
                vals[key] = raw
        return GoalSpec(kind=self.kind, object=_name(vals.get("object"), "object"),
                        on=_name(vals.get("on"), "on"), into=_name(vals.get("into"), "into"),
                        at=_pair(vals, "at"), offset=_pair(vals, "offset") or (0.0, 0.0),
                        tolerance=_tolerance(self.kind, vals.get("tolerance")),
                        pending=pending)


def _name(value: Any, what: str) -> str | None:
    if value is None:
        return None
    if not isinstance(value, str) or not value:
        raise ValueError(f"goal {what}: expected an object name, got {value!r}")
    return value


def _length(value: Any, what: str) -> float:
    try:
        return float(parse_quantity(value, "length"))
    except (ValueError, TypeError) as exc:
        raise ValueError(f"goal {what}: {exc}") from None


def _pair(vals: Mapping[str, Any], name: str) -> tuple[float, float] | None:
    if f"{name}.0" not in vals:
        return None
    return (_length(vals[f"{name}.0"], f"{name}[0]"), _length(vals[f"{name}.1"], f"{name}[1]"))


def _tolerance(kind: str, value: Any) -> float:
    if value is None:
        return DEFAULT_TOLERANCE.get(kind, 0.1 * INCH)
    if kind == "calibrated":
        if isinstance(value, int | float) and not isinstance(value, bool) and value > 0:
            return float(value)
        raise ValueError(f"goal tolerance of calibrated: raster units (a number), got {value!r}")
    tol = _length(value, "tolerance")
    if tol <= 0:
        raise ValueError(f"goal tolerance must be positive, got {value!r}")
    return tol


@dataclass(frozen=True, slots=True)
class GoalSpec:
    """A goal with its values known (SI): what the evaluator checks."""

    kind: str
    object: str | None = None
    on: str | None = None
    into: str | None = None
    at: tuple[float, float] | None = None
    offset: tuple[float, float] = (0.0, 0.0)
    tolerance: float = 0.1 * INCH
    also: tuple[GoalSpec, ...] = ()
    """The plan's further goals (a plan stating several): all must hold."""
    pending: bool = False
    """Resolved before the run: values read from ``start`` are placeholders."""

    @property
    def every(self) -> tuple[GoalSpec, ...]:
        """This goal and the further ones, in the plan's order."""
        return (self, *self.also)

    def with_also(self, more: tuple[GoalSpec, ...]) -> GoalSpec:
        return GoalSpec(self.kind, self.object, self.on, self.into, self.at, self.offset,
                        self.tolerance, tuple(more), self.pending or any(g.pending for g in more))

    def describe(self) -> str:
        """One line for a person: ``A stacked on B within 0.10 in`` (several goals
        joined by ``and``)."""
        return " and ".join(g._describe_one() for g in self.every)

    def _describe_one(self) -> str:
        if self.pending and self.kind == "placed":
            return (f"{self.object} placed where the plan's goal says, from where things "
                    f"start, within {self.tolerance / INCH:.2f} in")
        if self.kind == "unmoved":
            return f"{self.object} left where it was within {self.tolerance / INCH:.2f} in"
        if self.kind == "calibrated":
            return f"camera calibrated within {self.tolerance:g} raster units"
        tol = f"within {self.tolerance / INCH:.2f} in"
        if self.kind == "grasped":
            return f"{self.object} grasped {tol}"
        if self.kind == "placed":
            assert self.at is not None
            return (f"{self.object} placed at ({self.at[0] / INCH:.2f}, "
                    f"{self.at[1] / INCH:.2f}) in {tol}")
        if self.kind == "stacked":
            return (f"{self.object} stacked on {self.on} at offsets ({self.offset[0] / INCH:.2f}, "
                    f"{self.offset[1] / INCH:.2f}) in {tol}")
        return f"{self.object} inserted into {self.into} {tol}"


__all__ = ["ALLOWED", "DEFAULT_TOLERANCE", "PENDING_START", "Goal", "GoalKind", "GoalSpec",
           "NEEDS", "StartObject", "StartPoint", "StartState", "with_quantities"]
