"""The simulated camera head: pan/tilt/focus servos with pots, lens turret, filter
wheel and the vidicon's window reads (thesis 2.1.2, 2.1.3, A.1).

It implements :class:`planexec.hw.protocols.Camera`. The head's physical state
(true pan, tilt, vidicon distance) lives here; pot readings are computed from it
through the TRUE pot constants, with noise. Frames are synthesised from the
scene by :func:`render.render_frame` only when the scene or the head changed
(``scene_version()`` and the head state key a one-frame cache); the first window
read at a new key renders only that window, grown by :data:`REGION_MARGIN` (the same
volts as the whole frame's there), a read the region does not cover the whole frame. Each
window read adds fresh video noise inside the window only, then digitises it to
4 bits within the clips.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from planexec.errors import IllegalCommand, PotNoise, WindowReadError
from planexec.geometry import camera as cm
from planexec.geometry.camera import CameraParams
from planexec.hw.clock import SimClock
from planexec.hw.protocols import PotReading
from planexec.hw.sim.render import Region, RenderBox, grown, render_frame
from planexec.hw.window import (
    FRAME_HEIGHT,
    FRAME_SHAPE,
    Clips,
    Intensities,
    Window,
    check_window,
    digitise,
)
from planexec.units import INCH, Angle, Length

log = logging.getLogger(__name__)

FIELD_TIME = 1.0 / 60.0
"""One field of the 60 fields/s, 2:1 interlaced raster (2.1.2)."""
SAMPLED_FIELD_PERIOD = 2 * FIELD_TIME
"""Only one of the two fields is sampled (2.1.2): a sampled field starts every 1/30 s."""
SERVO_PERIOD = 1.0 / 60.0
"""The servo compares pots with their targets 60 times a second (2.1.3)."""
TURRET_STEP_TIME = 1.0
"""Seconds to rotate the turret by one position (A.1 CHNG_LENS)."""
POT_READ_TIME = 0.5e-3
"""Seconds per single pot conversion (all three pots)."""
FILTERS = ("clear", "red", "green", "blue")
REGION_MARGIN = 0
"""Pixels rendered around the first window read at a new head state or scene (docs/tuning.md)."""


class CameraHeadConfig(BaseModel):
    """The scene's ``camera.true`` section: the true model and the head's initial state."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    model: CameraParams
    """The TRUE camera model (its focal_length is replaced by the turret lens in use)."""
    pan: Angle
    tilt: Angle
    focus_range: Length
    """Initial range in focus, from the lens centre."""
    lens: int = Field(default=1, ge=0, le=3)
    lens_focal_lengths: tuple[Length, Length, Length, Length] = cm.TURRET_FOCAL_LENGTHS
    pot_noise: tuple[float, float, float] = (0.3, 0.15, 0.02)
    """RMS noise of single (pan, tilt, focus) pot readings, pot units. The A.1
    check of 40 averaged readings passes while each is below about 5 x its limit
    (:func:`planexec.geometry.camera.pot_noise_limits`)."""
    video_noise: float = Field(default=1.0 / 60.0, ge=0.0)
    """RMS video noise, volts (60:1 signal to noise, 2.1.2)."""
    background_volts: float = Field(default=0.1, ge=0.0, le=1.0)
    """The dark table."""
    blur_sigma_px: float = Field(default=0.35, ge=0.0)
    """In-focus spread of lens and vidicon (Gaussian sigma, pixels)."""
    filter_transmission: dict[str, float] = Field(
        default_factory=lambda: {"clear": 1.0, "red": 0.45, "green": 0.55, "blue": 0.35})
    pan_limits: tuple[Angle, Angle] = (-math.pi, math.pi)
    tilt_limits: tuple[Angle, Angle] = (-0.5, 1.45)
    min_focus_range: Length = 8 * INCH
    """The vidicon's travel: from focus at infinity to this range (for the longest lens)."""

    @model_validator(mode="after")
    def _check(self) -> CameraHeadConfig:
        if set(self.filter_transmission) != set(FILTERS):
            raise ValueError(f"filter_transmission needs exactly {', '.join(FILTERS)}")
        f = self.lens_focal_lengths[self.lens]
        if self.focus_range <= f:
            raise ValueError(f"focus_range {self.focus_range} m is inside the focal length {f} m")
        for name, v, (lo, hi) in (("pan", self.pan, self.pan_limits),
                                  ("tilt", self.tilt, self.tilt_limits)):
            if not lo <= v <= hi:
                raise ValueError(f"initial {name} {v} rad is outside its limits [{lo}, {hi}]")
        return self


class SimCamera:
    """The pan/tilt vidicon camera of 2.1.3 over a scene of :class:`RenderBox`es."""

    def __init__(self, config: CameraHeadConfig, clock: SimClock, rng: np.random.Generator,
                 scene: Callable[[], Sequence[RenderBox]],
                 scene_version: Callable[[], int]) -> None:
        self._config = config
        self._clock = clock
        self._rng = rng
        self._scene = scene
        self._scene_version = scene_version
        self._base = config.model
        self._lens = config.lens
        self._pan = config.pan
        self._tilt = config.tilt
        self._foc = cm.foc_for_range(config.lens_focal_lengths[config.lens], config.focus_range)
        self._filter = "clear"
        self._failing_reads = 0
        self._cache_key: tuple | None = None
        self._frame: np.ndarray | None = None
        self._region: tuple[Region, np.ndarray] | None = None
        """The rectangle rendered for the cache key when the whole frame is not."""
        self.render_regions: bool = True
        """False: every render is of the whole frame (the same volts, more work)."""
        self.pot_noise_scale: float = 1.0
        """Multiplies the pot noise (the injector's burst of pot noise)."""
        self.lighting: float = 1.0
        """Multiplies face volts (the injector's lighting change)."""
        self.frames_rendered = 0
        """Whole frames rendered."""
        self.regions_rendered = 0
        """Window regions rendered in place of a whole frame."""
        self.window_reads = 0

    # ------------------------------------------------------------ protocol

    @property
    def frame_shape(self) -> tuple[int, int]:
        return FRAME_SHAPE

    @property
    def lens(self) -> int:
        return self._lens

    def read_pots(self, count: int = cm.POT_READS) -> PotReading:
        """Average ``count`` noisy readings of each pot; PotNoise if A.1's check fails."""
        if count < 1:
            raise IllegalCommand(f"cannot read the pots {count} times", count=count)
        true = np.array(self._true_pots())
        sigma = np.asarray(self._config.pot_noise) * self.pot_noise_scale
        samples = true + self._rng.standard_normal((count, 3)) * sigma
        self._clock.advance(count * POT_READ_TIME)
        mean = samples.mean(axis=0)
        noise = (samples.max(axis=0) - samples.min(axis=0)) / (4.0 * math.sqrt(count))
        reading = PotReading(pan=float(mean[0]), tilt=float(mean[1]), focus=float(mean[2]),
                             noise=(float(noise[0]), float(noise[1]), float(noise[2])),
                             count=count)
        bad = cm.pot_noise_violations(self.true_params(), reading.noise)
        if bad:
            raise PotNoise(f"pot readings too noisy ({', '.join(bad)}; A.1 check)",
                           pots=bad, noise=list(reading.noise),
                           limits=list(cm.pot_noise_limits(self.true_params())))
        return reading

    def servo_to(self, pan_pot: float, tilt_pot: float, focus_pot: float) -> float:
        """Run the on/off servos at constant rates until each pot is within its dead-zone.

        The three axes move at once; the time taken is the slowest axis', in
        whole servo periods (the servo samples the pots at 60 Hz, 2.1.3).
        """
        tp = self.true_params()
        pan, tilt = cm.pots_to_angles(tp, pan_pot, tilt_pot)
        foc = cm.focus_pot_to_foc(tp, focus_pot)
        self._check_reachable(pan, tilt, foc)
        dz_pan, dz_tilt, dz_foc = cm.dead_zones(tp)
        steps = []
        new_state = []
        for now, target, rate, dz_pot, scale in (
                (self._pan, pan, cm.PAN_RATE, dz_pan, tp.pan_pot_scale),
                (self._tilt, tilt, cm.TILT_RATE, dz_tilt, tp.tilt_pot_scale),
                (self._foc, foc, cm.VIDICON_RATE, dz_foc, tp.focus_scale)):
            half = 0.5 * dz_pot * abs(scale)  # dead-zone half-width in physical units
            step = rate * SERVO_PERIOD
            err = target - now
            n = 0 if abs(err) <= half else math.ceil((abs(err) - half) / step - 1e-12)
            steps.append(n)
            new_state.append(now + math.copysign(n * step, err) if n else now)
        self._pan, self._tilt, self._foc = new_state
        seconds = max(steps) * SERVO_PERIOD
        self._clock.advance(seconds)
        log.debug("servo: %.3f s to pan %.5f tilt %.5f foc %.6f", seconds, *new_state)
        return seconds

    def change_lens(self, lens: int) -> float:
        """Rotate the turret (about 1 s per position, the shorter way round)."""
        if not isinstance(lens, int) or not 0 <= lens <= 3:
            raise IllegalCommand(f"no lens {lens!r} on the turret (0-3)", lens=lens)
        d = (lens - self._lens) % 4
        seconds = min(d, 4 - d) * TURRET_STEP_TIME
        f = self._config.lens_focal_lengths[lens]
        if self._foc <= f:  # the vidicon is inside the new focal length: at infinity stop
            self._foc = f * (1.0 + 1e-6)
        self._lens = lens
        self._clock.advance(seconds)
        return seconds

    def set_filter(self, name: str) -> None:
        if name not in FILTERS:
            raise IllegalCommand(f"no filter {name!r}; use one of {', '.join(FILTERS)}",
                                 filter=name)
        self._filter = name

    def read_window(self, window: Window, clips: Clips) -> Intensities:
        """4-bit intensities of ``window``: wait for the next field, then scan it (2.1.2)."""
        check_window(window, FRAME_SHAPE)
        fline = window.fline
        self._advance_for_read(fline, fline + window.height - 1)
        self.window_reads += 1
        if self._failing_reads > 0:
            self._failing_reads -= 1
            raise WindowReadError("window read failed (injected fault)", injected=True,
                                  x=window.x, y=window.y)
        volts = self._window_volts(window)
        sigma = self._config.video_noise
        if sigma > 0.0:
            # In place, the same values as volts + noise * sigma (one draw per sample,
            # in the same order): no temporaries.
            noisy = self._rng.standard_normal(volts.shape)
            noisy *= sigma
            noisy += volts
            volts = noisy
        return digitise(volts, clips)

    # ---------------------------------------------------------- fault hooks

    def fail_next_window_reads(self, n: int = 1) -> None:
        """The next ``n`` window reads raise :class:`WindowReadError`."""
        if n < 0:
            raise ValueError("n must be >= 0")
        self._failing_reads += n

    def drift_pots(self, d_pan_offset: float, d_tilt_offset: float,
                   d_focus_offset: float) -> None:
        """Shift the TRUE pot offsets (PPOT0, TPOT0 in rad, FOCLEN0 in m): the head
        stays put, its pots now read differently."""
        b = self._base
        self._base = b.model_copy(update={
            "pan_pot_offset": b.pan_pot_offset + d_pan_offset,
            "tilt_pot_offset": b.tilt_pot_offset + d_tilt_offset,
            "focus_offset": b.focus_offset + d_focus_offset,
        })

    # --------------------------------------------------------------- truth

    def true_params(self) -> CameraParams:
        """The true model of the lens in use: for the simulator's Truth object only."""
        return self._base.with_lens(self._config.lens_focal_lengths[self._lens])

    def true_head(self) -> tuple[float, float, float]:
        """True (pan, tilt, foc): for the simulator's Truth object only."""
        return self._pan, self._tilt, self._foc

    def frame(self) -> np.ndarray:
        """The current noiseless frame of volts (cached until the scene or head changes)."""
        self._check_cache()
        if self._frame is None:
            self._frame = self._render(None)
            self.frames_rendered += 1
        return self._frame

    # ------------------------------------------------------------- helpers

    def _window_volts(self, window: Window) -> np.ndarray:
        """The noiseless volts of ``window``: from the cached frame, else from the cached
        region if it covers the window, else from a region rendered for it if none is
        cached for this key yet, else (a second region would be needed) the frame."""
        x0, y0 = window.lside, window.fline
        x1, y1 = x0 + window.width, y0 + window.height
        self._check_cache()
        if self._frame is None and self.render_regions:
            if self._region is None:
                rect = grown((x0, y0, x1, y1), REGION_MARGIN, FRAME_SHAPE)
                self._region = rect, self._render(rect)
                self.regions_rendered += 1
            (rx0, ry0, rx1, ry1), volts = self._region
            if rx0 <= x0 and ry0 <= y0 and x1 <= rx1 and y1 <= ry1:
                return volts[y0 - ry0:y1 - ry0, x0 - rx0:x1 - rx0]
        return self.frame()[y0:y1, x0:x1]

    def _check_cache(self) -> None:
        """Forget the cached frame and region if the scene or the head changed."""
        key = (self._scene_version(), self._pan, self._tilt, self._foc, self._lens,
               self._filter, self.lighting, self._base)
        if key != self._cache_key:
            self._cache_key = key
            self._frame = None
            self._region = None

    def _render(self, region: Region | None) -> np.ndarray:
        """Render the current scene and head state (the whole frame, or ``region``)."""
        light = self.lighting * self._config.filter_transmission[self._filter]
        volts = render_frame(
            self._scene(), self.true_params(), self._pan, self._tilt, self._foc,
            background_volts=self._config.background_volts * light, lighting=light,
            blur_sigma_px=self._config.blur_sigma_px, region=region)
        volts.setflags(write=False)
        return volts

    def _true_pots(self) -> tuple[float, float, float]:
        tp = self.true_params()
        pan_pot, tilt_pot = cm.angles_to_pots(tp, self._pan, self._tilt)
        return pan_pot, tilt_pot, cm.foc_to_focus_pot(tp, self._foc)

    def _check_reachable(self, pan: float, tilt: float, foc: float) -> None:
        c = self._config
        f = c.lens_focal_lengths[self._lens]
        foc_max = cm.foc_for_range(max(c.lens_focal_lengths), c.min_focus_range)
        problems = []
        if not c.pan_limits[0] <= pan <= c.pan_limits[1]:
            problems.append(f"pan {pan:.4f} rad outside {c.pan_limits}")
        if not c.tilt_limits[0] <= tilt <= c.tilt_limits[1]:
            problems.append(f"tilt {tilt:.4f} rad outside {c.tilt_limits}")
        if not f < foc <= foc_max:
            problems.append(f"vidicon distance {foc:.5f} m outside ({f:.5f}, {foc_max:.5f}]")
        if problems:
            raise IllegalCommand("camera servo target out of range: " + "; ".join(problems),
                                 pan=pan, tilt=tilt, foc=foc)

    def _advance_for_read(self, fline: int, lline: int) -> None:
        """Wait until a sampled field's scan has passed the whole window, lines ``fline``
        to ``lline`` (2.1.2): the scan must reach the window's first line after the
        request; the read ends when it has passed the last line. At most 1/30 s plus
        the window's own scan time."""
        now = self._clock.now
        first = fline / FRAME_HEIGHT * FIELD_TIME
        last = (lline + 1) / FRAME_HEIGHT * FIELD_TIME
        start = math.ceil((now - first) / SAMPLED_FIELD_PERIOD - 1e-9) * SAMPLED_FIELD_PERIOD
        self._clock.advance(max(0.0, start + last - now))

