"""Scouting the operating envelope (docs/envelope.md): one campaign per envelope family
(scenes/families/) with the plans that family is for, seeds of the tune range, one
worker; prints one JSON object per family and plan: the count of each result kind
(a)-(e) (and crash/timeout), the true final error of the successes (median, p95, max,
inches), the feedback loops' iterations (median, max) and wall seconds per run.

Run: python bench/envelope.py [--trials 20] [--seed 0] [--out campaigns/envelope]
     [--family placement ...] [--plan stack ...] [--workers 1]
     python bench/envelope.py --report --seed 40000 --trials 200 --workers 2 --out R
``--report`` runs the report range (seeds 5000 and up, refused below): the figures the
closing note gives, on seeds nothing was tuned on.
The campaigns stay in OUT/FAMILY (planexec campaign report OUT/FAMILY, and every
failed trial's trace for planexec explain). Seeds 0-99 are the tune range; 5000 and up
are the report range, not to be run while tuning.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from planexec.campaign.figures import summary
from planexec.campaign.runner import resume_campaign, run_campaign
from planexec.campaign.store import DB_NAME

PLANS = {
    "placement": ["grasp", "place", "stack"],
    "errors": ["stack", "place"],
    "light": ["stack", "place"],
    "clutter": ["stack", "place"],
    "big_on_small": ["stack"],
    "tower": ["tower"],
    "tower4": ["tower4"],
    "unstack": ["unstack"],
    "envelope": ["stack", "place"],
}
"""Each envelope family's plans (its `tasks:` give them their parameters)."""


def run_family(family: str, plans: list[str], seeds: range, out: Path,
               workers: int = 1) -> list[dict]:
    """Run (or finish) the family's campaign in ``out`` and return its groups' figures."""
    if (out / DB_NAME).exists():
        resume_campaign(out, workers=workers, quiet=True)
    else:
        run_campaign({"campaign": f"envelope-{family}", "plans": plans,
                      "scenes": [{"family": family}],
                      "seeds": {"range": [seeds.start, seeds.stop]},
                      "timeout": "600 s", "keep": {"reports": "all", "traces": "failures"}},
                     out=out, workers=workers, quiet=True)
    rows = []
    for g in summary(out)["groups"]:
        err = g["true_error_in"]
        rows.append({"family": family, "plan": g["plan"], "trials": g["trials"],
                     "counts": g["counts"], "success": g["success"]["rate"],
                     "success_95": [g["success"]["lo"], g["success"]["hi"]],
                     "true_error_in": {k: err.get(k) for k in ("median", "p95", "max")},
                     "loops": g["loops"], "wall_s": g["wall_s"], "folder": str(out)})
    return rows


def markdown(rows: list[dict]) -> str:
    """The rows as the table docs/envelope.md gives (counts (a)/(b)/(c)/(d)/(e), the
    success rate with its Wilson 95 % interval, true error of the (a), wall s)."""
    out = ["| family | plan | trials | (a)/(b)/(c)/(d)/(e) | success (95 % interval) "
           "| true error median / p95 / max (in) | wall s median |",
           "|---|---|---|---|---|---|---|"]
    for r in rows:
        c, e = r["counts"], r["true_error_in"]
        kinds = "/".join(str(c[k]) for k in "abcde")
        extra = "".join(f", {c[k]} {k}" for k in ("crash", "timeout") if c.get(k))
        lo, hi = r["success_95"]
        err = " / ".join("-" if e[k] is None else f"{e[k]:.3f}" for k in ("median", "p95", "max"))
        out.append(f"| {r['family']} | {r['plan'].upper()} | {r['trials']} | {kinds}{extra} | "
                   f"{100 * r['success']:.1f} % ({100 * lo:.1f}-{100 * hi:.1f}) | {err} | "
                   f"{r['wall_s']['median']:.1f} |")
    return "\n".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default="campaigns/envelope")
    ap.add_argument("--family", action="append", help="only these families")
    ap.add_argument("--plan", action="append", help="only these plans")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--report", action="store_true",
                    help="the report range: seeds 5000 and up, nothing tuned on them")
    args = ap.parse_args()
    if args.report and args.seed < 5000:
        raise SystemExit("bench/envelope.py: the report range starts at seed 5000")
    if not args.report and args.seed + args.trials > 100:
        raise SystemExit("bench/envelope.py: tune seeds are 0-99 (5000 and up are held out; "
                         "--report runs them)")
    seeds = range(args.seed, args.seed + args.trials)
    rows: list[dict] = []
    for family in args.family or list(PLANS):
        plans = [p for p in PLANS[family] if not args.plan or p in args.plan]
        if plans:
            for row in run_family(family, plans, seeds, Path(args.out) / family,
                                  args.workers):
                rows.append(row)
                print(json.dumps(row), flush=True)
    print(markdown(rows), file=sys.stderr)


if __name__ == "__main__":
    main()
