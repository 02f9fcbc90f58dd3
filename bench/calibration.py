"""Benchmark of pan/tilt calibration updating on the DART simulator (h6, thesis 4.4, 6.3.1).

The default scene with the table cleared and the pot constants drifted by 12 and
-10 mrad (about 20 raster units of mean prediction error), one updating run of
13 arm positions (farthest first, instant adaptation), then a check on 13 other
positions. For each case and solver it reports, in raster units:

  before / after        mean hand-mark prediction error measured by the robot
                        (corner-finder vs prediction) before the run and after it,
                        on positions not used by the run; contains the arm's
                        repeatability (0.04 in, about 1.5 raster units here)
  model_before / _after mean disagreement of the believed and the TRUE camera model
                        over table points seen anywhere within 40 raster units of
                        the image centre (the camera model's own error)
  found                 corners found in the run (of 13)
  run_s / sim_s         wall-clock and simulated seconds of the run

and, after the no-field exact run, focus updating (4.5: 8 positions, auto-focus on
the corner, line fit) from a focus pot offset drifted by 0.01 in: ``focus_before`` /
``focus_after``, the mean |range in focus| error in inches of the believed against
the true model at 16-40 in, ``focus_s`` its wall-clock seconds.

Cases: ``no_field`` (the coordination error is the pots' only) and ``field`` (the
default arm error field of up to 0.4 in as well: not a pot error, so it cannot all
be fitted away). Thesis (6.3.1): from up to 20 to under 4 in one or two runs.
Prints one JSON object on its last line.
"""

from __future__ import annotations

import json
import sys
import time
from typing import Any

from planexec.harness.scenes import calibration_scene
from planexec.hw.sim import Simulator  # noqa: E402
from planexec.perception.calibration import (  # noqa: E402
    HandMarkRig,
    calibration_positions,
    focus_disagreement,
    mean_error,
    model_disagreement,
    prediction_errors,
    update_focus,
    update_pan_tilt,
)
from planexec.perception.camera_module import CameraModule  # noqa: E402
from planexec.units import INCH  # noqa: E402


def run(field: bool, solver: str, seed: int, focus: bool = False) -> dict[str, Any]:
    scene = calibration_scene(field)
    if focus:
        scene["camera"]["drift"]["focus_offset"] = "0.01 in"
    sim = Simulator.from_scene(scene, seed=seed)
    true = sim.truth.camera_params()
    module = CameraModule(sim.camera, sim.believed.camera)
    rig = HandMarkRig(sim.arm, sim.hand, sim.camera, module)
    check = calibration_positions(module.params.p, seed=seed + 100)
    before = mean_error(prediction_errors(rig, check))
    model_before = model_disagreement(module.params, true)
    t0, s0 = time.perf_counter(), sim.clock.now
    update = update_pan_tilt(rig, solver=solver,  # type: ignore[arg-type]
                             positions=calibration_positions(module.params.p, seed=seed))
    run_s, sim_s = time.perf_counter() - t0, sim.clock.now - s0
    after = mean_error(prediction_errors(rig, check))
    extra: dict[str, Any] = {}
    if focus:
        f0 = focus_disagreement(module.params, true) / INCH
        t1 = time.perf_counter()
        update_focus(rig)
        extra = {"focus_before": round(f0, 3),
                 "focus_after": round(focus_disagreement(module.params, true) / INCH, 3),
                 "focus_s": round(time.perf_counter() - t1, 2)}
    return {**extra, "before": round(before, 3), "after": round(after, 3),
            "model_before": round(model_before, 3),
            "model_after": round(model_disagreement(module.params, true), 3),
            "found": update.found, "run_s": round(run_s, 2), "sim_s": round(sim_s, 1)}


def main(seeds: int = 3) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for field in (False, True):
        for solver in ("exact", "approximate"):
            focus = not field and solver == "exact"
            rows = [run(field, solver, s, focus) for s in range(seeds)]
            key = f"{'field' if field else 'no_field'}_{solver}"
            out[key] = {k: round(sum(r[k] for r in rows) / len(rows), 3) for k in rows[0]}
            print(key, rows, file=sys.stderr)
    return out


if __name__ == "__main__":
    print(json.dumps(main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)))
