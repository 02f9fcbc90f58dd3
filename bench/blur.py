"""The simulated vidicon's blurs in a STACK run: numpy (planexec.hw.sim.render.gaussian_blur)
against OpenCV's GaussianBlur, side by side on the very images a run blurs.

Runs ``plans/stack.yaml`` once in this process, keeping a copy of every whole image the
renderer blurs (the frames' in-focus blur, the layers' defocus blurs; a region render's
partial blurs, planexec.hw.sim.render.blurred_part, are not kept), then times each
blur both ways, interleaved, the least of ``--repeat`` rounds per image; and the import
of cv2 in fresh processes (with numpy already imported: what a run paid for OpenCV).

- ``frame_us``: one frame's blur (median over the run's frames), numpy and cv2;
- ``layers_us``: one layer's blur, colour and alpha (median over the run's layers);
- ``run_blur_ms``: all the run's blurs, each way; ``cv2_import_ms``: OpenCV's import
  (least of ``--repeat`` fresh processes); ``run_ms_with_import``: cv2's blurs plus its
  import, against numpy's blurs (what a single run pays either way).

Prints one JSON object on its last line.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from planexec.hw.sim import render

ROOT = Path(__file__).resolve().parent.parent
Call = tuple[str, np.ndarray, float, int]
"""(what, image, sigma, radius): ``frame`` (edge border) or ``layer`` (mirrored, a
colour-and-alpha stack)."""


def record_stack_run() -> list[Call]:
    """The images a STACK run blurs, in order."""
    calls: list[Call] = []
    blur = render.gaussian_blur

    def keeping(image: np.ndarray, sigma: float, radius: int, border: str) -> np.ndarray:
        what = "frame" if border == "edge" else "layer"
        calls.append((what, image.copy(), sigma, radius))
        return blur(image, sigma, radius, border)  # type: ignore[arg-type]

    from planexec.cli import main
    render.gaussian_blur = keeping  # type: ignore[assignment]
    try:
        main(["run", "-q", str(ROOT / "plans" / "stack.yaml")])
    finally:
        render.gaussian_blur = blur
    return calls


def _numpy(call: Call) -> None:
    what, image, sigma, radius = call
    render.gaussian_blur(image.copy(), sigma, radius, "edge" if what == "frame" else "symmetric")


def _cv2(call: Call) -> None:
    what, image, sigma, radius = call
    k = 2 * radius + 1
    if what == "frame":
        cv2.GaussianBlur(image, (k, k), sigma, borderType=cv2.BORDER_REPLICATE)
        return
    for layer in image:  # the renderer blurred colour and alpha one after the other
        cv2.GaussianBlur(layer, (k, k), sigma, borderType=cv2.BORDER_REFLECT)


def _copy(call: Call) -> None:
    call[1].copy()


def best_us(fn: Any, call: Call, repeat: int) -> float:
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn(call)
        best = min(best, time.perf_counter() - t0)
    return best * 1e6


def cv2_import_ms(repeat: int) -> float:
    code = ("import time, numpy; t = time.perf_counter(); import cv2; "
            "print(time.perf_counter() - t)")
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)
    return min(float(subprocess.run([sys.executable, "-c", code], check=True,
                                    capture_output=True, text=True).stdout) * 1e3
               for _ in range(repeat))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=15)
    opts = ap.parse_args()
    calls = record_stack_run()
    times: dict[str, dict[str, list[float]]] = {"frame": {"numpy": [], "cv2": []},
                                                "layer": {"numpy": [], "cv2": []}}
    for call in calls:
        # the numpy blur works in place on a copy: the copy's time is taken off
        copy = best_us(_copy, call, opts.repeat)
        times[call[0]]["numpy"].append(max(0.0, best_us(_numpy, call, opts.repeat) - copy))
        times[call[0]]["cv2"].append(best_us(_cv2, call, opts.repeat))
    imp = cv2_import_ms(max(3, opts.repeat // 3))
    run = {way: sum(sum(times[w][way]) for w in times) / 1e3 for way in ("numpy", "cv2")}
    out = {
        "bench": "blur", "frames": len(times["frame"]["numpy"]),
        "layers": len(times["layer"]["numpy"]),
        "frame_us": {w: round(statistics.median(v), 1) for w, v in times["frame"].items()},
        "layers_us": {w: round(statistics.median(v), 1) for w, v in times["layer"].items()},
        "run_blur_ms": {w: round(v, 2) for w, v in run.items()},
        "cv2_import_ms": round(imp, 1),
        "run_ms_with_import": {"numpy": round(run["numpy"], 2),
                               "cv2": round(run["cv2"] + imp, 2)},
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
