"""The camera's window read (thesis 2.1.2), shared by the simulator and perception.

A *window* is a rectangle of the 333 x 256 sample frame, parallel to it, given
here by its centre in image coordinates; the thesis' FLINE/LLINE/LSIDE/RSIDE
are derived. *Clips* choose which 1/8 V interval(s) of the 0-1 V video signal
the A/D converter maps onto its 16 levels.

Image coordinates: x along the scan line (sample index), y down the lines; the
centre of the pixel in row i, column j is (x = j, y = i).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

from planexec.errors import WindowReadError

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

FRAME_WIDTH = 333
"""Samples per line (2.1.2)."""
FRAME_HEIGHT = 256
"""Lines per field (2.1.2)."""
FRAME_SHAPE = (FRAME_HEIGHT, FRAME_WIDTH)
LEVELS = 16
"""4-bit intensities."""

if TYPE_CHECKING:
    Intensities = npt.NDArray[np.uint8]
    """A window's 4-bit intensities, shape (height, width), values 0..15."""
    Volts = npt.NDArray[np.floating]
    """Video volts in [0, 1], shape (lines, samples)."""
else:
    def __getattr__(name: str) -> Any:
        """``Intensities`` and ``Volts``, numpy's array types made on first use: the
        hardware protocols (and a run on test doubles) import no numpy."""
        if name not in ("Intensities", "Volts"):
            raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
        import numpy as np
        import numpy.typing as npt

        globals()["Intensities"] = npt.NDArray[np.uint8]
        globals()["Volts"] = npt.NDArray[np.floating]
        return globals()[name]


@dataclass(frozen=True, slots=True)
class Window:
    """A window centred at image point (x, y); ``width`` samples by ``height`` lines."""

    x: float
    y: float
    width: int = 18
    height: int = 18

    @property
    def lside(self) -> int:
        """First sample (column) in the window (LSIDE)."""
        return math.floor(self.x + 0.5) - self.width // 2  # rounded half up, inline: hot

    @property
    def rside(self) -> int:
        """Last sample (column) in the window (RSIDE), inclusive."""
        return self.lside + self.width - 1

    @property
    def fline(self) -> int:
        """First line (row) in the window (FLINE)."""
        return math.floor(self.y + 0.5) - self.height // 2

    @property
    def lline(self) -> int:
        """Last line (row) in the window (LLINE), inclusive."""
        return self.fline + self.height - 1

    @property
    def origin(self) -> tuple[int, int]:
        """Image coordinates (x, y) of the window's element [0, 0]."""
        return self.lside, self.fline

    def inside(self, frame_shape: tuple[int, int] = FRAME_SHAPE) -> bool:
        """Whether the whole window lies on a frame of ``(lines, samples)``."""
        lines, samples = frame_shape
        lside, fline = self.lside, self.fline
        return (self.width >= 1 and self.height >= 1 and lside >= 0 and fline >= 0
                and lside + self.width - 1 < samples and fline + self.height - 1 < lines)

    def moved(self, dx: float, dy: float) -> Window:
        return Window(self.x + dx, self.y + dy, self.width, self.height)


@dataclass(frozen=True, slots=True)
class Clips:
    """TCLIP and BCLIP in 1/8 V steps counted down from 1 V (thesis fig. 3).

    The digitised interval is ``[(7 - bclip) / 8, (8 - tclip) / 8]`` volts, so
    ``Clips(0, 7)`` is open (the whole 0-1 V range) and ``tclip == bclip`` is
    the narrowest (1/8 V). SETCLIP sets ``tclip = (15 - MAXI) // 2``,
    ``bclip = (15 - MINI) // 2``.
    """

    tclip: int = 0
    bclip: int = 7

    def __post_init__(self) -> None:
        if not (0 <= self.tclip <= 7 and 0 <= self.bclip <= 7 and self.tclip <= self.bclip):
            raise WindowReadError(
                f"illegal clips TCLIP={self.tclip}, BCLIP={self.bclip}: "
                "need 0 <= TCLIP <= BCLIP <= 7", tclip=self.tclip, bclip=self.bclip)

    @property
    def low_volts(self) -> float:
        return (7 - self.bclip) / 8.0

    @property
    def high_volts(self) -> float:
        return (8 - self.tclip) / 8.0

    @classmethod
    def open(cls) -> Clips:
        return cls(0, 7)


def check_window(window: Window, frame_shape: tuple[int, int] = FRAME_SHAPE) -> None:
    """Raise :class:`WindowReadError` for a window the hardware would refuse."""
    if window.width < 1 or window.height < 1:
        raise WindowReadError(f"illegal window size {window.width} x {window.height}",
                              width=window.width, height=window.height)
    if not window.inside(frame_shape):
        raise WindowReadError(
            f"window lines {window.fline}..{window.lline}, samples {window.lside}.."
            f"{window.rside} is off the {frame_shape[1]} x {frame_shape[0]} frame",
            x=window.x, y=window.y, width=window.width, height=window.height)


def digitise(volts: Volts, clips: Clips) -> Intensities:
    """4-bit A/D conversion of video volts within the clips (2.1.2)."""
    lo, hi = clips.low_volts, clips.high_volts
    import numpy as np  # imported once the simulator reads a window

    levels = np.asarray(volts, dtype=np.float64) - lo  # a fresh array: safe to work in place
    levels *= LEVELS / (hi - lo)
    np.maximum(levels, 0.0, out=levels)  # in place: np.clip's wrapper costs more than the work
    np.minimum(levels, LEVELS - 1.0, out=levels)
    return levels.astype(np.uint8)  # truncation: the floor of these non-negative levels


@runtime_checkable
class ImageSource(Protocol):
    """Anything the corner-finder can read windows from: the camera or a test array."""

    @property
    def frame_shape(self) -> tuple[int, int]:
        """(lines, samples) of the full frame."""
        ...

    def read_window(self, window: Window, clips: Clips) -> Intensities:
        """The window's 4-bit intensities, shape (height, width).

        Raises :class:`~planexec.errors.WindowReadError` for an illegal window.
        """
        ...
