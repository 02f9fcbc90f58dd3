"""Design data of the hand-eye hardware: what a robot engineer knows from the
drawings, shared by the simulator (to build it) and the robot side (to predict
where the hand-mark appears). Not truth about errors: the coordination error,
pot drift and noise live in the simulator alone.

Table coordinates (t.c.s.): origin at the centre of the table top, z up, the
table top (rubber pad surface) at z = 0, the table spanning
x, y in [-20 in, 20 in]. The camera stands off the -y edge, looking across the
table; the arm's base stands off the +y edge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from planexec.units import INCH

TABLE_SIZE = 40 * INCH
"""Side of the square table (40 in)."""
TABLE_HALF = TABLE_SIZE / 2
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


@dataclass(frozen=True, slots=True)
class HandGeometry:
    """The two-finger hand (2.1.4, fig. 6).

    Hand frame (h.c.s.): origin at the reference point, the midpoint between the
    touch sensors (5.1.5); x along the closing axis (finger 1 at -x, finger 2 at
    +x), z up, y = z cross x. The hand points down. Rotating the hand by ``yaw``
    about the vertical turns h.c.s. x to (cos yaw, sin yaw, 0) in t.c.s.
    """

    max_opening: float = 2.4 * INCH
    """Largest distance between the touch-sensor tips."""
    finger_width: float = 0.75 * INCH
    """Extent of a finger along h.c.s. y."""
    finger_thickness: float = 0.35 * INCH
    """From the touch-sensor tip to the finger's outer face (the hand-mark's plane)."""
    finger_length: float = 3.0 * INCH
    """Vertical extent of a finger below the palm."""
    sensor_height: float = 0.45 * INCH
    """Height of the touch sensors (and the reference point) above the fingertips."""
    mark_width: float = 0.5 * INCH
    """Hand-mark extent along h.c.s. y, centred on the finger."""
    mark_height: float = 0.8 * INCH
    """Hand-mark extent along z."""
    mark_bottom: float = 0.15 * INCH
    """Height of the hand-mark's lower edge above the fingertips."""

    def mark_corners(self, opening: float, finger: int) -> tuple[tuple[float, float, float], ...]:
        """The hand-mark's corners in h.c.s. for the given sensor-tip ``opening``:
        (lower -y, lower +y, upper +y, upper -y) on the outer face of ``finger`` (1 or 2)."""
        if finger not in (1, 2):
            raise ValueError("finger is 1 or 2")
        sign = -1.0 if finger == 1 else 1.0
        x = sign * (opening / 2 + self.finger_thickness)
        z0 = self.mark_bottom - self.sensor_height
        z1 = z0 + self.mark_height
        hw = self.mark_width / 2
        return ((x, -hw, z0), (x, hw, z0), (x, hw, z1), (x, -hw, z1))


HAND = HandGeometry()
"""The hand as built."""
