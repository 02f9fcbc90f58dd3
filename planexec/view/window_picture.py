"""``planexec view TRACE --window N -o win.png``: the corner-finder's own picture of one
window read (thesis fig. 25: the intensity map, the boundary points followed, the fitted
lines, the feature found), from the pixels the trace holds (``window`` records, written
with ``run --frames``, ``--html``, ``--serve``, ``--mcap`` or ``--record``).

Reads are numbered 1, 2, ... in the order of the trace's window reads (the replay page
shows the numbers). FINDIMAG reads a window twice, with open clips and then with the
clips SETCLIP chose (3.2.2); the pair N belongs to is analysed again exactly as read.
The trace does not say which feature the skill asked for, so the analysis uses the
default query (any corner, every SLICE bound): its boundaries and fits are the ones the
skill's analysis saw for that bound set; which feature it accepted is in its own record.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from planexec.errors import InputError


def _reads(records: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    return [r for r in records if r.get("kind") == "hardware" and r.get("part") == "camera"
            and r.get("command") == "read_window"]


def _same_window(a: dict[str, Any], b: dict[str, Any]) -> bool:
    return (a.get("args") or [None])[0] == (b.get("args") or [None])[0]


def _open(r: dict[str, Any]) -> bool:
    clips = (r.get("args") or [None, None])[1] or {}
    return clips.get("tclip") == 0 and clips.get("bclip") == 7


def window_pair(records: Sequence[dict[str, Any]], n: int) -> tuple[list[int], dict[str, Any]]:
    """The read numbers FINDIMAG read read ``n`` with (itself and its partner), and the
    hardware record of ``n``. InputError for a number the trace does not have."""
    reads = _reads(records)
    if not 1 <= n <= len(reads):
        raise InputError(f"--window {n}: the trace has {len(reads)} window reads "
                         f"(numbered 1 to {len(reads)})")
    rec = reads[n - 1]
    if _open(rec) and n < len(reads) and _same_window(rec, reads[n]):
        return [n, n + 1], rec
    if n > 1 and _open(reads[n - 2]) and _same_window(rec, reads[n - 2]) and not _open(rec):
        return [n - 1, n], rec
    return [n], rec


class _Replay:
    """An image source that returns the recorded reads in order."""

    def __init__(self, arrays: list[Any], frame_shape: tuple[int, int]) -> None:
        self._arrays = arrays
        self._next = 0
        self.frame_shape = frame_shape

    def read_window(self, window: Any, clips: Any) -> Any:
        out = self._arrays[min(self._next, len(self._arrays) - 1)]
        self._next += 1
        return out


def window_picture(records: Sequence[dict[str, Any]], n: int, scale: int = 24) -> Any:
    """The BGR picture of read ``n`` re-analysed (see the module doc)."""
    import numpy as np

    from planexec.hw.window import FRAME_SHAPE, Clips, Window
    from planexec.perception.corner.findimag import Reader, analyse
    from planexec.perception.corner.types import FeatureQuery
    from planexec.perception.debug import render_trace
    from planexec.view.observe import pixels_from_hex

    numbers, rec = window_pair(records, n)
    pixels = {r["read"]: r for r in records if r.get("kind") == "window"}
    if not pixels:
        raise InputError("the trace holds no window pixels: run with --frames (or --html, "
                         "--serve, --mcap, --record) to record them")
    missing = [k for k in numbers if k not in pixels]
    if missing:
        raise InputError(f"--window {n}: read {missing[0]} failed or has no pixels in the "
                         "trace")
    arrays = [pixels_from_hex(pixels[k]["pixels"], pixels[k]["width"], pixels[k]["height"])
              for k in numbers]
    a = rec["args"][0]
    window = Window(float(a["x"]), float(a["y"]), int(a["width"]), int(a["height"]))
    reader = Reader(_Replay(arrays, FRAME_SHAPE))
    analyse(reader, window, FeatureQuery(), may_recenter=False, searching=False)
    trace = reader.traces[0]
    last = pixels[numbers[-1]]
    if last.get("clips"):
        trace.clips = Clips(int(last["clips"]["tclip"]), int(last["clips"]["bclip"]))
    img = render_trace(trace, scale)
    return _caption(img, f"read {'+'.join(map(str, numbers))} at t {rec['t']:.3f} s, "
                         f"{rec.get('step', '')}", np)


def _caption(img: Any, text: str, np: Any) -> Any:
    import cv2

    band = np.full((22, img.shape[1], 3), 32, dtype=np.uint8)
    cv2.putText(band, text[: img.shape[1] // 7], (4, 15), cv2.FONT_HERSHEY_PLAIN, 0.9,
                (255, 255, 255), 1, cv2.LINE_AA)
    return np.vstack((band, img))


def write_window_picture(trace: str | Path, n: int, out: str | Path) -> Path:
    """Write the picture of read ``n`` of the trace file to ``out`` (PNG)."""
    import cv2

    from planexec.exec.trace import read_trace
    from planexec.view.files import atomic_output

    img = window_picture(list(read_trace(trace)), n)
    ok, png = cv2.imencode(".png", img)
    if not ok:  # pragma: no cover
        raise OSError(f"could not encode {out}")
    with atomic_output(out, "wb") as f:
        f.write(png.tobytes())
    return Path(out)


__all__ = ["window_pair", "window_picture", "write_window_picture"]
