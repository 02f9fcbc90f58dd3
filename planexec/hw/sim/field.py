"""The coordination error (thesis 4.1.2, 6.4): where the hand really goes minus
where the arm model says it is. A smooth systematic field over the table plus
repeatability noise drawn per move (2.1.4: accuracy 0.1-0.2 in, repeatability
0.03-0.05 in; errors corrected up to 0.6 in).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from planexec.geometry.table import TABLE_HALF

Array = npt.NDArray[np.float64]

_MODES = 4
_GRID = 41


class CoordinationField:
    """A smooth 3-D error field e(x, y), seeded; max |e_xy| over the table is ``max_xy``.

    A sum of a constant bias and a few random plane waves of the given
    ``wavelength``, scaled on a grid over the table so its largest horizontal
    magnitude is exactly ``max_xy`` and its largest vertical one ``max_z``.
    """

    def __init__(self, max_xy: float, max_z: float, wavelength: float, seed: int) -> None:
        if max_xy < 0 or max_z < 0 or wavelength <= 0:
            raise ValueError("field magnitudes must be >= 0 and the wavelength > 0")
        rng = np.random.default_rng(seed)
        self._bias = rng.normal(size=3)
        angles = rng.uniform(0, 2 * math.pi, size=(3, _MODES))
        k = 2 * math.pi / wavelength * rng.uniform(0.6, 1.4, size=(3, _MODES))
        self._kx = k * np.cos(angles)
        self._ky = k * np.sin(angles)
        self._phase = rng.uniform(0, 2 * math.pi, size=(3, _MODES))
        self._amp = rng.normal(size=(3, _MODES))
        self._scale = np.ones(3)
        g = np.linspace(-TABLE_HALF, TABLE_HALF, _GRID)
        gx, gy = np.meshgrid(g, g)
        raw = self._raw(gx.ravel(), gy.ravel())
        xy = float(np.max(np.hypot(raw[:, 0], raw[:, 1])))
        z = float(np.max(np.abs(raw[:, 2])))
        self._scale = np.array([max_xy / xy if xy > 0 else 0.0] * 2
                               + [max_z / z if z > 0 else 0.0])

    def _raw(self, x: Array, y: Array) -> Array:
        x = np.atleast_1d(x)[:, None, None]
        y = np.atleast_1d(y)[:, None, None]
        waves = self._amp * np.sin(self._kx * x + self._ky * y + self._phase)
        return (self._bias + waves.sum(axis=-1)) * self._scale

    def __call__(self, x: float, y: float) -> Array:
        """The systematic error (dx, dy, dz) in metres at table point (x, y)."""
        return self._raw(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))[0]

    def grid(self, x: Array, y: Array) -> Array:
        """Errors (N, 3) at many points (for the evaluator and plots)."""
        return self._raw(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
