"""One campaign trial as a worker runs it: a :class:`~planexec.campaign.spec.TrialJob`
in, a store row and the files to keep out.

The worker writes nothing: it returns the row and the files' texts (the drawn scene,
the report, the trace) and the process that owns the store writes them, so a trial on
a Ray node far away is kept the same as one in a local process. The scene runs from
exactly the text that is kept (``planexec run --scene`` of the kept file gives the
same trial).
"""

from __future__ import annotations

import gc
import json
import logging
import time
import traceback
from functools import cache
from pathlib import Path
from typing import Any

from planexec.campaign.spec import TRIALS, TrialJob

log = logging.getLogger(__name__)

Result = dict[str, Any]
"""``{"row": store row, "files": {path relative to the campaign folder: text}}``."""


def warm_up() -> None:
    """Pay once per worker process what a first trial would: imports (DART, OpenCV, the
    skills), the bundled plans and policy, a first simulated world."""
    import planexec.evaluator  # noqa: F401
    import planexec.trial  # noqa: F401
    from planexec.bundled import BUILTIN_PLANS
    from planexec.exec import load_policy
    from planexec.plan import load_plan
    from planexec.session import build_rig

    load_policy(None)
    for plan in sorted(BUILTIN_PLANS.glob("*.yaml")):
        load_plan(plan, require_params=False)
    build_rig(None, seed=0)
    # What is loaded now lives as long as the worker: keep it out of the cyclic
    # collector's full passes (one over this heap costs ~65 ms, about every third
    # STACK trial; bench/trial.py).
    gc.freeze()


@cache
def _family(data_json: str) -> Any:
    from planexec.families import Family

    return Family.from_json(json.loads(data_json))


@cache
def _policy(path: str | None) -> Any:
    from planexec.exec import load_policy

    return load_policy(path)


@cache
def _skills(modules: tuple[str, ...]) -> None:
    import importlib

    for m in modules:
        importlib.import_module(m)


def execute(job: TrialJob) -> Result:
    """Run one trial; a Python error in it is a ``crash`` row (with its traceback kept),
    never an exception out of here."""
    t0 = time.perf_counter()
    files: dict[str, str] = {}
    try:
        data, trace, params = _run(job, files)
    except Exception as exc:  # a crash is a result: record it, keep the campaign going
        tb = traceback.format_exc()
        log.warning("trial %s crashed: %s", job.key, exc)
        files[f"{TRIALS}/{job.key}/crash.txt"] = tb
        return {"row": failed_row(job, "crash", f"{type(exc).__name__}: {exc}",
                                  time.perf_counter() - t0), "files": files}
    wall = time.perf_counter() - t0
    row = report_row(job, data, params, wall)
    failed = data.get("outcome") != "a"
    if _kept(job.keep.get("reports", "all"), failed):
        rel = f"{TRIALS}/{job.key}/report.json"
        files[rel] = json.dumps(data, indent=1) + "\n"
        row["report_path"] = rel
    if trace is not None and _kept(job.keep.get("traces", "failures"), failed):
        rel = f"{TRIALS}/{job.key}/trace.jsonl"
        files[rel] = "".join(line + "\n" for line in trace.lines)
        row["trace_path"] = rel
    return {"row": row, "files": files}


def _kept(policy: str, failed: bool) -> bool:
    return policy == "all" or (policy == "failures" and failed)


def _run(job: TrialJob, files: dict[str, str]) -> tuple[dict[str, Any], Any, dict[str, str]]:
    import yaml

    from planexec.exec import MemorySink
    from planexec.plan import load_plan
    from planexec.session import run_trial

    _skills(job.skills)
    params = dict(job.params)
    if job.family_data is not None:
        family = _family(json.dumps(job.family_data, sort_keys=True))
        draw = family.draw(job.scene_seed if job.scene_seed is not None else job.seed)
        text = draw.scene_text()
        files[job.scene_file] = text
        plan = load_plan(job.plan_path, job.plan_dirs, require_params=False)
        params = {**draw.params_for(plan), **params}
    else:
        text = job.scene_text or ""
    scene = yaml.safe_load(text)  # what planexec run reads from the kept file
    sink = MemorySink() if job.keep.get("traces", "failures") != "none" else None
    trial = run_trial(job.plan_path, scene=scene, faults=job.fault_spec, seed=job.seed,
                      params=params, policy=_policy(job.policy), library_dirs=job.plan_dirs,
                      sinks=[sink] if sink is not None else [],
                      scene_label=str(Path(job.folder) / job.scene_file))
    return trial.data, sink, trial.params


def _max_abs(values: Any) -> float | None:
    return max(abs(float(v)) for v in values) if values else None


def base_row(job: TrialJob) -> dict[str, Any]:
    """The columns that say which trial it is."""
    return {"key": job.key, "idx": job.idx, "campaign_id": job.campaign_id, "plan": job.plan,
            "params": dict(job.params), "scene": job.scene_file if job.scene else None,
            "family": job.family,
            "scene_seed": job.scene_seed, "faults": job.faults, "fault_spec": job.fault_spec,
            "seed": job.seed}


def report_row(job: TrialJob, data: dict[str, Any], params: dict[str, str],
               wall: float) -> dict[str, Any]:
    """The store row of a trial that ran, from its report."""
    truth = data.get("truth") or {}
    true = truth.get("final_error_in")
    chain = data.get("chain") or []
    root = chain[0] if chain and data.get("status") != "succeeded" else {}
    return {**base_row(job), "params": params, "status": data["status"],
            "outcome": data.get("outcome"), "outcome_reason": data.get("outcome_reason"),
            "true_error_in": _max_abs(true),
            "true_error_x_in": float(true[0]) if true else None,
            "true_error_y_in": float(true[1]) if true else None,
            "believed_error_in": _max_abs(data.get("believed_error_in")),
            "loops": data.get("loops") or {},
            "loop_iterations": sum(int(r.get("iterations") or 0)
                                   for r in data.get("loop_runs") or []),
            "skill_calls": data.get("steps"),
            "sim_s": (data.get("times") or {}).get("sim_s"),
            "wall_s": round(wall, 3),
            "faults_injected": data.get("faults_injected") or [],
            "root_code": root.get("code", root.get("type")) if root else None,
            "root_message": root.get("message") if root else None}


def failed_row(job: TrialJob, status: str, why: str, wall: float) -> dict[str, Any]:
    """The row of a trial that gave no report: ``crash`` or ``timeout``."""
    return {**base_row(job), "status": status, "outcome": None,
            "outcome_reason": f"{status}: {why}", "wall_s": round(wall, 3),
            "root_code": status, "root_message": why}


__all__ = ["Result", "base_row", "execute", "failed_row", "report_row", "warm_up"]
