"""Automatic focus (thesis appendix B): search the focus setting that maximises
a thresholded Sobel-gradient score of one window.

The blocks keep the thesis' names: INIT (focus at the estimate, SETCLIP, the
first interval), MEASURE (10 equidistant ranges, the 3 best scores kept),
TVSCREEN (the window read 4 times and averaged, the Sobel gradient magnitude on
the interior points, thresholded by CUT and summed) and ACOMEVAL (new range and
uncertainty from the 3 best, exit rules (a)-(d)). AUTOFOC(est_range, interval,
ncut) is :func:`autofocus`.

Focus is driven through :class:`FocusDrive`: :class:`ModuleFocusDrive` over the
robot's camera module (keeps its state current), or :class:`PotFocusDrive`
straight over the :class:`~planexec.hw.protocols.Camera` protocol and the
believed camera model (the focus equation and the focus pot constants).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import numpy.typing as npt

from planexec.errors import FocusFailed, HardwareFault
from planexec.geometry.camera import CameraParams, depth_of_field, focus_pot_for_range
from planexec.hw.protocols import Camera
from planexec.hw.window import LEVELS, Clips, ImageSource, Window, check_window
from planexec.perception.camera_module import CameraModule

log = logging.getLogger(__name__)

# Empirical parameters of appendix B, kept together here (7.3).
POINTS = 10
"""Equidistant ranges per MEASURE."""
KEPT = 3
"""Highest scores kept by MEASURE."""
READS = 4
"""Window reads averaged by TVSCREEN."""
DOF_FACTOR = 3.0
"""The smallest search interval, in DOFREQ (the score stays above 90 % of its
maximum within 3 DOFREQ of the peak)."""
IMPROVEMENTS = 3
"""ACOMEVAL rule (d): MEASURE passes that may narrow the uncertainty."""
BOUNDARY_POINTS = 1
"""Rule (b)'s "too close to the boundary": the best point is within this many
steps of an end (0 = only the end points; 1 measured better, since noise often
puts the best one step inside on a rising slope)."""
FLAT_RATIO = 0.85
"""Not in the thesis: when both ends of the interval score above this fraction of
the best, the pass saw no peak (far out of focus, the score is noise); the
interval is doubled instead of trusting rule (c). Measured: with a 1 in initial
interval 2-4 in off at 30 in, the thesis' rules alone stop on the flat curve in
1-5 of 10 runs; with widening, none."""
RISING_RATIO = 0.95
"""Rule (b) extended (not in the thesis): when one end of the interval scores
above this fraction of the best, the score is still rising there and the search
moves to that end rather than trusting the top 3 (a rising slope with noise)."""
PLATEAU_RATIO = 0.97
"""Scores within this fraction of the best belong to the plateau around focus."""
MAX_MEASURES = 12
"""Guard against rule (b) walking forever (not in the thesis): then FOCFLG."""
AUTO_CUT_FRACTION = 0.6
"""Automatic CUT: this fraction of the largest gradient seen at the best-scoring
point so far (when NCUT < 0 and |NCUT| >= 1). Measured on 4-bit edge windows:
0.3 leaves the score flat over +-3 in at 40 in (the gradient sum of a blurred
edge is its contrast, whatever the blur), 0.6 peaks within one DOFREQ."""

FloatArray = npt.NDArray[np.float64]


def sobel_magnitude(intensity: npt.ArrayLike) -> FloatArray:
    """G(X, Y) of TVSCREEN on the interior points (the perimeter is dropped)."""
    i = np.asarray(intensity, dtype=np.float64)
    if i.ndim != 2 or min(i.shape) < 3:
        raise ValueError(f"need a 2-D window of at least 3 x 3, got shape {i.shape}")
    # I(X, Y): X along the line (columns), Y down the lines (rows).
    left = i[:-2, :-2] + 2 * i[1:-1, :-2] + i[2:, :-2]
    right = i[:-2, 2:] + 2 * i[1:-1, 2:] + i[2:, 2:]
    top = i[:-2, :-2] + 2 * i[:-2, 1:-1] + i[:-2, 2:]
    bottom = i[2:, :-2] + 2 * i[2:, 1:-1] + i[2:, 2:]
    return np.hypot(left - right, top - bottom)


def thresholded_score(gradient: FloatArray, cut: float) -> float:
    """The TVSCREEN score: the sum of H = G where G >= CUT, else 0."""
    return float(gradient[gradient >= cut].sum())


def set_clips(intensity: npt.ArrayLike) -> Clips:
    """SETCLIP without tail snipping: clips bracketing the intensities of an
    open-clip read, TCLIP = (15 - MAXI) // 2, BCLIP = (15 - MINI) // 2."""
    i = np.asarray(intensity)
    top = (LEVELS - 1 - int(i.max())) // 2
    bottom = (LEVELS - 1 - int(i.min())) // 2
    return Clips(min(top, bottom), bottom)


class FocusDrive(Protocol):
    """What auto-focus needs of the camera: focus at a range, read a window."""

    focal_length: float
    f_number: float

    def focus_at(self, range_: float) -> None:
        """Servo the vidicon so the camera focuses at ``range_`` metres."""
        ...

    def read_window(self, window: Window, clips: Clips) -> npt.NDArray[np.uint8]:
        ...


class PotFocusDrive:
    """Focus through the Camera protocol with the believed focus pot constants:
    FOC = FOCLEN0 + FOCLEN * FOCPOT (A.2) and the focus equation; pan and tilt
    are held at their current readings."""

    def __init__(self, camera: Camera, model: CameraParams) -> None:
        self.camera = camera
        self.model = model
        self.focal_length = model.focal_length
        self.f_number = model.f_number

    def focus_pot_for_range(self, range_: float) -> float:
        return focus_pot_for_range(self.model, range_)

    def focus_at(self, range_: float) -> None:
        pots = self.camera.read_pots()
        self.camera.servo_to(pots.pan, pots.tilt, focus_pot_for_range(self.model, range_))

    def read_window(self, window: Window, clips: Clips) -> npt.NDArray[np.uint8]:
        return self.camera.read_window(window, clips)


class ModuleFocusDrive:
    """Focus through the robot's camera module (CHNG_FOCUS, A.1), so its state
    (CAMRANG, the pot readings) stays current while auto-focus moves the vidicon."""

    def __init__(self, module: CameraModule, source: ImageSource) -> None:
        self.module = module
        self.source = source
        self.focal_length = module.params.focal_length
        self.f_number = module.params.f_number

    def focus_at(self, range_: float) -> None:
        self.module.focus(range_)

    def read_window(self, window: Window, clips: Clips) -> npt.NDArray[np.uint8]:
        return self.source.read_window(window, clips)


def _screen(source: FocusDrive, window: Window, clips: Clips, reads: int) -> FloatArray:
    """TVSCREEN's gradient G of the window averaged over ``reads`` reads; scored later,
    once MEASURE knows its CUT (:func:`thresholded_score`)."""
    total = np.zeros((window.height, window.width))
    for _ in range(reads):
        total += source.read_window(window, clips)
    return sobel_magnitude(total / reads)


@dataclass(frozen=True, slots=True)
class FocusSample:
    """One TVSCREEN result of MEASURE."""

    range: float
    score: float
    max_gradient: float


@dataclass(frozen=True, slots=True)
class FocusResult:
    """AUTOFOC's outputs: FOCRANG, FOCDELTA and FOCFLG (``failure``, None on success)."""

    range: float
    uncertainty: float
    failure: str | None
    cut: float
    measures: int
    samples: tuple[FocusSample, ...]

    @property
    def ok(self) -> bool:
        return self.failure is None

    def raise_if_failed(self) -> FocusResult:
        """Return self, or raise :class:`FocusFailed` with the reason."""
        if self.failure is not None:
            raise FocusFailed(f"auto-focus failed: {self.failure}", reason=self.failure,
                              range=self.range, uncertainty=self.uncertainty)
        return self


def measure(drive: FocusDrive, window: Window, clips: Clips, centre: float, interval: float,
            points: int = POINTS, reads: int = READS) -> list[tuple[float, FloatArray]]:
    """MEASURE: the averaged window's gradient G at ``points`` equidistant ranges
    over the interval (scored by :func:`score_samples` with the current CUT)."""
    low = max(centre - interval / 2, 2 * drive.focal_length)   # never inside the lens
    out = []
    for r in np.linspace(low, low + interval, points):
        drive.focus_at(float(r))
        out.append((float(r), _screen(drive, window, clips, reads)))
    return out


def score_samples(measured: list[tuple[float, FloatArray]], cut: float) -> list[FocusSample]:
    """TVSCREEN's scores of MEASURE's gradients with threshold CUT."""
    return [FocusSample(r, thresholded_score(g, cut), float(g.max())) for r, g in measured]


@dataclass(frozen=True, slots=True)
class _Estimate:
    range: float
    uncertainty: float
    at_boundary: bool
    all_zero: bool
    flat: bool = False


def acomeval_estimate(samples: list[FocusSample], kept: int = KEPT) -> _Estimate:
    """ACOMEVAL's estimate from the ``kept`` highest scores: the score-weighted
    mean of their ranges, the spread of their ranges as the uncertainty, and
    whether the best one sits on the interval's boundary (rule (b)).

    Two measured additions: a *plateau* (more than ``kept`` scores within
    :data:`PLATEAU_RATIO` of the best: at 4 bits the Sobel score cannot tell blur
    circles under about 1.5 raster units apart, so near focus the 3 best are a
    random pick of a plateau) is estimated by its centre and width; and a score
    still rising at an end (:data:`RISING_RATIO`) counts as the boundary."""
    n = len(samples)
    order = sorted(range(n), key=lambda k: samples[k].score, reverse=True)
    best = [samples[k] for k in order[:kept]]
    weights = np.array([s.score for s in best])
    ranges = np.array([s.range for s in best])
    if weights.sum() <= 0:
        return _Estimate(samples[n // 2].range, math.inf, False, True)
    top = best[0].score
    ends = (samples[0].score, samples[-1].score)
    near = [k for k in range(n) if samples[k].score >= PLATEAU_RATIO * top]
    lo, hi = min(near), max(near)
    low_end, high_end = lo <= BOUNDARY_POINTS, hi >= n - 1 - BOUNDARY_POINTS
    if min(ends) > FLAT_RATIO * top or (len(near) > kept and low_end and high_end):
        return _Estimate(float(np.mean([s.range for s in samples])), math.inf, False, False,
                         True)
    if len(near) > kept and not (low_end or high_end):       # a plateau inside
        return _Estimate((samples[lo].range + samples[hi].range) / 2,
                         samples[hi].range - samples[lo].range, False, False)
    if len(near) > kept:          # a plateau running out at one end: move there, wider
        span = samples[-1].range - samples[0].range
        return _Estimate(samples[0 if low_end else -1].range, 2 * span, True, False)
    # "too close to the boundary": one of the two outermost points at either end
    if min(order[0], n - 1 - order[0]) <= BOUNDARY_POINTS:
        return _Estimate(samples[order[0]].range, float(np.ptp(ranges)), True, False)
    if max(ends) > RISING_RATIO * top:
        return _Estimate(samples[0 if ends[0] > ends[1] else -1].range, float(np.ptp(ranges)),
                         True, False)
    estimate = float((weights * ranges).sum() / weights.sum())
    return _Estimate(estimate, float(np.ptp(ranges)), False, False)


def autofocus(drive: FocusDrive, window: Window, est_range: float, interval: float,
              ncut: float = -AUTO_CUT_FRACTION, *, points: int = POINTS,
              reads: int = READS, improvements: int = IMPROVEMENTS) -> FocusResult:
    """AUTOFOC(EST_RANGE, RANGINVAL, NCUT) of appendix B.

    ``ncut`` > 0 is CUT itself (in 4-bit gradient units); ``ncut`` <= 0 asks for
    CUT to be set automatically: |ncut| (if under 1, else :data:`AUTO_CUT_FRACTION`)
    of the largest gradient G seen so far, from INIT on -- the thesis' "fraction of
    the maximum at the point of highest score", kept current as focus improves.
    The camera is left focused at the returned range. Hardware faults of the
    camera module and an illegal window are reported as FOCFLG reasons, as in
    the thesis. ``improvements`` bounds rule (d)'s narrowing passes (a check that needs
    a range to a fraction of an inch, not the sharpest focus, stops sooner).
    """
    try:
        check_window(window)
        return _autofocus(drive, window, est_range, interval, ncut, points, reads,
                          improvements)
    except HardwareFault as fault:
        log.info("auto-focus stopped by the camera: %s", fault)
        return FocusResult(est_range, interval, f"camera: {fault.code}: {fault.message}",
                           0.0, 0, ())


def _autofocus(drive: FocusDrive, window: Window, est_range: float, interval: float,
               ncut: float, points: int, reads: int, most: int) -> FocusResult:
    # INIT: focus at the estimate, bracket the intensities, choose CUT.
    drive.focus_at(est_range)
    clips = set_clips(drive.read_window(window, Clips.open()))
    fraction = -ncut if 0 < -ncut < 1 else AUTO_CUT_FRACTION
    gmax = float(_screen(drive, window, clips, reads).max())
    cut = ncut if ncut > 0 else fraction * gmax
    estimate, uncertainty = est_range, interval
    best = (est_range, interval)
    history: list[FocusSample] = []
    improvements = 0
    failure: str | None = None
    passes = 0
    while True:
        if passes == MAX_MEASURES:
            failure = f"no focus maximum found in {MAX_MEASURES} passes (peak at the boundary)"
            best = (estimate, uncertainty)
            break
        passes += 1
        dof = depth_of_field(estimate, drive.focal_length, drive.f_number)
        span = max(uncertainty, DOF_FACTOR * dof)
        measured = measure(drive, window, clips, estimate, span, points, reads)
        if ncut <= 0:   # CUT: a fraction of the largest G at the point of highest score
            gmax = max(gmax, *(float(g.max()) for _, g in measured))
            cut = fraction * gmax
        samples = score_samples(measured, cut)
        history.extend(samples)
        new = acomeval_estimate(samples)
        if new.all_zero:                       # rule (a)
            failure = "all scores are zero (nothing in the window above CUT)"
            break
        if new.at_boundary:                    # rule (b); a plateau also widens
            estimate = new.range
            if new.uncertainty > span:
                uncertainty = new.uncertainty
            continue
        if new.flat:                           # no peak seen: widen (not in the thesis)
            uncertainty = 2 * span
            continue
        estimate = new.range
        if new.uncertainty > uncertainty or new.uncertainty < dof:   # rule (c)
            if new.uncertainty <= best[1]:
                best = (new.range, new.uncertainty)
            break
        best = (new.range, new.uncertainty)    # rule (d)
        uncertainty = new.uncertainty
        improvements += 1
        if improvements >= most:
            break
    if failure is None:
        drive.focus_at(best[0])
    log.debug("auto-focus: range %.4f m +- %.4f m after %d passes (%s)",
              best[0], best[1], passes, failure or "ok")
    return FocusResult(best[0], best[1], failure, cut, passes, tuple(history))
