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
     [--max-error 0.6] [--max-drift 20]
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import multiprocessing as mp
import statistics
import sys
import time
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from planexec.units import INCH, parse_quantity

DATA = Path(__file__).resolve().parents[1] / "planexec" / "data"
SCENE = DATA / "scenes" / "default.yaml"
PLANS = DATA / "plans"

RASTER_ANGLE = 1.0 / (600.0 * 2.0)
"""About one raster unit of image motion as a pan or tilt angle (rad): 1 / (KX F) for
the 2 in lens and 600 samples per inch."""
SIZES = {"A": 1.25 * INCH, "B": 1.50 * INCH}


@cache
def _default_scene() -> dict[str, Any]:
    return yaml.safe_load(SCENE.read_text(encoding="utf-8"))


def _positions(rng: np.random.Generator) -> list[tuple[float, float, float]]:
    """Centres and yaws of A and B in front of the camera, far enough apart that the
    fingers fit between them (rule V's clearance and a little more)."""
    while True:
        pts = [(rng.uniform(-4.0, 4.0) * INCH, rng.uniform(-2.0, 3.0) * INCH,
                math.radians(rng.uniform(-40.0, 40.0))) for _ in SIZES]
        if math.dist(pts[0][:2], pts[1][:2]) > 3.2 * INCH:
            return pts


def draw_scene(seed: int, max_error: float = 0.6 * INCH, max_drift: float = 20.0
               ) -> dict[str, Any]:
    """The default scene with this trial's perturbations (a fresh dict, SI numbers):
    coordination error field up to ``max_error`` (m), pot drift up to ``max_drift``
    raster units."""
    rng = np.random.default_rng(seed)
    data = copy.deepcopy(_default_scene())
    data["seed"] = seed
    for obj, (x, y, yaw) in zip(data["objects"], _positions(rng), strict=True):
        obj["position"] = [x, y]
        obj["yaw"] = yaw
    data["arm"]["error_field"]["max"] = float(rng.uniform(0.0, 1.0)) * max_error
    data["arm"]["error_field"]["seed"] = int(rng.integers(1 << 30))
    data["arm"]["repeatability"] = float(rng.uniform(0.03, 0.05)) * INCH
    units = float(rng.uniform(0.0, 1.0)) * max_drift
    angle = float(rng.uniform(0.0, 2.0 * math.pi))
    drift = data["camera"]["drift"]
    drift["pan_pot_offset"] = units * RASTER_ANGLE * math.cos(angle)
    drift["tilt_pot_offset"] = units * RASTER_ANGLE * math.sin(angle)
    return data


def _place_target(scene: dict[str, Any], rng: np.random.Generator) -> tuple[float, float]:
    """A free table point for PLACE: clear of both cubes (the moved one is still there
    when CHECK_EMPTY looks) by more than rule V's clearance, and not where a cube's top
    seen from the camera falls on the table plane (up to ~3 in behind it), which a look
    at the place could not tell from a cube lying there."""
    head = scene["camera"].get("true", scene["camera"].get(True))  # YAML 1.1 reads true: as True
    cam = head["model"]["p"]
    cx, cy = (float(parse_quantity(v, "length")) for v in cam[:2])
    behind = []
    for o in scene["objects"]:
        ox, oy = o["position"]
        d = math.hypot(ox - cx, oy - cy)
        behind += [(ox + k * (ox - cx) / d * INCH, oy + k * (oy - cy) / d * INCH)
                   for k in (0.0, 1.0, 2.0, 3.0)]
    for _ in range(10000):
        x, y = rng.uniform(-6.0, 6.0) * INCH, rng.uniform(-3.0, 3.0) * INCH
        if all(math.dist((x, y), p) > 3.2 * INCH for p in behind):
            return float(x), float(y)
    raise RuntimeError("no free place for PLACE on this scene")


def _param(plan: Any, *names: str) -> str | None:
    return next((n for n in names if n in plan.params), None)


def trial_args(task: str, plan: Any, scene: dict[str, Any], seed: int) -> dict[str, Any]:
    """Parameter overrides for one trial (typed values)."""
    rng = np.random.default_rng([seed, 7])
    out: dict[str, Any] = {}
    if task == "grasp":
        cube = str(rng.choice(sorted(SIZES)))
        name = _param(plan, "cube", "object")
        if name:
            out[name] = cube
    elif task == "place":
        name = _param(plan, "cube", "object")
        cube = "A"
        if name:
            out[name] = cube
        x, y = _place_target(scene, rng)
        for names, v in ((("x", "at_x", "target_x"), x), (("y", "at_y", "target_y"), y)):
            pname = _param(plan, *names)
            if pname:
                out[pname] = v
    return out


def run_trial(job: tuple[str, int, str, float, float]) -> dict[str, Any]:
    """One judged run of ``task`` (the plan in folder ``plans``) on the scene drawn
    from ``seed`` (with the largest coordination error and drift)."""
    task, seed, plans, max_error, max_drift = job
    from planexec.cli import make_rig
    from planexec.plan import load_plan
    from planexec.trial import run_judged

    path = Path(plans) / f"{task}.yaml"
    scene = draw_scene(seed, max_error, max_drift)
    t0 = time.perf_counter()
    try:
        plan = load_plan(path)
        args = trial_args(task, plan, scene, seed)
        if args:
            plan = load_plan(path, overrides=args)
        rig = make_rig("sim", scene=scene, seed=seed)  # type: ignore[arg-type]
        run = run_judged(plan, rig, seed=seed)
    except Exception as exc:  # a crash is a result too: report it, do not lose the bench
        return {"task": task, "seed": seed, "outcome": "crash", "status": "crash",
                "root": f"crash {type(exc).__name__}", "failed_step": None,
                "why": f"{type(exc).__name__}: {exc}", "wall_s": time.perf_counter() - t0,
                "loops": [], "error_in": None}
    data = run.data
    truth = data.get("truth") or {}
    err = truth.get("final_error_in")
    return {"task": task, "seed": seed, "outcome": data.get("outcome"),
            "status": data["status"], "why": data.get("outcome_reason"),
            "root": (data.get("chain") or [{}])[0].get("code"),
            "failed_step": data.get("failed_step"),
            "wall_s": data["times"]["wall_s"], "sim_s": data["times"]["sim_s"],
            "loops": [r["iterations"] for r in data.get("loop_runs", [])],
            "error_in": max(abs(e) for e in err) if err else None,
            "absolute_in": (max(abs(e) for e in truth["absolute_error_in"])
                            if truth.get("absolute_error_in") else None)}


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
    ap.add_argument("--max-error", type=float, default=0.6,
                    help="largest coordination error drawn, inches (default 0.6)")
    ap.add_argument("--max-drift", type=float, default=20.0,
                    help="largest pot drift drawn, raster units (default 20)")
    ap.add_argument("--plan-dir", default=str(PLANS),
                    help="folder of the plans (default: the bundled plans)")
    opts = ap.parse_args()
    n = 10 if opts.quick else opts.trials
    tasks = [t.strip() for t in opts.plans.split(",") if t.strip()]
    plans = Path(opts.plan_dir)
    missing = [t for t in tasks if not (plans / f"{t}.yaml").is_file()]
    for t in missing:
        print(f"skipping {t}: no plan {plans / t}.yaml", file=sys.stderr)
    tasks = [t for t in tasks if t not in missing]
    from planexec.plan import load_plan

    for t in tasks:  # a plan that does not load is one message, not N crashed trials
        load_plan(plans / f"{t}.yaml")
    jobs = [(t, opts.seed + i, str(plans), opts.max_error * INCH, opts.max_drift)
            for t in tasks for i in range(n)]
    t0 = time.perf_counter()
    ctx = mp.get_context("fork")
    rows: list[dict[str, Any]] = []
    with ctx.Pool(max(1, opts.workers)) as pool:
        for i, row in enumerate(pool.imap_unordered(run_trial, jobs, chunksize=1), 1):
            rows.append(row)
            if row["outcome"] != "a":
                print(f"[{i}/{len(jobs)}] {row['task']} seed {row['seed']}: "
                      f"({row['outcome']}) {row['why']}", file=sys.stderr)
            elif i % 20 == 0:
                print(f"[{i}/{len(jobs)}] ...", file=sys.stderr)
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
