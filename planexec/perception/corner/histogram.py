"""OPENCLIP, HISTO, SETCLIP and SLICE (thesis 3.2.2): from a window's intensities to
the regions the boundary follower separates."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Literal

import numpy as np
import numpy.typing as npt

from planexec.hw.window import LEVELS, Clips, Intensities

Labels = npt.NDArray[np.int8]

TAIL_SNIP_FRACTION = 1.0 / 64.0
"""SETCLIP snips at most this share of the samples off each histogram tail (fig. 13)."""


OPEN_CLIPS = Clips.open()
"""The clips OPENCLIP sets (Clips is frozen: one instance serves every window)."""


def openclip() -> Clips:
    """OPENCLIP: the whole 0-1 V range is digitised (3.2.2)."""
    return OPEN_CLIPS


def histo(intensities: Intensities) -> npt.NDArray[np.int64]:
    """HISTO: the number of samples at each of the 16 intensity levels (3.2.2)."""
    return np.bincount(intensities.ravel(), minlength=LEVELS)[:LEVELS]


def setclip(hist: npt.NDArray[np.int64], snip_tails: bool = True) -> Clips:
    """SETCLIP: clips that bracket the intensities found (3.2.2, figs. 12-13).

    TCLIP = (15 - MAXI) / 2 and BCLIP = (15 - MINI) / 2 in integer arithmetic; with
    ``snip_tails`` the few samples on each tail (at most 1/64 of the window) are not
    counted in MAXI / MINI, which closes the clips further.
    """
    h = np.asarray(hist).tolist()
    budget = int(sum(h) * TAIL_SNIP_FRACTION) if snip_tails else 0
    mini, acc = 0, h[0]
    while acc <= budget and mini < LEVELS - 1:
        mini += 1
        acc += h[mini]
    maxi, acc = LEVELS - 1, h[-1]
    while acc <= budget and maxi > 0:
        maxi -= 1
        acc += h[maxi]
    if maxi < mini:  # everything in one level: keep that level
        mini = maxi = h.index(max(h))
    return Clips((LEVELS - 1 - maxi) // 2, (LEVELS - 1 - mini) // 2)


TOP_HEAVY_RATIO = 8.0
"""An open-clip read whose top level holds this many times the samples of the level
below may be saturated: a face at 0.96 V or more (the default light's brightest face,
0.95 V, gives about 3: a quarter of its noise falls one level lower)."""
SATURATION_PROBE = Clips(0, 0)
"""Clips closed onto the top 1/8 V (0.875-1 V, 16 levels): a face under the limiter
spreads over them, a saturated one piles against the top level (2.1.2)."""


def top_heavy(hist: npt.NDArray[np.int64], width: int, height: int) -> bool:
    """Whether an open-clip read may be saturated: a region's worth of samples (SLICE's
    threshold) at the top level, few one level lower. Open clips cannot tell 0.96 V
    from the limiter's 1 V; :data:`SATURATION_PROBE` can."""
    top, below = int(hist[LEVELS - 1]), int(hist[LEVELS - 2])
    return top > peak_threshold(width, height) and top >= TOP_HEAVY_RATIO * below


def saturated(probe: npt.NDArray[np.int64], width: int, height: int) -> bool:
    """Whether a read through :data:`SATURATION_PROBE` shows the video saturated: a
    one-sided histogram, a region's worth of samples piled against the top level (the
    limiter keeps the signal at 1 V, so faces brighter than that merge there and no clip
    setting can part them again, 2.1.2)."""
    top, below = int(probe[LEVELS - 1]), int(probe[LEVELS - 2])
    return top > peak_threshold(width, height) and top >= below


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
        return _label_table(self.bounds)[intensities]


@lru_cache(maxsize=256)
def _label_table(bounds: tuple[float, ...]) -> Labels:
    """Region number of each intensity level: how many bounds it exceeds."""
    lut = np.array([sum(level > b for b in bounds) for level in range(LEVELS)], dtype=np.int8)
    lut.setflags(write=False)
    return lut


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


VALLEY = 0.5
"""Improved SLICE: two maxima are distinct regions only if the histogram between them
falls below this share of the lower one."""


def find_maxima_by_mass(hist: npt.NDArray[np.int64], threshold: float) -> tuple[int, ...]:
    """The improved SLICE ("a more detailed analysis of the histogram", 3.2.2): a
    maximum counts when the samples in its hill, not at its top level alone, exceed
    the threshold, and neighbouring maxima without a noticeable valley between them
    are one region. Noise spreads a small region over several levels; this keeps it."""
    h = [0, *np.asarray(hist).tolist(), 0]
    n = len(h)
    tops = [i for i in range(1, n - 1) if h[i] > 0 and h[i] >= h[i - 1] and h[i] > h[i + 1]]
    kept: list[int] = []
    for i in tops:
        lo = i
        while lo > 1 and h[lo - 1] <= h[lo] and h[lo - 1] > 0:
            lo -= 1
        hi = i
        while hi < n - 2 and h[hi + 1] <= h[hi] and h[hi + 1] > 0:
            hi += 1
        if sum(h[lo:hi + 1]) <= threshold:
            continue
        if kept:
            j = kept[-1]
            valley = min(h[j:i + 1])
            if valley > VALLEY * min(h[i], h[j]):
                if h[i] > h[j]:
                    kept[-1] = i
                continue
        kept.append(i)
    return tuple(i - 1 for i in kept)


def slice_regions(hist: npt.NDArray[np.int64], width: int, height: int,
                  bounds: Literal["high", "low", "all"] = "all",
                  by_mass: bool = False) -> Slicing:
    """SLICE: bounds at the midpoints between maxima (3.2.2, fig. 14); ``high`` / ``low``
    merge all regions but the highest / lowest into one (the anti-shadow option, fig. 15).
    Fewer than two maxima gives an empty ``bounds``. ``by_mass`` selects the improved
    maxima (:func:`find_maxima_by_mass`) instead of the thesis' rule."""
    thr = peak_threshold(width, height)
    maxima = find_maxima_by_mass(hist, thr) if by_mass else find_maxima(hist, thr)
    mids = tuple((a + b) / 2.0 for a, b in zip(maxima, maxima[1:], strict=False))
    if mids and bounds == "high":
        mids = mids[-1:]
    elif mids and bounds == "low":
        mids = mids[:1]
    return Slicing(maxima, mids)
