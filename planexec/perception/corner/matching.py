"""RELINT and COLT (thesis 3.2.2): the relative inside intensity and the form match,
plus the ordering of a fit's sides into first and second (3.1.2)."""

from __future__ import annotations

from typing import Literal

from planexec.geometry.frames import Form, ImageVector
from planexec.perception.corner.cornfit import Fit

Inside = Literal["light", "dark"]


def cross(a: ImageVector, b: ImageVector) -> float:
    return a[0] * b[1] - a[1] * b[0]


def dot(a: ImageVector, b: ImageVector) -> float:
    return a[0] * b[0] + a[1] * b[1]


def relint(fit: Fit, region_lighter: bool) -> tuple[Form, Inside]:
    """RELINT for a corner: its sides as (first, second) and its inside intensity.

    The traced region lies left of the walk (as seen). The walk comes in along side
    a and leaves along side b, so the region is the corner's inside when it turns
    left, that is when cross(a, b) > 0 in image coordinates (y down); then side a,
    found first, is the first side, as the thesis' rule for the two highest bounds
    says (3.2.2 RELINT).
    """
    a, b = fit.dir_a, fit.dir_b
    region_inside = cross(a, b) > 0
    sides = (a, b) if region_inside else (b, a)
    inside: Inside = "light" if region_inside == region_lighter else "dark"
    return sides, inside


def orient_line(d: ImageVector, region_normal_sign: float, region_lighter: bool,
                want: Inside | None, form_first: ImageVector | None) -> tuple[Form, Inside]:
    """A line's sides (d, -d), with the ``inside`` region clockwise (as seen) of d:
    the demanded intensity's side, else the side agreeing with the form's first
    direction, else the traced region's side."""
    # The region lies on the side of the normal (-dy, dx) with the given sign.
    inside_region = region_normal_sign > 0
    inside: Inside = "light" if inside_region == region_lighter else "dark"
    if want is not None and want != inside or (
            want is None and form_first is not None and dot(d, form_first) < 0):
        d = (-d[0], -d[1])
        inside = "dark" if inside == "light" else "light"
    return (d, (-d[0], -d[1])), inside


def colt(sides: Form, form: Form, tolerance: float,
         match: Literal["both", "first", "second", "either"]) -> tuple[bool, int, bool]:
    """COLT: (matched, code, contra). Code 0 both sides matched, 1 / 2 the found side
    that matched, -1 none; when both sides were demanded and not matched, the found
    side whose direction is opposite to a given side is reported with contra=True
    (it guides FOLMATCH, 3.2.3)."""
    s1, s2 = sides
    f1, f2 = form

    def ok(s: ImageVector, f: ImageVector) -> bool:
        return 1.0 - dot(s, f) <= tolerance

    if match == "both":
        if ok(s1, f1) and ok(s2, f2):
            return True, 0, False
        for k, s in ((1, s1), (2, s2)):
            if any(1.0 + dot(s, f) <= tolerance for f in (f1, f2)):
                return False, k, True
        return False, -1, False
    targets = {"first": (f1,), "second": (f2,), "either": (f1, f2)}[match]
    for k, s in ((1, s1), (2, s2)):
        if any(ok(s, f) for f in targets):
            return True, k, False
    return False, -1, False
