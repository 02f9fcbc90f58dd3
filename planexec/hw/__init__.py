"""Hardware: the protocols the robot side uses, and their DART simulation.

Importing this package is cheap: the simulator (and dartpy) load only when
``planexec.hw.sim`` is imported.
"""

from planexec.hw.protocols import (
    Arm,
    Camera,
    Clock,
    GripResult,
    Hand,
    MoveResult,
    PotReading,
    TouchResult,
)
from planexec.hw.window import FRAME_SHAPE, Clips, ImageSource, Window

__all__ = [
    "Arm", "Camera", "Clips", "Clock", "FRAME_SHAPE", "GripResult", "Hand",
    "ImageSource", "MoveResult", "PotReading", "TouchResult", "Window",
]
