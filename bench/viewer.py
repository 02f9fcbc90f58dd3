"""What seeing a run costs: the replay page of a ~60-step STACK run (its size, the time
to write it) and the live view's share of a run's wall time, measured side by side in
one process.

The run: the bundled STACK on the default scene with the bundled stacking_trouble
faults, seed 2 (60 skill calls: a guard failure, a misjudged stack re-stacked, lost
window reads, a bumped cube). "plain" is what ``planexec run --trace`` does (the trace
file and the harness' world/truth records); "live" adds what ``--serve`` does (camera
frames and window pixels in the trace, the live server, and one client reading the
event stream as a browser would). Plain and live runs alternate; medians are compared.

Prints one JSON object. Run: python bench/viewer.py [--repeats 3] [--seed 2]
"""

from __future__ import annotations

import argparse
import http.client
import json
import statistics
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "planexec" / "data"
FAULTS = DATA / "faults" / "stacking_trouble.yaml"


def _rig(seed: int) -> Any:
    from planexec.session import build_rig

    return build_rig(DATA / "scenes" / "default.yaml", seed=seed, faults=FAULTS)


def _reader(port: int, got: list[int]) -> None:
    """A browser's EventSource: reads the stream to its end."""
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=120)
    conn.request("GET", "/events?from=0")
    resp = conn.getresponse()
    for line in resp:
        if line.startswith(b"data: {"):
            got.append(1)
    conn.close()


def one_run(plan: Any, seed: int, folder: Path, live: bool) -> dict[str, Any]:
    from planexec.exec import JsonlSink
    from planexec.trial import goal_of, run_judged
    from planexec.view.live import LiveView
    from planexec.view.observe import RunObserver

    rig = _rig(seed)
    trace = folder / ("live.jsonl" if live else "plain.jsonl")
    sinks: list[Any] = [JsonlSink(trace)]
    observer = RunObserver(rig.world, rig.simulator, goal=goal_of(plan), frames=live)
    view, reader, got = None, None, []
    if live:
        view = LiveView(plan)
        view.start()
        sinks.append(view)
        reader = threading.Thread(target=_reader, args=(view.port, got), daemon=True)
        reader.start()
        time.sleep(0.05)  # connected before the run starts
    wall, cpu = time.perf_counter(), time.thread_time()
    run = run_judged(plan, rig, seed=seed, sinks=sinks, watchers=[observer])
    wall, cpu = time.perf_counter() - wall, time.thread_time() - cpu
    if view is not None:
        assert reader is not None
        reader.join(60)
        view.stop()
    return {"wall_s": wall, "cpu_s": cpu, "steps": run.report.steps, "trace": trace,
            "streamed": len(got), "outcome": run.verdict.outcome.value}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--seed", type=int, default=2)
    a = p.parse_args()
    from planexec.exec.trace import read_trace
    from planexec.plan import load_plan
    from planexec.view.mcap_log import write_mcap
    from planexec.view.page import write_page, write_trace_page
    from planexec.view.replay import load_run_plan

    plan = load_plan(DATA / "plans" / "stack.yaml")
    folder = Path(tempfile.mkdtemp(prefix="planexec-bench-viewer-"))
    one_run(plan, a.seed, folder, live=True)  # warm: imports, renderer, first page
    plain, live = [], []
    for _ in range(a.repeats):
        plain.append(one_run(plan, a.seed, folder, live=False))
        live.append(one_run(plan, a.seed, folder, live=True))
    records = list(read_trace(live[-1]["trace"]))
    t = time.perf_counter()
    write_page(folder / "mem.html", records, plan)
    from_records = time.perf_counter() - t
    t = time.perf_counter()
    page = write_trace_page(live[-1]["trace"], folder / "run.html")
    from_file = time.perf_counter() - t
    t = time.perf_counter()
    write_mcap(folder / "run.mcap", records)
    mcap_s = time.perf_counter() - t
    t = time.perf_counter()
    load_run_plan(records)
    plan_s = time.perf_counter() - t
    plain_s = statistics.median(r["wall_s"] for r in plain)
    live_s = statistics.median(r["wall_s"] for r in live)
    print(json.dumps({
        "run": f"STACK, default scene, stacking_trouble faults, seed {a.seed}",
        "skill_calls": live[-1]["steps"], "outcome": live[-1]["outcome"],
        "records": len(records), "records_streamed": live[-1]["streamed"],
        "page_bytes": page.stat().st_size,
        "page_write_s": {"from_records": round(from_records, 3),
                         "from_trace_file": round(from_file, 3),
                         "of_which_plan_load": round(plan_s, 3)},
        "mcap_bytes": (folder / "run.mcap").stat().st_size, "mcap_write_s": round(mcap_s, 3),
        "plain_trace_bytes": plain[-1]["trace"].stat().st_size,
        "live_trace_bytes": live[-1]["trace"].stat().st_size,
        "wall_s": {"plain": [round(r["wall_s"], 3) for r in plain],
                   "live": [round(r["wall_s"], 3) for r in live]},
        "live_overhead": round(live_s / plain_s - 1.0, 3),
        # the run's own thread: what the live sink costs the run, whatever else the
        # machine (or the stand-in browser thread) does; the least of the repeats
        "run_thread_cpu_s": {"plain": round(min(r["cpu_s"] for r in plain), 3),
                             "live": round(min(r["cpu_s"] for r in live), 3)},
        "live_overhead_cpu": round(min(r["cpu_s"] for r in live)
                                   / min(r["cpu_s"] for r in plain) - 1.0, 3),
        "note": "wall figures are provisional on a shared machine; the ratios are of runs "
                "alternated in one process",
    }))


if __name__ == "__main__":
    main()
