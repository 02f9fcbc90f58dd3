"""Benchmark of hand-eye coordination memory across runs (thesis 5.1.5, ``--world-state``).

For each of ``seeds`` arms (the default scene with a coordination error field of up to
0.6 in, its shape fixed by the seed), GRASP_RELEASE (grasp A with visual feedback,
release it, move away: planexec.harness.memory_runs) runs twice as ``planexec run
--world-state FILE`` does (planexec.session.run_trial, then the save) on fresh
simulators of the same scene: first from nothing, then
from what the first run saved (square corrections WM2/WM3, the h.t.c. WM8 of A),
with other repeatability noise and scene analysis. Per run it reports:

  loops        feedback-loop iterations (as ``--report`` counts them)
  corrections  correcting moves made from a measured error (measure-and-correct cycles,
               the pre-grasp centring included)
  error_in     the first measured grasp error, inches
  calls        skill calls; ok: runs that succeeded; wall_s: seconds per run

as ``first`` and ``second`` (mean, median and max where it matters), and the share of
arms where the second run needed fewer (``fewer``) or no more (``no_more``) correcting
cycles.

``stack`` (5.1.5 a: "the initial error in stacking is smaller if the supporting object
has already been grasped once"), over the first ``stack_seeds`` arms: STACK (A on B)
from nothing (``alone``) against STACK from the state a GRASP_RELEASE of B saved
(``after``): the stacking loop's iterations (``loops``), its first measured error
(``error_in``), successes (``ok``), and the share of arms with fewer stacking loops.
Prints one JSON object on its last line.
"""

from __future__ import annotations

import json
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from planexec.harness.memory_runs import RunStats, stack_runs, two_runs


def summary(runs: list[RunStats], walls: list[float]) -> dict[str, Any]:
    return {"loops": _stats([r.loops for r in runs]),
            "corrections": _stats([r.corrections for r in runs]),
            "error_in": _stats([r.first_error_in for r in runs]),
            "calls": round(statistics.fmean(r.skill_calls for r in runs), 2),
            "ok": sum(r.exit_code == 0 for r in runs),
            "wall_s": round(statistics.median(walls), 2)}


def _stats(values: list[float], digits: int = 3) -> dict[str, float]:
    return {"mean": round(statistics.fmean(values), digits),
            "median": round(statistics.median(values), digits),
            "max": round(max(values), digits)}


def stacking(seeds: int, tmp: Path) -> dict[str, Any]:
    out: dict[str, list[RunStats]] = {"alone": [], "after": []}
    for seed in range(seeds):
        alone, learned, after = stack_runs(tmp / f"stack{seed}", seed, seed)
        out["alone"].append(alone)
        out["after"].append(after)
        print(f"arm {seed} stack: loops {alone.loops_of('STACK/feedback')} -> "
              f"{after.loops_of('STACK/feedback')}, first error "
              f"{alone.first_error('STACK/feedback/measure'):.3f} -> "
              f"{after.first_error('STACK/feedback/measure'):.3f} in "
              f"(learning run exit {learned.exit_code})", file=sys.stderr)
    res: dict[str, Any] = {"seeds": seeds}
    for key, runs in out.items():
        errors = [r.first_error("STACK/feedback/measure") for r in runs]
        res[key] = {"loops": _stats([r.loops_of("STACK/feedback") for r in runs]),
                    "error_in": _stats([e for e in errors if math.isfinite(e)] or [math.nan]),
                    "ok": sum(r.exit_code == 0 for r in runs)}
    res["fewer"] = round(sum(b.loops_of("STACK/feedback") < a.loops_of("STACK/feedback")
                             for a, b in zip(out["alone"], out["after"], strict=True))
                         / seeds, 3)
    return res


def main(seeds: int = 20, stack_seeds: int = 10) -> dict[str, Any]:
    firsts: list[RunStats] = []
    seconds: list[RunStats] = []
    walls: list[float] = []
    with tempfile.TemporaryDirectory(prefix="planexec-memory-") as tmp:
        for seed in range(seeds):
            t0 = time.perf_counter()
            first, second = two_runs(Path(tmp) / str(seed), seed, seed)
            walls.append((time.perf_counter() - t0) / 2)
            firsts.append(first)
            seconds.append(second)
            print(f"arm {seed}: corrections {first.corrections} -> {second.corrections}, "
                  f"loops {first.loops} -> {second.loops}, first error "
                  f"{first.first_error_in:.3f} -> {second.first_error_in:.3f} in",
                  file=sys.stderr)
        stack = stacking(stack_seeds, Path(tmp))
    pairs = list(zip(firsts, seconds, strict=True))
    return {"seeds": seeds, "field_max_in": 0.6,
            "first": summary(firsts, walls), "second": summary(seconds, walls),
            "fewer": round(sum(b.corrections < a.corrections for a, b in pairs) / seeds, 3),
            "no_more": round(sum(b.corrections <= a.corrections for a, b in pairs) / seeds, 3),
            "stack": stack}


if __name__ == "__main__":
    args = [int(a) for a in sys.argv[1:3]]
    print(json.dumps(main(*args)))
