"""Campaign results stores filled by hand, for the report and compare tests.

``fill_store`` writes rows shaped like the runner's (every column of the ``trials``
table the report reads): 2 plans x 2 scene families x 3 fault sets, outcomes drawn
per fault set from a seeded generator, plus a few trials of every attention kind
placed where the tests expect them. Nothing here runs a simulation.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from planexec.campaign.store import CampaignMeta, Store

PLANS = ("stack", "place")
FAMILIES = ("tabletop", "cluttered")
FAULTS = (None, "arm_stop", "slip")
SEEDS = 25
"""Seeds per group: 2 x 2 x 3 x 25 = 300 trials."""
SHARES = {None: {"a": 0.94, "b": 0.02, "c": 0.02, "d": 0.02},
          "arm_stop": {"a": 0.80, "b": 0.12, "c": 0.04, "d": 0.04},
          "slip": {"a": 0.70, "b": 0.16, "c": 0.06, "d": 0.08}}
LOOPS = {"stack": ("STACK/grasp/GRASP/feedback", "STACK/feedback"),
         "place": ("PLACE/grasp/GRASP/feedback", "PLACE/feedback")}
REASONS = {"a": "the goal holds and the plan succeeded",
           "b": "an injected fault it could not recover from: arm_stop on arm.move_to",
           "c": "the plan quit although nothing justified it",
           "d": "A is 0.31 in off B's offsets and the plan failed",
           "e": "A is 0.22 in off B's offsets but the plan claimed success"}
SPECIAL = {7: "e", 40: "e", 11: "c", 95: "crash", 130: "timeout"}
"""Trial index -> the kind forced there (so every attention kind occurs)."""


def trial_key(plan: str, family: str, faults: str | None, seed: int) -> str:
    return f"{plan}|{family}|{faults or '-'}|{seed}"


def make_rows(campaign_id: str = "c1", *, seed: int = 0,
              change: Callable[[dict[str, Any]], None] | None = None) -> list[dict[str, Any]]:
    """The rows of one campaign; ``change`` may edit each row before it is kept."""
    rng = np.random.default_rng(seed)
    rows: list[dict[str, Any]] = []
    for plan in PLANS:
        for family in FAMILIES:
            for faults in FAULTS:
                for s in range(SEEDS):
                    rows.append(_row(rng, campaign_id, len(rows), plan, family, faults,
                                     1000 + s))
    for row in rows:
        if change is not None:
            change(row)
    return rows


def _row(rng: np.random.Generator, cid: str, idx: int, plan: str, family: str,
         faults: str | None, seed: int) -> dict[str, Any]:
    shares = SHARES[faults]
    kind = SPECIAL.get(idx) or str(rng.choice(list(shares), p=list(shares.values())))
    row: dict[str, Any] = {
        "key": trial_key(plan, family, faults, seed), "idx": idx, "campaign_id": cid,
        "plan": plan,
        "params": ({"top": "A", "bottom": "B"} if plan == "stack"
                   else {"cube": "A", "x": f"{rng.uniform(-5, 5):.2f} in"}),
        "scene": None, "family": family, "scene_seed": seed,
        "faults": faults, "fault_spec": {"faults": [{"kind": faults}]} if faults else None,
        "seed": seed, "loops": {}, "loop_iterations": 0,
        "skill_calls": int(rng.integers(20, 60)), "sim_s": float(rng.uniform(20, 60)),
        "wall_s": round(float(rng.uniform(0.8, 3.5)), 3),
        "faults_injected": [{"kind": faults, "command": "arm.move_to", "time": 3.0}]
        if faults else [],
        "report_path": f"trials/{idx:05d}/report.json",
        "trace_path": f"trials/{idx:05d}/trace.jsonl",
        "rerun": f"planexec run {plan} --seed {seed} --scene scenes/{idx:05d}.yaml"
                 + (f" --faults faults/{faults}.yaml" if faults else ""),
        "finished_at": "2026-01-01T00:00:00",
    }
    if kind in ("crash", "timeout"):
        row.update(status=kind, outcome=None, outcome_reason=None, root_code=kind,
                   root_message="RuntimeError: boom" if kind == "crash"
                   else "no result after 120 s")
        return row
    loops = {name: int(rng.integers(1, 4)) for name in LOOPS[plan]}
    true = abs(float(rng.normal(0.03, 0.02)))
    if kind == "a":
        true = min(true, 0.095)
    elif kind in ("d", "e"):
        true = float(rng.uniform(0.12, 0.4))
    row.update(
        status="succeeded" if kind in ("a", "e") else "failed", outcome=kind,
        outcome_reason=REASONS[kind], loops=loops, loop_iterations=sum(loops.values()),
        true_error_in=round(true, 4), true_error_x_in=round(true, 4),
        true_error_y_in=round(true / 2, 4),
        believed_error_in=round(abs(true - float(rng.normal(0, 0.01))), 4)
        if kind != "e" else 0.04,
        root_code=None if kind in ("a", "e") else "tolerance",
        root_message=None if kind in ("a", "e") else "the feedback loop ran out")
    return row


def fill_store(folder: Path, rows: list[dict[str, Any]], campaign_id: str = "c1") -> Path:
    """Write ``rows`` into a new store in ``folder`` (returned)."""
    with Store.open(folder, write=True) as store:
        store.set_meta(CampaignMeta(campaign_id, {"plans": list(PLANS)}, "2026-01-01T00:00",
                                    "0.1.0", len(rows)))
        for row in rows:
            store.add(row)
    return folder


def fake_rerun(folder: Path, key: str, *, record_dir: Path) -> dict[str, Any]:
    """What ``planexec.campaign.runner.rerun_trial`` does, as far as the report sees:
    two measurement frames (real PNGs) in ``record_dir`` and the re-run's outcome."""
    import cv2

    record_dir.mkdir(parents=True, exist_ok=True)
    for n in (1, 2):
        img = np.zeros((60, 80, 3), np.uint8)
        img[10 * n:10 * n + 20, 20:50] = 255
        assert cv2.imwrite(str(record_dir / f"measurement_{n:03d}.png"), img)
    with Store.open(folder) as store:
        row = next(r for r in store.trials() if r["key"] == key)
    return {"key": key, "outcome": row["outcome"], "status": row["status"]}
