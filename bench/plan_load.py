"""Plan loading cost per step at 1k, 10k and 100k steps: is it linear?

Each size is a plan of NOOP skill calls (rule II on one step in ten, as
bench/executor.py), loaded with ``load_plan`` from a file: YAML with marks, key
checks, pydantic validation, linking and compiling. The 1 MiB cap on files users
name is lifted here (a 100k-step plan is about 1.9 MB).

Prints one JSON object on its last line: per size the best ``us_per_step`` (wall)
and ``cpu_us_per_step`` over its repetitions, and ``ratio_100k_to_1k`` (CPU per step
at the largest size over the smallest; 1.0 is linear).
"""

from __future__ import annotations

import argparse
import gc
import json
import tempfile
import time
from pathlib import Path
from typing import Any

from planexec import yamlio
from planexec.plan import load_plan


def plan_text(steps: int) -> str:
    body = "\n".join("  - skill: NOOP\n    guards: [II]" if i % 10 == 0 else "  - skill: NOOP"
                     for i in range(steps))
    return f"plan: BENCH\ndoc: {steps} no-op skill calls\nsteps:\n{body}\n"


def time_load(path: Path) -> tuple[float, float]:
    gc.collect()  # each load starts from the same heap, not from the previous one's garbage
    t0, c0 = time.perf_counter(), time.process_time()
    plan = load_plan(path)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    assert plan.steps
    return wall, cpu


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, nargs="+", default=[1000, 10000, 100000])
    ap.add_argument("--repeat", type=int, default=3,
                    help="repetitions of the largest size (smaller ones get more)")
    opts = ap.parse_args()
    yamlio.load_yaml.__kwdefaults__["max_bytes"] = 1 << 26
    out: dict[str, Any] = {"bench": "plan_load"}
    sizes = sorted(opts.steps)
    with tempfile.TemporaryDirectory() as tmp:
        for steps in sizes:
            path = Path(tmp) / f"bench{steps}.yaml"
            path.write_text(plan_text(steps), encoding="utf-8")
            load_plan(path)  # warm: skill modules imported, caches filled
            reps = opts.repeat * max(1, sizes[-1] // steps // 10 + 1)
            runs = [time_load(path) for _ in range(min(reps, 20))]
            out[str(steps)] = {"us_per_step": round(min(r[0] for r in runs) / steps * 1e6, 2),
                               "cpu_us_per_step": round(min(r[1] for r in runs) / steps * 1e6, 2),
                               "repeat": len(runs)}
    first, last = out[str(sizes[0])], out[str(sizes[-1])]
    out[f"ratio_{sizes[-1] // 1000}k_to_{sizes[0] // 1000}k"] = round(
        last["cpu_us_per_step"] / first["cpu_us_per_step"], 3)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
