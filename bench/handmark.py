"""Benchmark of FIND_HAND's eye part on the DART simulator (h6, thesis 5.1.7).

The default scene (cubes A and B on the table, drifted camera model, arm error
field), the hand moved 4 in above random table points with the hand-mark turned
towards the camera +-25 deg, the camera centred on the mark with the believed
model. Scored against the true image of the true hand (truth, for scoring only):

  found          share of positions where both lower corners were found
  right_first    share found in the normal order (right corner first)
  median_px /    median and p95 distance of the found corners from their true
  p95_px         images (raster units)
  error_px       mean image prediction error measured (what WM2 stores)
  ms             wall-clock milliseconds per FIND_HAND (corner-finder included)

and auto-focus (appendix B) on a window at the found right corner, started 1 in
off the believed range with a 2 in interval:
  focus_ok       share that succeeded
  focus_dof      median and p95 of |true range in focus - true depth of the corner|
  focus_dof_p95  in depths of field (DOFREQ at that depth)
  focus_s        median wall-clock seconds per AUTOFOC

and edge location (5.4 b) of the top and bottom corners of cubes A and B over
``seeds`` fresh scenes, believed model and object estimates, scored against the
true image of the true cube:
  corner_found   share found;  corner_median_px / corner_p95_px  image error
Prints one JSON object on its last line.
"""

from __future__ import annotations

import json
import math
import sys
import time

import numpy as np

from planexec.bundled import DEFAULT_SCENE
from planexec.errors import FeatureNotFound  # noqa: E402
from planexec.geometry import camera as cm  # noqa: E402
from planexec.geometry.frames import HandPose  # noqa: E402
from planexec.harness.views import sim_cube_views
from planexec.hw.sim import Simulator  # noqa: E402
from planexec.hw.window import Window  # noqa: E402
from planexec.perception.autofocus import ModuleFocusDrive, autofocus  # noqa: E402
from planexec.perception.camera_module import CameraModule  # noqa: E402
from planexec.perception.edges import locate_cube_corner, predict_cube_edges  # noqa: E402
from planexec.perception.handmark import find_hand_mark, look_at_hand  # noqa: E402
from planexec.perception.predict import (  # noqa: E402
    View,
    image_of,
    predict_hand_mark,
    yaw_facing,
)
from planexec.units import INCH  # noqa: E402


def main(count: int = 40, seed: int = 0) -> dict[str, float]:
    rng = np.random.default_rng(seed)
    sim = Simulator.from_scene(DEFAULT_SCENE, seed=seed)
    module = CameraModule(sim.camera, sim.believed.camera)
    dists: list[float] = []
    errors: list[float] = []
    times: list[float] = []
    found = right_first = focus_ok = 0
    focus: list[float] = []
    focus_s: list[float] = []
    for _ in range(count):
        x, y = rng.uniform(-10, 10) * INCH, rng.uniform(-6, 12) * INCH
        yaw = yaw_facing(x, y, module.params.p) + math.radians(rng.uniform(-25, 25))
        pose = sim.arm.move_to(HandPose(x, y, 4 * INCH, yaw)).pose
        opening = sim.hand.opening()
        state = look_at_hand(module, pose, opening)
        t0 = time.perf_counter()
        try:
            mark = find_hand_mark(sim.camera, state, pose, opening)
        except FeatureNotFound:
            continue
        finally:
            times.append((time.perf_counter() - t0) * 1e3)
        found += 1
        right_first += mark.right_first
        pan, tilt, foc = sim.truth.camera_head()
        truth = predict_hand_mark(View(sim.truth.camera_params(), pan, tilt, foc),
                                  sim.truth.hand_pose(), opening, mark.prediction.finger)
        dists += [math.dist(mark.right.vertex, truth.right.vertex),
                  math.dist(mark.left.vertex, truth.left.vertex)]
        errors.append(math.hypot(*mark.error))
        believed = float(cm.to_camera(state.params, mark.prediction.right.point, state.pan,
                                      state.tilt)[2])
        x0, y0 = mark.right.vertex
        t0 = time.perf_counter()
        result = autofocus(ModuleFocusDrive(module, sim.camera), Window(x0 - 2, y0 - 2),
                           believed + 1 * INCH, 2 * INCH)
        focus_s.append(time.perf_counter() - t0)
        if result.ok:
            focus_ok += 1
            true = sim.truth.camera_params()
            pan, tilt, _ = sim.truth.camera_head()
            hp = sim.truth.hand_pose()
            corner = np.asarray(mark.prediction.right.point) + np.array(
                [hp.x - pose.x, hp.y - pose.y, hp.z - pose.z])
            depth = float(cm.to_camera(true, corner, pan, tilt)[2])
            in_focus = cm.range_for_focus_pot(true, sim.camera.read_pots().focus)
            focus.append(abs(in_focus - depth) / cm.depth_of_field(depth, true.focal_length))
    return {"positions": count, "found": found / count,
            "right_first": right_first / max(found, 1),
            "median_px": round(float(np.median(dists)), 3),
            "p95_px": round(float(np.percentile(dists, 95)), 3),
            "error_px": round(float(np.mean(errors)), 2),
            "ms": round(float(np.median(times)), 1),
            "focus_ok": focus_ok / max(found, 1),
            "focus_dof": round(float(np.median(focus)), 3),
            "focus_dof_p95": round(float(np.percentile(focus, 95)), 3),
            "focus_s": round(float(np.median(focus_s)), 2)}


def corners(seeds: int = 10) -> dict[str, float]:
    dists: list[float] = []
    tried = 0
    for seed in range(seeds):
        sim = Simulator.from_scene(DEFAULT_SCENE, seed=seed)
        for name in ("A", "B"):
            cube, state, true, tv = sim_cube_views(sim, name)
            for level in ("top", "bottom"):
                tried += 1
                try:
                    found = locate_cube_corner(sim.camera, state, cube, level)
                except FeatureNotFound:
                    continue
                corner = predict_cube_edges(tv, true, level).corner
                if corner is not None:
                    dists.append(math.dist(found.image_corner, image_of(tv, corner)))
    return {"corner_found": round(len(dists) / tried, 3),
            "corner_median_px": round(float(np.median(dists)), 3),
            "corner_p95_px": round(float(np.percentile(dists, 95)), 3)}


if __name__ == "__main__":
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 40
    print(json.dumps({**main(n), **corners(max(2, n // 4))}))
