"""Synthetic video-volt images of corners, lines and convex polygons, antialiased by
area sampling, for the corner-finder's tests and benchmark.

Conventions as the corner-finder's: image coordinates (x = column, y = row, pixel
centres at integers), corner sides as unit directions from the vertex with
``cross(first, second) > 0`` (the inside is swept turning from the first side to
the second through less than pi).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]
SUPERSAMPLE = 8


def _grid(shape: tuple[int, int], n: int) -> tuple[Array, Array]:
    h, w = shape
    sub = (np.arange(n) + 0.5) / n - 0.5
    ys = (np.arange(h)[:, None] + sub[None, :]).reshape(-1)
    xs = (np.arange(w)[:, None] + sub[None, :]).reshape(-1)
    return xs, ys


def _render(shape: tuple[int, int], inside_fn, inside: float, outside: float,
            n: int = SUPERSAMPLE) -> Array:
    h, w = shape
    xs, ys = _grid(shape, n)
    X, Y = np.meshgrid(xs, ys)
    cover = inside_fn(X, Y).astype(np.float64).reshape(h, n, w, n).mean(axis=(1, 3))
    return outside + (inside - outside) * cover


def wedge(shape: tuple[int, int], vertex: tuple[float, float],
          first: tuple[float, float], second: tuple[float, float],
          inside: float, outside: float, n: int = SUPERSAMPLE) -> Array:
    """A corner: the region swept from ``first`` to ``second`` (angle < pi) is ``inside``."""
    vx, vy = vertex
    (ax, ay), (bx, by) = first, second
    if ax * by - ay * bx <= 0:
        raise ValueError("need cross(first, second) > 0: swap the sides")

    def fn(X: Array, Y: Array) -> npt.NDArray[np.bool_]:
        rx, ry = X - vx, Y - vy
        return (ax * ry - ay * rx >= 0) & (rx * by - ry * bx >= 0)

    return _render(shape, fn, inside, outside, n)


def half_plane(shape: tuple[int, int], point: tuple[float, float],
               direction: tuple[float, float], inside: float, outside: float,
               n: int = SUPERSAMPLE) -> Array:
    """A straight edge through ``point``: the side clockwise (as seen) of ``direction``,
    where the normal (-dy, dx) points, is ``inside``."""
    px, py = point
    dx, dy = direction

    def fn(X: Array, Y: Array) -> npt.NDArray[np.bool_]:
        return (X - px) * -dy + (Y - py) * dx >= 0

    return _render(shape, fn, inside, outside, n)


def polygon(shape: tuple[int, int], vertices: list[tuple[float, float]], inside: float,
            outside: float, n: int = SUPERSAMPLE) -> Array:
    """A convex polygon, vertices in either order, filled with ``inside``."""
    pts = np.asarray(vertices, dtype=np.float64)
    c = pts.mean(axis=0)

    def fn(X: Array, Y: Array) -> npt.NDArray[np.bool_]:
        ok = np.ones(X.shape, dtype=bool)
        for i in range(len(pts)):
            p, q = pts[i], pts[(i + 1) % len(pts)]
            e = q - p
            s_c = e[0] * (c[1] - p[1]) - e[1] * (c[0] - p[0])
            ok &= (e[0] * (Y - p[1]) - e[1] * (X - p[0])) * s_c >= 0
        return ok

    return _render(shape, fn, inside, outside, n)


def unit(angle: float) -> tuple[float, float]:
    return math.cos(angle), math.sin(angle)


@dataclass(frozen=True, slots=True)
class CornerCase:
    """One random corner of the benchmark: its image and its truth."""

    volts: Array
    vertex: tuple[float, float]
    sides: tuple[tuple[float, float], tuple[float, float]]
    inside: str
    window_centre: tuple[float, float]


def random_corner(rng: np.random.Generator, contrast: float, size: int = 36,
                  window: int = 18, offset: float = 1.5,
                  angles: tuple[float, float] = (60.0, 150.0)) -> CornerCase:
    """A corner with its vertex within ``offset`` px of the window centre, inside angle
    uniform in ``angles`` degrees, any orientation, ``contrast`` between the regions
    (which one is lighter is random), on a ``size`` x ``size`` image."""
    c = size // 2
    wc = (c - 0.5, c - 0.5) if window % 2 == 0 else (float(c), float(c))
    r = offset * math.sqrt(rng.uniform())
    phi = rng.uniform(0, 2 * math.pi)
    vertex = (wc[0] + r * math.cos(phi), wc[1] + r * math.sin(phi))
    opening = math.radians(rng.uniform(*angles))
    a0 = rng.uniform(0, 2 * math.pi)
    first, second = unit(a0), unit(a0 + opening)
    mid = rng.uniform(0.35, 0.65)
    light = bool(rng.integers(2))
    hi, lo = mid + contrast / 2, mid - contrast / 2
    inside, outside = (hi, lo) if light else (lo, hi)
    volts = wedge((size, size), vertex, first, second, inside, outside)
    return CornerCase(volts, vertex, (first, second), "light" if light else "dark", wc)
