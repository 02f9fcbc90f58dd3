"""The hand's pose in table coordinates (thesis 5.1.5, 5.1.7), apart from the frames'
array types (planexec.geometry.frames, which re-exports it) so that what only moves a
pose (the test doubles, the hardware protocols) imports no numpy."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class HandPose:
    """Pose of the hand's reference point in table coordinates (t.c.s.).

    The reference point is the midpoint between the touch sensors (5.1.5). The
    hand points down (fingers vertical, 5.1.7: every trajectory starts and ends
    so); ``yaw`` is the angle from the table x axis to the fingers' closing axis.
    """

    x: float
    y: float
    z: float
    yaw: float = 0.0

    def moved(self, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0,
              dyaw: float = 0.0) -> HandPose:
        return HandPose(self.x + dx, self.y + dy, self.z + dz, self.yaw + dyaw)
