"""What the robot side may use of the hardware, and all it may use (thesis 2.1).

These are the signals the 1972 hand-eye hardware gave: the arm model's hand
pose computed from joint readings (h.t.c., never the true pose), touch-sensor
and force-stop states, the finger opening, pot readings, and window reads of
the camera image. The DART simulator implements them; skills and perception
see nothing else. Distances are metres, angles radians, times seconds; the hand's
pose is a :class:`planexec.geometry.frames.HandPose` (t.c.s.).

Failures raise subclasses of :class:`planexec.errors.HardwareFault`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

from planexec.geometry.pose import HandPose
from planexec.hw.window import ImageSource


@dataclass(frozen=True, slots=True)
class MoveResult:
    """How an arm move ended."""

    pose: HandPose
    """The arm model's hand pose at the end (h.t.c.)."""
    duration: float
    """Simulated seconds the move took."""
    stopped_by_touch: bool = False
    """An enabled touch sensor tripped and stopped the move."""
    stopped_by_force: bool = False
    """The opposing force exceeded the threshold (force-stopped moves)."""


@dataclass(frozen=True, slots=True)
class TouchResult:
    """How a slow close with touch sensors enabled ended (5.2 b)."""

    touched: bool
    """A finger touched something before the hand closed fully."""
    sensors: tuple[bool, bool]
    """Which touch sensors are activated (finger 1, finger 2)."""
    opening: float
    """Distance between the touch-sensor tips when the motion stopped."""


@dataclass(frozen=True, slots=True)
class GripResult:
    """How a close-until-force ended (2.1.4 a)."""

    force_reached: bool
    """The opposing force exceeded the threshold before the fingers closed fully."""
    opening: float
    """Distance between the touch-sensor tips at the end."""


@dataclass(frozen=True, slots=True)
class PotReading:
    """Averaged pot readings of the camera head (CAM_UPDATE, A.1)."""

    pan: float
    tilt: float
    focus: float
    noise: tuple[float, float, float]
    """(MAX - MIN) / (4 sqrt N) of each pot over the N readings, in pot units."""
    count: int
    """N, the number of readings averaged (40)."""


@runtime_checkable
class Arm(Protocol):
    """The 6-joint arm (2.1.4). Moves are planned trajectories unless stated."""

    def move_to(self, pose: HandPose, *, stop_on_touch: bool = False,
                clear_height: float | None = None) -> MoveResult:
        """Move the hand to ``pose`` (as the arm model understands it) by a
        planned trajectory: lift-off, transfer, set-down (2.1.4 a). The transfer
        keeps the hand's reference point at least ``clear_height`` above the table
        (the planner's default rise otherwise), so whatever hangs below the hand
        passes over the objects the robot knows of. Raises ``ArmStopped`` on a
        hardware error and ``IllegalCommand`` for an unreachable pose."""
        ...

    def move_incremental(self, dx: float, dy: float, dz: float = 0.0,
                         dyaw: float = 0.0) -> MoveResult:
        """A small correcting move in the trajectory's "wait" segment (2.1.4).
        Not idempotent: repeating it moves the hand again."""
        ...

    def move_down_until_force(self, threshold: float, max_travel: float) -> MoveResult:
        """Move straight down until the opposing force exceeds ``threshold``
        newtons (placing, 2.1.4 b), at most ``max_travel`` metres."""
        ...

    def lift(self, height: float) -> MoveResult:
        """Move straight up by ``height`` metres."""
        ...

    def hand_pose(self) -> HandPose:
        """The hand pose computed by the arm model from the joint readings (h.t.c.)."""
        ...

    def halt(self) -> None:
        """Stop all motion and hold (safe stop)."""
        ...


@runtime_checkable
class Hand(Protocol):
    """The two coupled opposing fingers with touch sensors (2.1.4, fig. 6)."""

    max_opening: float
    """Largest distance between the touch-sensor tips (2.4 in)."""

    def open_to(self, distance: float) -> float:
        """Open (or close) to ``distance`` between the sensor tips; returns the
        opening reached. Releases whatever is held."""
        ...

    def close_until_touch(self, speed: float = 0.0254) -> TouchResult:
        """Close slowly with the touch sensors enabled until a finger touches
        (5.2 b); the sensors are disabled again afterwards."""
        ...

    def grip(self, force_threshold: float) -> GripResult:
        """Close until the opposing force exceeds ``force_threshold`` newtons."""
        ...

    def opening(self) -> float:
        """The current distance between the touch-sensor tips."""
        ...

    def touch_sensors(self) -> tuple[bool, bool]:
        """Whether each finger's touch sensor is activated."""
        ...


@runtime_checkable
class Camera(ImageSource, Protocol):
    """The pan/tilt vidicon camera with lens turret, filter wheel and focus (2.1.3)."""

    def read_pots(self, count: int = 40) -> PotReading:
        """Read the pan, tilt and focus pots ``count`` times and average (A.1)."""
        ...

    def servo_to(self, pan_pot: float, tilt_pot: float, focus_pot: float) -> float:
        """Servo the head until the pots read the targets within the dead-zones,
        at the constant rates of 2.1.3; returns the simulated seconds taken."""
        ...

    def change_lens(self, lens: int) -> float:
        """Rotate the turret to lens ``lens`` (0-3); returns seconds taken."""
        ...

    def set_filter(self, name: str) -> None:
        """Colour filter: 'clear', 'red', 'green' or 'blue'."""
        ...

    @property
    def lens(self) -> int:
        """The lens facing the vidicon."""
        ...


@runtime_checkable
class Clock(Protocol):
    """Simulated time; every motion advances it."""

    @property
    def now(self) -> float:
        """Simulated seconds since the world was built."""
        ...
