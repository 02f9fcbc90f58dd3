"""Costs of the plan language and the world model that the executor pays.

- ``load_ms``: loading a plan of ``--steps`` skill steps (YAML with marks, schema,
  registry checks, expressions), best of ``--repeat``.
- ``tx_empty_us``: an empty world-model transaction (target < 5 us).
- ``tx_two_ops_us``: a transaction with set_held + set_firmly_held (journal included).
- ``guard_us``: checking rules I-V once each on a 10-object world.
- ``until_us``: evaluating ``err.max_abs < threshold and world.held == cube``.

Prints one JSON object on its last line.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable

from pydantic import BaseModel

from planexec.plan import compile_expression, load_plan
from planexec.units import INCH
from planexec.world import RULES, GuardSubject, Pose, WorldModel, WorldState, check_rule


def plan_text(steps: int) -> str:
    body = "\n".join("  - skill: NOOP" for _ in range(steps))
    return f"plan: BENCH\nparams:\n  t: {{type: length, default: '0.1 in'}}\nsteps:\n{body}\n"


def best(fn: Callable[[], None], n: int, repeat: int) -> float:
    """Best per-call seconds over ``repeat`` rounds of ``n`` calls."""
    out = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        out = min(out, (time.perf_counter() - t0) / n)
    return out


class Err(BaseModel):
    max_abs: float


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()

    text = plan_text(a.steps)
    load_s = best(lambda: load_plan("bench.yaml", text=text), 1, a.repeat)

    wm = WorldModel.from_objects([
        {"name": f"C{i}", "size": 1.5 * INCH, "ctc": {"x": 0.1 * (i - 5), "y": 0.1},
         "ctc_status": "fresh"} for i in range(10)])

    def empty() -> None:
        with wm.transaction("s", "before"):
            pass

    def two_ops() -> None:
        with wm.transaction("s", "before"):
            wm.set_held("C1")
            wm.set_firmly_held("C1", not wm.object("C1").firmly_held)
        wm.journal.clear()

    subject = GuardSubject(object="C1", position=(0.3, -0.3))

    def guards() -> None:
        for r in RULES:
            check_rule(r, wm, subject)

    expr = compile_expression("err.max_abs < threshold and world.held == cube",
                              {"err": Err, "threshold": None, "cube": None,
                               "world": WorldState})
    names = {"err": Err(max_abs=0.001), "threshold": 0.00254, "cube": "C1",
             "world": wm.facts()}
    with wm.transaction("s", "p"):
        wm.set_ctc("C1", Pose(x=0.0, y=0.0))

    out = {
        "steps": a.steps,
        "load_ms": round(load_s * 1e3, 2),
        "tx_empty_us": round(best(empty, 20000, a.repeat) * 1e6, 3),
        "tx_two_ops_us": round(best(two_ops, 5000, a.repeat) * 1e6, 3),
        "guard_us": round(best(guards, 2000, a.repeat) * 1e6, 3),
        "until_us": round(best(lambda: expr.evaluate(names), 5000, a.repeat) * 1e6, 3),
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
