"""One exception hierarchy for planexec, rooted in :class:`PlanexecError`.

Two families matter to users:

* :class:`InputError` -- a bad plan, scene, fault or world-state file, or bad
  command-line input. Rejected before anything runs; the CLI exits with 2 and
  prints one message (file, line, column, what was expected).
* :class:`RobotFailure` -- something went wrong while the robot worked: a guard
  rule broke, the hardware reported a fault, the eye found nothing, a feedback
  loop did not converge, or a skill raised. Each carries a ``code`` the central
  failure handler routes on (thesis 7.2.5); a rule naming a parent class also
  matches its children.

``TypeError`` / ``ValueError`` stay for programmer mistakes.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any, ClassVar


def did_you_mean(name: str, options: Iterable[str]) -> str:
    """`` (did you mean 'x'?)`` naming the option closest to a misspelt ``name``, or ''
    (the one way every bad-input message suggests a name)."""
    import difflib  # here: only a bad input needs it (start-up)

    close = difflib.get_close_matches(name, list(options), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


class PlanexecError(Exception):
    """Root of every error planexec raises on purpose."""


# --------------------------------------------------------------------------- input


class InputError(PlanexecError):
    """Invalid user input; reported as one clear message, exit code 2."""

    def __init__(
        self,
        message: str,
        *,
        file: str | None = None,
        line: int | None = None,
        column: int | None = None,
    ) -> None:
        self.message = message
        self.file = file
        self.line = line
        self.column = column
        super().__init__(self.__str__())

    def location(self) -> str:
        """``file:line:column`` as far as known ('' when nothing is known)."""
        parts = [p for p in (self.file, self.line, self.column) if p is not None]
        return ":".join(str(p) for p in parts)

    def __str__(self) -> str:
        where = self.location()
        return f"{where}: {self.message}" if where else self.message


class PlanError(InputError):
    """A plan file is invalid (YAML, schema, skills, names, routes)."""


class SceneError(InputError):
    """A scene file is invalid (unknown keys, overlaps, off-table objects...)."""


class FaultFileError(InputError):
    """A fault-injection file is invalid."""


class WorldStateError(InputError):
    """A saved world-model file cannot be read."""


class MissingComponentError(InputError):
    """A part of planexec the command needs is not available (yet)."""


class CampaignError(InputError):
    """A campaign file, folder or results store is invalid or in use."""


# --------------------------------------------------------------------- robot level


class RobotFailure(PlanexecError):
    """A failure while the robot works; routed by the central failure handler.

    ``code`` is a stable, dotted, human-readable name (``hardware.arm_stopped``)
    used by routing rules and traces. ``details`` holds JSON-able facts.
    """

    code: ClassVar[str] = "failure"

    def __init__(self, message: str = "", **details: Any) -> None:
        self.message = message or self.code
        self.details: dict[str, Any] = details
        super().__init__(self.message)

    @classmethod
    def family(cls) -> list[str]:
        """Codes of this class and all its RobotFailure ancestors, nearest first."""
        return [
            k.code
            for k in cls.__mro__
            if isinstance(k, type) and issubclass(k, RobotFailure) and "code" in k.__dict__
        ]

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"type": type(self).__name__, "code": self.code,
                               "message": self.message}
        if self.details:
            out["details"] = self.details
        if self.__cause__ is not None:
            cause = self.__cause__
            out["cause"] = (cause.to_json() if isinstance(cause, RobotFailure)
                            else {"type": type(cause).__name__, "message": str(cause)})
        return out


class GuardViolation(RobotFailure):
    """A guard rule (I-V, thesis 5.1.6) does not hold before a step."""

    code = "guard"


class HardwareFault(RobotFailure):
    """The (simulated) hardware reported an error."""

    code = "hardware"


class ArmStopped(HardwareFault):
    """The arm stopped with an error mid-trajectory (a transient, 5.1.6)."""

    code = "hardware.arm_stopped"


class TouchTripped(HardwareFault):
    """An enabled touch sensor tripped during a move that should not touch."""

    code = "hardware.touch"


class GripFailed(HardwareFault):
    """Closing to force did not produce a grip (nothing between the fingers)."""

    code = "hardware.grip_failed"


class GripSlipped(HardwareFault):
    """A held object slipped out of the grip."""

    code = "hardware.grip_slipped"


class IllegalCommand(HardwareFault):
    """A command the hardware refuses (out of reach, illegal lens, bad window)."""

    code = "hardware.illegal"


class WindowReadError(IllegalCommand):
    """A window read was refused: the window is off the frame or the clips are bad."""

    code = "hardware.window"


class CameraFault(HardwareFault):
    """The camera head failed: servo error, pot noise above the A.1 limits."""

    code = "hardware.camera"


class PotNoise(CameraFault):
    """Averaged pot readings too noisy (A.1 noise check)."""

    code = "hardware.camera.pot_noise"


class PerceptionFailure(RobotFailure):
    """The eye did not find what was asked; ``reason`` is the EYEFLG reason."""

    code = "perception"


class FeatureNotFound(PerceptionFailure):
    """The corner-finder did not find the feature (reason in details)."""

    code = "perception.not_found"


class FocusFailed(PerceptionFailure):
    """Auto-focus failed (FOCFLG, appendix B)."""

    code = "perception.focus"


class ToleranceNotReached(RobotFailure):
    """A feedback loop ran its ``max`` iterations without meeting ``until``."""

    code = "tolerance"


class SkillError(RobotFailure):
    """A skill raised an unexpected exception; the original is chained."""

    code = "skill_error"


class Aborted(RobotFailure):
    """The run was aborted by the failure handler (safe stop)."""

    code = "aborted"


class SimulationError(PlanexecError):
    """The simulator itself failed (not a modelled hardware fault)."""


class ArmBlocked(ArmStopped):
    """A planned move stopped because the hand pressed on something (thesis 6.4, fig. 38 a:
    the hand pressing a cube from above): not a transient, repeating the move presses
    again. Appended by the simulator engineer (h3)."""

    code = "hardware.arm_stopped.opposing_force"


class TaskRejected(RobotFailure):
    """The task cannot be done in this world as asked (an unknown object, a cube that
    would not stand where it is to go): refused before the arm moves."""

    code = "rejected"


class BudgetExceeded(RobotFailure):
    """The run used up its step, simulated-time or wall-time budget (``--max-steps``,
    ``--max-sim-time``, ``--max-wall-time`` or the plan's ``limits:``): it is stopped
    safely, never routed to a retry or recovery."""

    code = "budget"


class TouchStuck(TouchTripped):
    """A touch sensor read a touch before the fingers moved (CLOSE_TOUCH): stuck, or
    pressed by something where nothing should be; the touch says nothing of the cube."""

    code = "hardware.touch.stuck"
