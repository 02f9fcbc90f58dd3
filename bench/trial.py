"""Benchmark: what one STACK trial costs in CPU against its physics and rendering floor.

In one persistent process, as a campaign worker runs trials: the imports, the bundled
plans and a first world paid once (the worker's own warm-up), one warm-up trial, then
``--trials`` STACK trials on the default scene (seeds from ``--seed``). Each trial runs
again and again, which gives the same trial bit for bit: plain, for the process CPU
time of the whole trial (build, plan, skills, eye, evaluator, report); and with timers
(``time.process_time``) around DART's ``World.step`` and around the synthesis of camera
frames (the render boxes read from DART, then the rasteriser) alone, for the floor: what
the trial would cost if everything but the physics and the picture were free. Plain and
timed runs alternate ``--repeat`` times and the least CPU of each is kept (other jobs
on a shared machine only ever add). A timer call's own CPU (measured here, a microsecond
or two on a virtual machine) is taken off each timed interval.

Prints one JSON object on its last line: ``trial_cpu_s`` and ``floor_cpu_s`` (median
per trial), ``ratio`` (all trials' CPU over all their floor), the floor's parts
(``step_cpu_s``, ``render_cpu_s``), the world steps and frames per trial, each trial's
outcome, and ``targets`` (ratio below 1.25).

    python bench/trial.py                   # 5 trials
    python bench/trial.py --trials 3 --profile /tmp/stack.prof   # cProfile the plain runs
"""

from __future__ import annotations

import argparse
import cProfile
import json
import statistics
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager, nullcontext
from typing import Any

TARGET_RATIO = 1.25


class Meter:
    """CPU seconds and calls inside the timed functions, by name."""

    def __init__(self) -> None:
        self.seconds = {"step": 0.0, "render": 0.0, "render_boxes": 0.0}
        self.calls = {"step": 0, "render": 0, "render_boxes": 0}

    def timed(self, name: str, fn: Callable[..., Any]) -> Callable[..., Any]:
        clock = time.process_time
        seconds, calls = self.seconds, self.calls

        def run(*args: Any, **kwargs: Any) -> Any:
            t0 = clock()
            try:
                return fn(*args, **kwargs)
            finally:
                seconds[name] += clock() - t0
                calls[name] += 1

        return run


class TimedWorld:
    """A DART world whose ``step`` is timed; everything else passes through."""

    def __init__(self, world: Any, meter: Meter) -> None:
        self._world = world
        self.step = meter.timed("step", world.step)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._world, name)


@contextmanager
def timed_rendering(meter: Meter) -> Iterator[None]:
    """Time frame synthesis: the render boxes read from the world, and the rasteriser."""
    from planexec.hw.sim import camera, simulator

    saved = camera.render_frame, simulator.scene_boxes
    camera.render_frame = meter.timed("render", saved[0])
    simulator.scene_boxes = meter.timed("render_boxes", saved[1])
    try:
        yield
    finally:
        camera.render_frame, simulator.scene_boxes = saved


def one_trial(plan: str, seed: int, profile: cProfile.Profile | None = None,
              meter: Meter | None = None) -> dict[str, Any]:
    """Run ``plan`` once: its outcome and CPU time, and with ``meter`` the floor inside it
    (the timers then cost the trial their own time too)."""
    from planexec.session import Attachments, run_trial

    def attach(rig: Any) -> Attachments:
        if meter is not None:
            physics = rig.simulator.physics
            physics.world = TimedWorld(physics.world, meter)
        return Attachments()

    with timed_rendering(meter) if meter is not None else nullcontext():
        if profile is not None:
            profile.enable()
        t0 = time.process_time()
        trial = run_trial(plan, seed=seed, attach=attach)
        cpu = time.process_time() - t0
        if profile is not None:
            profile.disable()
    out = {"seed": seed, "outcome": trial.data.get("outcome"), "cpu_s": cpu,
           "sim_s": (trial.data.get("times") or {}).get("sim_s")}
    if meter is not None:
        step = meter.seconds["step"]
        render = meter.seconds["render"] + meter.seconds["render_boxes"]
        out.update({"step_cpu_s": step, "render_cpu_s": render, "floor_cpu_s": step + render,
                    "world_steps": meter.calls["step"], "frames": meter.calls["render"]})
    return out


def timer_cost() -> float:
    """CPU seconds one ``process_time`` call costs (the part of a timed interval that is
    the timer's own): the median of many back-to-back pairs."""
    clock = time.process_time
    pairs = []
    for _ in range(2000):
        t0 = clock()
        pairs.append(clock() - t0)
    return statistics.median(pairs)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=5, help="measured trials (default 5)")
    ap.add_argument("--seed", type=int, default=1000, help="first measured trial's seed")
    ap.add_argument("--repeat", type=int, default=2,
                    help="runs of each trial, plain and timed each (default 2; the least "
                         "CPU of each is kept)")
    ap.add_argument("--plan", default="stack", help="bundled plan (default stack)")
    ap.add_argument("--profile", metavar="FILE",
                    help="write cProfile statistics of the measured trials here")
    args = ap.parse_args(argv)

    from planexec.campaign.worker import warm_up

    w0 = time.process_time()
    warm_up()
    warm_cpu = time.process_time() - w0
    one_trial(args.plan, args.seed - 1)
    profile = cProfile.Profile(time.process_time) if args.profile else None
    runs = []
    for k in range(args.trials):
        # The same trial again and again (a seed gives the same trial bit for bit):
        # plain, for its CPU, and with the timers, for the floor inside it, alternately
        # ``--repeat`` times; the least of each (other jobs on the machine only add).
        plains, timeds = [], []
        for _ in range(args.repeat):
            plains.append(one_trial(args.plan, args.seed + k, profile))
            timeds.append(one_trial(args.plan, args.seed + k, meter=Meter()))
        seen = {(r["outcome"], r["sim_s"]) for r in plains + timeds}
        if len(seen) != 1 or len({r["world_steps"] for r in timeds}) != 1:
            raise SystemExit(f"seed {args.seed + k}: the runs of one trial differ ({seen}); "
                             "the floor would not be this trial's")
        timed = min(timeds, key=lambda r: r["floor_cpu_s"])
        runs.append({**timed, "cpu_s": min(r["cpu_s"] for r in plains),
                     "timed_cpu_s": min(r["cpu_s"] for r in timeds)})
    if profile is not None:
        profile.dump_stats(args.profile)
    tick = timer_cost()
    for r in runs:
        # Each timed interval holds about one timer call's own cost: not the floor's.
        r["floor_cpu_s"] -= tick * (r["world_steps"] + 2 * r["frames"])
        print(f"seed {r['seed']}: {r['outcome']} cpu {r['cpu_s']:.3f} s, step "
              f"{r['step_cpu_s']:.3f} s ({r['world_steps']} steps), render "
              f"{r['render_cpu_s']:.3f} s ({r['frames']} frames)", file=sys.stderr)
    total = sum(r["cpu_s"] for r in runs)
    floor = sum(r["floor_cpu_s"] for r in runs)
    ratio = total / floor if floor > 0 else None

    def med(key: str) -> float:
        return round(statistics.median(r[key] for r in runs), 4)

    result = {
        "bench": "trial", "plan": args.plan, "trials": args.trials,
        "seeds": [args.seed, args.seed + args.trials - 1],
        "trial_cpu_s": med("cpu_s"), "floor_cpu_s": med("floor_cpu_s"),
        "ratio": round(ratio, 3) if ratio is not None else None,
        "step_cpu_s": med("step_cpu_s"), "render_cpu_s": med("render_cpu_s"),
        "world_steps": med("world_steps"), "frames": med("frames"), "repeat": args.repeat,
        "timed_trial_cpu_s": med("timed_cpu_s"), "timer_call_us": round(tick * 1e6, 2),
        "warm_up_cpu_s": round(warm_cpu, 3),
        "outcomes": [r["outcome"] for r in runs],
        "targets": {f"ratio_below_{TARGET_RATIO}": ratio is not None and ratio < TARGET_RATIO},
    }
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
