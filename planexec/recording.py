"""``planexec run --record DIR``: the camera frames the robot looked at.

OUTSIDE the wall (like the evaluator): a trace sink that, when the trace shows a
window read, grabs the simulator's current frame (``sim.truth.frame()``, the
noiseless image the read sampled) and notes the window; skills' ``feature``
records add what the corner-finder found. Every feedback measurement (a saved
Result with ``max_abs``) becomes one PNG of the frame with the windows read on it,
the features found, the cubes labelled, a legend and the measured error against its
threshold, and one PNG of the table seen from above (believed against true,
planexec.view.topdown); the whole run becomes an animated GIF with a bar of simulated
time. The cube labels, the world model and the truth come from the harness' records
(planexec.view.observe). Files are written to a temporary folder beside DIR
(``.DIR.XXXX.tmp``) and renamed into place at the end, so a failed run leaves nothing
half-written; the folder is removed on every exit path (one a killed run left is
removed by the next recording into DIR).
"""

from __future__ import annotations

import logging
import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from planexec.fileio import temp_folder
from planexec.progress import result_dict
from planexec.units import INCH
from planexec.view.observe import grey_frame
from planexec.view.state import image_points

log = logging.getLogger(__name__)

SCALE = 2
"""Pixels per raster unit in the pictures."""
GIF_FRAMES = 240
"""Most frames kept for the GIF (evenly thinned beyond that)."""
GIF_MS = 250
"""Milliseconds per GIF frame."""

WINDOW_BGR = (0, 200, 255)
FOUND_BGR = (0, 0, 255)
SIDE_BGR = (0, 255, 0)
MISSED_BGR = (255, 0, 255)
PREDICTED_BGR = (255, 255, 0)
FEATURE_KINDS = ("feature", "find_hand", "measurement")
"""Trace records of skills that say where the corner-finder looked and what it found
(image coordinates): ``predicted`` and ``found`` points, or FIND_HAND's ``right``/``left``."""


@dataclass
class _View:
    """One distinct frame and what was looked for in it."""

    frame: npt.NDArray[np.uint8]
    """The frame as 8-bit grey (volts scaled to the frame's brightest)."""
    t: float
    step: str
    windows: list[tuple[float, float, int, int]] = field(default_factory=list)
    features: list[dict[str, Any]] = field(default_factory=list)
    labels: dict[str, list[float]] = field(default_factory=dict)
    """Cube name -> where its top face truly is in the frame (image x, y)."""


def _window(value: Any) -> tuple[float, float, int, int] | None:
    """A window from a trace value: {x, y, width, height} or [x, y, w, h]."""
    if isinstance(value, dict) and "x" in value and "y" in value:
        return (float(value["x"]), float(value["y"]), int(value.get("width", 18)),
                int(value.get("height", 18)))
    if isinstance(value, list | tuple) and len(value) >= 2:
        w = int(value[2]) if len(value) > 2 else 18
        h = int(value[3]) if len(value) > 3 else w
        return float(value[0]), float(value[1]), w, h
    return None


LEGEND = (("window read", WINDOW_BGR), ("predicted", PREDICTED_BGR), ("found", FOUND_BGR),
          ("corner sides", SIDE_BGR), ("not found", MISSED_BGR))
BAND_BGR = (32, 32, 32)


def _band(width: int, lines: list[str], height: int = 16) -> npt.NDArray[np.uint8]:
    """A dark band with white text lines: readable over any frame."""
    import cv2

    band = np.full((4 + height * len(lines), width, 3), BAND_BGR, dtype=np.uint8)
    for i, line in enumerate(lines):
        cv2.putText(band, line[: width // 7], (4, height * (i + 1) - 2),
                    cv2.FONT_HERSHEY_PLAIN, 0.9, (255, 255, 255), 1, cv2.LINE_AA)
    return band


def _legend(width: int) -> npt.NDArray[np.uint8]:
    import cv2

    band = np.full((20, width, 3), BAND_BGR, dtype=np.uint8)
    x = 4
    for text, colour in LEGEND:
        cv2.rectangle(band, (x, 7), (x + 12, 12), colour, -1)
        cv2.putText(band, text, (x + 16, 14), cv2.FONT_HERSHEY_PLAIN, 0.8, (230, 230, 230), 1,
                    cv2.LINE_AA)
        x += 24 + 8 * len(text)
    return band


def _progress(width: int, fraction: float) -> npt.NDArray[np.uint8]:
    """A bar of simulated time: how far into the run the frame is."""
    bar = np.full((6, width, 3), (70, 70, 70), dtype=np.uint8)
    bar[:, : int(round(width * min(max(fraction, 0.0), 1.0)))] = (0, 200, 255)
    return bar


def draw(view: _View, caption: str = "", details: list[str] | None = None,
         progress: float | None = None) -> npt.NDArray[np.uint8]:
    """A BGR picture of a frame with its windows (orange), predicted points (cyan
    crosses), found features (red circles, green sides), misses (magenta) and the cubes
    labelled; the caption and ``details`` on a dark band above, a legend below, and with
    ``progress`` (0-1) a bar of simulated time under it all."""
    import cv2

    grey = view.frame
    img = cv2.cvtColor(cv2.resize(grey, None, fx=SCALE, fy=SCALE,
                                  interpolation=cv2.INTER_NEAREST), cv2.COLOR_GRAY2BGR)

    def px(x: float, y: float) -> tuple[int, int]:
        return int(round((x + 0.5) * SCALE)), int(round((y + 0.5) * SCALE))

    for x, y, w, h in view.windows:
        x0, y0 = round(x) - w // 2, round(y) - h // 2
        cv2.rectangle(img, px(x0 - 0.5, y0 - 0.5), px(x0 + w - 0.5, y0 + h - 0.5),
                      WINDOW_BGR, 1)
    for f in view.features:
        for x, y in image_points(f.get("predicted")):
            c = px(x, y)
            cv2.drawMarker(img, c, PREDICTED_BGR, cv2.MARKER_CROSS, 7, 1)
        found = f.get("found")
        if isinstance(found, dict) and "vertex" in found:
            vx, vy = (float(v) for v in found["vertex"])
            for side in found.get("sides") or []:
                cv2.line(img, px(vx, vy), px(vx + 12.0 * side[0], vy + 12.0 * side[1]),
                         SIDE_BGR, 1, cv2.LINE_AA)
            cv2.circle(img, px(vx, vy), 4, FOUND_BGR, 1, cv2.LINE_AA)
        elif f.get("kind") == "find_hand":
            for x, y in image_points(f.get("right")) + image_points(f.get("left")):
                cv2.circle(img, px(x, y), 4, FOUND_BGR, 1, cv2.LINE_AA)
        elif found:
            for x, y in image_points(found):
                cv2.circle(img, px(x, y), 4, FOUND_BGR, 1, cv2.LINE_AA)
        else:
            for x, y in image_points(f.get("predicted")):
                cv2.circle(img, px(x, y), 9, MISSED_BGR, 1, cv2.LINE_AA)
            win = _window(f.get("window"))
            if win is not None:  # a query that found nothing
                x, y, w, h = win
                cv2.rectangle(img, px(x - w / 2, y - h / 2), px(x + w / 2, y + h / 2),
                              MISSED_BGR, 1)
    for name, (x, y) in view.labels.items():
        at = px(x, y)
        if 0 <= at[0] < img.shape[1] and 0 <= at[1] < img.shape[0]:
            (tw, th), _ = cv2.getTextSize(name, cv2.FONT_HERSHEY_SIMPLEX, 0.5, 1)
            org = (at[0] - tw // 2, at[1] + th // 2)
            cv2.rectangle(img, (org[0] - 3, org[1] - th - 3), (org[0] + tw + 3, org[1] + 4),
                          BAND_BGR, -1)
            cv2.putText(img, name, org, cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1,
                        cv2.LINE_AA)
    width = img.shape[1]
    parts = [_band(width, [caption or f"{view.t:.1f} s  {view.step}", *(details or [])]), img,
             _legend(width)]
    if progress is not None:
        parts.append(_progress(width, progress))
    return np.vstack(parts)


def _viewer_notes(recorder: Any) -> _Notes:
    notes = recorder.__dict__.get("_notes")
    if notes is None:
        notes = recorder.__dict__["_notes"] = _Notes()
    return notes


@dataclass
class _Notes:
    """What the recorder keeps of the harness' records for its captions and the
    top-down pictures."""

    state: Any = None
    thresholds: dict[str, float] = field(default_factory=dict)
    """Step path -> the ``threshold`` argument it was called with."""
    t_end: float = 0.0

    def __post_init__(self) -> None:
        from planexec.view.state import RunState

        self.state = RunState()


class Recorder:
    """A trace sink recording the frames a simulated run looked at into ``out_dir``.

    ``frame`` returns the simulator's current frame (``sim.truth.frame``); the same
    array object is returned while nothing in view changes, which is how reads of
    one frame are grouped.
    """

    def __init__(self, out_dir: str | Path, frame: Any) -> None:
        self.out_dir = Path(out_dir)
        self._frame = frame
        self._tmp = temp_folder(self.out_dir)  # .DIR.XXXX.tmp beside DIR
        self.views: list[_View] = []
        self.pngs: list[str] = []
        self._last: Any = None
        self._step = ""
        self.closed = False

    def _current(self, t: float) -> _View:
        frame = self._frame()
        if not self.views or self._last is not frame:
            self._last = frame
            self.views.append(_View(grey_frame(frame), t, self._step))
        return self.views[-1]

    def write(self, record: dict[str, Any]) -> None:
        kind = record.get("kind")
        t = float(record.get("t", 0.0))
        notes = _viewer_notes(self)
        notes.t_end = max(notes.t_end, t)
        notes.state.feed(record)
        if kind == "frame" and self.views:  # the harness' record of the frame just read
            self.views[-1].labels = dict(record.get("cubes") or {})
        if kind == "step_start" and "skill" in record:
            self._step = f"{record['step']}"
            args = result_dict(record.get("args")) or {}
            if isinstance(args.get("threshold"), int | float):
                notes.thresholds[record["step"]] = float(args["threshold"])
        elif (kind == "hardware" and record.get("part") == "camera"
              and record.get("command") == "read_window"):
            command_args = record.get("args") or []
            win = _window(command_args[0]) if command_args else None
            view = self._current(t)
            if win is not None:
                view.windows.append(win)
        elif kind in FEATURE_KINDS:
            self._current(t).features.append(record)
        elif kind == "saved":
            value = result_dict(record.get("value"))
            if value is not None and "max_abs" in value and self.views:
                self._measurement(record, value)

    def _measurement(self, record: dict[str, Any], value: dict[str, Any]) -> None:
        import cv2

        from planexec.view.topdown import draw_topdown

        view = self.views[-1]
        notes = _viewer_notes(self)
        n = len(self.pngs) + 1
        err = float(value["max_abs"]) / INCH
        step = str(record.get("step", ""))
        threshold = notes.thresholds.get(step)
        which = "threshold"
        if threshold is None:  # the step has none of its own: the plan's parameter
            threshold, which = notes.state.params.get("threshold"), "plan threshold"
        caption = f"#{n}  {record.get('t', 0):.1f} s  {step}"
        line = f"measured error {err:.3f} in (dx {float(value.get('dx', 0)) / INCH:+.3f}, " \
               f"dy {float(value.get('dy', 0)) / INCH:+.3f})"
        if isinstance(threshold, int | float):
            line += (f"  {which} {threshold / INCH:.3f} in: "
                     + ("within" if err * INCH < threshold else "over"))
        name = f"measurement_{n:03d}.png"
        cv2.imwrite(str(self._tmp / name), draw(view, caption, [line]))
        cv2.imwrite(str(self._tmp / f"topdown_{n:03d}.png"),
                    draw_topdown(notes.state, f"#{n}  {record.get('t', 0):.1f} s  {err:.3f} in"))
        self.pngs.append(name)

    def close(self) -> None:
        """Write the GIF and move everything into ``out_dir`` (replacing its old
        recording files); nothing is left behind on failure."""
        if self.closed:
            return
        self.closed = True
        try:
            if self.views:
                self._gif(self._tmp / "run.gif")
            self.out_dir.mkdir(parents=True, exist_ok=True)
            for p in sorted(self._tmp.iterdir()):
                os.replace(p, self.out_dir / p.name)
        finally:
            shutil.rmtree(self._tmp, ignore_errors=True)

    def discard(self) -> None:
        """Drop everything recorded (a run that could not finish)."""
        self.closed = True
        shutil.rmtree(self._tmp, ignore_errors=True)

    def _gif(self, path: Path) -> None:
        from PIL import Image

        views = self.views
        if len(views) > GIF_FRAMES:
            keep = np.linspace(0, len(views) - 1, GIF_FRAMES).round().astype(int)
            views = [views[i] for i in sorted(set(keep.tolist()))]
        end = max(_viewer_notes(self).t_end, views[-1].t, 1e-9)
        frames = [Image.fromarray(draw(v, progress=v.t / end)[:, :, ::-1].copy())
                  for v in views]
        part = path.with_suffix(".part")
        frames[0].save(part, format="GIF", save_all=True, append_images=frames[1:],
                       duration=GIF_MS, loop=0)
        os.replace(part, path)


__all__ = ["Recorder", "draw"]
