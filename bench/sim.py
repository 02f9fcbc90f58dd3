"""Benchmark of the DART simulation of the hand-eye hardware (issue 3).

Prints one JSON object on its last line:
  build_ms         a fresh default world (DART table, arm, hand, cubes, camera, believed
                   models) from an already-loaded scene; median of repeats
  load_ms          reading and validating scenes/default.yaml
  realtime_factor  simulated seconds per wall second over a planned arm trajectory of
                   about 4 s (the longest, capped at 3.8 s) with cube B gripped
  frame_ms         synthesising the full 333 x 256 frame of the default scene with the
                   hand in view (render boxes from DART + rendering); median
  window_us        one 18 x 18 window read through sim.camera (cached frame); median
Targets: build < 20 ms, realtime factor > 5, frame < 10 ms, window < 500 us.
Run: python bench/sim.py [--repeats N]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

from planexec.geometry.frames import HandPose
from planexec.hw.sim.render import render_frame
from planexec.hw.sim.scene import load_scene
from planexec.hw.sim.simulator import Simulator
from planexec.hw.window import Clips, Window
from planexec.units import INCH

SCENE = Path(__file__).resolve().parents[1] / "planexec" / "data" / "scenes" / "default.yaml"


def _median_ms(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times) * 1e3


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=20)
    args = ap.parse_args()
    n = args.repeats

    load_ms = _median_ms(lambda: load_scene(SCENE), n)
    scene = load_scene(SCENE)
    Simulator.from_scene(scene)  # warm-up: imports dartpy, cv2
    build_ms = _median_ms(lambda: Simulator.from_scene(scene), n)

    factors = []
    for _ in range(max(1, n // 5)):
        sim = Simulator.from_scene(scene)
        b = sim.believed.object("B")
        sim.arm.move_to(HandPose(b.x, b.y, b.z + 0.25 * b.size, b.yaw))
        sim.hand.grip(5.0)
        sim.arm.lift(0.5 * INCH)
        t0 = sim.clock.now
        w = time.perf_counter()
        res = sim.arm.move_to(HandPose(-18 * INCH, -18 * INCH, 4 * INCH, b.yaw + 1.0))
        wall = time.perf_counter() - w
        factors.append((sim.clock.now - t0) / wall)
        trajectory_s = res.duration
    realtime = statistics.median(factors)

    sim = Simulator.from_scene(scene)
    b = sim.believed.object("B")
    sim.arm.move_to(HandPose(b.x, b.y, b.z + b.size / 2 + 1.2 * INCH, b.yaw + 1.57))
    cfg = scene.camera_true
    truth = sim.truth

    def frame() -> None:
        pan, tilt, foc = truth.camera_head()
        render_frame(sim.render_boxes(), truth.camera_params(), pan, tilt, foc,
                     background_volts=cfg.background_volts, blur_sigma_px=cfg.blur_sigma_px)

    frame_ms = _median_ms(frame, n)
    window = Window(166, 128)
    clips = Clips.open()
    sim.camera.read_window(window, clips)
    window_us = _median_ms(lambda: sim.camera.read_window(window, clips), 50 * n) * 1e3

    load = os.getloadavg()[0]
    print(f"default world built in {build_ms:.2f} ms; {trajectory_s:.2f} s trajectory with a "
          f"cube at {realtime:.1f}x real time; frame {frame_ms:.2f} ms; window "
          f"{window_us:.0f} us (load average {load:.2f})")
    print(json.dumps({"build_ms": round(build_ms, 3), "load_ms": round(load_ms, 3),
                      "realtime_factor": round(realtime, 2), "trajectory_s": round(trajectory_s, 3),
                      "frame_ms": round(frame_ms, 3), "window_us": round(window_us, 1),
                      "load_average": round(load, 2)}))


if __name__ == "__main__":
    main()
