"""Benchmark of the thesis' visual-feedback tasks on the DART simulator (issue 5).

Runs each of GRASP, PLACE and STACK (the bundled plans) over seeded trials, each on
the default scene with drawn perturbations: the coordination error field's largest
value up to 0.6 in, repeatability noise 0.03-0.05 in, pot drift up to 20 raster
units (pan and tilt offsets), and the cubes' positions and yaws. Every run is judged
by the evaluator against the simulator's truth (thesis 6.1 result kinds).

Prints one JSON object on its last line with, per plan: trials, success_rate (kind
(a)), kinds (count of each result kind), final_error_in (true, successes: median,
p95, max), loops (feedback-loop iterations over all loop runs: median, max),
wall_s (per run: median, max), failures (the first few non-(a) runs: seed and why);
PLACE also absolute_error_in (against the place itself, not where the robot's camera
model names it: the camera model's own error included).
Targets: GRASP, PLACE >= 99%, STACK >= 97%, no (e), the true final error < 0.1 in in
every success, median loops <= 2, a STACK run < 10 s wall.

Run: python bench/tasks.py [--trials N | --quick] [--plans grasp,place,stack]
     [--workers 2] [--seed S] [--plan-dir DIR]
     [--max-error 0.6] [--max-drift 20] [--out DIR]

The trials are a campaign (planexec.campaign) over the scene family ``default``
(scenes/families/default.yaml: the scenes, GRASP's cube and PLACE's target, drawn per
seed); ``--out DIR`` keeps its folder for ``planexec campaign report DIR``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from planexec.campaign.runner import run_campaign
from planexec.campaign.spec import campaign_from_data
from planexec.families import LengthRange, NumberRange, load_family
from planexec.units import INCH
from planexec.yamlio import Marks

DATA = Path(__file__).resolve().parents[1] / "planexec" / "data"
PLANS = DATA / "plans"
MAX_ERROR, MAX_DRIFT = 0.6, 20.0
"""The family ``default``'s largest coordination error (in) and pot drift (raster units)."""


def family_ref(max_error: float, max_drift: float, folder: Path) -> str:
    """The scene family to draw from: ``default`` itself, or a copy with the largest
    coordination error and drift changed (written into ``folder``)."""
    if (max_error, max_drift) == (MAX_ERROR, MAX_DRIFT):
        return "default"
    base = load_family("default")
    spec = base.spec.model_copy(update={
        "family": f"default-error{max_error:g}in-drift{max_drift:g}",
        "base": str(DATA / "scenes" / "default.yaml"),
        "arm": base.spec.arm.model_copy(update={
            "error_field": LengthRange(lo=0.0, hi=max_error, unit=INCH)}),
        "camera": base.spec.camera.model_copy(update={
            "drift": NumberRange(lo=0.0, hi=max_drift)})})
    path = folder / "family.yaml"
    path.write_text(yaml.safe_dump(spec.model_dump(mode="json"), sort_keys=False),
                    encoding="utf-8")
    return str(path)


def bench_rows(trials: list[dict[str, Any]], folder: Path) -> list[dict[str, Any]]:
    """One row per trial in the bench's terms (from the store and each kept report)."""
    rows = []
    for t in trials:
        task = Path(t["plan"]).stem
        if t["status"] in ("crash", "timeout"):
            rows.append({"task": task, "seed": t["seed"], "outcome": "crash",
                         "status": t["status"], "root": f"{t['status']} {t['root_message']}"
                         [:60], "failed_step": None, "why": t["root_message"],
                         "wall_s": t["wall_s"], "loops": [], "error_in": None})
            continue
        data = json.loads((folder / t["report_path"]).read_text(encoding="utf-8"))
        truth = data.get("truth") or {}
        rows.append({"task": task, "seed": t["seed"], "outcome": data.get("outcome"),
                     "status": data["status"], "why": data.get("outcome_reason"),
                     "root": (data.get("chain") or [{}])[0].get("code"),
                     "failed_step": data.get("failed_step"),
                     "wall_s": data["times"]["wall_s"], "sim_s": data["times"]["sim_s"],
                     "loops": [r["iterations"] for r in data.get("loop_runs", [])],
                     "error_in": t["true_error_in"],
                     "absolute_in": (max(abs(e) for e in truth["absolute_error_in"])
                                     if truth.get("absolute_error_in") else None)})
    return rows


def run_bench(tasks: list[str], plans: Path, seeds: range, workers: int, max_error: float,
              max_drift: float, out: Path, work: Path) -> list[dict[str, Any]]:
    """The bench as a campaign into ``out``: every plan on the family's scene of every
    seed (``work``: a scratch folder)."""
    data = {"campaign": "bench-tasks", "plans": [str(plans / f"{t}.yaml") for t in tasks],
            "scenes": [{"family": family_ref(max_error, max_drift, work)}],
            "seeds": {"range": [seeds.start, seeds.stop]}, "workers": workers,
            "keep": {"reports": "all", "traces": "none"}}
    loaded = campaign_from_data(data, Marks("bench/tasks.py"), Path.cwd(),
                                default_name="bench-tasks")
    result = run_campaign(loaded, out=out)
    return bench_rows(result.trials(), out)


def _stats(values: list[float]) -> dict[str, float | None]:
    if not values:
        return {"median": None, "p95": None, "max": None}
    return {"median": round(statistics.median(values), 4),
            "p95": round(float(np.percentile(values, 95)), 4), "max": round(max(values), 4)}


def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """One plan's figures from its trial rows."""
    kinds = {k: 0 for k in ("a", "b", "c", "d", "e", "crash", "none")}
    for r in rows:
        kinds[r["outcome"] if r["outcome"] in kinds else "none"] += 1
    ok = [r for r in rows if r["outcome"] == "a"]
    errors = [r["error_in"] for r in ok if r["error_in"] is not None]
    absolute = [r["absolute_in"] for r in ok if r.get("absolute_in") is not None]
    loops = [n for r in rows for n in r["loops"]]
    walls = [r["wall_s"] for r in rows]
    bad = [{"seed": r["seed"], "outcome": r["outcome"], "root": r.get("root"),
            "step": r.get("failed_step"), "why": (r["why"] or "")[:160]}
           for r in rows if r["outcome"] != "a"]
    roots: dict[str, int] = {}
    for r in rows:
        if r["outcome"] != "a":
            key = f"{r.get('root')} at {r.get('failed_step')}"
            roots[key] = roots.get(key, 0) + 1
    return {
        "trials": len(rows),
        "success_rate": round(len(ok) / len(rows), 4) if rows else None,
        "kinds": {k: v for k, v in kinds.items() if v or k in "abcde"},
        "final_error_in": _stats(errors),
        **({"absolute_error_in": _stats(absolute)} if absolute else {}),
        "loops": {"median": statistics.median(loops) if loops else None,
                  "max": max(loops) if loops else None},
        "wall_s": {"median": round(statistics.median(walls), 3) if walls else None,
                   "max": round(max(walls), 3) if walls else None},
        "failure_causes": dict(sorted(roots.items(), key=lambda kv: -kv[1])),
        "seeds": {k: [r["seed"] for r in rows if r["outcome"] == k]
                  for k in ("b", "c", "d", "e", "crash") if kinds[k]},
        "failures": bad[:8],
    }


TARGET_RATE = {"GRASP": 0.99, "PLACE": 0.99, "STACK": 0.97}


def targets(name: str, fig: dict[str, Any]) -> dict[str, bool | None]:
    """Which of the issue's targets a plan's figures meet."""
    err = fig["final_error_in"]["max"]
    loops = fig["loops"]["median"]
    out: dict[str, bool | None] = {
        "success_rate": (fig["success_rate"] or 0.0) >= TARGET_RATE.get(name, 0.99),
        "no_e": fig["kinds"].get("e", 0) == 0,
        "error_under_0.1_in": err is not None and err < 0.1,
        "median_loops_le_2": loops is not None and loops <= 2,
    }
    if name == "STACK":
        out["a_run_under_10_s"] = (fig["wall_s"]["median"] or 1e9) < 10.0
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=200, help="trials per plan (default 200)")
    ap.add_argument("--quick", action="store_true", help="10 trials per plan")
    ap.add_argument("--plans", default="grasp,place,stack",
                    help="comma-separated bundled plans (default grasp,place,stack)")
    ap.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    ap.add_argument("--seed", type=int, default=1000, help="first trial's seed")
    ap.add_argument("--max-error", type=float, default=MAX_ERROR,
                    help="largest coordination error drawn, inches (default 0.6)")
    ap.add_argument("--max-drift", type=float, default=MAX_DRIFT,
                    help="largest pot drift drawn, raster units (default 20)")
    ap.add_argument("--plan-dir", default=str(PLANS),
                    help="folder of the plans (default: the bundled plans)")
    ap.add_argument("--out", metavar="DIR",
                    help="keep the campaign folder here (planexec campaign report DIR reads "
                         "it; default: a temporary folder)")
    opts = ap.parse_args()
    n = 10 if opts.quick else opts.trials
    tasks = [t.strip() for t in opts.plans.split(",") if t.strip()]
    plans = Path(opts.plan_dir)
    missing = [t for t in tasks if not (plans / f"{t}.yaml").is_file()]
    for t in missing:
        print(f"skipping {t}: no plan {plans / t}.yaml", file=sys.stderr)
    tasks = [t for t in tasks if t not in missing]
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="planexec-bench-") as tmp:
        out_dir = Path(opts.out) if opts.out else Path(tmp) / "campaign"
        rows = run_bench(tasks, plans, range(opts.seed, opts.seed + n), opts.workers,
                         opts.max_error, opts.max_drift, out_dir, Path(tmp))
    out: dict[str, Any] = {}
    for t in tasks:
        out[t.upper()] = summarise(sorted((r for r in rows if r["task"] == t),
                                          key=lambda r: r["seed"]))
    out["targets"] = {name: targets(name, fig) for name, fig in out.items()}
    out["skipped"] = missing
    out["total_wall_s"] = round(time.perf_counter() - t0, 1)
    out["workers"] = opts.workers
    out["perturbations"] = {"max_error_in": opts.max_error, "max_drift_raster": opts.max_drift,
                            "repeatability_in": [0.03, 0.05]}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
