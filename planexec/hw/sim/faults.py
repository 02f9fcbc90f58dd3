"""The faults to inject at the hardware level (thesis 5.1.6: transients, 6.4: the bottom
cube moved by the top one). A fault file lists faults, each with a trigger
(command name, n-th occurrence, seeded probability or simulated time) and its
effect; every fault that takes effect is recorded for the run's report, with its
start and end in simulated time.

Each kind declares the commands it can fire on (a fault file naming another is
refused at load), whether it is TRANSIENT (it ends by itself: 5.1.6's "transients
in the hardware") or LASTING (5.1.6's "semi-permanent" failures: something must be
fixed from outside), and what it disables while in force -- what the evaluator
needs to judge whether a quit was justified (docs/faults.md).

Format: ``planexec/data/scenes/README.md`` (section "Fault files").

These are the fault *specs* (read by scene and campaign loading, the evaluator); the
injector that fires them during a simulation is ``planexec.hw.sim.injector``, which a
run without a fault file imports alone (the specs' pydantic models are not built).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from planexec.errors import FaultFileError
from planexec.hw.sim.injector import LASTING, TRANSIENT
from planexec.units import INCH, Angle, Duration, Length
from planexec.yamlio import Marks, load_yaml, validation_error

COMMANDS = (
    "arm.move_to", "arm.move_incremental", "arm.move_down_until_force", "arm.lift",
    "hand.open_to", "hand.close_until_touch", "hand.grip",
    "camera.read_window", "camera.read_pots", "camera.servo_to", "camera.change_lens",
)
"""Hardware commands a trigger can name (``move_to`` alone means ``arm.move_to``...)."""
ARM_MOVES = ("arm.move_to", "arm.move_incremental", "arm.move_down_until_force", "arm.lift")

CAPABILITIES = {
    "arm": "the arm's planned moves",
    "touch": "the touch sensors",
    "window": "window reads",
    "pots": "the pot readings' A.1 noise check",
    "vision": "what the eye sees (features found, feedback measured)",
}
"""What a fault can disable while it is in force (``disables`` of each kind)."""


def full_command(name: str) -> str:
    """``move_to`` -> ``arm.move_to`` (a name with a dot is returned as it is)."""
    if "." in name:
        return name
    return next((c for c in COMMANDS if c.split(".", 1)[1] == name), name)


class _Fault(BaseModel):
    # defer_build: the validators are built on the first fault file read, not by every
    # run that imports the simulator (eleven models, ~45 ms)
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, defer_build=True)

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
    fires_on: ClassVar[tuple[str, ...]] = COMMANDS
    """The commands this kind can act on; a fault file naming another is refused."""
    fires_on_why: ClassVar[str] = ""
    """Why it fires only on those (for the refusal's message)."""
    disables: ClassVar[tuple[str, ...]] = ()
    """What it disables while in force (keys of :data:`CAPABILITIES`)."""

    @field_validator("command")
    @classmethod
    def _known_commands(cls, value: str | list[str] | None) -> str | list[str] | None:
        names = [value] if isinstance(value, str) else list(value or ())
        kind = cls.model_fields["kind"].annotation.__args__[0]  # type: ignore[union-attr]
        for name in names:
            c = full_command(name)
            if c not in COMMANDS:
                raise ValueError(f"unknown command {c!r}; use one of {', '.join(COMMANDS)}")
            if c not in cls.fires_on:
                raise ValueError(f"{kind} cannot fire on {c}: {cls.fires_on_why}; it fires on "
                                 f"{', '.join(cls.fires_on)}")
        return value

    @model_validator(mode="after")
    def _one_trigger(self) -> _Fault:
        given = [n for n in ("occurrence", "probability", "at_time")
                 if getattr(self, n) is not None]
        if len(given) > 1:
            raise ValueError(f"give at most one of occurrence, probability, at_time "
                             f"(got {', '.join(given)})")
        return self

    def commands(self) -> tuple[str, ...]:
        if self.command is None:
            return self.default_on
        names = [self.command] if isinstance(self.command, str) else list(self.command)
        return tuple(full_command(n) for n in names)

    @property
    def persistence(self) -> str:
        """:data:`TRANSIENT` or :data:`LASTING` (a kind with a ``duration`` is transient
        when one is given)."""
        duration = getattr(self, "duration", None)
        return TRANSIENT if duration is not None else LASTING

    def end_after(self, start: float) -> float | None:
        """When a fault that takes effect at ``start`` ends (simulated s), if that is
        known then; None for a lasting fault or one that ends by use (window reads)."""
        duration = getattr(self, "duration", None)
        return None if duration is None else start + float(duration)


class ArmStop(_Fault):
    """The arm stops with an error mid-trajectory (a transient, 5.1.6): it is over as
    soon as it happened, the next command works."""

    kind: Literal["arm_stop"]
    at_fraction: float = Field(default=0.5, gt=0.0, lt=1.0)
    """Where the arm stops: this fraction of the move's planned steps (a force-stopped
    descent: of its largest travel; one stopped by force or touch first is not stopped,
    the fault waits for a later call)."""
    default_on: ClassVar[tuple[str, ...]] = ARM_MOVES
    fires_on: ClassVar[tuple[str, ...]] = ARM_MOVES
    fires_on_why: ClassVar[str] = "it stops an arm move"
    disables: ClassVar[tuple[str, ...]] = ("arm",)

    @property
    def persistence(self) -> str:
        return TRANSIENT

    def end_after(self, start: float) -> float | None:
        return start


class TouchDead(_Fault):
    """A touch sensor that never activates."""

    kind: Literal["touch_dead"]
    finger: Literal[1, 2] = 1
    duration: Duration | None = Field(default=None, gt=0.0)
    """Seconds the sensor stays dead (for ever if absent)."""
    default_on: ClassVar[tuple[str, ...]] = COMMANDS
    disables: ClassVar[tuple[str, ...]] = ("touch",)


class TouchStuck(_Fault):
    """A touch sensor that reads activated whatever touches it."""

    kind: Literal["touch_stuck"]
    finger: Literal[1, 2] = 1
    duration: Duration | None = Field(default=None, gt=0.0)
    """Seconds the sensor stays stuck (for ever if absent)."""
    default_on: ClassVar[tuple[str, ...]] = COMMANDS
    disables: ClassVar[tuple[str, ...]] = ("touch",)


class GripSlip(_Fault):
    """The held cube slips out of the grip during an arm move. Lasting: the cube stays
    where it fell; it disables nothing (the hand can grasp it again)."""

    kind: Literal["grip_slip"]
    at_fraction: float = Field(default=0.5, gt=0.0, lt=1.0)
    default_on: ClassVar[tuple[str, ...]] = ("arm.move_to", "arm.lift")
    fires_on: ClassVar[tuple[str, ...]] = ARM_MOVES
    fires_on_why: ClassVar[str] = "a held cube slips while the arm moves it"


class WindowFail(_Fault):
    """Window reads fail (the channel drops them)."""

    kind: Literal["window_fail"]
    reads: int = Field(default=1, ge=1)
    """How many window reads fail, starting with the next (on read_window: this one)."""
    default_on: ClassVar[tuple[str, ...]] = ("camera.read_window",)
    disables: ClassVar[tuple[str, ...]] = ("window", "vision")  # the eye sees by window reads

    @property
    def persistence(self) -> str:
        return TRANSIENT  # it ends when its reads have failed


class PotNoiseBurst(_Fault):
    """A burst of pot noise (power-supply spikes): pot readings fail A.1's check."""

    kind: Literal["pot_noise"]
    scale: float = Field(default=20.0, gt=1.0, le=1000.0)
    duration: Duration = Field(default=2.0, gt=0.0)
    default_on: ClassVar[tuple[str, ...]] = ("camera.read_pots",)
    disables: ClassVar[tuple[str, ...]] = ("pots",)


class CubeBump(_Fault):
    """The bottom cube is pushed when another is set down on it (6.4)."""

    kind: Literal["cube_bump"]
    distance: Length = Field(default=0.15 * INCH, gt=0.0, le=2.0 * INCH)
    """How far the bottom cube slides (approximately: friction decides)."""
    default_on: ClassVar[tuple[str, ...]] = ("arm.move_down_until_force",)
    fires_on: ClassVar[tuple[str, ...]] = ("arm.move_down_until_force",)
    fires_on_why: ClassVar[str] = ("the bottom cube is pushed when a held cube is set down "
                                   "on it by force (6.4)")


class Lighting(_Fault):
    """The lighting changes: every face's volts are multiplied by ``factor``."""

    kind: Literal["lighting"]
    factor: float = Field(gt=0.0, le=3.0)
    duration: Duration | None = Field(default=None, gt=0.0)
    """Seconds until the lighting is back as it was (for ever if absent)."""
    default_on: ClassVar[tuple[str, ...]] = COMMANDS
    disables: ClassVar[tuple[str, ...]] = ("vision",)


class PotDrift(_Fault):
    """The pot constants drift further (the head stays, its pots read differently)."""

    kind: Literal["pot_drift"]
    pan: Angle = Field(default=0.0, ge=-0.1, le=0.1)
    tilt: Angle = Field(default=0.0, ge=-0.1, le=0.1)
    focus: Length = Field(default=0.0, ge=-2 * INCH, le=2 * INCH)
    default_on: ClassVar[tuple[str, ...]] = COMMANDS
    disables: ClassVar[tuple[str, ...]] = ("vision",)


FaultSpec = Annotated[ArmStop | TouchDead | TouchStuck | GripSlip | WindowFail | PotNoiseBurst
                      | CubeBump | Lighting | PotDrift, Field(discriminator="kind")]

KINDS: dict[str, type[_Fault]] = {
    k.model_fields["kind"].annotation.__args__[0]: k  # type: ignore[union-attr]
    for k in (ArmStop, TouchDead, TouchStuck, GripSlip, WindowFail, PotNoiseBurst, CubeBump,
              Lighting, PotDrift)}
"""Fault kind name -> its model (what it fires on, disables, how long it lasts)."""


class FaultFile(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, defer_build=True)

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

