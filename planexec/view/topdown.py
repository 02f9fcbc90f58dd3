"""The table seen from above as a picture (``run --record``: one per measurement): the
cubes and the hand as the robot believes them (blue, solid), as they truly are (purple,
dashed; simulated runs) and the goal's true target (green, dashed). x to the right,
y up: the camera stands off the bottom edge."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from planexec.geometry.table import SQUARE_SIZE, TABLE_HALF
from planexec.units import INCH
from planexec.view.state import RunState

SIZE = 420
"""Picture side in pixels (the drawing area; bands above and below)."""
BELIEVED_BGR = (192, 101, 21)
TRUE_BGR = (170, 36, 142)
GOAL_BGR = (50, 125, 46)
GRID_BGR = (225, 225, 225)


def _bounds(state: RunState) -> tuple[float, float, float]:
    """(x0, y0, side) of the square shown: everything in it with 3 in to spare."""
    xs: list[float] = []
    ys: list[float] = []
    for p, _ in state.believed_cubes().values():
        xs.append(p["x"])
        ys.append(p["y"])
    if state.truth is not None:
        for c in state.truth["cubes"].values():
            xs.append(c[0])
            ys.append(c[1])
    if not xs:
        xs, ys = [0.0], [0.0]
    pad = 3 * INCH
    side = max(max(xs) - min(xs) + 2 * pad, max(ys) - min(ys) + 2 * pad, 8 * INCH)
    cx, cy = (max(xs) + min(xs)) / 2, (max(ys) + min(ys)) / 2
    return cx - side / 2, cy - side / 2, side


def _corners(x: float, y: float, size: float, yaw: float) -> list[tuple[float, float]]:
    h, c, s = size / 2, math.cos(yaw), math.sin(yaw)
    return [(x + a * c - b * s, y + a * s + b * c) for a, b in ((-h, -h), (h, -h), (h, h),
                                                                (-h, h))]


def draw_topdown(state: RunState, caption: str = "", goal_object: str | None = None,
                 goal_on: str | None = None) -> npt.NDArray[np.uint8]:
    """A BGR picture of ``state`` (see the module doc)."""
    import cv2

    x0, y0, side = _bounds(state)
    k = SIZE / side
    img = np.full((SIZE, SIZE, 3), 255, dtype=np.uint8)

    def px(x: float, y: float) -> tuple[int, int]:
        return int(round((x - x0) * k)), int(round((y0 + side - y) * k))

    g = math.ceil((x0 + TABLE_HALF) / SQUARE_SIZE) * SQUARE_SIZE - TABLE_HALF
    while g <= x0 + side:
        cv2.line(img, px(g, y0), px(g, y0 + side), GRID_BGR, 1)
        g += SQUARE_SIZE
    g = math.ceil((y0 + TABLE_HALF) / SQUARE_SIZE) * SQUARE_SIZE - TABLE_HALF
    while g <= y0 + side:
        cv2.line(img, px(x0, g), px(x0 + side, g), GRID_BGR, 1)
        g += SQUARE_SIZE

    def outline(pts: list[tuple[float, float]], colour: tuple[int, int, int],
                dashed: bool) -> None:
        corners = [px(*p) for p in pts]
        for a, b in zip(corners, corners[1:] + corners[:1], strict=True):
            if not dashed:
                cv2.line(img, a, b, colour, 2, cv2.LINE_AA)
                continue
            n = max(2, int(math.dist(a, b) // 6))
            for i in range(0, n, 2):
                p = (a[0] + (b[0] - a[0]) * i // n, a[1] + (b[1] - a[1]) * i // n)
                q = (a[0] + (b[0] - a[0]) * (i + 1) // n, a[1] + (b[1] - a[1]) * (i + 1) // n)
                cv2.line(img, p, q, colour, 2, cv2.LINE_AA)

    def label(x: float, y: float, text: str, colour: tuple[int, int, int],
              line: int = 0) -> None:  # line: stacked labels of cubes one over another
        at = px(x, y)
        cv2.putText(img, text, (at[0], at[1] + 14 * line), cv2.FONT_HERSHEY_SIMPLEX, 0.45,
                    colour, 1, cv2.LINE_AA)

    truth = state.truth
    if truth is not None and truth.get("target"):
        tx, ty = truth["target"]
        size = state.sizes.get(goal_object or "", INCH)
        bottom = truth["cubes"].get(goal_on or "")
        outline(_corners(tx, ty, size, bottom[3] if bottom else 0.0), GOAL_BGR, True)
        label(tx + size / 2, ty + size / 2, "goal", GOAL_BGR)
    if truth is not None:
        for i, (name, c) in enumerate(truth["cubes"].items()):
            size = state.sizes.get(name, INCH)
            outline(_corners(c[0], c[1], size, c[3]), TRUE_BGR, True)
            label(c[0] + size / 2, c[1] - size / 2 - 0.3 * INCH, f"{name} true", TRUE_BGR, i)
        hx, hy = truth["hand"][:2]
        cv2.circle(img, px(hx, hy), 6, TRUE_BGR, 1, cv2.LINE_AA)
    for i, (name, (p, size)) in enumerate(state.believed_cubes().items()):
        outline(_corners(p["x"], p["y"], size, p.get("yaw", 0.0)), BELIEVED_BGR, False)
        label(p["x"] - size / 2, p["y"] + size / 2 + 0.1 * INCH, f"{name} believed",
              BELIEVED_BGR, -i)
    if state.hand is not None:
        h = state.hand
        cv2.drawMarker(img, px(h["x"], h["y"]), BELIEVED_BGR, cv2.MARKER_CROSS, 14, 2)
    legend = np.full((40, SIZE, 3), 32, dtype=np.uint8)
    for (text, colour), at in zip((("believed (solid)", (250, 180, 100)),
                                   ("true (dashed)", (230, 140, 220)),
                                   ("goal target (true)", (120, 220, 120)),
                                   ("+ hand (arm)  o hand (true)", (230, 230, 230))),
                                  ((6, 15), (176, 15), (6, 33), (176, 33)), strict=True):
        cv2.putText(legend, text, at, cv2.FONT_HERSHEY_SIMPLEX, 0.42, colour, 1, cv2.LINE_AA)
    band = np.full((24, SIZE, 3), 32, dtype=np.uint8)
    cv2.putText(band, (caption or f"{state.t:.1f} s")[:64], (6, 17),
                cv2.FONT_HERSHEY_SIMPLEX, 0.45, (255, 255, 255), 1, cv2.LINE_AA)
    foot = np.full((18, SIZE, 3), 255, dtype=np.uint8)
    cv2.putText(foot, "camera side (-y); grid: 4 in table squares", (6, 13),
                cv2.FONT_HERSHEY_SIMPLEX, 0.38, (120, 120, 120), 1, cv2.LINE_AA)
    return np.vstack((band, img, foot, legend))


__all__ = ["draw_topdown"]
