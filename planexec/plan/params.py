"""Typed plan parameters: converting defaults, ``-p name=value`` overrides and call
arguments to SI values of the declared type."""

from __future__ import annotations

import contextlib
import math
from collections.abc import Mapping, Sequence
from typing import Any

from planexec.errors import InputError
from planexec.plan.models import ParamSpec, ParamType
from planexec.units import brief, parse_quantity

_TRUE = {"true", "yes", "on", "1"}
_FALSE = {"false", "no", "off", "0"}


def _numeric(value: Any, conv: type, accepted: tuple[type, ...], what: str,
             from_text: bool) -> Any:
    out: Any = None
    if isinstance(value, accepted) and not isinstance(value, bool):
        try:
            out = conv(value)
        except OverflowError:
            raise ValueError(f"{brief(value)} is not a finite number") from None
    elif from_text and isinstance(value, str):
        with contextlib.suppress(ValueError):
            out = conv(value)
    if out is None:
        raise ValueError(f"expected {what}, got {brief(value)}")
    if isinstance(out, float) and not math.isfinite(out):
        raise ValueError(f"{brief(value)} is not a finite number")
    return out


def coerce(value: Any, kind: ParamType, *, from_text: bool = False) -> Any:
    """``value`` as a parameter of type ``kind`` (lengths/angles in SI).

    ``from_text`` is for command-line overrides, where every value is a string.
    Raises ValueError saying what was expected.
    """
    if kind == "length":
        return parse_quantity(value, "length")
    if kind == "angle":
        return parse_quantity(value, "angle")
    if kind == "number":
        return _numeric(value, float, (int, float), "a number", from_text)
    if kind == "int":
        return _numeric(value, int, (int,), "an integer", from_text)
    if kind == "bool":
        if isinstance(value, bool):
            return value
        if from_text and isinstance(value, str) and value.lower() in _TRUE | _FALSE:
            return value.lower() in _TRUE
        raise ValueError(f"expected true or false, got {value!r}")
    if kind in ("string", "object"):
        if isinstance(value, str) and value:
            return value
        what = "an object name" if kind == "object" else "a string"
        raise ValueError(f"expected {what}, got {brief(value)}")
    raise ValueError(f"unknown parameter type {kind!r}")


def parse_override(text: str) -> tuple[str, str]:
    """Split a ``name=value`` command-line override."""
    name, sep, value = text.partition("=")
    if not sep or not name.strip():
        raise ValueError(f"expected name=value, got {text!r}")
    return name.strip(), value.strip()


def parse_overrides(items: Sequence[str]) -> dict[str, str]:
    """The ``-p name=value`` overrides of a command line, by name (InputError naming the
    bad one)."""
    out: dict[str, str] = {}
    for item in items:
        try:
            name, value = parse_override(item)
        except ValueError as exc:
            raise InputError(f"-p {item}: {exc}") from None
        out[name] = value
    return out


def param_text(value: Any) -> str:
    """A parameter value as ``-p name=value`` would type it (floats exactly: repr)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def bind(params: Mapping[str, ParamSpec], given: Mapping[str, Any], *,
         from_text: bool = False) -> dict[str, Any]:
    """Parameter values: ``given`` (converted) over the defaults; every param gets one.

    Raises KeyError for an unknown name and ValueError for a bad or missing value;
    messages name the parameter.
    """
    out: dict[str, Any] = {}
    for name in given:
        if name not in params:
            known = ", ".join(params) or "none"
            raise KeyError(f"unknown parameter {name!r}; parameters: {known}")
    for name, spec in params.items():
        if name in given:
            try:
                out[name] = coerce(given[name], spec.type, from_text=from_text)
            except ValueError as exc:
                raise ValueError(f"parameter {name!r}: {exc}") from None
        elif spec.default is not None:
            try:
                out[name] = coerce(spec.default, spec.type)
            except ValueError as exc:
                raise ValueError(f"default of parameter {name!r}: {exc}") from None
        else:
            raise ValueError(f"parameter {name!r} ({spec.type}) has no default and no value")
    return out
