"""The robot's side of the simulated camera: exactly the Camera protocol.

The camera engineer's SimCamera also carries fault hooks and the true model
(for the Truth object). The robot is handed this port instead, which forwards
the protocol calls only and lets the fault injector act before each command.
"""

from __future__ import annotations

from planexec.errors import WindowReadError
from planexec.hw.protocols import PotReading
from planexec.hw.sim.core import SimMachine
from planexec.hw.window import Clips, Intensities, Window


class CameraPort:
    """Implements :class:`planexec.hw.protocols.Camera` (and so ``ImageSource``)."""

    __slots__ = ("_cam", "_hw")

    def __init__(self, camera: object, hw: SimMachine) -> None:
        self._cam = camera
        self._hw = hw

    @property
    def frame_shape(self) -> tuple[int, int]:
        return self._cam.frame_shape  # type: ignore[attr-defined]

    @property
    def lens(self) -> int:
        return self._cam.lens  # type: ignore[attr-defined]

    def read_window(self, window: Window, clips: Clips) -> Intensities:
        self._hw.begin("camera.read_window")
        try:
            return self._cam.read_window(window, clips)  # type: ignore[attr-defined]
        except WindowReadError as exc:
            if exc.details.get("injected"):
                self._hw.window_read_failed()
            raise

    def read_pots(self, count: int = 40) -> PotReading:
        self._hw.begin("camera.read_pots")
        return self._cam.read_pots(count)  # type: ignore[attr-defined]

    def servo_to(self, pan_pot: float, tilt_pot: float, focus_pot: float) -> float:
        self._hw.begin("camera.servo_to")
        return self._cam.servo_to(pan_pot, tilt_pot, focus_pot)  # type: ignore[attr-defined]

    def change_lens(self, lens: int) -> float:
        self._hw.begin("camera.change_lens")
        return self._cam.change_lens(lens)  # type: ignore[attr-defined]

    def set_filter(self, name: str) -> None:
        self._cam.set_filter(name)  # type: ignore[attr-defined]
