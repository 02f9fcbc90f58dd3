"""Benchmark of hand-eye coordination memory across runs (thesis 5.1.5, ``--world-state``).

For each of ``seeds`` arms (the default scene with a coordination error field of up to
0.6 in, its shape fixed by the seed), GRASP_RELEASE (grasp A with visual feedback,
release it, move away: tests/memory_support.py) runs twice through ``planexec run
--world-state FILE`` on fresh simulators of the same scene: first from nothing, then
from what the first run saved (square corrections WM2/WM3, the h.t.c. WM8 of A),
with other repeatability noise and scene analysis. Per run it reports:

  loops        feedback-loop iterations (as ``--report`` counts them)
  corrections  correcting moves made from a measured error (measure-and-correct cycles,
               the pre-grasp centring included)
  error_in     the first measured grasp error, inches
  calls        skill calls; ok: runs that succeeded; wall_s: seconds per run

as ``first`` and ``second`` (mean, median and max where it matters), and the share of
arms where the second run needed fewer (``fewer``) or no more (``no_more``) correcting
cycles. Prints one JSON object on its last line.
"""

from __future__ import annotations

import json
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from memory_support import RunStats, two_runs  # noqa: E402


def summary(runs: list[RunStats], walls: list[float]) -> dict[str, Any]:
    def stats(values: list[float], digits: int = 3) -> dict[str, float]:
        return {"mean": round(statistics.fmean(values), digits),
                "median": round(statistics.median(values), digits),
                "max": round(max(values), digits)}

    return {"loops": stats([r.loops for r in runs]),
            "corrections": stats([r.corrections for r in runs]),
            "error_in": stats([r.first_error_in for r in runs]),
            "calls": round(statistics.fmean(r.skill_calls for r in runs), 2),
            "ok": sum(r.exit_code == 0 for r in runs),
            "wall_s": round(statistics.median(walls), 2)}


def main(seeds: int = 20) -> dict[str, Any]:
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
    pairs = list(zip(firsts, seconds, strict=True))
    return {"seeds": seeds, "field_max_in": 0.6,
            "first": summary(firsts, walls), "second": summary(seconds, walls),
            "fewer": round(sum(b.corrections < a.corrections for a, b in pairs) / seeds, 3),
            "no_more": round(sum(b.corrections <= a.corrections for a, b in pairs) / seeds, 3)}


if __name__ == "__main__":
    print(json.dumps(main(int(sys.argv[1]) if len(sys.argv) > 1 else 20)))
