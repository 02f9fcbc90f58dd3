"""STACK's wall time per run against an earlier checkout, side by side (issue 11: the
envelope's recovery must not make STACK much slower than it was).

Runs ``planexec run`` of the bundled STACK plan on the default scene, seed by seed, in
this tree and in ``--baseline`` (a checkout of the earlier commit, e.g. made with ``git
worktree add /tmp/base be83da7``), alternating which goes first so machine load falls on
both alike. Each run is a fresh process (what a user waits for); the report's in-process
``wall_s`` (imports excluded) is read too. Prints one JSON object: per tree the median
process wall and report wall, outcomes; ``ratio`` (this tree's median report wall over
the baseline's) and ``ratio_process`` (the same for the whole process).

Run: python bench/stack_wall.py --baseline DIR [--seeds 10] [--seed-base 1000]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parents[1]
PLAN = Path("planexec") / "data" / "plans" / "stack.yaml"


def one_run(tree: Path, seed: int) -> dict[str, Any]:
    """One STACK run in a fresh process on ``tree``'s code: its walls and outcome."""
    with tempfile.TemporaryDirectory() as tmp:
        report = Path(tmp) / "report.json"
        env = {**os.environ, "PYTHONPATH": str(tree)}
        cmd = [sys.executable, "-c", "from planexec.cli import main; raise SystemExit(main())",
               "run", str(tree / PLAN), "--seed", str(seed), "--report", str(report), "-q"]
        t0 = time.perf_counter()
        subprocess.run(cmd, cwd=tree, env=env, capture_output=True, check=False)
        process = time.perf_counter() - t0
        data = json.loads(report.read_text()) if report.is_file() else {}
    times = data.get("times") or {}
    return {"process_s": process, "wall_s": times.get("wall_s"),
            "outcome": data.get("outcome") or data.get("status") or "no report"}


def _figures(rows: list[dict[str, Any]]) -> dict[str, Any]:
    walls = [r["wall_s"] for r in rows if r["wall_s"] is not None]
    outcomes: dict[str, int] = {}
    for r in rows:
        outcomes[r["outcome"]] = outcomes.get(r["outcome"], 0) + 1
    return {"runs": len(rows), "median_wall_s": round(statistics.median(walls), 3) if walls
            else None, "median_process_s": round(statistics.median(
                r["process_s"] for r in rows), 3), "outcomes": outcomes}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--baseline", required=True, help="a checkout of the earlier commit")
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--seed-base", type=int, default=1000)
    args = ap.parse_args()
    base = Path(args.baseline).resolve()
    if not (base / PLAN).is_file():
        raise SystemExit(f"bench/stack_wall.py: {base} has no {PLAN} (not a planexec checkout)")
    rows: dict[str, list[dict[str, Any]]] = {"this": [], "baseline": []}
    for i in range(args.seeds):
        seed = args.seed_base + i
        order = [("this", HERE), ("baseline", base)]
        for name, tree in order if i % 2 == 0 else order[::-1]:
            rows[name].append(one_run(tree, seed))
        print(f"[{i + 1}/{args.seeds}] seed {seed}", file=sys.stderr, flush=True)
    this, old = _figures(rows["this"]), _figures(rows["baseline"])
    out = {"this": this, "baseline": {**old, "tree": str(base)},
           "ratio": round(this["median_wall_s"] / old["median_wall_s"], 3)
           if this["median_wall_s"] and old["median_wall_s"] else None,
           "ratio_process": round(this["median_process_s"] / old["median_process_s"], 3),
           "seeds": [args.seed_base, args.seed_base + args.seeds - 1],
           "command": "python bench/stack_wall.py " + " ".join(sys.argv[1:])}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
