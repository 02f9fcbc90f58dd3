"""ArrayImage: a float array of video volts served like the camera (thesis 2.1.2).

Tests and benchmarks use it as the :class:`~planexec.hw.window.ImageSource` the
corner-finder reads from, so the finder cannot tell it from the simulated camera:
each read adds fresh (seeded) noise and digitises to 4 bits within the clips. On the
corner-finder's compiled path (:mod:`planexec.perception.corner.compiled`) the noisy
volts are digitised in one compiled loop: the same levels bit for bit, a third of the
read's time (most of what is left is drawing the noise).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from planexec.hw.window import LEVELS, Clips, Intensities, Window, check_window, digitise
from planexec.perception.corner import compiled


class ArrayImage:
    """Video volts in [0, 1] of any shape (usually 256 x 333) behind a window read.

    ``noise`` is the standard deviation of Gaussian noise in volts added afresh on
    every read (the vidicon's 60:1 signal to noise is about 1/60); ``seed`` makes the
    noise reproducible. ``reads`` counts window reads.
    """

    def __init__(self, volts: npt.ArrayLike, noise: float = 0.0,
                 seed: int | np.random.Generator | None = None) -> None:
        arr = np.asarray(volts, dtype=np.float64)
        if arr.ndim != 2 or arr.size == 0:
            raise ValueError(f"volts must be a non-empty 2-D array, got shape {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ValueError("volts must be finite")
        if noise < 0:
            raise ValueError(f"noise must be >= 0, got {noise}")
        self._volts = np.clip(arr, 0.0, 1.0)
        self._volts.setflags(write=False)
        self.noise = float(noise)
        self._rng = np.random.default_rng(seed)
        self.reads = 0

    @property
    def frame_shape(self) -> tuple[int, int]:
        """(lines, samples) of the whole frame."""
        lines, samples = self._volts.shape
        return lines, samples

    @property
    def volts(self) -> npt.NDArray[np.float64]:
        """The noiseless volts (read-only)."""
        return self._volts

    def read_window(self, window: Window, clips: Clips) -> Intensities:
        """4-bit intensities of the window within the clips; WindowReadError if illegal."""
        f, s = window.fline, window.lside
        h, w = window.height, window.width
        lines, samples = self._volts.shape
        if not (h >= 1 and w >= 1 and f >= 0 and s >= 0 and f + h <= lines
                and s + w <= samples):
            check_window(window, self.frame_shape)  # raises, with the message
        v = self._volts[f:f + h, s:s + w]
        self.reads += 1
        if self.noise <= 0.0:
            return digitise(v, clips)
        # The same draws as normal(0, noise), without its per-call overhead.
        noise = self._rng.standard_normal((h, w))
        fast = compiled.kernels()
        if fast is not None:  # digitise(noise * sigma + v) in one compiled loop
            low = clips.low_volts
            return fast.noisy_levels(noise, v, self.noise, low,
                                     LEVELS / (clips.high_volts - low))
        noise *= self.noise
        noise += v
        return digitise(noise, clips)
