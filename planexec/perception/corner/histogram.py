"""OPENCLIP, HISTO, SETCLIP and SLICE (thesis 3.2.2): from a window's intensities to
the regions the boundary follower separates."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from planexec.hw.window import LEVELS, Clips, Intensities

Labels = npt.NDArray[np.int8]

TAIL_SNIP_FRACTION = 1.0 / 64.0
"""SETCLIP snips at most this share of the samples off each histogram tail (fig. 13)."""


def openclip() -> Clips:
    """OPENCLIP: the whole 0-1 V range is digitised (3.2.2)."""
    return Clips.open()


def histo(intensities: Intensities) -> npt.NDArray[np.int64]:
    """HISTO: the number of samples at each of the 16 intensity levels (3.2.2)."""
    return np.bincount(intensities.ravel(), minlength=LEVELS)[:LEVELS]


def setclip(hist: npt.NDArray[np.int64], snip_tails: bool = True) -> Clips:
    """SETCLIP: clips that bracket the intensities found (3.2.2, figs. 12-13).

    TCLIP = (15 - MAXI) / 2 and BCLIP = (15 - MINI) / 2 in integer arithmetic; with
    ``snip_tails`` the few samples on each tail (at most 1/64 of the window) are not
    counted in MAXI / MINI, which closes the clips further.
    """
    nz = np.flatnonzero(hist)
    mini, maxi = int(nz[0]), int(nz[-1])
    if snip_tails:
        budget = int(hist.sum() * TAIL_SNIP_FRACTION)
        cum = np.cumsum(hist)
        mini = int(np.searchsorted(cum, budget, side="right"))
        rcum = np.cumsum(hist[::-1])
        maxi = LEVELS - 1 - int(np.searchsorted(rcum, budget, side="right"))
        if maxi < mini:  # everything in one level: keep that level
            mini = maxi = int(np.argmax(hist))
    return Clips((LEVELS - 1 - maxi) // 2, (LEVELS - 1 - mini) // 2)


def uniform(clips: Clips) -> bool:
    """SLICE's first exit: SETCLIP closed the clips onto one 1/8 V interval."""
    return clips.tclip == clips.bclip


@dataclass(frozen=True, slots=True)
class Slicing:
    """SLICE's output: the histogram maxima and the bounds between regions."""

    maxima: tuple[int, ...]
    bounds: tuple[float, ...]
    """Interior bounds (the -1 and 16 of the thesis are implicit), ascending."""

    def labels(self, intensities: Intensities) -> Labels:
        """Region number of every sample: how many bounds its intensity exceeds."""
        lut = np.zeros(LEVELS, dtype=np.int8)
        levels = np.arange(LEVELS)
        for b in self.bounds:
            lut += (levels > b).astype(np.int8)
        return lut[intensities]


def peak_threshold(width: int, height: int) -> float:
    """1/16 of the samples in the largest square inscribed in the window (3.2.2)."""
    side = min(width, height)
    return side * side / 16.0


def find_maxima(hist: npt.NDArray[np.int64], threshold: float) -> tuple[int, ...]:
    """Maxima of H: H(I) > threshold, H(I) >= H(I-1), H(I) > H(I+1); H(-1) = H(16) = 0."""
    h = np.concatenate(([0], hist, [0]))
    mid = h[1:-1]
    ok = (mid > threshold) & (mid >= h[:-2]) & (mid > h[2:])
    return tuple(int(i) for i in np.flatnonzero(ok))


def slice_regions(hist: npt.NDArray[np.int64], width: int, height: int,
                  bounds: Literal["high", "low", "all"] = "all") -> Slicing:
    """SLICE: bounds at the midpoints between maxima (3.2.2, fig. 14); ``high`` / ``low``
    merge all regions but the highest / lowest into one (the anti-shadow option, fig. 15).
    Fewer than two maxima gives an empty ``bounds``."""
    maxima = find_maxima(hist, peak_threshold(width, height))
    mids = tuple((a + b) / 2.0 for a, b in zip(maxima, maxima[1:], strict=False))
    if mids and bounds == "high":
        mids = mids[-1:]
    elif mids and bounds == "low":
        mids = mids[:1]
    return Slicing(maxima, mids)
