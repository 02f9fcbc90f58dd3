"""Fault injection at the hardware level (thesis 5.1.6: transients, 6.4: the bottom
cube moved by the top one). A fault file lists faults, each with a trigger
(command name, n-th occurrence, seeded probability or simulated time) and its
effect; every fault that fires is recorded for the run's report.

Format: ``planexec/data/scenes/README.md`` (section "Fault files").
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from planexec.errors import FaultFileError
from planexec.units import INCH, Angle, Duration, Length
from planexec.yamlio import Marks, load_yaml, validation_error

log = logging.getLogger(__name__)

COMMANDS = (
    "arm.move_to", "arm.move_incremental", "arm.move_down_until_force", "arm.lift",
    "hand.open_to", "hand.close_until_touch", "hand.grip",
    "camera.read_window", "camera.read_pots", "camera.servo_to", "camera.change_lens",
)
"""Hardware commands a trigger can name (``move_to`` alone means ``arm.move_to``...)."""
ARM_MOVES = ("arm.move_to", "arm.move_incremental", "arm.move_down_until_force", "arm.lift")


class _Fault(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    command: str | list[str] | None = None
    """Command(s) that can fire the fault; each kind has a default."""
    occurrence: int | None = Field(default=None, ge=1)
    """Fire on the n-th call of the command(s) (1-based)."""
    probability: float | None = Field(default=None, ge=0.0, le=1.0)
    """Fire on each call with this probability (seeded)."""
    at_time: Duration | None = Field(default=None, ge=0.0)
    """Fire on the first call at or after this simulated time (s)."""
    times: int = Field(default=1, ge=1)
    """How often the fault may fire."""

    default_on: ClassVar[tuple[str, ...]] = ()

    @model_validator(mode="after")
    def _one_trigger(self) -> _Fault:
        given = [n for n in ("occurrence", "probability", "at_time")
                 if getattr(self, n) is not None]
        if len(given) > 1:
            raise ValueError(f"give at most one of occurrence, probability, at_time "
                             f"(got {', '.join(given)})")
        for c in self.commands():
            if c not in COMMANDS:
                raise ValueError(f"unknown command {c!r}; use one of {', '.join(COMMANDS)}")
        return self

    def commands(self) -> tuple[str, ...]:
        if self.command is None:
            return self.default_on
        names = [self.command] if isinstance(self.command, str) else list(self.command)
        out = []
        for n in names:
            if "." not in n:
                n = next((c for c in COMMANDS if c.split(".", 1)[1] == n), n)
            out.append(n)
        return tuple(out)


class ArmStop(_Fault):
    """The arm stops with an error mid-trajectory (a transient, 5.1.6)."""

    kind: Literal["arm_stop"]
    at_fraction: float = Field(default=0.5, gt=0.0, lt=1.0)
    default_on: ClassVar[tuple[str, ...]] = ARM_MOVES


class TouchDead(_Fault):
    """A touch sensor that never activates."""

    kind: Literal["touch_dead"]
    finger: Literal[1, 2] = 1
    duration: Duration | None = Field(default=None, gt=0.0)
    """Seconds the sensor stays dead (for ever if absent)."""
    default_on: ClassVar[tuple[str, ...]] = COMMANDS


class TouchStuck(_Fault):
    """A touch sensor that reads activated whatever touches it."""

    kind: Literal["touch_stuck"]
    finger: Literal[1, 2] = 1
    duration: Duration | None = Field(default=None, gt=0.0)
    default_on: ClassVar[tuple[str, ...]] = COMMANDS


class GripSlip(_Fault):
    """The held cube slips out of the grip during an arm move."""

    kind: Literal["grip_slip"]
    at_fraction: float = Field(default=0.5, gt=0.0, lt=1.0)
    default_on: ClassVar[tuple[str, ...]] = ("arm.move_to", "arm.lift")


class WindowFail(_Fault):
    """Window reads fail (the channel drops them)."""

    kind: Literal["window_fail"]
    reads: int = Field(default=1, ge=1)
    default_on: ClassVar[tuple[str, ...]] = ("camera.read_window",)


class PotNoiseBurst(_Fault):
    """A burst of pot noise (power-supply spikes): pot readings fail A.1's check."""

    kind: Literal["pot_noise"]
    scale: float = Field(default=20.0, gt=1.0, le=1000.0)
    duration: Duration = Field(default=2.0, gt=0.0)
    default_on: ClassVar[tuple[str, ...]] = ("camera.read_pots",)


class CubeBump(_Fault):
    """The bottom cube is pushed when another is set down on it (6.4)."""

    kind: Literal["cube_bump"]
    distance: Length = Field(default=0.15 * INCH, gt=0.0, le=2.0 * INCH)
    """How far the bottom cube slides (approximately: friction decides)."""
    default_on: ClassVar[tuple[str, ...]] = ("arm.move_down_until_force",)


class Lighting(_Fault):
    """The lighting changes: every face's volts are multiplied by ``factor``."""

    kind: Literal["lighting"]
    factor: float = Field(gt=0.0, le=3.0)
    default_on: ClassVar[tuple[str, ...]] = COMMANDS


class PotDrift(_Fault):
    """The pot constants drift further (the head stays, its pots read differently)."""

    kind: Literal["pot_drift"]
    pan: Angle = Field(default=0.0, ge=-0.1, le=0.1)
    tilt: Angle = Field(default=0.0, ge=-0.1, le=0.1)
    focus: Length = Field(default=0.0, ge=-2 * INCH, le=2 * INCH)
    default_on: ClassVar[tuple[str, ...]] = COMMANDS


FaultSpec = Annotated[ArmStop | TouchDead | TouchStuck | GripSlip | WindowFail | PotNoiseBurst
                      | CubeBump | Lighting | PotDrift, Field(discriminator="kind")]


class FaultFile(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    seed: int | None = None
    """Seed of the probability triggers (default: the scene's seed)."""
    faults: list[FaultSpec] = Field(default_factory=list)


def load_faults(source: str | Path | dict[str, Any] | None) -> FaultFile:
    """A validated fault file (path or dict); ``None`` means no faults."""
    if source is None:
        return FaultFile()
    if isinstance(source, dict):
        data, marks = source, Marks("<faults dict>")
    else:
        data, marks = load_yaml(source, error_cls=FaultFileError)
    if not isinstance(data, dict):
        raise marks.error(FaultFileError, "a fault file is a mapping with a 'faults' list")
    try:
        return FaultFile.model_validate(data)
    except ValidationError as exc:
        raise validation_error(exc, marks, FaultFileError) from None


class FaultInjector:
    """Decides, command by command, which faults fire; records every one that does."""

    def __init__(self, spec: FaultFile, seed: int, now: Any) -> None:
        self._faults = list(spec.faults)
        self._rng = np.random.default_rng(spec.seed if spec.seed is not None else seed)
        self._now = now
        self._calls: dict[str, int] = {}
        self._fired = [0] * len(self._faults)
        self.injected: list[dict[str, Any]] = []

    def fire(self, command: str, applicable: Any = None) -> list[Any]:
        """Faults that fire on this call of ``command``.

        ``applicable(fault) -> bool`` says whether a fault can take effect now
        (a slip needs a held cube); a fault that cannot is not consumed.
        """
        self._calls[command] = self._calls.get(command, 0) + 1
        out = []
        for i, f in enumerate(self._faults):
            if self._fired[i] >= f.times or command not in f.commands():
                continue
            if applicable is not None and not applicable(f):
                continue
            if f.occurrence is not None:
                calls = sum(self._calls.get(c, 0) for c in f.commands())
                ok = calls >= f.occurrence
            elif f.probability is not None:
                ok = bool(self._rng.random() < f.probability)
            elif f.at_time is not None:
                ok = self._now() >= f.at_time
            else:
                ok = True
            if ok:
                self._fired[i] += 1
                out.append(f)
        return out

    def record(self, fault: Any, command: str, **details: Any) -> dict[str, Any]:
        """Note a fault that took effect (for ``Simulator.faults_injected``); the entry
        is returned so its effect can be added once measured."""
        entry = {"kind": fault.kind, "command": command, "time": round(self._now(), 6),
                 "call": self._calls.get(command, 0), **details}
        self.injected.append(entry)
        log.info("fault injected: %s", entry)
        return entry
