"""Benchmark of the simulated eye: frame synthesis and window reads (h4).

Prints one JSON object on its last line:
  frame_ms       full 333 x 256 frame, 2 cubes + a hand (fingers, hand-marks, palm,
                 wrist) in view, defocus blur on (median over repeats)
  window_us      one 18 x 18 window read from the cached frame: noise, 4-bit digitising
  antialiasing   p95 of: an edge's position recovered from row coverage sums (px), the
                 area error of random 6-30 px quadrilaterals (relative) and their
                 centroid error (px) -- how exact the analytic coverage is
  centre_err_px  |image of the point - (PP1, PP2)| after A.3 centring: thesis closed form
                 (SWING = 0 assumed) and the exact solve, for SWING = 1.5 deg
Targets (issue 3): frame under 10 ms, window read under 500 us.
"""

from __future__ import annotations

import json
import math
import statistics
import time

import numpy as np

from planexec.geometry import camera as cm  # noqa: E402
from planexec.harness.camera_alone import cube, head_config, make_params, sim_camera
from planexec.hw.sim.render import RenderBox, polygon_coverage, render_frame  # noqa: E402
from planexec.hw.window import Clips, Window  # noqa: E402
from planexec.units import INCH  # noqa: E402


def hand_boxes(x: float, y: float, z: float, opening: float = 2.0 * INCH) -> list[RenderBox]:
    """A hand like the simulator's: two light fingers, black marks, palm and wrist."""
    eye = np.eye(3)
    out = []
    for sign in (-1.0, 1.0):
        fx = x + sign * (opening / 2 + 0.175 * INCH)
        out.append(RenderBox(f"finger{sign:+.0f}", np.array([fx, y, z + 1.5 * INCH]), eye,
                             np.array([0.175, 0.375, 1.5]) * INCH, (0.85,) * 6))
        mx = x + sign * (opening / 2 + 0.35 * INCH + 0.1e-3)
        out.append(RenderBox(f"mark{sign:+.0f}", np.array([mx, y, z + 0.5 * INCH]), eye,
                             np.array([0.1e-3, 0.25 * INCH, 0.4 * INCH]), (0.04,) * 6))
    out.append(RenderBox("palm", np.array([x, y, z + 3.25 * INCH]), eye,
                         np.array([1.5, 0.5, 0.25]) * INCH, (0.55, 0.55, 0.6, 0.6, 0.7, 0.4)))
    out.append(RenderBox("wrist", np.array([x, y, z + 5.5 * INCH]), eye,
                         np.array([0.4, 0.4, 2.0]) * INCH, (0.35, 0.35, 0.4, 0.4, 0.45, 0.3)))
    return out


def scene() -> list[RenderBox]:
    return [cube("A", -0.03, 0.0, size=1.25 * INCH, yaw=0.2),
            cube("B", 0.04, 0.02, yaw=-0.3)] + hand_boxes(0.0, 0.05, 0.02)


def frame_ms(repeats: int = 60) -> float:
    cfg = head_config(focus_range=37 * INCH)
    params = cfg.model.with_lens(2 * INCH)
    foc = cm.foc_for_range(params.focal_length, cfg.focus_range)
    boxes = scene()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        render_frame(boxes, params, cfg.pan, cfg.tilt, foc, background_volts=0.1)
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3


def window_us(repeats: int = 2000) -> float:
    cam, _, _ = sim_camera(scene())
    cam.frame()
    win, clips = Window(166, 128), Clips(2, 6)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        cam.read_window(win, clips)
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e6


def polygon_errors(n: int = 400, seed: int = 0) -> dict[str, float]:
    """Antialiasing of random quadrilaterals (6-30 px): edge, area and centroid errors."""
    rng = np.random.default_rng(seed)
    edge, area, centroid = [], [], []
    ys, xs = np.mgrid[0:80, 0:80].astype(float)
    for _ in range(n):
        x0, angle = rng.uniform(90, 110), rng.uniform(-1.0, 1.0)
        t = math.tan(angle)  # a half-plane edge: row sums recover its x exactly
        hp = np.array([[-50, -50], [x0 + t * (-90), -50], [x0 + t * 90, 130], [-50, 130]])
        est = polygon_coverage(hp, 0, 0, 200, 80)[20:60].sum(axis=1) - 0.5
        edge.extend(np.abs(est - (x0 + t * (np.arange(20, 60) - 40))) * math.cos(angle))
        size = rng.uniform(6, 30)
        ang = np.sort(rng.uniform(0, 2 * math.pi, 4))
        quad = np.c_[np.cos(ang), np.sin(ang)] * size / 2 + rng.uniform(35, 45, 2)
        cov = polygon_coverage(quad, 0, 0, 80, 80)
        q2 = np.roll(quad, -1, axis=0)
        cross = quad[:, 0] * q2[:, 1] - q2[:, 0] * quad[:, 1]
        a = cross.sum() / 2
        cx = ((quad[:, 0] + q2[:, 0]) * cross).sum() / (6 * a)
        cy = ((quad[:, 1] + q2[:, 1]) * cross).sum() / (6 * a)
        area.append(abs(cov.sum() - abs(a)) / abs(a))
        centroid.append(math.hypot((cov * xs).sum() / cov.sum() - cx,
                                   (cov * ys).sum() / cov.sum() - cy))
    return {"edge_p95_px": float(np.percentile(edge, 95)),
            "area_rel_p95": float(np.percentile(area, 95)),
            "centroid_p95_px": float(np.percentile(centroid, 95))}


def centre_errors(n: int = 200, seed: int = 0) -> dict[str, float]:
    rng = np.random.default_rng(seed)
    params = make_params("1.5 deg")
    out: dict[str, list[float]] = {"thesis": [], "exact": []}
    for _ in range(n):
        point = np.array([rng.uniform(-0.4, 0.4), rng.uniform(-0.3, 0.45), rng.uniform(0, 0.1)])
        for key, exact in (("thesis", False), ("exact", True)):
            pan, tilt, rng_ = cm.centre_angles(params, point, exact=exact)
            foc = cm.foc_for_range(params.focal_length, rng_)
            xi, yi = cm.project(params, point, pan, tilt, foc)
            out[key].append(math.hypot(xi - params.pp1, yi - params.pp2))
    return {f"{k}_median": float(np.median(v)) for k, v in out.items()} | {
        f"{k}_max": float(np.max(v)) for k, v in out.items()}


def main() -> None:
    result = {
        "frame_ms": round(frame_ms(), 3),
        "window_us": round(window_us(), 1),
        "antialiasing": {k: float(f"{v:.3g}") for k, v in polygon_errors().items()},
        "centre_err_px": {k: float(f"{v:.3g}") for k, v in centre_errors().items()},
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
