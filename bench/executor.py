"""Executor overhead per skill call: a 1,000-step plan of NOOP skills, all phases
(guards, before/after transactions, command) and JSONL tracing to a temp file
(``--sink null``: no trace file, to see what writing it costs).

Prints one JSON object on its last line: ``us_per_step`` is the best of
``--repeat`` runs in wall time (the machine is shared, so the best run is the least
noisy); ``cpu_us_per_step`` the best in this process's CPU time (user + system,
which other processes on the machine disturb far less).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from planexec.exec import JsonlSink, NullSink, Trace, run_plan
from planexec.plan import load_plan
from planexec.skills.testing import fake_hardware
from planexec.world import WorldModel


def plan_text(steps: int) -> str:
    body = "\n".join("  - skill: NOOP\n    guards: [II]" if i % 10 == 0 else "  - skill: NOOP"
                     for i in range(steps))
    return f"plan: BENCH\ndoc: {steps} no-op skill calls\nsteps:\n{body}\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--sink", choices=("file", "null"), default="file",
                    help="file: the JSONL trace file of `planexec run --trace`; null: none")
    opts = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.yaml"
        path.write_text(plan_text(opts.steps), encoding="utf-8")
        plan = load_plan(path)
        times: list[float] = []
        cpu: list[float] = []
        records = 0
        for _ in range(opts.repeat):
            sink = JsonlSink(Path(tmp) / "trace.jsonl") if opts.sink == "file" else NullSink()
            trace = Trace([sink])
            t0, c0 = time.perf_counter(), time.process_time()
            report = run_plan(plan, hardware=fake_hardware(), world=WorldModel.empty(),
                              seed=0, trace=trace)
            trace.close()
            times.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
            assert report.ok and report.steps == opts.steps, report.summary()
            records = trace.seq
    best = min(times)
    print(json.dumps({"bench": "executor", "steps": opts.steps, "repeat": opts.repeat,
                      "sink": opts.sink,
                      "us_per_step": round(best / opts.steps * 1e6, 2),
                      "cpu_us_per_step": round(min(cpu) / opts.steps * 1e6, 2),
                      "us_per_step_median": round(sorted(times)[len(times) // 2]
                                                  / opts.steps * 1e6, 2),
                      "trace_records": records}))


if __name__ == "__main__":
    main()
