"""FINDIMAG (thesis 3.2.2, fig. 11): analyse one window; INPUT, RECENTER and MORE
here, the other blocks in their own modules."""

from __future__ import annotations

import logging
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from enum import Enum

import numpy as np
import numpy.typing as npt

from planexec.errors import WindowReadError
from planexec.geometry.frames import ImagePoint
from planexec.hw.window import Clips, ImageSource, Intensities, Window
from planexec.perception.corner import compiled
from planexec.perception.corner.boundary import Boundary, Rejection, boundaries, startcorner
from planexec.perception.corner.cornfit import Fit, FitRejection, cornfit
from planexec.perception.corner.fastpass import Pair, improved_pass, setclip_pass
from planexec.perception.corner.histogram import (
    OPEN_CLIPS,
    SATURATION_PROBE,
    Labels,
    Slicing,
    histo,
    openclip,
    saturated,
    setclip,
    slice_regions,
    top_heavy,
    uniform,
)
from planexec.perception.corner.matching import colt, orient_line, relint
from planexec.perception.corner.positional import positional
from planexec.perception.corner.subpixel import (
    EdgeImage,
    SideReads,
    cornfit_improved,
    maximum_levels,
    region_levels,
    side_levels,
)
from planexec.perception.corner.types import Feature, FeatureQuery, FindFailure

log = logging.getLogger(__name__)

MIN_WINDOW = 6
"""Smallest window side INPUT accepts: CORNFIT needs 3 points on each side."""
MAX_RECENTER = 3
"""Recentering moves allowed per FINDIMAG call (guards against looping, 3.2.3)."""
RECENTER_FRACTION = 1.0 / 8.0
"""RECENTER moves the window when the vertex is farther than this share of the
window dimension from its centre (3.2.2)."""

# When no feature is accepted, the most advanced rejection is reported.
_new_feature = positional(Feature)

_RANK = [FindFailure.NO_BOUNDARY, FindFailure.FIT_REJECTED, FindFailure.VERTEX_OUTSIDE,
         FindFailure.WRONG_KIND, FindFailure.INTENSITY_MISMATCH, FindFailure.NO_FORM_MATCH]


class Outcome(Enum):
    """How one FINDIMAG call ended (MORE's exits, 3.2.2)."""

    FOUND = "found"
    LINE = "line found while a corner is searched for"
    CONTRA = "contra-match"
    FAILED = "failed"


@dataclass
class Reader:
    """Counts window reads and keeps the traces of the windows analysed."""

    source: ImageSource
    reads: int = 0
    traces: list[WindowTrace] = field(default_factory=list)

    def read(self, window: Window, clips: Clips) -> Intensities:
        self.reads += 1
        return self.source.read_window(window, clips)


@dataclass
class WindowTrace:
    """What one window's analysis saw, for the fig. 25 debugging picture."""

    window: Window
    clips: Clips | None = None
    intensities: Intensities | None = None
    maxima: tuple[int, ...] = ()
    bounds: tuple[float, ...] = ()
    boundaries: list[Boundary] = field(default_factory=list)
    """The boundaries followed (window coordinates)."""
    fits: list[Fit] = field(default_factory=list)
    """Fits in window coordinates."""
    features: list[Feature] = field(default_factory=list)
    outcome: str = ""
    saturated: bool = False
    """The window read with the clips closed on the top 1/8 V showed the video saturated
    (read when the open-clip read was top-heavy: histogram.top_heavy, saturated)."""


@dataclass
class Pass:
    """The result of FINDIMAG on one window (after any recentering)."""

    outcome: Outcome
    window: Window
    features: list[Feature] = field(default_factory=list)
    failure: FindFailure | None = None
    detail: str = ""

    @property
    def feature(self) -> Feature | None:
        return self.features[0] if self.features else None


def input_check(window: Window, frame_shape: tuple[int, int]) -> str | None:
    """INPUT's legality check (3.2.2): why the window is illegal, or None."""
    if window.width < MIN_WINDOW or window.height < MIN_WINDOW:
        return (f"window {window.width} x {window.height} is smaller than "
                f"{MIN_WINDOW} x {MIN_WINDOW}")
    if not window.inside(frame_shape):
        return (f"window lines {window.fline}..{window.lline}, samples {window.lside}.."
                f"{window.rside} is off the {frame_shape[1]} x {frame_shape[0]} frame")
    return None


def recenter(v: tuple[float, float], window: Window,
             origin: tuple[int, int] | None = None) -> Window | None:
    """RECENTER (3.2.2): the window centred on the vertex (or a line's midpoint) when it
    is farther than 1/8 of the window dimension from the centre, else None.
    ``origin`` is the window's, when the caller has it."""
    ox, oy = origin or window.origin
    cx = ox + (window.width - 1) / 2.0
    cy = oy + (window.height - 1) / 2.0
    if (abs(v[0] - cx) > window.width * RECENTER_FRACTION
            or abs(v[1] - cy) > window.height * RECENTER_FRACTION):
        return Window(v[0], v[1], window.width, window.height)
    return None


def _feature(fit: Fit, b: Boundary, window: Window, query: FeatureQuery,
             origin: tuple[int, int]) -> Feature:
    ox, oy = origin
    lighter = b.region > b.wall
    if fit.is_line:
        # dir_a is the walk's direction; the traced region is on its left (as seen).
        sides, inside = orient_line(fit.dir_a, -1.0, lighter, query.inside,
                                    query.form[0] if query.form else None)
    else:
        sides, inside = relint(fit, lighter)
    return _new_feature(ImagePoint((fit.vertex[0] + ox, fit.vertex[1] + oy)), sides,
                        fit.is_line, inside, -1, False, fit.residual, window)


def _boundary_fits(intens: Intensities, labels: Labels, start: int, trace_lower: bool,
                   improved: bool, hist: npt.NDArray[np.int64], sl: Slicing
                   ) -> Iterator[Pair]:
    """PERIMETER, FOLLOW, PRUNE and CORNFIT, boundary after boundary as the walk meets
    them (the numpy path): each boundary, or why it was given up, and its fit."""
    h, w = labels.shape
    levels = region_levels(hist, sl.maxima, sl.bounds) if improved else {}
    values = EdgeImage(intens) if improved else None
    # more maxima than two: a corner's sides may border different ones
    reads = (SideReads(intens, sl.maxima, tuple(maximum_levels(hist, sl.maxima)))
             if improved and len(sl.maxima) > 2 else None)
    for b in boundaries(labels, start, trace_lower):
        if isinstance(b, Rejection):                                 # FOLLOW, PRUNE
            yield b, None
            continue
        sides = side_levels(b.xs, b.ys, labels, levels, b.region, b.wall) if levels else None
        if sides is not None and values is not None:                 # CORNFIT
            yield b, cornfit_improved(b.xs, b.ys, w, h, values, sides, reads)
        else:
            yield b, cornfit(b.xs, b.ys, w, h)


def analyse(reader: Reader, window: Window, query: FeatureQuery, may_recenter: bool,
            searching: bool) -> Pass | Window:
    """One FINDIMAG pass over one window: a Pass, or the window RECENTER moves to."""
    tr = WindowTrace(window)
    reader.traces.append(tr)
    try:
        first = reader.read(window, openclip())                     # OPENCLIP, INPUT
    except WindowReadError as exc:
        tr.outcome = FindFailure.WINDOW_READ.value
        return Pass(Outcome.FAILED, window, failure=FindFailure.WINDOW_READ, detail=str(exc))
    fast = compiled.kernels()
    if fast is not None:                                             # HISTO, SETCLIP
        clips, heavy = setclip_pass(fast, first, query.snip_tails)
    else:
        first_hist = histo(first)
        heavy = top_heavy(first_hist, window.width, window.height)
        clips = setclip(first_hist, query.snip_tails)                # HISTO, SETCLIP
    if heavy:                                                        # saturated? (2.1.2)
        try:
            probe = reader.read(window, SATURATION_PROBE)
        except WindowReadError as exc:
            tr.outcome = FindFailure.WINDOW_READ.value
            return Pass(Outcome.FAILED, window, failure=FindFailure.WINDOW_READ,
                        detail=str(exc))
        tr.saturated = saturated(histo(probe), window.width, window.height)
    tr.clips, tr.intensities = OPEN_CLIPS, first
    if uniform(clips):                                               # SLICE exit 1
        tr.outcome = FindFailure.UNIFORM.value
        return Pass(Outcome.FAILED, window, failure=FindFailure.UNIFORM)
    try:
        intens = reader.read(window, clips)
    except WindowReadError as exc:
        tr.outcome = FindFailure.WINDOW_READ.value
        return Pass(Outcome.FAILED, window, failure=FindFailure.WINDOW_READ, detail=str(exc))
    tr.clips, tr.intensities = clips, intens
    h, w = intens.shape
    bkgr = query.effective_bounds
    improved = query.method == "improved"
    start = startcorner(query.form[0] if query.form else None, w, h)  # STARTCORNER
    pairs: Iterable[Pair]
    if fast is not None and improved:      # HISTO to CORNFIT compiled, in one call
        sl, pairs = improved_pass(fast, intens, bkgr, start, bkgr != "high")
    else:
        hist = histo(intens)
        sl = slice_regions(hist, w, h, bkgr, by_mass=improved)      # SLICE
    tr.maxima, tr.bounds = sl.maxima, sl.bounds
    if not sl.bounds:                                                # SLICE exit 2
        tr.outcome = FindFailure.ONE_PEAK.value
        return Pass(Outcome.FAILED, window, failure=FindFailure.ONE_PEAK,
                    detail=f"maxima {sl.maxima}")
    if fast is None or not improved:
        labels = sl.labels(intens)
        pairs = _boundary_fits(intens, labels, start, bkgr != "high", improved, hist, sl)
    ox, oy = window.origin
    worst = -1
    accepted: list[Feature] = []

    def note(reason: FindFailure) -> None:
        nonlocal worst
        worst = max(worst, _RANK.index(reason))

    for b, fit in pairs:
        if isinstance(b, Rejection):                                 # FOLLOW, PRUNE
            note(FindFailure.NO_BOUNDARY)
            continue
        tr.boundaries.append(b)
        if isinstance(fit, FitRejection) or fit is None:
            note(FindFailure.FIT_REJECTED if fit is FitRejection.FIT
                 else FindFailure.VERTEX_OUTSIDE)
            continue
        tr.fits.append(fit)
        feat = _feature(fit, b, window, query, (ox, oy))
        if query.inside is not None and feat.inside != query.inside:  # RELINT
            note(FindFailure.INTENSITY_MISMATCH)
            continue
        kind_ok = feat.is_line == (query.kind == "line")
        moved = (recenter(feat.vertex, window, (ox, oy))
                 if may_recenter and (kind_ok or searching) else None)
        if moved is not None:                                        # RECENTER
            tr.outcome = "recenter"
            return moved
        if query.form is not None and query.tolerance is not None:   # COLT
            ok, code, contra = colt(feat.sides, query.form, query.tolerance, query.match)
            feat = _new_feature(feat.vertex, feat.sides, feat.is_line, feat.inside, code,
                                contra, feat.residual, window)
            if not ok:
                if contra and searching:                             # MORE c
                    tr.features.append(feat)
                    tr.outcome = Outcome.CONTRA.value
                    return Pass(Outcome.CONTRA, window, [feat])
                note(FindFailure.NO_FORM_MATCH)
                continue
        if not kind_ok:
            if feat.is_line and searching and not query.form_demanded:  # MORE b
                tr.features.append(feat)
                tr.outcome = Outcome.LINE.value
                return Pass(Outcome.LINE, window, [feat])
            note(FindFailure.WRONG_KIND)
            continue
        accepted.append(feat)
        tr.features.append(feat)
        if len(accepted) >= query.wanted:                            # MORE a
            break
    if accepted:
        tr.outcome = Outcome.FOUND.value
        return Pass(Outcome.FOUND, window, accepted)
    reason = _RANK[worst] if worst >= 0 else FindFailure.NO_BOUNDARY
    tr.outcome = reason.value
    return Pass(Outcome.FAILED, window, failure=reason)


def findimag(reader: Reader, window: Window, query: FeatureQuery,
             searching: bool = False) -> Pass:
    """FINDIMAG with RECENTER: start again on a window centred on the feature
    (3.2.2 RECENTER) at most MAX_RECENTER times, never onto a window seen already
    or off the frame. Recentering is permitted unless SEARCH < 0."""
    frame = reader.source.frame_shape
    seen = {window.origin}
    moves = 0
    while True:
        allowed = query.search >= 0 and moves < MAX_RECENTER
        got = analyse(reader, window, query, allowed, searching)
        if isinstance(got, Pass):
            return got
        if got.origin in seen or input_check(got, frame) is not None:
            # Recentering would loop or leave the frame: analyse in place, no move.
            moves = MAX_RECENTER
            continue
        log.debug("recenter %s -> %s", window, got)
        seen.add(got.origin)
        window = got
        moves += 1
