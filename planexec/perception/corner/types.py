"""The corner-finder's query, its features and its result (thesis 3.3: BKGR, INT,
SEARCH, TOLER, DIRC in, the 8-cell feature arrays and EYEFLG out).

Image coordinates (i.c.s., :mod:`planexec.geometry.frames`): x along the scan line, y
down the lines. Directions
are unit vectors in those coordinates. The *first* side of a corner is the one
reached counter-clockwise, as seen on the image, from points inside the corner
(3.1.2); with y pointing down this means ``cross(first, second) > 0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, field_validator, model_validator

from planexec.errors import FeatureNotFound
from planexec.geometry.frames import Form, ImagePoint, ImageVector
from planexec.hw.window import Window


class FindFailure(StrEnum):
    """Why the corner-finder found nothing (EYEFLG, 3.3). Every member is a reason a
    user can act on; the value is the stable string used in traces."""

    ILLEGAL_PARAMETERS = "illegal_parameters"
    """INPUT refused the request: the window is off the frame or too small to hold a
    feature (3.2.2 INPUT)."""
    WINDOW_READ = "window_read"
    """The image source refused or failed the window read (a WindowReadError)."""
    UNIFORM = "uniform_window"
    """SETCLIP closed the clips onto one 1/8 V interval: the intensity is almost
    uniform, there is no edge to find (3.2.2 SLICE, first exit)."""
    ONE_PEAK = "one_histogram_peak"
    """The histogram has fewer than two noticeable maxima (3.2.2 SLICE, second exit;
    fig. 8 cases C, D)."""
    NO_BOUNDARY = "no_boundary"
    """No region boundary long enough was found from the perimeter (PERIMETER,
    FOLLOW singular points, loops and patches, PRUNE)."""
    FIT_REJECTED = "fit_rejected"
    """The boundary is neither a line nor a simple corner within the CORNFIT mean
    distance thresholds (0.25 / 0.5 raster units)."""
    VERTEX_OUTSIDE = "vertex_outside_window"
    """The fitted corner's vertex lies outside the window (fig. 19)."""
    WRONG_KIND = "wrong_kind"
    """Only a line was found where a corner was sought, or a corner where a line."""
    INTENSITY_MISMATCH = "intensity_mismatch"
    """The feature's relative inside intensity is not the one demanded (RELINT)."""
    NO_FORM_MATCH = "no_form_match"
    """A feature was found but its form does not match within TOLER (COLT)."""
    SEARCH_EXHAUSTED = "search_space_exhausted"
    """The search (spiral, FOLINE, FOLMATCH) left the search space without finding
    a matching feature (3.2.3)."""


FitMethod = Literal["improved", "faithful"]


def _unit(v: tuple[float, float]) -> ImageVector:
    n = math.hypot(v[0], v[1])
    if not n > 1e-12 or not math.isfinite(n):
        raise ValueError(f"direction {v} has no length")
    return (v[0] / n, v[1] / n)


class FeatureQuery(BaseModel):
    """What to look for (the thesis' BKGR, INT, SEARCH, TOLER, DIRC under readable names).

    - ``kind``: a corner or a line (DIRC cell 7).
    - ``inside``: the relative inside intensity to demand (INT: light = -1, dark = 1,
      None = 0: not checked).
    - ``bounds``: which SLICE bounds to trace (BKGR): ``high`` the two highest (the
      highest region against the rest merged), ``low`` the two lowest, ``all``.
      None picks from ``inside`` (light -> high, dark -> low, None -> all).
    - ``search``: > 0 permits recentering and a spiral search over (search + 1) window
      sizes; 0 permits recentering only; < 0 neither, and -search features are wanted.
    - ``tolerance``: TOLER, the largest accepted 1 - cos(angle) between matched
      sides; None demands no form match.
    - ``form``: unit directions from the vertex along the first and second side
      (DIRC cells 1-4); for a line, the line's direction and its opposite.
    - ``match``: which sides must match (COLT: both, first, second, either).
    - ``method``: ``improved`` fits subpixel edge positions; ``faithful`` fits the
      integer boundary points as the thesis does.
    - ``snip_tails``: SETCLIP closes the clips further by snipping histogram tails.
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    kind: Literal["corner", "line"] = "corner"
    inside: Literal["light", "dark"] | None = None
    bounds: Literal["high", "low", "all"] | None = None
    search: int = 0
    tolerance: float | None = None
    form: Form | None = None
    match: Literal["both", "first", "second", "either"] = "both"
    method: FitMethod = "improved"
    snip_tails: bool = True

    @field_validator("form")
    @classmethod
    def _unit_form(cls, v: Form | None) -> Form | None:
        return None if v is None else (_unit(v[0]), _unit(v[1]))

    @field_validator("tolerance")
    @classmethod
    def _tolerance(cls, v: float | None) -> float | None:
        if v is not None and not (v >= 0.0 and math.isfinite(v)):
            raise ValueError("tolerance is 1 - cos(angle): a number >= 0")
        return v

    @model_validator(mode="after")
    def _form_for_tolerance(self) -> FeatureQuery:
        if self.tolerance is not None and self.form is None:
            raise ValueError("a form match (tolerance) needs a form to match against")
        return self

    @property
    def effective_bounds(self) -> Literal["high", "low", "all"]:
        """BKGR as used: given, or chosen from the demanded inside intensity."""
        if self.bounds is not None:
            return self.bounds
        if self.inside == "light":
            return "high"
        return "low" if self.inside == "dark" else "all"

    @property
    def form_demanded(self) -> bool:
        return self.tolerance is not None and self.form is not None

    @property
    def wanted(self) -> int:
        """How many features FINDIMAG should find in a window (3.3 c)."""
        return -self.search if self.search < 0 else 1


@dataclass(frozen=True, slots=True)
class Feature:
    """A line or simple corner found in a window (the thesis' 8-cell array, 3.2.2).

    ``vertex`` is the corner's vertex, or a line's midpoint within the window, in
    image coordinates. ``sides`` are unit directions from the vertex along the first
    and second side (for a line: the line direction and its opposite, oriented so
    that the ``inside`` region lies clockwise, as seen, of ``sides[0]``).
    ``match`` is COLT's code: -1 no match (or none demanded), 0 both sides matched,
    1 / 2 the found side that matched (or contra-matched when ``contra``).
    """

    vertex: ImagePoint
    sides: Form
    is_line: bool
    inside: Literal["light", "dark"]
    match: int = -1
    contra: bool = False
    residual: float = 0.0
    """How well the line(s) fit, raster units: the mean distance of the boundary points
    (faithful, the thesis' measure), the RMS distance of the subpixel edge positions
    (improved)."""
    window: Window | None = None
    """The window this feature was found in."""

    @property
    def angle(self) -> float:
        """The inside angle between the sides, radians (pi for a line)."""
        (ax, ay), (bx, by) = self.sides
        return math.acos(max(-1.0, min(1.0, ax * bx + ay * by)))


@dataclass(frozen=True, slots=True)
class FindResult:
    """What find_feature returns: never raises for a window it can explain."""

    found: bool
    features: tuple[Feature, ...] = ()
    failure: FindFailure | None = None
    windows_read: int = 0
    windows: tuple[Window, ...] = ()
    """The windows analysed, in order (recentering and search moves)."""
    detail: str = ""
    traces: tuple[Any, ...] = field(default=(), repr=False, compare=False)
    """Per-window analysis records (findimag.WindowTrace) for the debugging picture."""
    saturated: bool = False
    """Some window read showed the video saturated (faces may have merged)."""
    filter: str = "clear"
    """The filter the windows were read through (another one after saturation)."""

    @property
    def feature(self) -> Feature | None:
        """The first feature found, if any."""
        return self.features[0] if self.features else None

    def raise_for_failure(self) -> Feature:
        """The first feature, or FeatureNotFound carrying the EYEFLG reason."""
        if self.found and self.features:
            return self.features[0]
        reason = self.failure.value if self.failure else "unknown"
        raise FeatureNotFound(f"corner-finder: {reason}" + (f" ({self.detail})"
                                                            if self.detail else ""),
                              reason=reason, windows_read=self.windows_read)
