"""Benchmark of the campaign machinery: STACK trials per minute on the local pool at 1
and 2 workers (the scaling), and the machinery's cost per trial against a bare loop of
the same trials.

``bare_loop``: the trials one after the other in this process, each what ``planexec run``
does (:func:`planexec.session.run_trial` on the family's scene), imports paid before.
``local_1`` / ``local_2``: the same trials as a campaign (process pool, store, kept
scene and report files, progress off) at 1 and 2 workers, each from the call to its end
(worker start-up included). The three take turns over the seeds in ``--rounds`` rounds
(in rotating order), so a machine growing busier or quieter meanwhile weighs on each
alike. ``overhead_pct``: ``vs_bare_loop`` the campaign at 1 worker
against the bare loop; ``in_campaign`` the campaign at 1 worker against the sum of its
own trials' times (measured in the worker, so side by side with the machinery however
busy the machine is); ``machinery_ms_per_trial`` the same without the workers' start-up
(``worker_startup_s``, once per round). ``estimate``: 10,000 trials here at 2 workers,
and the core-hours they cost anywhere (a Ray cluster of N machines of C cores:
core-hours / (N C)).
``same_results``: the two campaigns' rows agree (every column but times and paths).

Run: python bench/campaign.py [--trials 200] [--seed 2000] [--plan stack] [--rounds 4]
Prints one JSON object last.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

from planexec.campaign.runner import run_campaign
from planexec.campaign.spec import campaign_from_data
from planexec.yamlio import Marks

TIMES = ("wall_s", "finished_at", "rerun", "campaign_id")


def bare_loop(plan: str, seeds: range) -> float:
    """Seconds for the trials one after another here (imports paid before)."""
    from planexec.campaign.worker import warm_up
    from planexec.families import load_family
    from planexec.session import run_trial

    warm_up()
    family = load_family("default")
    t0 = time.perf_counter()
    for seed in seeds:
        run_trial(plan, family=family, seed=seed)
    return time.perf_counter() - t0


def campaign(plan: str, seeds: range, workers: int, out: Path) -> tuple[float, list[dict]]:
    """Seconds for the trials as a campaign into ``out``, and its rows."""
    data = {"campaign": f"bench-{plan}-{workers}", "plans": [plan],
            "scenes": [{"family": "default"}], "seeds": {"range": [seeds.start, seeds.stop]},
            "keep": {"reports": "all", "traces": "failures"}}
    loaded = campaign_from_data(data, Marks("bench/campaign.py"), Path.cwd(),
                                default_name=data["campaign"])
    t0 = time.perf_counter()
    result = run_campaign(loaded, out=out, workers=workers, quiet=True)
    return time.perf_counter() - t0, result.trials()


def worker_startup() -> float:
    """Seconds to start one worker process and import what a trial needs."""
    import multiprocessing as mp

    from planexec.campaign.worker import warm_up

    ctx = mp.get_context("spawn")
    t0 = time.perf_counter()
    p = ctx.Process(target=warm_up)
    p.start()
    p.join()
    return time.perf_counter() - t0


def _rate(n: int, seconds: float) -> float:
    return round(n / seconds * 60.0, 2)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=200, help="trials per measurement")
    ap.add_argument("--seed", type=int, default=2000, help="the first trial's seed")
    ap.add_argument("--plan", default="stack", help="the bundled plan (default stack)")
    ap.add_argument("--rounds", type=int, default=4,
                    help="the measurements take turns in this many rounds (default 4)")
    opts = ap.parse_args()
    seeds = range(opts.seed, opts.seed + opts.trials)
    n = len(seeds)
    load_before = os.getloadavg()
    startup = worker_startup()
    rounds = max(1, min(opts.rounds, n))
    bare = one_s = two_s = 0.0
    one: list[dict] = []
    two: list[dict] = []
    with tempfile.TemporaryDirectory(prefix="planexec-bench-campaign-") as tmp:
        for r in range(rounds):  # side by side: the three take turns, in rotating order
            chunk = seeds[r * n // rounds:(r + 1) * n // rounds]
            for mode in [("bare", "one", "two")[(i + r) % 3] for i in range(3)]:
                if mode == "bare":
                    bare += bare_loop(opts.plan, chunk)
                else:
                    workers = 1 if mode == "one" else 2
                    dt, rows = campaign(opts.plan, chunk, workers, Path(tmp) / f"{mode}{r}")
                    if mode == "one":
                        one_s += dt
                        one += rows
                    else:
                        two_s += dt
                        two += rows
    in_trials = sum(r["wall_s"] for r in one)
    per_trial = bare / n
    kinds: dict[str, int] = {}
    for r in two:
        k = r["outcome"] or r["status"]
        kinds[k] = kinds.get(k, 0) + 1
    same = ([{k: v for k, v in r.items() if k not in TIMES} for r in one]
            == [{k: v for k, v in r.items() if k not in TIMES} for r in two])
    out: dict[str, Any] = {
        "plan": opts.plan.upper(), "trials": n, "seeds": [seeds.start, seeds.stop - 1],
        "bare_loop": {"wall_s": round(bare, 2), "trials_per_min": _rate(n, bare)},
        "local_1": {"wall_s": round(one_s, 2), "trials_per_min": _rate(n, one_s)},
        "local_2": {"wall_s": round(two_s, 2), "trials_per_min": _rate(n, two_s)},
        "scaling_2_over_1": round(one_s / two_s, 3),
        "overhead_pct": {"vs_bare_loop": round((one_s - bare) / bare * 100.0, 2),
                         "in_campaign": round((one_s - in_trials) / in_trials * 100.0, 2)},
        "machinery_ms_per_trial": round((one_s - rounds * startup - in_trials) / n * 1e3, 1),
        "worker_startup_s": round(startup, 2),
        "trial_s": {"mean": round(per_trial, 3),
                    "median_in_campaign": round(statistics.median(r["wall_s"] for r in one),
                                                3)},
        "outcomes": kinds,
        "not_a": [{"seed": r["seed"], "outcome": r["outcome"] or r["status"],
                   "why": (r["outcome_reason"] or "")[:120]} for r in two
                  if r["outcome"] != "a"][:10],
        "same_results": same,
        "estimate": {"10000_trials_here_2_workers_h": round(10000 / n * two_s / 3600.0, 2),
                     "10000_trials_core_h": round(10000 * per_trial / 3600.0, 2)},
        "cores": os.cpu_count(),
        "load_average": {"start": [round(x, 2) for x in load_before],
                         "end": [round(x, 2) for x in os.getloadavg()]},
        "provisional": max(*load_before, *os.getloadavg()) > 0.5 * (os.cpu_count() or 1),
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
