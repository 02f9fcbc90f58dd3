"""Design data of the two-finger hand (2.1.4, fig. 6) in hand coordinates (h.c.s.).

What a robot engineer knows from the drawings, shared by the simulator (to build the
hand) and the robot side (to predict where the hand-mark appears). Not truth about
errors: the coordination error, pot drift and noise live in the simulator alone.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planexec.geometry.frames import HandPoint
from planexec.units import INCH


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

    def mark_corners(self, opening: float, finger: int) -> HandPoint:
        """The hand-mark's corners (4, 3) in h.c.s. for the given sensor-tip ``opening``:
        (lower -y, lower +y, upper +y, upper -y) on the outer face of ``finger`` (1 or 2)."""
        if finger not in (1, 2):
            raise ValueError("finger is 1 or 2")
        sign = -1.0 if finger == 1 else 1.0
        x = sign * (opening / 2 + self.finger_thickness)
        z0 = self.mark_bottom - self.sensor_height
        z1 = z0 + self.mark_height
        hw = self.mark_width / 2
        return HandPoint(np.array([(x, -hw, z0), (x, hw, z0), (x, hw, z1), (x, -hw, z1)]))


HAND = HandGeometry()
"""The hand as built."""
