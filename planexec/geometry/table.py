"""The table and the cubes on it: design data in table coordinates (t.c.s.).

Table coordinates: origin at the centre of the table top, z up, the table top (rubber
pad surface) at z = 0, the table spanning x, y in [-20 in, 20 in]. The camera stands
off the -y edge, looking across the table; the arm's base stands off the +y edge.
What a robot engineer knows from the drawings, shared by the simulator (to build the
table) and the robot side (to name its squares): not truth about errors.
"""

from __future__ import annotations

import math

from planexec.units import INCH

TABLE_SIZE = 40 * INCH
"""Side of the square table (40 in)."""
TABLE_HALF = TABLE_SIZE / 2
"""The table spans x, y in [-TABLE_HALF, TABLE_HALF]."""
SQUARE_SIZE = 4 * INCH
"""Side of a table square for image corrections (5.1.5)."""
SQUARES_PER_SIDE = 10

CUBE_SIZES = (1.25 * INCH, 1.50 * INCH)
"""The thesis' cubes (6.4)."""


def table_square(x: float, y: float) -> tuple[int, int]:
    """Index (i, j) of the 4-inch square under table point (x, y), clamped to the table."""
    def idx(v: float) -> int:
        return min(SQUARES_PER_SIDE - 1, max(0, math.floor((v + TABLE_HALF) / SQUARE_SIZE)))
    return idx(x), idx(y)


def square_centre(i: int, j: int) -> tuple[float, float]:
    """Table coordinates of the centre of square (i, j)."""
    return (-TABLE_HALF + (i + 0.5) * SQUARE_SIZE, -TABLE_HALF + (j + 0.5) * SQUARE_SIZE)


def fold_yaw(a: float) -> float:
    """A cube's yaw folded into [-pi/4, pi/4): its four vertical faces look alike."""
    return (a + math.pi / 4) % (math.pi / 2) - math.pi / 4


def footprint(x: float, y: float, yaw: float, size: float) -> list[tuple[float, float]]:
    """A cube's footprint: its four corners on the table, counter-clockwise seen from above
    (centre (x, y), edge ``size``, ``yaw`` of one face normal from the x axis)."""
    h = size / 2
    c, s = math.cos(yaw), math.sin(yaw)
    return [(x + c * u - s * v, y + s * u + c * v) for u, v in ((h, h), (-h, h), (-h, -h),
                                                                  (h, -h))]


def segment_distance(p: tuple[float, float], a: tuple[float, float],
                     b: tuple[float, float]) -> float:
    """The distance from point ``p`` to the segment from ``a`` to ``b`` (any plane)."""
    ax, ay = b[0] - a[0], b[1] - a[1]
    length2 = ax * ax + ay * ay
    if length2 == 0.0:
        return math.dist(p, a)
    t = ((p[0] - a[0]) * ax + (p[1] - a[1]) * ay) / length2
    t = min(1.0, max(0.0, t))
    return math.dist(p, (a[0] + t * ax, a[1] + t * ay))
