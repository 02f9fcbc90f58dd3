"""Fault campaign on STACK (issue 8): is every injected fault recovered, or quit knowingly?

Runs the bundled STACK plan on the default scene (seeded) with one injected fault per
run: every fault kind (scenes/README.md, "Fault files") x every trigger kind
(``occurrence``, ``probability``, ``at_time`` and no trigger) x ``--seeds`` seeds. The
fault's command, occurrence, time and parameters are drawn from the seed, the commands
in turn over the seeds so every command a kind can fire on (and STACK sends) is
exercised. Each run is judged by the evaluator against the simulator's truth (thesis
6.1 result kinds).

Prints, per kind, the count of each result kind (a)-(e) and of crashes, split into
transient and lasting faults, and the root causes of every run not (a); then one JSON
object on the last line: per kind ``runs``, ``fired`` (runs where the fault took
effect) and ``fired_a`` (of those, how many reached (a)), ``kinds``, ``transient`` and
``lasting`` (the kinds of each class), ``unsafe`` (runs that left a cube fallen or
leaning) and ``unsafe_seeds``, ``causes`` and ``seeds`` (per result kind); ``targets``
(no (e); transient faults >= 95 % (a); lasting faults all (a), (b) or (d) with no
unsafe release); the command line.

Transient faults end by themselves (an arm stop, a slip, a bump, failed window reads,
a pot-noise burst, a touch sensor dead or stuck for a while); lasting ones do not (a
touch sensor dead or stuck for ever, a lighting change, a pot drift).

Tune on one range of seeds and report on another (docs/tuning.md): e.g. tune with
``--seed-base 0`` and report with ``--seed-base 100 --seeds 20``.

``--family NAME`` draws each run's scene from that scene family (scenes/families/,
docs/envelope.md) with the run's seed instead of the default scene, and gives STACK the
task values the family draws: the fault campaign over the whole envelope.

Run: python bench/faults.py [--seeds 10] [--seed-base 0] [--kinds arm_stop,pot_noise]
     [--triggers occurrence,probability,at_time,none] [--workers 2] [--family envelope]
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing as mp
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from planexec.units import INCH

PLAN = Path(__file__).resolve().parents[1] / "planexec" / "data" / "plans" / "stack.yaml"
KINDS = ("arm_stop", "touch_dead", "touch_stuck", "grip_slip", "window_fail", "pot_noise",
         "cube_bump", "lighting", "pot_drift")
TRIGGERS = ("occurrence", "probability", "at_time", "none")
CALLS = {"arm.move_to": 5, "arm.move_incremental": 2, "arm.move_down_until_force": 2,
         "arm.lift": 2, "hand.open_to": 3, "hand.close_until_touch": 1, "hand.grip": 1,
         "camera.read_window": 80, "camera.read_pots": 15, "camera.servo_to": 14}
"""Calls of each command in a fault-free STACK run on the default scene (seeds 0-2;
``camera.change_lens`` is never sent): the range occurrences and probabilities are
drawn from. Fixed, so the same seed injects the same fault before and after a change
to the plans."""
RUN_TIME = 30.0
"""Simulated seconds of a fault-free STACK run (seeds 0-2): the range of ``at_time``."""
ANY = tuple(CALLS)
COMMANDS = {
    "arm_stop": ("arm.move_to", "arm.move_incremental", "arm.move_down_until_force",
                 "arm.lift"),
    "touch_dead": ANY, "touch_stuck": ANY,
    "grip_slip": ("arm.move_to", "arm.lift"),
    "window_fail": ("camera.read_window",),
    "pot_noise": ("camera.read_pots",),
    "cube_bump": ("arm.move_down_until_force",),
    "lighting": ANY, "pot_drift": ANY,
}
"""The commands each kind is fired on, in turn over the seeds: the kind's default
commands that STACK sends."""
RASTER_ANGLE = 1.0 / (600.0 * 2.0)
"""About one raster unit of image motion as a pan or tilt angle (rad), 2 in lens."""


def draw_fault(kind: str, trigger: str, seed: int) -> dict[str, Any]:
    """The one fault of a run (a fault-file entry, SI numbers), drawn from ``seed``."""
    k, t = KINDS.index(kind), TRIGGERS.index(trigger)
    rng = np.random.default_rng([seed, k, t])
    commands = COMMANDS[kind]
    command = commands[(seed + t) % len(commands)]
    fault: dict[str, Any] = {"kind": kind, "command": command}
    if trigger == "occurrence":
        fault["occurrence"] = int(rng.integers(1, CALLS[command] + 1))
    elif trigger == "probability":
        fault["probability"] = round(min(1.0, float(rng.uniform(0.5, 2.0)) / CALLS[command]), 4)
    elif trigger == "at_time":
        fault["at_time"] = round(float(rng.uniform(0.0, RUN_TIME - 2.0)), 3)
    if kind in ("arm_stop", "grip_slip"):
        fault["at_fraction"] = round(float(rng.uniform(0.2, 0.8)), 3)
    elif kind in ("touch_dead", "touch_stuck"):
        fault["finger"] = int(rng.integers(1, 3))
        if seed % 2:  # odd seeds: for a while (transient); even: for ever (lasting)
            fault["duration"] = round(float(rng.uniform(1.0, 5.0)), 3)
    elif kind == "window_fail":
        fault["reads"] = int(rng.integers(1, 4))
    elif kind == "pot_noise":  # the documented burst length (2 s), noise drawn
        fault["scale"] = round(float(rng.uniform(10.0, 40.0)), 2)
    elif kind == "cube_bump":
        fault["distance"] = round(float(rng.uniform(0.05, 0.3)) * INCH, 6)
    elif kind == "lighting":
        fault["factor"] = round(float(rng.uniform(0.6, 1.4)), 3)
    elif kind == "pot_drift":
        units = float(rng.uniform(2.0, 10.0))
        angle = float(rng.uniform(0.0, 2.0 * math.pi))
        fault["pan"] = round(units * RASTER_ANGLE * math.cos(angle), 7)
        fault["tilt"] = round(units * RASTER_ANGLE * math.sin(angle), 7)
    return fault


def lasting(fault: dict[str, Any]) -> bool:
    """Whether the fault does not end by itself (a sensor dead or stuck for ever, a
    lighting change, a pot drift)."""
    if fault["kind"] in ("touch_dead", "touch_stuck"):
        return "duration" not in fault
    return fault["kind"] in ("lighting", "pot_drift")


def make_trial_rig(seed: int, fault: dict[str, Any]) -> Any:
    """The rig of one run: the default scene, this seed, this one fault (the one place
    this bench assembles a rig, as ``planexec run`` does)."""
    from planexec.session import build_rig

    return build_rig(seed=seed, faults={"faults": [fault]})


def run_trial(job: tuple[str, str, int, str | None]) -> dict[str, Any]:
    """One judged STACK run with the fault drawn for (kind, trigger, seed), on the
    default scene or on the scene ``family`` draws for the seed."""
    kind, trigger, seed, family = job
    from planexec.plan import load_plan
    from planexec.session import run_trial as run_family_trial
    from planexec.trial import run_judged

    fault = draw_fault(kind, trigger, seed)
    row: dict[str, Any] = {"kind": kind, "trigger": trigger, "seed": seed, "fault": fault,
                           "lasting": lasting(fault)}
    t0 = time.perf_counter()
    try:
        if family is None:
            run = run_judged(load_plan(PLAN), make_trial_rig(seed, fault), seed=seed)
        else:
            run = run_family_trial(PLAN, family=family, faults={"faults": [fault]},
                                   seed=seed)
    except Exception as exc:  # a crash is a result too: report it, do not lose the bench
        return {**row, "outcome": "crash", "status": "crash", "fired": None,
                "root": f"crash {type(exc).__name__}", "failed_step": None,
                "why": f"{type(exc).__name__}: {exc}", "unsafe": False,
                "wall_s": round(time.perf_counter() - t0, 3)}
    data = run.data
    truth = data.get("truth") or {}
    chain = data.get("chain") or []
    return {**row, "outcome": data.get("outcome"), "status": data["status"],
            "fired": len(data.get("faults_injected") or []),
            "root": _root(chain),
            "root_message": (chain[0].get("message") or "")[:160] if chain else None,
            "failed_step": data.get("failed_step"),
            "why": (data.get("outcome_reason") or "")[:200],
            "unsafe": any("fell or leans" in d for d in truth.get("disturbed") or []),
            "error_in": (max(abs(e) for e in truth["final_error_in"])
                         if truth.get("final_error_in") else None),
            "wall_s": data["times"]["wall_s"], "sim_s": data["times"]["sim_s"]}


OUTCOMES = ("a", "b", "c", "d", "e", "crash")


def _root(chain: list[dict[str, Any]]) -> str | None:
    """The root cause's failure code; a raw exception (a skill's crash) as
    ``skill_error (TypeName)``."""
    if not chain:
        return None
    first = chain[0]
    if first.get("code"):
        return str(first["code"])
    wrapped = next((c.get("code") for c in chain if c.get("code")), None)
    return f"{wrapped} ({first.get('type')})"


def _tally(rows: list[dict[str, Any]]) -> dict[str, int]:
    out = dict.fromkeys(OUTCOMES, 0)
    for r in rows:
        out[r["outcome"] if r["outcome"] in out else "crash"] += 1
    return out


def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """One kind's figures from its rows."""
    causes = Counter(f"({r['outcome']}) {r.get('root')} at {r.get('failed_step')}"
                     for r in rows if r["outcome"] != "a")
    return {
        "runs": len(rows),
        "fired": sum(1 for r in rows if r.get("fired")),
        "fired_a": sum(1 for r in rows if r.get("fired") and r["outcome"] == "a"),
        "kinds": _tally(rows),
        "transient": _tally([r for r in rows if not r["lasting"]]),
        "lasting": _tally([r for r in rows if r["lasting"]]),
        "unsafe": sum(1 for r in rows if r["unsafe"]),
        "causes": dict(causes.most_common()),
        "seeds": {k: sorted(f"{r['trigger']}:{r['seed']}" for r in rows if r["outcome"] == k)
                  for k in OUTCOMES[1:] if any(r["outcome"] == k for r in rows)},
        "unsafe_seeds": sorted(f"{r['trigger']}:{r['seed']}" for r in rows if r["unsafe"]),
    }


def targets(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """The issue's targets over all rows."""
    transient = [r for r in rows if not r["lasting"]]
    kept = [r for r in rows if r["lasting"]]
    rate = (sum(r["outcome"] == "a" for r in transient) / len(transient)) if transient else None
    return {
        "no_e": not any(r["outcome"] == "e" for r in rows),
        "no_crash": not any(r["outcome"] == "crash" for r in rows),
        "transient_a_rate": round(rate, 4) if rate is not None else None,
        "transient_a_ge_95": rate is not None and rate >= 0.95,
        "lasting_a_b_d_safe": all(r["outcome"] in ("a", "b", "d") and not r["unsafe"]
                                  for r in kept),
    }


def _print_table(out: dict[str, Any]) -> None:
    print(f"{'kind':12s} {'runs':>4s} {'fired':>5s} {'a/fired':>7s}  "
          + " ".join(f"{k:>5s}" for k in OUTCOMES) + "  transient a/n  lasting a/b/d/n  unsafe")
    for kind, fig in out["per_kind"].items():
        tr, la = fig["transient"], fig["lasting"]
        n_tr, n_la = sum(tr.values()), sum(la.values())
        print(f"{kind:12s} {fig['runs']:4d} {fig['fired']:5d} {fig['fired_a']:7d}  "
              + " ".join(f"{fig['kinds'][k]:5d}" for k in OUTCOMES)
              + f"  {tr['a']:>5d}/{n_tr:<5d}     {la['a'] + la['b'] + la['d']:>5d}/{n_la:<5d}"
              f"  {fig['unsafe']:5d}")
    for kind, fig in out["per_kind"].items():
        for cause, n in fig["causes"].items():
            print(f"  {kind}: {n} x {cause}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10, help="seeds per kind and trigger (10)")
    ap.add_argument("--seed-base", type=int, default=0, help="first seed (default 0)")
    ap.add_argument("--kinds", default=",".join(KINDS), help="comma-separated fault kinds")
    ap.add_argument("--triggers", default=",".join(TRIGGERS),
                    help="comma-separated trigger kinds")
    ap.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    ap.add_argument("--family", help="draw each run's scene from this scene family")
    opts = ap.parse_args()
    kinds = [k.strip() for k in opts.kinds.split(",") if k.strip()]
    triggers = [t.strip() for t in opts.triggers.split(",") if t.strip()]
    for name, given, known in (("kind", kinds, KINDS), ("trigger", triggers, TRIGGERS)):
        bad = [g for g in given if g not in known]
        if bad:
            ap.error(f"unknown {name} {bad[0]!r}; use {', '.join(known)}")
    from planexec.plan import load_plan

    load_plan(PLAN)  # a plan that does not load is one message, not N crashed runs
    if opts.family is not None:
        from planexec.families import load_family

        load_family(opts.family)  # a family that does not load is one message too
    jobs = [(k, t, opts.seed_base + i, opts.family) for k in kinds for t in triggers
            for i in range(opts.seeds)]
    t0 = time.perf_counter()
    rows: list[dict[str, Any]] = []
    with mp.get_context("fork").Pool(max(1, opts.workers)) as pool:
        for i, row in enumerate(pool.imap_unordered(run_trial, jobs, chunksize=1), 1):
            rows.append(row)
            if row["outcome"] != "a":
                print(f"[{i}/{len(jobs)}] {row['kind']} {row['trigger']} seed {row['seed']}: "
                      f"({row['outcome']}) {row['why']}", file=sys.stderr)
            elif i % 20 == 0:
                print(f"[{i}/{len(jobs)}] ...", file=sys.stderr)
    rows.sort(key=lambda r: (KINDS.index(r["kind"]), TRIGGERS.index(r["trigger"]), r["seed"]))
    out: dict[str, Any] = {
        "per_kind": {k: summarise([r for r in rows if r["kind"] == k]) for k in kinds},
        "all": _tally(rows),
        "targets": targets(rows),
        "seeds": [opts.seed_base, opts.seed_base + opts.seeds - 1],
        "triggers": triggers,
        "workers": opts.workers,
        "family": opts.family,
        "total_wall_s": round(time.perf_counter() - t0, 1),
        "command": "python bench/faults.py " + " ".join(sys.argv[1:]),
    }
    _print_table(out)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
