"""The corner-finder's debugging picture, like thesis fig. 25: the window's intensity
map, the boundary points followed, the fitted lines and the feature found.

OpenCV is imported only when a picture is drawn.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from planexec.perception.corner.types import FindResult

log = logging.getLogger(__name__)

Image = npt.NDArray[np.uint8]


def _px(x: float, y: float, scale: int) -> tuple[int, int]:
    return int(round((x + 0.5) * scale)), int(round((y + 0.5) * scale))


def render_trace(trace: Any, scale: int = 24, digits: bool = True) -> Image:
    """A BGR picture of one analysed window (a ``findimag.WindowTrace``)."""
    import cv2

    win = trace.window
    if trace.intensities is None:
        grey = np.zeros((win.height, win.width), dtype=np.uint8)
    else:
        grey = (trace.intensities.astype(np.uint16) * 17).astype(np.uint8)
    img = cv2.cvtColor(cv2.resize(grey, None, fx=scale, fy=scale,
                                  interpolation=cv2.INTER_NEAREST), cv2.COLOR_GRAY2BGR)
    ox, oy = win.origin
    if digits and trace.intensities is not None and scale >= 16:
        for i, row in enumerate(trace.intensities):
            for j, v in enumerate(row):
                colour = (0, 0, 0) if v > 7 else (200, 200, 200)
                cv2.putText(img, f"{v:X}", (j * scale + scale // 3, i * scale + 2 * scale // 3),
                            cv2.FONT_HERSHEY_PLAIN, scale / 24.0, colour, 1, cv2.LINE_AA)
    for b in trace.boundaries:
        for x, y in zip(b.xs.tolist(), b.ys.tolist(), strict=True):
            cv2.circle(img, _px(x, y, scale), max(2, scale // 6), (255, 160, 0), 1,
                       cv2.LINE_AA)
    reach = 2.0 * max(win.width, win.height)
    for fit in trace.fits:
        vx, vy = fit.vertex
        if fit.is_line:
            (dx, dy) = fit.dir_a
            a = _px(vx - reach * dx, vy - reach * dy, scale)
            b = _px(vx + reach * dx, vy + reach * dy, scale)
            cv2.line(img, a, b, (0, 200, 0), 1, cv2.LINE_AA)
        else:
            for dx, dy in (fit.dir_a, fit.dir_b):
                cv2.line(img, _px(vx, vy, scale), _px(vx + reach * dx, vy + reach * dy, scale),
                         (0, 200, 0), 1, cv2.LINE_AA)
    for f in trace.features:
        cx, cy = _px(f.vertex[0] - ox, f.vertex[1] - oy, scale)
        cv2.drawMarker(img, (cx, cy), (0, 0, 255), cv2.MARKER_CROSS, scale, 2)
    label = f"{win.x:.1f},{win.y:.1f} clips {trace.clips} maxima {trace.maxima}: {trace.outcome}"
    band = np.full((max(24, scale), img.shape[1], 3), 255, dtype=np.uint8)
    cv2.putText(band, label[: img.shape[1] // 7], (4, band.shape[0] - 8),
                cv2.FONT_HERSHEY_PLAIN, 0.9, (0, 0, 0), 1, cv2.LINE_AA)
    return np.vstack((img, band))


def render(result: FindResult, scale: int = 24, digits: bool = True) -> Image:
    """All windows the call analysed, side by side, in order."""
    pics = [render_trace(t, scale, digits) for t in result.traces]
    if not pics:
        return np.full((scale, scale, 3), 255, dtype=np.uint8)
    h = max(p.shape[0] for p in pics)
    pad = [np.vstack((p, np.full((h - p.shape[0], p.shape[1], 3), 255, np.uint8)))
           for p in pics]
    gap = np.full((h, 6, 3), 255, dtype=np.uint8)
    row: list[Image] = []
    for p in pad:
        row.extend((p, gap))
    return np.hstack(row[:-1])


def write_debug_png(result: FindResult, path: str | Path, scale: int = 24,
                    digits: bool = True) -> Path:
    """Write the fig. 25 picture of a find_feature call to ``path`` (PNG)."""
    import cv2

    out = Path(path)
    if not cv2.imwrite(str(out), render(result, scale, digits)):
        raise OSError(f"could not write {out}")
    log.debug("corner-finder debug picture written to %s", out)
    return out
