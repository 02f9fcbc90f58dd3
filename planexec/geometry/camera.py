"""The camera model of thesis appendix A (Sobel's model, 4.2): pure functions.

Coordinate systems (:mod:`planexec.geometry.frames`): table (t.c.s., metres, z up),
camera (c.c.s.: origin at the lens centre, z along the principal ray, y towards the
table top) and image (i.c.s.: x along the scan line, y down the lines; pixel (row i,
col j) has its centre at (x=j, y=i)). A :class:`CameraParams` holds the 17 parameters
of one lens (4.2.2, 4.2.3) plus the lens' focal length; everything else is a pure
function of it and of the head state (pan, tilt, foc).

The same code serves the robot (with the *believed* parameters) and the
simulator's eye (with the *true* ones); it never touches either side's state.

One deliberate reading of the thesis: A.2 prints INT23 = PP2 - PP1/333, which
would put the image of the principal ray at (PP1, PP2 - PP1/333), whereas A.1
(CAM_CENTER) and A.4 (the alpha/beta equations) both say it is at (PP1, PP2).
We use INT23 = PP2 so the three sections agree; the skew term INT21 =
-FOC*KX/333 (scan lines slanted by 1/333 rad, 4.2.3 d) is kept as printed.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Annotated

import numpy as np
import numpy.typing as npt
from pydantic import BaseModel, BeforeValidator, ConfigDict

from planexec.geometry.frames import CameraPoint, ImagePoint, Mat3, TablePoint, Vec3
from planexec.units import INCH, LENGTH_UNITS, Angle, Length

SAMPLES_PER_LINE = 333
"""The 1/333 rad slant of the scan lines comes from this (4.2.3 d)."""
RASTER_CELL = INCH / 600.0
"""Size of a raster cell on the vidicon face, C of appendix B (about 1/600 in)."""

_PER_LENGTH = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(?:/|per)\s*"
                         r"([A-Za-z]+)\s*$")


def _per_length(value: object) -> float:
    """Raster units per metre from a number (already per metre) or ``"600 / in"``."""
    if isinstance(value, str):
        m = _PER_LENGTH.match(value)
        if not m or m.group(2) not in LENGTH_UNITS:
            raise ValueError(f"expected a resolution such as '600 / in', got {value!r}")
        return float(m.group(1)) / LENGTH_UNITS[m.group(2)]
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"expected a resolution such as '600 / in', got {value!r}")
    return float(value)


PerLength = Annotated[float, BeforeValidator(_per_length)]
"""Samples per metre, accepting ``"600 / in"`` or a number (per metre)."""


class CameraParams(BaseModel):
    """The camera model of one lens (thesis 4.2.2, 4.2.3, A.2); SI units."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    p: tuple[Length, Length, Length]
    """P1 P2 P3: intersection of the pan and tilt axes, t.c.s."""
    swing: Angle = 0.0
    """SWING: the fixed rotation about the principal ray."""
    dp: tuple[Length, Length, Length]
    """DP1 DP2 DP3: lens centre offset from P, in c.c.s. axes."""
    pan_pot_offset: Angle
    """PPOT0: PAN = PPOT0 + PPOTD * PANPOT."""
    pan_pot_scale: Angle
    """PPOTD, radians per pot unit."""
    tilt_pot_offset: Angle
    """TPOT0: TILT = TPOT0 + TPOTD * TILPOT."""
    tilt_pot_scale: Angle
    """TPOTD, radians per pot unit."""
    focus_offset: Length
    """FOCLEN0: FOC = FOCLEN0 + FOCLEN * FOCPOT (lens centre to vidicon face)."""
    focus_scale: Length
    """FOCLEN, metres per pot unit."""
    pp1: float = 166.0
    """Principal point, image x."""
    pp2: float = 128.0
    """Principal point, image y."""
    kx: PerLength
    """KX: samples per metre along a scan line (about 600 / in)."""
    ky: PerLength
    """KY: lines per metre."""
    focal_length: Length
    """Focal length of the lens in use (the 2 in lens is 0.0508 m)."""
    f_number: float = 1.4
    """Aperture; left fully open (appendix B)."""

    def with_lens(self, focal_length: float) -> CameraParams:
        """The same head with another lens of the turret in front of the vidicon."""
        return self.model_copy(update={"focal_length": float(focal_length)})

    # Thin conveniences over the module functions (the contract's spelling).
    def project(self, point: npt.ArrayLike, pan: float, tilt: float,
                foc: float) -> ImagePoint:
        return project(self, point, pan, tilt, foc)

    def col(self, pan: float, tilt: float, foc: float) -> Mat3:
        return col_matrix(self, pan, tilt, foc)

    def lens_centre(self, pan: float, tilt: float) -> TablePoint:
        return lens_centre(self, pan, tilt)

    def back_project(self, xi: float, yi: float, pan: float, tilt: float,
                     foc: float) -> Ray:
        return back_project(self, xi, yi, pan, tilt, foc)


# ------------------------------------------------------------------- A.2 matrices


def rotation(pan: float, tilt: float, swing: float = 0.0) -> Mat3:
    """[R] of A.2: t.c.s. -> c.c.s. axes (rows are the c.c.s. axes in t.c.s.)."""
    sp, cp = math.sin(pan), math.cos(pan)
    st, ct = math.sin(tilt), math.cos(tilt)
    ss, cs = math.sin(swing), math.cos(swing)
    return np.array([
        [-cs * sp + ss * st * cp, cs * cp + ss * st * sp, -ss * ct],
        [ss * sp + cs * st * cp, -ss * cp + cs * st * sp, -cs * ct],
        [-ct * cp, -ct * sp, -st],
    ])


def ext_matrix(params: CameraParams, pan: float, tilt: float) -> Mat3:
    """[EXT] of A.2: table-top point (x, y, 1) -> c.c.s. (u, v, w)."""
    r = rotation(pan, tilt, params.swing)
    m = r @ np.asarray(params.p) + np.asarray(params.dp)
    return np.column_stack([r[:, 0], r[:, 1], -m])


def int_matrix(params: CameraParams, foc: float) -> Mat3:
    """[INT] of A.2: c.c.s. (u, v, w) -> homogeneous i.c.s. (skewed scan lines)."""
    fkx, fky = foc * params.kx, foc * params.ky
    return np.array([
        [fkx, 0.0, params.pp1],
        [-fkx / SAMPLES_PER_LINE, fky, params.pp2],
        [0.0, 0.0, 1.0],
    ])


def col_matrix(params: CameraParams, pan: float, tilt: float, foc: float) -> Mat3:
    """[COL] = [INT] [EXT], the camera transformation matrix (A.2)."""
    return int_matrix(params, foc) @ ext_matrix(params, pan, tilt)


def lens_centre(params: CameraParams, pan: float, tilt: float) -> TablePoint:
    """[C] = [P] + INV([R]) [DP], the lens centre in t.c.s. (A.2)."""
    r = rotation(pan, tilt, params.swing)
    return TablePoint(np.asarray(params.p) + r.T @ np.asarray(params.dp))


def to_camera(params: CameraParams, points: npt.ArrayLike, pan: float,
              tilt: float) -> CameraPoint:
    """[U] = [R] ([B] - [P]) - [DP] for points (..., 3) in t.c.s. (A.2)."""
    r = rotation(pan, tilt, params.swing)
    b = np.asarray(points, dtype=np.float64)
    return CameraPoint((b - np.asarray(params.p)) @ r.T - np.asarray(params.dp))


# ------------------------------------------------------------------- projection


def project_points(params: CameraParams, points: npt.ArrayLike, pan: float, tilt: float,
                   foc: float) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Image points (..., 2) and c.c.s. depths w (...) of t.c.s. points (..., 3).

    Equivalent to A.2's construction for points off the table top (the line
    through the point and the lens centre, cut with the table, then [COL]):
    both give the image of the ray through the lens centre. Points with
    w <= 0 are behind the lens; their image coordinates are meaningless.
    """
    u = to_camera(params, points, pan, tilt)
    w = u[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        a, b = u[..., 0] / w, u[..., 1] / w
    fkx, fky = foc * params.kx, foc * params.ky
    xi = fkx * a + params.pp1
    yi = -fkx / SAMPLES_PER_LINE * a + fky * b + params.pp2
    return np.stack([xi, yi], axis=-1), w


def project(params: CameraParams, point: npt.ArrayLike, pan: float, tilt: float,
            foc: float) -> ImagePoint:
    """Image coordinates (xi, yi) of a t.c.s. point seen through the lens centre (A.2).

    Raises ``ValueError`` for a point at or behind the lens plane.
    """
    xy, w = project_points(params, point, pan, tilt, foc)
    if not w > 0.0:
        raise ValueError(f"point {tuple(np.asarray(point))} is behind the camera (w={w:.4g})")
    return ImagePoint((float(xy[0]), float(xy[1])))


def project_table_point(params: CameraParams, x: float, y: float, pan: float, tilt: float,
                        foc: float) -> ImagePoint:
    """A.2 literally: [J] = [COL] (x, y, 1), xi = J1/J3, yi = J2/J3 for a table-top point."""
    j = col_matrix(params, pan, tilt, foc) @ np.array([x, y, 1.0])
    return ImagePoint((float(j[0] / j[2]), float(j[1] / j[2])))


# ------------------------------------------------------------ back-projection


@dataclass(frozen=True, eq=False)
class Ray:
    """A ray in t.c.s. from the lens centre through an image point (4.2.1)."""

    origin: TablePoint
    direction: Vec3
    """Unit vector (normalised on construction)."""

    def __post_init__(self) -> None:
        d = np.asarray(self.direction, dtype=np.float64)
        object.__setattr__(self, "origin", np.asarray(self.origin, dtype=np.float64))
        object.__setattr__(self, "direction", d / np.linalg.norm(d))

    def at(self, t: float) -> TablePoint:
        return TablePoint(self.origin + t * self.direction)

    def intersect_plane(self, normal: npt.ArrayLike, offset: float) -> TablePoint:
        """The point where the ray meets the plane ``normal . X = offset``.

        Raises ``ValueError`` if the ray is parallel to the plane or the plane
        is behind the camera (the hypothesis cannot hold).
        """
        n = np.asarray(normal, dtype=np.float64)
        denom = float(n @ self.direction)
        if abs(denom) < 1e-12:
            raise ValueError("the ray is parallel to the plane")
        t = (offset - float(n @ self.origin)) / denom
        if t <= 0.0:
            raise ValueError("the plane is behind the camera along this ray")
        return self.at(t)

    def intersect_z(self, height: float = 0.0) -> TablePoint:
        """The support hypothesis (4.1.2, 5.1.4): the point lies on the plane z = height."""
        return self.intersect_plane((0.0, 0.0, 1.0), height)



def image_to_camera_direction(params: CameraParams, xi: float, yi: float,
                              foc: float) -> Vec3:
    """(u/w, v/w, 1) of an image point: INV([INT]) (xi, yi, 1), A.4's alpha and beta: a
    direction in c.c.s."""
    alpha = (xi - params.pp1) / (foc * params.kx)
    beta = (yi - params.pp2 + (xi - params.pp1) / SAMPLES_PER_LINE) / (foc * params.ky)
    return np.array([alpha, beta, 1.0])


def back_project(params: CameraParams, xi: float, yi: float, pan: float, tilt: float,
                 foc: float) -> Ray:
    """The ray of t.c.s. points whose image is (xi, yi) (4.2.1)."""
    r = rotation(pan, tilt, params.swing)
    d = r.T @ image_to_camera_direction(params, xi, yi, foc)
    return Ray(lens_centre(params, pan, tilt), d)


def image_to_table(params: CameraParams, xi: float, yi: float, pan: float, tilt: float,
                   foc: float, height: float = 0.0) -> TablePoint:
    """The t.c.s. point imaged at (xi, yi) assuming it lies on z = ``height``."""
    return back_project(params, xi, yi, pan, tilt, foc).intersect_z(height)


# ----------------------------------------------------------- A.3 centring


def _centre_swing0(params: CameraParams, point: Vec3) -> tuple[float, float, float]:
    """A.3 with SWING = 0: solve u = 0 for PAN, then v = 0 for TILT, then w."""
    p1, p2, p3 = params.p
    dp1, dp2, dp3 = params.dp
    a, b, h = p1 - point[0], p2 - point[1], p3 - point[2]
    rho = math.hypot(a, b)
    if rho <= abs(dp1):
        raise ValueError(f"point {tuple(point)} is too close to the pan axis to centre on")
    # u = a sin P - b cos P - DP1 = rho sin(P - phi) - DP1; the root with the point in front.
    pan = math.atan2(b, a) + math.asin(dp1 / rho)
    g = a * math.cos(pan) + b * math.sin(pan)  # G of A.4
    rho2 = math.hypot(g, h)
    if rho2 <= abs(dp2):
        raise ValueError(f"point {tuple(point)} is too close to the tilt axis to centre on")
    # v = -G sin T + h cos T - DP2 = rho2 cos(T + psi) - DP2; the root with w > 0.
    tilt = math.acos(dp2 / rho2) - math.atan2(g, h)
    w = g * math.cos(tilt) + h * math.sin(tilt) - dp3
    return pan, tilt, w


def centre_angles(params: CameraParams, point: npt.ArrayLike, *,
                  exact: bool = True) -> tuple[float, float, float]:
    """PAN, TILT that put ``point`` on the principal ray, and its range WC (A.3).

    ``exact=False`` is the thesis' closed form, which assumes SWING = 0. With
    ``exact=True`` (default) a few Newton steps on u = v = 0 with the real
    SWING follow, so the point lands on (PP1, PP2) to float precision even
    when SWING is not zero (the thesis' SWING was under 2 deg).
    """
    b = np.asarray(point, dtype=np.float64)
    pan, tilt, w = _centre_swing0(params, b)
    if not exact or params.swing == 0.0:
        return pan, tilt, w
    x = np.array([pan, tilt])
    eps = 1e-7
    for _ in range(8):
        f = to_camera(params, b, x[0], x[1])[:2]
        if np.max(np.abs(f)) < 1e-13:
            break
        jac = np.empty((2, 2))
        for k in range(2):
            dx = x.copy()
            dx[k] += eps
            jac[:, k] = (to_camera(params, b, dx[0], dx[1])[:2] - f) / eps
        x = x - np.linalg.solve(jac, f)
    return float(x[0]), float(x[1]), float(to_camera(params, b, x[0], x[1])[2])


# -------------------------------------------------------------------- pots


def pots_to_angles(params: CameraParams, pan_pot: float, tilt_pot: float) -> tuple[float, float]:
    """PAN = PPOT0 + PPOTD * PANPOT, TILT = TPOT0 + TPOTD * TILPOT (A.2)."""
    return (params.pan_pot_offset + params.pan_pot_scale * pan_pot,
            params.tilt_pot_offset + params.tilt_pot_scale * tilt_pot)


def angles_to_pots(params: CameraParams, pan: float, tilt: float) -> tuple[float, float]:
    """The pan and tilt pot settings for PAN, TILT (inverse of :func:`pots_to_angles`)."""
    return ((pan - params.pan_pot_offset) / params.pan_pot_scale,
            (tilt - params.tilt_pot_offset) / params.tilt_pot_scale)


def focus_pot_to_foc(params: CameraParams, focus_pot: float) -> float:
    """FOC = FOCLEN0 + FOCLEN * FOCPOT (A.2): lens centre to vidicon face."""
    return params.focus_offset + params.focus_scale * focus_pot


def foc_to_focus_pot(params: CameraParams, foc: float) -> float:
    """The focus pot setting that puts the vidicon at ``foc``."""
    return (foc - params.focus_offset) / params.focus_scale


# --------------------------------------------------------------- appendix B


def foc_for_range(focal_length: float, range_: float) -> float:
    """The focus equation (thin lens, 4.2.2 d): vidicon distance that focusses at ``range_``."""
    if range_ <= focal_length:
        raise ValueError(f"cannot focus at {range_} m with a {focal_length} m lens")
    return focal_length * range_ / (range_ - focal_length)


def range_for_foc(focal_length: float, foc: float) -> float:
    """The range (from the lens centre) in focus with the vidicon at ``foc``."""
    if foc <= focal_length:
        raise ValueError(f"vidicon at {foc} m is inside the focal length {focal_length} m")
    return focal_length * foc / (foc - focal_length)


def depth_of_field(range_: float, focal_length: float, f_number: float = 1.4,
                   cell: float = RASTER_CELL) -> float:
    """DOFREQ = R^2 C F# / F^2 (appendix B): the smallest attainable range uncertainty."""
    return range_ * range_ * cell * f_number / (focal_length * focal_length)


def raster_cell(params: CameraParams) -> float:
    """C of appendix B for this camera: one raster unit on the vidicon face (1/KX)."""
    return 1.0 / params.kx


def params_depth_of_field(params: CameraParams, range_: float) -> float:
    """DOFREQ for this camera and lens at ``range_``."""
    return depth_of_field(range_, params.focal_length, params.f_number, raster_cell(params))


def focus_pot_for_range(params: CameraParams, range_: float) -> float:
    """The focus pot setting that focusses at ``range_`` (CHNG_FOCUS, A.1)."""
    return foc_to_focus_pot(params, foc_for_range(params.focal_length, range_))


def range_for_focus_pot(params: CameraParams, focus_pot: float) -> float:
    """The range in focus for a focus pot reading (CAMRANG, A.1)."""
    return range_for_foc(params.focal_length, focus_pot_to_foc(params, focus_pot))


def blur_diameter(params: CameraParams, foc: float, depth: float) -> float:
    """Diameter of the blur circle, in raster units, of a point at ``depth`` (c.c.s. w).

    Thin-lens geometry (appendix B): the point focusses at v = foc_for_range(depth);
    the cone from the aperture (diameter F / F#) meets the vidicon at ``foc`` in a
    circle of diameter (F / F#) |foc - v| / v.
    """
    f = params.focal_length
    if depth <= f:
        return math.inf
    v = foc_for_range(f, depth)
    return (f / params.f_number) * abs(foc - v) / v * params.kx


# ------------------------------------------------------------ the turret's lenses

TURRET_FOCAL_LENGTHS: tuple[float, float, float, float] = (
    1 * INCH, 2 * INCH, 3 * INCH, 6.5 * INCH)
"""Design focal lengths of the four turret lenses (2.1.3 a), metres."""


# ------------------------------------------------------------ A.1 servo figures

PAN_RATE = 0.13
"""Pan servo rate, rad/s (2.1.3)."""
TILT_RATE = 0.06
"""Tilt servo rate, rad/s (2.1.3)."""
VIDICON_RATE = 0.012 * INCH
"""Vidicon (focus) servo rate, m/s (2.1.3)."""
ANGLE_DEAD_ZONE = 3e-3
"""Full dead-zone of the pan and tilt servos, rad (A.1)."""
FOCUS_DEAD_ZONE_DOF = 1.0 / 5.0
"""Full dead-zone of the focus servo, in depths of field (A.1)."""
POT_READS = 40
"""Pot readings averaged by CAM_UPDATE (A.1)."""
PAN_NOISE_LIMIT = 2.5e-4
"""A.1 noise limit of the averaged pan reading, rad."""
TILT_NOISE_LIMIT = 1e-4
"""A.1 noise limit of the averaged tilt reading, rad."""
FOCUS_NOISE_LIMIT_DOF = 1.0 / 20.0
"""A.1 noise limit of the averaged focus reading, in depths of field."""


def vidicon_travel_per_dof(params: CameraParams) -> float:
    """Vidicon travel for one depth of field: F^2 DOFREQ / R^2 = C F# (appendix B).

    Independent of the range, as appendix B's last paragraph shows.
    """
    return raster_cell(params) * params.f_number


def pot_noise_limits(params: CameraParams) -> tuple[float, float, float]:
    """The A.1 noise limits of averaged (pan, tilt, focus) readings, in pot units."""
    return (PAN_NOISE_LIMIT / abs(params.pan_pot_scale),
            TILT_NOISE_LIMIT / abs(params.tilt_pot_scale),
            FOCUS_NOISE_LIMIT_DOF * vidicon_travel_per_dof(params) / abs(params.focus_scale))


def pot_noise_violations(params: CameraParams,
                         noise: tuple[float, float, float]) -> list[str]:
    """Names of the pots whose (MAX-MIN)/(4 sqrt N) exceeds its A.1 limit."""
    limits = pot_noise_limits(params)
    return [name for name, n, lim in zip(("pan", "tilt", "focus"), noise, limits, strict=True)
            if n > lim]


def dead_zones(params: CameraParams) -> tuple[float, float, float]:
    """Full servo dead-zones (pan, tilt, focus) in pot units (A.1)."""
    return (ANGLE_DEAD_ZONE / abs(params.pan_pot_scale),
            ANGLE_DEAD_ZONE / abs(params.tilt_pot_scale),
            FOCUS_DEAD_ZONE_DOF * vidicon_travel_per_dof(params) / abs(params.focus_scale))
