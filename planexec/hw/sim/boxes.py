"""What the eye sees of the DART world: boxes for the cubes, the fingers (light),
the black hand-marks on the fingers' outer faces (2.1.4) and the palm and
wrist near the hand, in their true poses.
"""

from __future__ import annotations

import numpy as np

from planexec.geometry.hand import HandGeometry
from planexec.hw.sim.render import FaceVolts, RenderBox
from planexec.hw.sim.world import PALM_THICKNESS, Handles, block_parts
from planexec.units import INCH

FINGER_VOLTS = 0.85
"""The fingers are light (the hand-mark stands out against them)."""
MARK_VOLTS = 0.04
"""The hand-mark is painted black."""
PALM_VOLTS = (0.55, 0.55, 0.60, 0.60, 0.70, 0.40)
WRIST_VOLTS = (0.35, 0.35, 0.40, 0.40, 0.45, 0.30)
MARK_THICKNESS = 0.2e-3


def _pose(body: object) -> tuple[np.ndarray, np.ndarray]:
    m = body.getWorldTransform().matrix()  # type: ignore[attr-defined]
    return m[:3, 3].copy(), m[:3, :3].copy()


def scene_boxes(h: Handles, faces: dict[str, FaceVolts], sizes: dict[str, float],
                hand: HandGeometry, wrist_length: float,
                holes: dict[str, tuple[float, float]] | None = None) -> list[RenderBox]:
    """The render boxes of the current world state (a holed block: its floor and walls)."""
    out: list[RenderBox] = []
    for name, body in h.cube_bodies.items():
        c, r = _pose(body)
        hole, depth = (holes or {}).get(name, (0.0, 0.0))
        for i, (extent, offset) in enumerate(block_parts(sizes[name], hole, depth)):
            out.append(RenderBox(name if i == 0 else f"{name}_{i}", c + r @ np.asarray(offset),
                                 r, np.asarray(extent) / 2, faces[name]))
    finger_z = (hand.finger_length - 2 * hand.sensor_height) / 2
    mark_z = hand.mark_bottom - hand.sensor_height + hand.mark_height / 2
    for i, body in enumerate(h.fingers, start=1):
        c, r = _pose(body)
        sign = -1.0 if i == 1 else 1.0
        centre = c + r @ np.array([sign * hand.finger_thickness / 2, 0.0, finger_z])
        out.append(RenderBox(f"finger{i}", centre, r,
                             np.array([hand.finger_thickness / 2, hand.finger_width / 2,
                                       hand.finger_length / 2]), (FINGER_VOLTS,) * 6))
        mark = c + r @ np.array([sign * (hand.finger_thickness + MARK_THICKNESS / 2), 0.0,
                                 mark_z])
        out.append(RenderBox(f"handmark{i}", mark, r,
                             np.array([MARK_THICKNESS / 2, hand.mark_width / 2,
                                       hand.mark_height / 2]), (MARK_VOLTS,) * 6))
    c, r = _pose(h.palm)
    top = hand.finger_length - hand.sensor_height
    palm_x = hand.max_opening + 2 * hand.finger_thickness + 0.3 * INCH
    out.append(RenderBox("palm", c + r @ np.array([0.0, 0.0, top + PALM_THICKNESS / 2]), r,
                         np.array([palm_x / 2, 0.5 * INCH, PALM_THICKNESS / 2]), PALM_VOLTS))
    wrist_h = wrist_length - top - PALM_THICKNESS
    out.append(RenderBox("wrist", c + r @ np.array([0.0, 0.0, top + PALM_THICKNESS
                                                    + wrist_h / 2]), r,
                         np.array([0.4 * INCH, 0.4 * INCH, wrist_h / 2]), WRIST_VOLTS))
    return out
