"""The judge on a fault campaign: old rule against new, on exactly the same runs.

Runs STACK (the bundled plan) on the bench's drawn scenes (bench/tasks.py) under
every fault kind, on several commands, with occurrence, probability and time
triggers, and classifies each run twice from the same run data: with the old rule
(any injected fault made a failed run (b), the root cause read from the chain's
first link) and with the evaluator's rule (docs/faults.md). Prints one JSON object
on its last line: per fault kind the counts of (a)-(e) old and new, the totals, every
run whose kind changed (fault, seed, old -> new, the new reason) and every other run
that did not reach (a).

Run: python bench/judge_check.py [--seeds 2000,2001,2002] [--workers 2] [--kinds K,...]
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

PLANS = Path(__file__).resolve().parents[1] / "planexec" / "data" / "plans"

VARIANTS: dict[str, list[dict[str, Any]]] = {
    "arm_stop": [
        {"command": "move_to", "occurrence": 3},
        {"command": "lift", "occurrence": 2},
        {"command": "move_down_until_force", "occurrence": 1, "at_fraction": 0.2},
        {"command": "move_incremental", "probability": 0.3},
        {"at_time": "25 s"},
    ],
    "touch_dead": [
        {"finger": 1},
        {"finger": 2, "at_time": "20 s"},
        {"finger": 1, "command": "close_until_touch", "duration": "2 s"},
    ],
    "touch_stuck": [
        {"finger": 1},
        {"finger": 2, "command": "close_until_touch", "duration": "1 s"},
    ],
    "grip_slip": [
        {"command": "lift", "occurrence": 1},
        {"command": "move_to", "occurrence": 1},
        {"command": "move_to", "probability": 0.3},
    ],
    "window_fail": [
        {"probability": 0.05, "times": 5},
        {"occurrence": 10, "reads": 3},
        {"at_time": "20 s", "reads": 100000},
    ],
    "pot_noise": [
        {"occurrence": 1},
        {"occurrence": 2, "scale": 30},
        {"at_time": "20 s"},
    ],
    "cube_bump": [
        {},
        {"distance": "0.5 in"},
    ],
    "lighting": [
        {"factor": 0.8, "at_time": "20 s"},
        {"factor": 0.3},
        {"factor": 0.3, "at_time": "20 s", "duration": "2 s"},
        {"factor": 1.5, "occurrence": 1},
    ],
    "pot_drift": [
        {"pan": "2 mrad", "at_time": "20 s"},
        {"pan": "20 mrad", "at_time": "10 s"},
        {"focus": "2 mm", "occurrence": 1},
    ],
}
"""Fault specs per kind (the kind is added): commands, triggers and sizes."""


def old_classify(status: str, chain: Sequence[Mapping[str, Any]], goal: Any, check: Any,
                 disturbed: Sequence[str], faults: Sequence[Any], end: Any) -> str | None:
    """The judge before issue 8: any injected fault justified a failed run unless the
    chain's FIRST link (the raw exception of a crash) had the skill_error code."""
    from planexec.evaluator import _guard_confirmed, _rejection_confirmed

    if goal is None or check is None:
        return None
    if status == "succeeded":
        return "a" if check.holds else "e"
    root = chain[0] if chain else {}
    code = str(root.get("code", root.get("type", "")))
    if check.holds:
        return "c"
    if check.unreachable and not disturbed:
        return "b"
    if disturbed:
        return "d"
    if code == "rejected" and _rejection_confirmed(goal, end):
        return "b"
    if code.startswith("guard") and _guard_confirmed(root, end, goal.object):
        return "b"
    if faults and not code.startswith("skill_error"):
        return "b"
    return "c"


def run_one(job: tuple[str, int, int, dict[str, Any]]) -> dict[str, Any]:
    """One judged STACK run under one fault; both judges' kinds."""
    kind, variant, seed, spec = job
    from planexec.evaluator import root_link
    from planexec.families import load_family
    from planexec.plan import load_plan
    from planexec.session import build_rig
    from planexec.trial import run_judged

    fault = {"kind": kind, **spec}
    t0 = time.perf_counter()
    try:
        rig = build_rig(load_family("default").draw(seed).scene, seed=seed,
                        faults={"faults": [fault]})
        run = run_judged(load_plan(PLANS / "stack.yaml"), rig, seed=seed)
    except Exception as exc:  # a crash of the harness is a finding too: keep the campaign
        return {"kind": kind, "variant": variant, "seed": seed, "old": "crash",
                "new": "crash", "why": f"{type(exc).__name__}: {exc}"}
    v = run.verdict
    old = old_classify(str(run.report.status), run.report.chain, v.goal, v.check,
                       v.disturbed, v.faults, v.end)
    return {"kind": kind, "variant": variant, "seed": seed, "fault": fault,
            "old": old, "new": str(v.outcome) if v.outcome else None,
            "root": root_link(run.report.chain).get("code"),
            "fired": len(v.faults), "why": v.reason,
            "wall_s": round(time.perf_counter() - t0, 2)}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", default="2000,2001,2002")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--kinds", default=",".join(VARIANTS))
    opts = ap.parse_args(argv)
    seeds = [int(s) for s in opts.seeds.split(",")]
    jobs = [(k, i, s, spec) for k in opts.kinds.split(",")
            for i, spec in enumerate(VARIANTS[k]) for s in seeds]
    rows: list[dict[str, Any]] = []
    t0 = time.perf_counter()
    with mp.get_context("spawn").Pool(opts.workers) as pool:
        for n, row in enumerate(pool.imap(run_one, jobs), 1):
            rows.append(row)
            print(f"[{n}/{len(jobs)}] {row['kind']} #{row['variant']} seed {row['seed']}: "
                  f"{row['old']} -> {row['new']}", file=sys.stderr, flush=True)
    kinds = ("a", "b", "c", "d", "e", "crash")

    def counts(sel: list[dict[str, Any]], which: str) -> dict[str, int]:
        return {k: sum(1 for r in sel if r[which] == k) for k in kinds}

    per_kind = {k: {"runs": len(sel), "old": counts(sel, "old"), "new": counts(sel, "new")}
                for k in opts.kinds.split(",")
                if (sel := [r for r in rows if r["kind"] == k])}
    def brief(r: dict[str, Any]) -> dict[str, Any]:
        return {"kind": r["kind"], "fault": r.get("fault"), "seed": r["seed"],
                "old": r["old"], "new": r["new"], "root": r.get("root"),
                "why": (r["why"] or "")[:300]}

    changed = [brief(r) for r in rows if r["old"] != r["new"]]
    kept = [brief(r) for r in rows if r["old"] == r["new"] and r["new"] != "a"]
    print(json.dumps({"plan": "STACK", "runs": len(rows), "seeds": seeds,
                      "old": counts(rows, "old"), "new": counts(rows, "new"),
                      "per_kind": per_kind, "changed": changed, "unchanged_not_a": kept,
                      "wall_s": round(time.perf_counter() - t0, 1)}))


if __name__ == "__main__":
    main()
