"""How well one auto-focus on the hand-mark shows a focus drift (docs/envelope.md item 17).

Usage: python bench/focus_check.py [SEEDS] [BASE] [REPEATS]   (envelope family, tune range)

For each scene of the ``envelope`` family (seeds BASE..BASE+SEEDS-1, never >= 5000) the
hand goes to the park (0, 14, 8 in, the arm's rest, about 40 in from the camera) with a
hand-mark facing the camera and auto-focuses on its corner REPEATS times; then the
focus pot's offset drifts by 0.005 in (the fault ``pot_drift focus: 0.005 in``) and it
checks once more. Reported, in inches (TRUTH is read here only to score):

  shift_table          the range shift a FOCLEN0 error of 0.002-0.01 in causes at
                       20-40 in (the focus equation)
  af_repeat_sd         AUTOFOC's spread over the repeats (same position, same drift)
  los_error            |coordination error along the line of sight| at the park
  residual             |disagreement - the shift the scene's own focus error explains|
                       (everything that is not focus drift: the check's noise)
  detected_drift       disagreement after the 0.005 in fault minus before
  offset_error_*       |FOCLEN0 believed - true| before and after the refit from one
                       check, without and with the 0.005 in fault
  flags / due          checks that found a drift / whose focus error's range shift
                       exceeds the noise bound (missed: due, not flagged)
  check_s              wall seconds of one check (move, centre, seek, AUTOFOC)

Prints one JSON object on its last line.
"""

from __future__ import annotations

import json
import math
import sys
import time
from typing import Any

import numpy as np

from planexec.families import load_family
from planexec.hw.sim import Simulator
from planexec.perception.calibration import HandMarkRig
from planexec.perception.camera_module import CameraModule
from planexec.perception.focus_check import check_focus, noise_bound, range_shift
from planexec.units import INCH

PARK = (0.0, 14 * INCH, 8 * INCH)
DRIFT = 0.005 * INCH


def los_error(sim: Simulator, module: CameraModule) -> float:
    """TRUTH: the coordination error's component along the camera's line of sight."""
    true, believed = sim.truth.hand_pose(), sim.arm.hand_pose()
    err = np.array([true.x - believed.x, true.y - believed.y, true.z - believed.z])
    sight = np.array([true.x, true.y, true.z]) - np.asarray(module.params.p)
    return float(abs(err @ sight) / np.linalg.norm(sight))


def one_scene(seed: int, repeats: int) -> dict[str, Any]:
    draw = load_family("envelope").draw(seed)
    sim = Simulator.from_scene(draw.scene, seed=seed)
    module = CameraModule(sim.camera, sim.believed.camera)
    rig = HandMarkRig(sim.arm, sim.hand, sim.camera, module)
    error = sim.truth.camera_params().focus_offset - module.params.focus_offset
    checks, seconds = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        checks.append(check_focus(rig, PARK))
        seconds.append(time.perf_counter() - t0)
    first = checks[0]
    explained = range_shift(module.params, error, first.predicted)
    sim._camera.drift_pots(0.0, 0.0, DRIFT)   # the fault, as the simulator applies it
    drifted = check_focus(rig, PARK)
    true_offset = sim.truth.camera_params().focus_offset
    bound = noise_bound(module.params, first.predicted)
    after = range_shift(module.params, error + DRIFT, drifted.predicted)
    return {
        "seed": seed, "range": first.predicted / INCH, "scene_focus_error": error / INCH,
        "disagreement": first.disagreement / INCH,
        "explained": explained / INCH,
        "residual": abs(first.disagreement - explained) / INCH,
        "af_repeat_sd": float(np.std([c.focused for c in checks], ddof=1)) / INCH
        if repeats > 1 else 0.0,
        "los_error": los_error(sim, module) / INCH,
        "bound": bound / INCH,
        "detected_drift": (drifted.disagreement - first.disagreement) / INCH,
        "offset_error_before": abs(error) / INCH,
        "offset_error_after": abs(first.offset - (true_offset - DRIFT)) / INCH,
        "offset_error_drifted": abs(error + DRIFT) / INCH,
        "offset_error_drifted_after": abs(drifted.offset - true_offset) / INCH,
        # flagged: the check says drift; due: the focus error's shift exceeds the bound
        "flags": [abs(first.disagreement) > bound, abs(drifted.disagreement) > bound],
        "due": [abs(explained) > bound, abs(after) > bound],
        "check_s": float(np.median(seconds)),
    }


def shift_table(params: Any) -> dict[str, dict[str, float]]:
    return {f"{e:.3f} in": {f"{r} in": round(range_shift(params, e * INCH, r * INCH) / INCH, 3)
                            for r in (20, 30, 40)} for e in (0.002, 0.005, 0.01)}


def main(count: int = 20, base: int = 20, repeats: int = 3) -> dict[str, Any]:
    if base + count > 5000:
        raise SystemExit("tune range only: seeds < 5000")
    rows = []
    for seed in range(base, base + count):
        row = one_scene(seed, repeats)
        print(json.dumps({k: round(v, 4) if isinstance(v, float) else v
                          for k, v in row.items()}), file=sys.stderr)
        rows.append(row)
    params = Simulator.from_scene(load_family("envelope").draw(base).scene,
                                  seed=base).believed.camera
    def stat(key: str) -> dict[str, float]:
        v = np.array([r[key] for r in rows])
        return {"median": round(float(np.median(v)), 4), "max": round(float(v.max()), 4)}
    return {"seeds": [base, base + count - 1], "repeats": repeats,
            "shift_table": shift_table(params),
            "dof_at_40in": round(40 * 40 / (600 * 4) * 1.4, 3),
            **{k: stat(k) for k in ("af_repeat_sd", "los_error", "residual", "bound",
                                    "detected_drift", "offset_error_before",
                                    "offset_error_after", "offset_error_drifted",
                                    "offset_error_drifted_after", "check_s")},
            "checks": 2 * len(rows),
            "flagged": sum(sum(r["flags"]) for r in rows),
            "due": sum(sum(r["due"]) for r in rows),
            "missed": sum(d and not f for r in rows for f, d in zip(r["flags"], r["due"],
                                                                      strict=True)),
            "spurious": sum(f and not d for r in rows for f, d in zip(r["flags"], r["due"],
                                                                        strict=True)),
            "nan": sum(math.isnan(r["residual"]) for r in rows)}


if __name__ == "__main__":
    a = [int(x) for x in sys.argv[1:]]
    print(json.dumps(main(*a)))
