"""FINDIMAG's blocks (thesis 3.2.2) in two compiled calls per window, the numba path of
:mod:`.compiled`: HISTO and SETCLIP on the open-clip read (kernels.setclip_window), and
HISTO to CORNFIT on SETCLIP's read, improved (kernels.improved_window).

The kernel runs the blocks in findimag.analyse's order, each its own compiled function
(SLICE: kernels.slice_improved; PERIMETER, FOLLOW, PRUNE: kernels.trace_boundaries; the
sides' levels: kernels.side_levels; CORNFIT: kernels.cornfit_improved), and fits every
boundary kept; RELINT, RECENTER, COLT and MORE stay in findimag. Same answers as the
numpy path (tests/test_corner_kernels.py).
"""

from __future__ import annotations

from functools import lru_cache
from types import ModuleType
from typing import Literal

import numpy as np
import numpy.typing as npt

from planexec.hw.window import Clips
from planexec.perception.corner.boundary import (
    Boundary,
    Perimeter,
    Rejection,
    _walk_tables,
    min_boundary_points,
)
from planexec.perception.corner.cornfit import Fit, FitRejection
from planexec.perception.corner.histogram import (
    TAIL_SNIP_FRACTION,
    TOP_HEAVY_RATIO,
    Slicing,
    peak_threshold,
)
from planexec.perception.corner.positional import positional
from planexec.perception.corner.subpixel import (
    _BOUNDS_MODE,
    _MARGINS,
    _PROBE_FRACTIONS,
    _fit_from,
    kernel_params,
    table_size,
)

Pair = tuple[Boundary | Rejection, Fit | FitRejection | None]
"""A boundary met on the perimeter walk (or why FOLLOW / PRUNE gave it up) and its fit."""

_REJECTIONS = {1: Rejection.SINGULAR, 2: Rejection.LOOP, 3: Rejection.SHORT}
"""kernels.trace_boundaries' outcome codes."""
_new_boundary = positional(Boundary)
_new_slicing = positional(Slicing)


@lru_cache(maxsize=64)
def _clips(tclip: int, bclip: int) -> Clips:
    """One Clips per setting (36 legal ones): built and checked once, not per window."""
    return Clips(tclip, bclip)


def setclip_pass(fast: ModuleType, first: npt.NDArray[np.uint8],
                 snip_tails: bool) -> tuple[Clips, bool]:
    """SETCLIP's clips for the open-clip read and whether it is top-heavy (may be
    saturated): histogram.setclip(histo(first)) and top_heavy in one compiled call."""
    h, w = first.shape
    tclip, bclip, heavy = fast.setclip_window(first, TAIL_SNIP_FRACTION, snip_tails,
                                              peak_threshold(w, h), TOP_HEAVY_RATIO)
    return _clips(tclip, bclip), heavy


@lru_cache(maxsize=64)
def walk_table(width: int, height: int) -> npt.NDArray[np.int64]:
    """kernels.improved_window's ``walk``: its sizes, then the perimeter's padded flat
    indices, the steps to the next point, FOLLOW's offsets and the perimeter mask."""
    per = Perimeter.of(width, height)
    here = [(y + 1) * (width + 2) + x + 1 for x, y in per.points]
    offs, edge = _walk_tables(width, height)
    out = np.array([len(here), table_size(height, width), min_boundary_points(width, height),
                    4 * width * height, *here, *per.steps, *offs, *edge], dtype=np.int64)
    out.setflags(write=False)
    return out


@lru_cache(maxsize=64)
def _constants(width: int, height: int
               ) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.float64], tuple[int, ...]]:
    """A window size's constants, looked up once per window: the walk table, the
    kernel parameters and the perimeter index of each STARTCORNER corner."""
    per = Perimeter.of(width, height)
    return (walk_table(width, height), kernel_params(width, height),
            tuple(per.corner_index(c) for c in range(4)))


def improved_pass(fast: ModuleType, intens: npt.NDArray[np.uint8],
                  bounds: Literal["high", "low", "all"], start_corner: int,
                  trace_lower: bool) -> tuple[Slicing, list[Pair]]:
    """SLICE's result and every boundary with its fit, from one compiled call."""
    h, w = intens.shape
    walk, params, starts = _constants(w, h)
    out = fast.improved_window(intens, walk, starts[start_corner], trace_lower,
                               _BOUNDS_MODE[bounds], params, _MARGINS, _PROBE_FRACTIONS)
    at, size = fast.WINDOW_HEAD, fast.ENTRY
    head = out[:at + size].tolist()  # the head and (most windows' only) first entry
    nm, nb = int(head[0]), int(head[1])
    sl = _new_slicing(tuple(map(int, head[2:2 + nm])), tuple(head[18:18 + nb]))
    if not nb:
        return sl, []
    m, used = int(head[at - 2]), int(head[at - 1])
    entries = head[at:] if m == 1 else out[at:at + size * m].tolist()
    xs = out[at + size * m:at + size * m + used]
    ys = out[at + size * m + used:]
    pairs: list[Pair] = []
    for e in range(0, size * m, size):
        outcome, region, wall, first, count = entries[e:e + 5]
        if outcome:
            pairs.append((_REJECTIONS[int(outcome)], None))
            continue
        lo = int(first)
        pairs.append((_new_boundary(xs[lo:lo + int(count)], ys[lo:lo + int(count)],
                                    int(region), int(wall)),
                      _fit_from(entries[e + 5:e + size])))
    return sl, pairs
