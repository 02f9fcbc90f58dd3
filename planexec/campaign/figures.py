"""A campaign's figures, read from its results store: what
``planexec campaign report DIR --json`` prints, and the cells of the table both the
terminal and ``report.html`` show (:mod:`planexec.campaign.report` writes them out).

The store (:mod:`planexec.campaign.store`) is opened for reading only: figures can be
made while the campaign still runs (they count the trials finished so far). Trials are
grouped per plan x scene family (or scene file) x fault set, and each trial gets one
*kind*: its outcome (a)-(e) as the evaluator judged it (thesis 6.1), or ``crash`` /
``timeout`` when the trial never got a verdict, or ``unjudged`` when its plan has no
goal.

Success rates carry a Wilson 95% score interval: with a few hundred trials per group
a rate of 97% is compatible with anything from about 94% to 99%, and the interval
says so where a bare percentage would not.
"""

from __future__ import annotations

import json
import logging
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from planexec.errors import PlanexecError

log = logging.getLogger(__name__)

KINDS = ("a", "b", "c", "d", "e", "crash", "timeout", "unjudged")
"""Every kind a trial can end as, in the order tables show them."""
KIND_NAMES = {
    "a": "goal achieved",
    "b": "quit for a justifiable reason",
    "c": "quit with no reason",
    "d": "wrong state, knew it",
    "e": "wrong state, claimed success",
    "crash": "the trial crashed (no verdict)",
    "timeout": "the trial ran out of time (no verdict)",
    "unjudged": "the plan has no goal to judge",
}
ATTENTION = ("e", "c", "crash", "timeout")
"""The kinds a person should look at first, worst first: (e) must never happen, (c)
gave up for nothing, a crash or timeout is a bug or a hang."""
Z95 = 1.959963984540054
"""The two-sided 95% normal quantile."""
HIST_BINS = 10
"""Bins of the true-error histogram, from 0 to the tolerance (or the largest error)."""


# --------------------------------------------------------------------- statistics
def wilson(successes: int, trials: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (no continuity correction).
    Unlike the normal approximation it stays inside [0, 1] and is not empty at 0 or n
    successes. ``trials == 0`` gives (0, 1): nothing is known."""
    if trials <= 0:
        return 0.0, 1.0
    if not 0 <= successes <= trials:
        raise ValueError(f"successes {successes} not in 0..{trials}")
    p = successes / trials
    z2 = z * z
    denom = 1.0 + z2 / trials
    centre = (p + z2 / (2 * trials)) / denom
    half = z * math.sqrt(p * (1 - p) / trials + z2 / (4 * trials * trials)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def rate(successes: int, trials: int) -> dict[str, Any]:
    """A success rate with its Wilson 95% interval (None rate when there are no trials)."""
    lo, hi = wilson(successes, trials)
    return {"k": successes, "n": trials,
            "rate": round(successes / trials, 4) if trials else None,
            "lo": round(lo, 4), "hi": round(hi, 4)}


def _percentile(values: Sequence[float], q: float) -> float:
    import numpy as np

    return float(np.percentile(np.asarray(values, dtype=float), q))


def distribution(values: Iterable[float | None]) -> dict[str, Any]:
    """n, median, p95 and max of the values given (None ones dropped)."""
    vals = [float(v) for v in values if v is not None and math.isfinite(float(v))]
    if not vals:
        return {"n": 0, "median": None, "p95": None, "max": None}
    return {"n": len(vals), "median": round(_percentile(vals, 50), 4),
            "p95": round(_percentile(vals, 95), 4), "max": round(max(vals), 4)}


def histogram(values: Sequence[float], top: float | None, bins: int = HIST_BINS
              ) -> dict[str, list[float] | list[int]]:
    """Counts of ``values`` in ``bins`` equal bins over [0, top] (top: the tolerance, or
    the largest value when None); a value beyond ``top`` counts in the last bin."""
    if top is None or top <= 0:
        top = max(values, default=0.0) or 1.0
    width = top / bins
    counts = [0] * bins
    for v in values:
        counts[min(bins - 1, max(0, int(v / width)))] += 1
    return {"edges": [round(i * width, 5) for i in range(bins + 1)], "counts": counts}


# --------------------------------------------------------------------- trials
def trial_kind(row: Mapping[str, Any]) -> str:
    """The trial's kind: its outcome a-e, else crash / timeout, else unjudged."""
    if row.get("outcome") in KIND_NAMES:
        return str(row["outcome"])
    status = row.get("status")
    return status if status in ("crash", "timeout") else "unjudged"


def where(row: Mapping[str, Any]) -> str:
    """The scene family's name, or the scene file's name, or ``default``."""
    if row.get("family"):
        return str(row["family"])
    if row.get("scene"):
        return Path(str(row["scene"])).name
    return "default"


def faults_name(row: Mapping[str, Any]) -> str:
    return str(row["faults"]) if row.get("faults") else "none"


def group_key(row: Mapping[str, Any]) -> tuple[str, str, str]:
    """(plan, family or scene, fault set): the rows a table line summarises."""
    return str(row["plan"]), where(row), faults_name(row)


def reason(row: Mapping[str, Any]) -> str:
    """One line saying why the trial ended as it did."""
    text = (row.get("outcome_reason") or row.get("root_message") or row.get("root_code")
            or row.get("status") or "")
    return " ".join(str(text).split())


def trial_json(row: Mapping[str, Any]) -> dict[str, Any]:
    """One trial for machines (the ``trials`` list of :func:`summary`)."""
    return {
        "key": row["key"], "idx": row["idx"], "seed": row["seed"], "plan": row["plan"],
        "params": row.get("params") or {}, "scene": row.get("scene"),
        "family": row.get("family"), "scene_seed": row.get("scene_seed"),
        "faults": row.get("faults"), "status": row["status"], "outcome": row.get("outcome"),
        "kind": trial_kind(row), "reason": reason(row),
        "true_error_in": row.get("true_error_in"),
        "believed_error_in": row.get("believed_error_in"),
        "loops": row.get("loops") or {}, "loop_iterations": row.get("loop_iterations"),
        "wall_s": row.get("wall_s"), "sim_s": row.get("sim_s"),
        "root_code": row.get("root_code"), "rerun": row.get("rerun"),
        "report_path": row.get("report_path"), "trace_path": row.get("trace_path"),
    }


def attention_first(trials: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """The trials with the (e) first, then (c), crashes and timeouts, then the rest,
    each part in campaign order."""
    rank = {k: i for i, k in enumerate(ATTENTION)}
    return sorted(trials, key=lambda t: (rank.get(t["kind"], len(ATTENTION)), t["idx"]))


# --------------------------------------------------------------------- groups
def _common_params(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The -p values every row shares (values drawn per trial are left to defaults)."""
    first = dict(rows[0].get("params") or {})
    return {k: v for k, v in first.items()
            if all((r.get("params") or {}).get(k) == v for r in rows)}


def plan_tolerance(plan: str, params: Mapping[str, Any], folder: Path) -> float | None:
    """The plan goal's tolerance in inches with ``params``, or None (no goal, a goal in
    raster units, or a plan that cannot be loaded here any more)."""
    from planexec.bundled import find_plan_file
    from planexec.plan import load_plan
    from planexec.trial import goal_of
    from planexec.units import INCH

    path = find_plan_file(plan)
    if not Path(path).exists() and (folder / plan).exists():
        path = str(folder / plan)
    try:
        goal = goal_of(load_plan(path, overrides=dict(params)))
    except (PlanexecError, OSError) as exc:
        log.info("no tolerance for %s: %s", plan, exc)
        return None
    if goal is None or goal.kind == "calibrated":
        return None
    return round(goal.tolerance / INCH, 4)


def group_figures(rows: Sequence[Mapping[str, Any]], tolerance: float | None
                  ) -> dict[str, Any]:
    """The figures of one group of trials (or of all of them)."""
    counts = dict.fromkeys(KINDS, 0)
    for r in rows:
        counts[trial_kind(r)] += 1
    ok = [r for r in rows if trial_kind(r) == "a"]
    errors = [float(r["true_error_in"]) for r in ok if r.get("true_error_in") is not None]
    loops: dict[str, list[int]] = {}
    for r in rows:
        for name, n in (r.get("loops") or {}).items():
            loops.setdefault(name, []).append(int(n))
    true_error = distribution(errors)
    true_error["histogram"] = histogram(errors, tolerance)
    true_error["within_tolerance"] = (sum(e < tolerance for e in errors)
                                      if tolerance is not None else None)
    wall = distribution(r.get("wall_s") for r in rows)
    return {
        "trials": len(rows), "counts": counts, "success": rate(counts["a"], len(rows)),
        "tolerance_in": tolerance, "true_error_in": true_error,
        "believed_error_in": distribution(r.get("believed_error_in") for r in ok),
        "loops": {name: {"trials": len(v), "median": round(_percentile(v, 50), 2),
                         "max": max(v)} for name, v in sorted(loops.items())},
        "wall_s": {"median": wall["median"], "p95": wall["p95"], "max": wall["max"]},
    }


def _groups(rows: Sequence[Mapping[str, Any]], folder: Path) -> list[dict[str, Any]]:
    by: dict[tuple[str, str, str], list[Mapping[str, Any]]] = {}
    for r in rows:
        by.setdefault(group_key(r), []).append(r)
    tolerances: dict[tuple[str, str], float | None] = {}
    out = []
    for key in sorted(by, key=lambda k: (k[0], k[1], k[2] != "none", k[2])):
        members = by[key]
        params = _common_params(members)
        tkey = (key[0], json.dumps(params, sort_keys=True, default=str))
        if tkey not in tolerances:
            tolerances[tkey] = plan_tolerance(key[0], params, folder)
        first = members[0]
        out.append({"plan": key[0], "where": key[1], "family": first.get("family"),
                    "scene": first.get("scene") if not first.get("family") else None,
                    "faults": key[2], **group_figures(members, tolerances[tkey])})
    return out


# --------------------------------------------------------------------- the summary
def summary(folder: Path) -> dict[str, Any]:
    """The campaign's figures (what ``planexec campaign report DIR --json`` prints):
    per plan x family (or scene) x fault set the count of each kind, the success rate
    with its Wilson 95% interval, the successes' true error (median, p95, max, a
    histogram over [0, tolerance]), loops per feedback loop (median, max), wall time per
    trial (median, p95); the same over all trials; and every trial (``trials``) with the
    (e), then (c), crash and timeout ones first. Raises CampaignError when ``folder``
    holds no results store."""
    from planexec.campaign.store import Store

    folder = Path(folder)
    with Store.open(folder) as store:
        meta = store.meta()
        rows = store.trials()
    groups = _groups(rows, folder)
    tols = {g["tolerance_in"] for g in groups}
    overall = group_figures(rows, tols.pop() if len(tols) == 1 else None)
    return {
        "folder": str(folder),
        "campaign": None if meta is None else {
            "id": meta.campaign_id, "created": meta.created, "version": meta.version,
            "total": meta.total},
        "finished": len(rows),
        "kinds": {k: KIND_NAMES[k] for k in KINDS},
        "overall": overall,
        "groups": groups,
        "trials": attention_first([trial_json(r) for r in rows]),
    }


# --------------------------------------------------------------------- text
def _pct(value: float | None) -> str:
    return "-" if value is None else f"{100 * value:.1f}"


def rate_text(success: Mapping[str, Any]) -> str:
    """``97.0% [94.1, 98.5]``: the rate and its 95% interval, in percent."""
    if success.get("rate") is None:
        return "-"
    return f"{_pct(success['rate'])}% [{_pct(success['lo'])}, {_pct(success['hi'])}]"


def number_text(value: float | None, fmt: str = ".3f") -> str:
    return "-" if value is None else format(value, fmt)


def error_text(err: Mapping[str, Any]) -> str:
    """``0.021/0.061/0.093``: the successes' true error median / p95 / max (in)."""
    if not err.get("n"):
        return "-"
    return "/".join(number_text(err[k]) for k in ("median", "p95", "max"))


def shown_kinds(summary: Mapping[str, Any]) -> list[str]:
    """a-e always; crash, timeout and unjudged only when some trial ended so."""
    counts = summary["overall"]["counts"]
    return [k for k in KINDS if k in "abcde" or counts.get(k)]


def table(header: Sequence[str], rows: Sequence[Sequence[str]], right: Iterable[int]
          ) -> list[str]:
    """Aligned columns (two spaces apart; columns in ``right`` right-aligned)."""
    right = set(right)
    widths = [max(len(str(r[i])) for r in [header, *rows]) for i in range(len(header))]

    def line(cells: Sequence[str]) -> str:
        return "  ".join(str(c).rjust(w) if i in right else str(c).ljust(w)
                         for i, (c, w) in enumerate(zip(cells, widths, strict=True))).rstrip()

    return [line(header), line(["-" * w for w in widths]), *(line(r) for r in rows)]


def summary_rows(summary: Mapping[str, Any]) -> tuple[list[str], list[list[str]]]:
    """The summary table's header and rows (one per group, then ``all``): what the
    terminal and report.html both show."""
    kinds = shown_kinds(summary)
    header = ["plan", "scene", "faults", "trials", *kinds, "success [95% interval]",
              "true err in med/p95/max", "tol in", "wall s"]

    def cells(label: Sequence[str], g: Mapping[str, Any]) -> list[str]:
        return [*label, str(g["trials"]), *(str(g["counts"][k]) for k in kinds),
                rate_text(g["success"]), error_text(g["true_error_in"]),
                number_text(g["tolerance_in"], ".2f"), number_text(g["wall_s"]["median"], ".1f")]

    rows = [cells((g["plan"], g["where"], g["faults"]), g) for g in summary["groups"]]
    if len(summary["groups"]) > 1:
        rows.append(cells(("all", "", ""), summary["overall"]))
    return header, rows


__all__ = ["ATTENTION", "KINDS", "KIND_NAMES", "distribution", "faults_name", "group_key",
           "number_text", "rate", "rate_text", "reason", "shown_kinds", "summary", "summary_rows",
           "table", "trial_kind", "where", "wilson"]
