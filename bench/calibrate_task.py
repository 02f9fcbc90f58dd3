"""Benchmark of calibrate.yaml on the DART simulator (thesis 4.4, 6.3.1), as a plan.

``plan``: calibrate.yaml (pan/tilt only) on the default scene (cubes A and B on the
table: positions near them are skipped) with the pot constants drifted by 12 and -10
mrad, over ``seeds`` seeds, in raster units:

  model_before / model_after  mean disagreement of the believed and the TRUE camera
                              model (planexec.perception.calibration.model_disagreement)
  fitted                      the robot's own measure: mean hand-mark prediction error
                              of the new model at the run's observations (includes the
                              arm's repeatability)
  runs                        pan/tilt runs the plan made (1 or 2); ok: plans that succeeded
  wall_s                      median wall-clock seconds per plan run

for ``no_field`` (the coordination error is the camera's, 4.4's assumption) and
``field`` (also the default 0.4 in arm error field: the fit absorbs part of it, so the
model gets no closer to the truth, and the plan says so when the fit stays above 4).

``drifted_yaml``: the shipped scenes/drifted.yaml (the same drift, an arm accurate to
0.1 in, the setting calibrate.yaml is meant for).

``drift``: no arm error, the drift scaled 1-2.5 times (about 21-52 raster units; thesis
6.3.1: "less than 30 raster units ... will seldom fail"), 2 seeds each: the model error
before and after (mean, max) and the share of corners found.

``calibrate_then_grasp``: worst_case.yaml (20 units of drift, 0.6 in field): GRASP of A
alone against calibrate.yaml (max_error 30) then GRASP in one run: the first measured
grasp error (inches, median and max) and successes. Prints one JSON object last.
"""

from __future__ import annotations

import copy
import json
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import yaml

from planexec.exec import MemorySink, Trace
from planexec.exec.runner import Executor
from planexec.hw.sim import Simulator
from planexec.perception.calibration import model_disagreement
from planexec.plan import load_plan
from planexec.session import rig_from_simulator
from planexec.units import INCH

DATA = Path(__file__).resolve().parents[1] / "planexec" / "data"
CALIBRATE = DATA / "plans" / "calibrate.yaml"
CAL_GRASP = """
plan: CALIBRATE_THEN_GRASP
steps:
  - {plan: calibrate, args: {max_error: 30, focus: false}}
  - {plan: grasp, args: {cube: A}}
"""
GRASP = "plan: GRASP_A\nsteps:\n  - {plan: grasp, args: {cube: A}}\n"


def run(plan: Any, sim: Simulator, seed: int, **overrides: str) -> tuple[Any, Executor,
                                                                         list[dict[str, Any]]]:
    rig = rig_from_simulator(sim)
    sink = MemorySink()
    ex = Executor(hardware=rig.hardware, world=rig.world, seed=seed, trace=Trace([sink]),
                  believed=rig.believed)
    return ex.run(load_plan(plan, overrides=overrides)), ex, sink.records


def scene(name: str, **arm: Any) -> dict[str, Any]:
    data = copy.deepcopy(yaml.safe_load((DATA / "scenes" / name).read_text(encoding="utf-8")))
    data["arm"]["error_field"].update(arm)
    return data


def plan_case(field: bool, seeds: int, scale: float = 1.0,
              shipped: str | None = None) -> dict[str, Any]:
    rows = []
    for seed in range(seeds):
        data = scene("default.yaml", **({} if field else {"max": 0.0, "z_max": 0.0}))
        data["camera"]["drift"] = {"pan_pot_offset": f"{12 * scale} mrad",
                                   "tilt_pot_offset": f"{-10 * scale} mrad"}
        if shipped is not None:
            data = scene(shipped)
        sim = Simulator.from_scene(data, seed=seed)
        true = sim.truth.camera_params()
        t0 = time.perf_counter()
        report, ex, records = run(CALIBRATE, sim, seed, focus="false")
        wall = time.perf_counter() - t0
        cals = [r for r in records if r["kind"] == "calibration"]
        learned = ex.ctx.run.camera or sim.believed.camera
        rows.append({"model_before": model_disagreement(sim.believed.camera, true),
                     "model_after": model_disagreement(learned, true),
                     "fitted": cals[-1]["fitted"] if cals else float("nan"),
                     "runs": len(cals), "ok": report.ok, "wall_s": wall,
                     "found": sum(c["found"] for c in cals) / max(1, sum(c["positions"]
                                                                         for c in cals))})
        case = shipped or ("field" if field else "no_field")
        print(f"{case} x{scale} seed {seed}: {rows[-1]}", file=sys.stderr)
    out = {k: round(statistics.fmean(r[k] for r in rows), 3)
           for k in ("model_before", "model_after", "fitted", "runs", "found")}
    out["model_after_max"] = round(max(r["model_after"] for r in rows), 3)
    out["ok"] = sum(r["ok"] for r in rows)
    out["wall_s"] = round(statistics.median(r["wall_s"] for r in rows), 2)
    return out


def first_grasp_error(records: list[dict[str, Any]]) -> float:
    for r in records:
        value = r.get("value")
        if r["kind"] == "saved" and isinstance(value, dict) and "max_abs" in value \
                and "/GRASP/" in r["step"]:
            return float(value["max_abs"]) / INCH
    return float("nan")


def grasp_case(seeds: int, folder: Path) -> dict[str, Any]:
    plans = {"alone": folder / "grasp_a.yaml", "calibrated": folder / "cal_grasp.yaml"}
    plans["alone"].write_text(GRASP, encoding="utf-8")
    plans["calibrated"].write_text(CAL_GRASP, encoding="utf-8")
    out: dict[str, Any] = {}
    for key, plan in plans.items():
        errors, ok = [], 0
        for seed in range(seeds):
            sim = Simulator.from_scene(scene("worst_case.yaml", seed=seed), seed=seed)
            report, _, records = run(plan, sim, seed)
            errors.append(first_grasp_error(records))
            ok += report.ok
        print(f"grasp {key}: first errors {[round(e, 3) for e in errors]}", file=sys.stderr)
        out[key] = {"first_error_in": {"median": round(statistics.median(errors), 3),
                                       "max": round(max(errors), 3)}, "ok": ok}
    return out


def main(seeds: int = 5) -> dict[str, Any]:
    import tempfile

    with tempfile.TemporaryDirectory(prefix="planexec-calibrate-") as tmp:
        grasp = grasp_case(seeds, Path(tmp))
    drift = {f"x{scale}": plan_case(False, 2, scale) for scale in (1.0, 1.5, 2.0, 2.5)}
    return {"seeds": seeds, "no_field": plan_case(False, seeds),
            "field": plan_case(True, seeds),
            "drifted_yaml": plan_case(True, seeds, shipped="drifted.yaml"),
            "drift": drift, "calibrate_then_grasp": grasp}


if __name__ == "__main__":
    print(json.dumps(main(int(sys.argv[1]) if len(sys.argv) > 1 else 5)))
