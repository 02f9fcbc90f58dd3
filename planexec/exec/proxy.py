"""Hardware proxies that write every command and its outcome to the trace.

Skills talk to hardware through the hw protocols; wrapping the parts here means
every arm, hand and camera command lands in the trace without each skill having
to record it. Large results (window reads) are summarised, not copied.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

from planexec.errors import RobotFailure
from planexec.skills.base import Hardware


def _summary(value: Any) -> Any:
    if hasattr(value, "shape") and hasattr(value, "dtype"):
        return {"array": list(value.shape), "dtype": str(value.dtype)}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _summary(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, tuple | list):
        return [_summary(v) for v in value]
    return value


class Recording:
    """Forwards to ``target``; calls of its methods are recorded as ``hardware`` records."""

    __slots__ = ("_target", "_part", "_emit")

    def __init__(self, target: Any, part: str, emit: Callable[..., None]) -> None:
        object.__setattr__(self, "_target", target)
        object.__setattr__(self, "_part", part)
        object.__setattr__(self, "_emit", emit)

    def __getattr__(self, name: str) -> Any:
        value = getattr(self._target, name)
        if name.startswith("_") or not callable(value):
            return value
        part, emit = self._part, self._emit

        def call(*args: Any, **kwargs: Any) -> Any:
            record: dict[str, Any] = {"part": part, "command": name}
            if args:
                record["args"] = [_summary(a) for a in args]
            if kwargs:
                record["kwargs"] = {k: _summary(v) for k, v in kwargs.items()}
            try:
                out = value(*args, **kwargs)
            except RobotFailure as exc:
                emit("hardware", **record, error=exc.code, message=exc.message)
                raise
            emit("hardware", **record, result=_summary(out))
            return out

        return call

    def __setattr__(self, name: str, value: Any) -> None:
        setattr(self._target, name, value)

    @property
    def unwrapped(self) -> Any:
        return self._target


def record_hardware(hw: Hardware, emit: Callable[..., None]) -> Hardware:
    """A Hardware whose arm, hand and camera record their commands through ``emit``."""
    def wrap(part: str) -> Any:
        target = getattr(hw, part)
        return None if target is None else Recording(target, part, emit)

    return Hardware(arm=wrap("arm"), hand=wrap("hand"), camera=wrap("camera"), clock=hw.clock,
                    hold=hw.hold)
