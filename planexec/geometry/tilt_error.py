"""What a head-tilt error does to points measured at a height (5.4 f, A.2).

A tilt pot whose constant has drifted turns every believed ray of every view about the
tilt axis by the same angle. Points measured on one plane all move alike (a loop that
compares them does not see it), but a point measured at a height moves against the table
point under it, by an amount that depends on the view: nothing where the line of sight
falls at 45 degrees, more the shallower it falls, with the sign turning between the two.
A shift per height measured on one cube therefore cannot serve a cube elsewhere; the
angle can. These pure functions turn the angle into the shift of any view and back.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from planexec.geometry.camera import CameraParams, back_project, project

Array = npt.NDArray[np.float64]

_STEP = 1e-4
"""The tilt step (rad) of the numerical derivative in :func:`tilt_sensitivity`."""


def true_point(params: CameraParams, pan: float, tilt: float, foc: float,
               measured: npt.ArrayLike, tilt_error: float) -> Array:
    """The point (x, y, z) a point ``measured`` on its plane (z kept) through the believed
    head state really is when the believed tilt is ``tilt_error`` too large: the image it
    was seen at, back through the head turned back by the error onto the same plane."""
    m = np.asarray(measured, dtype=np.float64)
    image = project(params, m, pan, tilt, foc)
    return np.asarray(back_project(params, *image, pan, tilt - tilt_error, foc)
                      .intersect_z(float(m[2])), dtype=np.float64)


def as_on_table(params: CameraParams, pan: float, tilt: float, foc: float,
                measured: npt.ArrayLike, tilt_error: float) -> Array:
    """The x-y the camera would give for the table point under a point ``measured`` at its
    height (z), under a tilt error: the true point moved by the error the view makes at
    the table there, so that points measured at different heights compare as points on
    the table do (their common error kept, the height's taken out)."""
    real = true_point(params, pan, tilt, foc, measured, tilt_error)
    below = np.array([real[0], real[1], 0.0])
    # where the believed head puts the table point under it: its true image, back
    seen = project(params, below, pan, tilt - tilt_error, foc)
    on_table = np.asarray(back_project(params, *seen, pan, tilt, foc).intersect_z(0.0),
                          dtype=np.float64)
    return on_table[:2]


def vertical_residual(params: CameraParams, pan: float, tilt: float, foc: float,
                      top: npt.ArrayLike, bottom: npt.ArrayLike,
                      tilt_error: float) -> Array:
    """x-y of a vertical edge's top end minus its bottom end, both measured in one view
    (each on its plane), once the tilt error is taken out: zero for the right error."""
    a = true_point(params, pan, tilt, foc, top, tilt_error)
    b = true_point(params, pan, tilt, foc, bottom, tilt_error)
    return (a - b)[:2]


def tilt_sensitivity(params: CameraParams, pan: float, tilt: float, foc: float,
                     top: npt.ArrayLike, bottom: npt.ArrayLike, about: float = 0.0) -> Array:
    """d(:func:`vertical_residual`)/d(tilt error) at the error ``about`` (m per rad)."""
    plus = vertical_residual(params, pan, tilt, foc, top, bottom, about + _STEP)
    minus = vertical_residual(params, pan, tilt, foc, top, bottom, about - _STEP)
    return (plus - minus) / (2.0 * _STEP)


def tilt_evidence(params: CameraParams, pan: float, tilt: float, foc: float,
                  top: npt.ArrayLike, bottom: npt.ArrayLike,
                  about: float = 0.0) -> tuple[float, float]:
    """What one vertical edge's two ends, measured in one view, say of the tilt error,
    linearised about the error ``about`` (the best estimate so far): (s . (s e - r),
    s . s), with r their :func:`vertical_residual` at e = ``about`` and s its derivative
    there; summed over looks (each divided by its noise squared), the least-squares
    error is the first sum over the second, its variance one over the second."""
    r = vertical_residual(params, pan, tilt, foc, top, bottom, about)
    s = tilt_sensitivity(params, pan, tilt, foc, top, bottom, about)
    return float(s @ (s * about - r)), float(s @ s)


def height_sensitivity(params: CameraParams, pan: float, tilt: float, foc: float,
                       point: npt.ArrayLike, lower: float, tilt_error: float) -> float:
    """How far (m per rad) a point at its height moves against the one under it at height
    ``lower``, both put on the table by :func:`as_on_table`, per radian of error in
    ``tilt_error``: what a check comparing the two heights shares with that estimate."""
    p = np.asarray(point, dtype=np.float64)
    q = np.array([p[0], p[1], lower])

    def gap(e: float) -> Array:
        return (as_on_table(params, pan, tilt, foc, p, e)
                - as_on_table(params, pan, tilt, foc, q, e))

    d = (gap(tilt_error + _STEP) - gap(tilt_error - _STEP)) / (2.0 * _STEP)
    return float(np.hypot(d[0], d[1]))
