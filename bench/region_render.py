"""The simulated camera's region renders (a window read at a new head state renders only
its window, planexec.hw.sim.render.render_frame's ``region``) in STACK runs.

Part ``views``: one STACK run (default scene, ``--seed``) in this process per region
margin (``--margins``, the pixels rendered around the first window of a view), keeping
what each render the camera asked for was given; then each is rendered again, the
least of ``--repeat`` rounds: the whole frame (what every view cost before) and, for a
view's first window, the region the run rendered. Reported: ``views`` (head states or
scenes window reads were made at), the median ``frame_ms`` and the run's total
``all_frames_ms`` if every view were a whole frame; per margin ``frames_needed`` (views
whose later window lay outside the first's region, so the whole frame was rendered too),
the median ``region_ms`` and ``renders_ms``, the run's regions plus frames needed.

Part ``runs``: STACK seeds ``--seed-base``.. in this process, region renders on and off
alternately (which goes first alternates too), each run's in-process wall (the report's
``wall_s``); medians, their ratio, the camera's counts, and whether the traces were the
same record for record (they must be: the volts are the same to the bit).

Run: python bench/region_render.py [--seed 1000] [--seeds 3] [--seed-base 1000]
     [--repeat 3] [--margins 0 6 12]
Prints one JSON object on its last line.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import statistics
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
PLAN = ROOT / "planexec" / "data" / "plans" / "stack.yaml"


def _run(seed: int, regions: bool) -> tuple[dict[str, Any], Any, str]:
    """One STACK run with region renders on or off: report, camera, trace digest."""
    from planexec.exec import MemorySink
    from planexec.session import Attachments, run_trial

    sink = MemorySink()

    def attach(rig: Any) -> Attachments:
        rig.simulator._camera.render_regions = regions  # the bench's switch, outside the wall
        return Attachments()

    trial = run_trial(PLAN, seed=seed, sinks=[sink], attach=attach)
    digest = hashlib.sha256("\n".join(sink.lines).encode()).hexdigest()
    return trial.data, trial.rig.simulator._camera, digest


def _least_ms(fn: Any, repeat: int) -> float:
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best * 1e3


def _recorded_renders(seed: int, margin: int) -> list[tuple[tuple[Any, ...], dict[str, Any]]]:
    """What each render the camera asked for in one STACK run was given, the camera's
    region margin set to ``margin``."""
    from planexec.hw.sim import camera as camera_module

    calls: list[tuple[tuple[Any, ...], dict[str, Any]]] = []
    render, kept = camera_module.render_frame, camera_module.REGION_MARGIN

    def keeping(*args: Any, **kw: Any) -> Any:
        calls.append(((list(args[0]), *args[1:]), dict(kw)))
        return render(*args, **kw)

    camera_module.render_frame = keeping  # type: ignore[assignment]
    camera_module.REGION_MARGIN = margin
    try:
        _run(seed, regions=True)
    finally:
        camera_module.render_frame, camera_module.REGION_MARGIN = render, kept
    return calls


def views(seed: int, repeat: int, margins: list[int]) -> dict[str, Any]:
    """Re-render the views of one STACK run whole, and as the regions (and the whole
    frames a second window needed) the run rendered with each margin."""
    from planexec.hw.sim.render import render_frame

    out: dict[str, Any] = {"seed": seed}
    for margin in margins:
        calls = _recorded_renders(seed, margin)
        region_ms, needed_ms, frame_ms = [], [], []
        for args, kw in calls:
            whole = {**kw, "region": None}
            ms = _least_ms(lambda a=args, k=whole: render_frame(*a, **k), repeat)
            if kw.get("region") is None:  # a second window of the view
                needed_ms.append(ms)
                continue
            frame_ms.append(ms)
            region_ms.append(_least_ms(lambda a=args, k=kw: render_frame(*a, **k), repeat))
        if "views" not in out:
            out |= {"views": len(frame_ms), "frame_ms": round(statistics.median(frame_ms), 3),
                    "all_frames_ms": round(sum(frame_ms), 1)}
        out[f"margin_{margin}"] = {"frames_needed": len(needed_ms),
                                   "region_ms": round(statistics.median(region_ms), 3),
                                   "renders_ms": round(sum(region_ms) + sum(needed_ms), 1)}
    return out


def runs(seed_base: int, seeds: int) -> dict[str, Any]:
    """STACK runs with region renders on and off, side by side."""
    rows: dict[bool, list[dict[str, Any]]] = {True: [], False: []}
    same = True
    for i in range(seeds):
        digests = {}
        order = (True, False) if i % 2 == 0 else (False, True)
        for regions in order:
            data, cam, digest = _run(seed_base + i, regions)
            digests[regions] = digest
            rows[regions].append({"wall_s": data["times"]["wall_s"],
                                  "frames": cam.frames_rendered,
                                  "regions": cam.regions_rendered,
                                  "reads": cam.window_reads})
        same &= digests[True] == digests[False]
        print(f"[{i + 1}/{seeds}] seed {seed_base + i}", file=sys.stderr, flush=True)

    def figures(r: list[dict[str, Any]]) -> dict[str, Any]:
        return {"median_wall_s": round(statistics.median(x["wall_s"] for x in r), 3),
                "window_reads": sum(x["reads"] for x in r),
                "frames_rendered": sum(x["frames"] for x in r),
                "regions_rendered": sum(x["regions"] for x in r)}

    on, off = figures(rows[True]), figures(rows[False])
    return {"seeds": [seed_base, seed_base + seeds - 1], "regions_on": on, "regions_off": off,
            "ratio": round(on["median_wall_s"] / off["median_wall_s"], 3),
            "traces_identical": same}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seed", type=int, default=1000, help="the run whose views are timed")
    ap.add_argument("--seeds", type=int, default=3, help="runs each way")
    ap.add_argument("--seed-base", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--margins", type=int, nargs="+", default=[0, 6, 12])
    args = ap.parse_args()
    _run(args.seed, regions=True)  # warm-up: imports, DART
    out = {"views": views(args.seed, args.repeat, args.margins),
           "runs": runs(args.seed_base, args.seeds),
           "command": "python bench/region_render.py " + " ".join(sys.argv[1:])}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
