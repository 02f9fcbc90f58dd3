"""What changed between two campaigns (``planexec campaign compare DIR_A DIR_B``).

Per group (plan x scene family or scene x fault set) the success rate before and
after, the difference with its own 95% interval (Newcombe's hybrid score interval,
built from the two Wilson intervals), whether the two Wilson intervals are disjoint
(a change beyond the intervals), and the count of each kind before and after. Trials
are matched by their key (plan, parameters, scene, faults, seed): a trial whose kind
changed is listed with both outcomes and both reasons, worst new kind first.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from planexec.campaign.figures import (
    ATTENTION,
    KINDS,
    faults_name,
    group_key,
    rate,
    rate_text,
    reason,
    table,
    trial_kind,
    where,
    wilson,
)

WORST_FIRST = (*ATTENTION, "d", "b", "unjudged", "a")
"""The order changed trials are listed in, by their kind in the second campaign."""
LISTED = 50
"""Changed trials compare_lines lists (the dict has them all)."""


def newcombe(k1: int, n1: int, k2: int, n2: int) -> tuple[float, float]:
    """95% interval of the difference p2 - p1 of two independent proportions
    (Newcombe 1998, method 10: the hybrid score interval from both Wilson intervals)."""
    l1, u1 = wilson(k1, n1)
    l2, u2 = wilson(k2, n2)
    p1 = k1 / n1 if n1 else 0.0
    p2 = k2 / n2 if n2 else 0.0
    d = p2 - p1
    return (d - math.sqrt((p2 - l2) ** 2 + (u1 - p1) ** 2),
            d + math.sqrt((u2 - p2) ** 2 + (p1 - l1) ** 2))


def _read(folder: Path) -> tuple[Any, list[dict[str, Any]]]:
    from planexec.campaign.store import Store

    with Store.open(folder) as store:
        return store.meta(), store.trials()


def _side(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any] | None:
    if not rows:
        return None
    counts = dict.fromkeys(KINDS, 0)
    for r in rows:
        counts[trial_kind(r)] += 1
    return {"trials": len(rows), "counts": counts, "success": rate(counts["a"], len(rows))}


def _change(before: Mapping[str, Any] | None, after: Mapping[str, Any] | None
            ) -> dict[str, Any]:
    """The success rate's change from ``before`` to ``after`` (None when one is missing)."""
    out: dict[str, Any] = {"before": before, "after": after, "delta": None,
                           "delta_lo": None, "delta_hi": None, "beyond_intervals": None}
    if before is None or after is None:
        return out
    b, a = before["success"], after["success"]
    lo, hi = newcombe(b["k"], b["n"], a["k"], a["n"])
    out.update(delta=round(a["k"] / a["n"] - b["k"] / b["n"], 4), delta_lo=round(lo, 4),
               delta_hi=round(hi, 4), beyond_intervals=a["lo"] > b["hi"] or a["hi"] < b["lo"])
    return out


def _changed_trial(old: Mapping[str, Any], new: Mapping[str, Any]) -> dict[str, Any]:
    return {"key": new["key"], "seed": new["seed"], "plan": new["plan"], "where": where(new),
            "faults": faults_name(new),
            "before": {"kind": trial_kind(old), "reason": reason(old),
                       "true_error_in": old.get("true_error_in")},
            "after": {"kind": trial_kind(new), "reason": reason(new),
                      "true_error_in": new.get("true_error_in")},
            "rerun": new.get("rerun")}


def compare(a: Path, b: Path) -> dict[str, Any]:
    """What changed from campaign ``a`` to campaign ``b`` (both folders with a results
    store): per group and overall the kinds before and after and the success rate's
    change with its interval; the trials, matched by key, whose kind changed; how many
    trials only one campaign has."""
    meta_a, rows_a = _read(Path(a))
    meta_b, rows_b = _read(Path(b))
    by_a: dict[tuple[str, str, str], list[dict[str, Any]]] = {}
    by_b: dict[tuple[str, str, str], list[dict[str, Any]]] = {}
    for rows, by in ((rows_a, by_a), (rows_b, by_b)):
        for r in rows:
            by.setdefault(group_key(r), []).append(r)
    groups = []
    for key in sorted(set(by_a) | set(by_b), key=lambda k: (k[0], k[1], k[2] != "none", k[2])):
        groups.append({"plan": key[0], "where": key[1], "faults": key[2],
                       **_change(_side(by_a.get(key, [])), _side(by_b.get(key, [])))})
    old = {r["key"]: r for r in rows_a}
    new = {r["key"]: r for r in rows_b}
    matched = [k for k in new if k in old]
    rank = {k: i for i, k in enumerate(WORST_FIRST)}
    changed = sorted((_changed_trial(old[k], new[k]) for k in matched
                      if trial_kind(old[k]) != trial_kind(new[k])),
                     key=lambda t: (rank[t["after"]["kind"]], rank[t["before"]["kind"]],
                                    new[t["key"]]["idx"]))
    moves: dict[str, int] = {}
    for t in changed:
        arrow = f"{t['before']['kind']}->{t['after']['kind']}"
        moves[arrow] = moves.get(arrow, 0) + 1
    return {
        "a": {"folder": str(a), "id": meta_a.campaign_id if meta_a else None,
              "trials": len(rows_a)},
        "b": {"folder": str(b), "id": meta_b.campaign_id if meta_b else None,
              "trials": len(rows_b)},
        "overall": _change(_side(rows_a), _side(rows_b)),
        "groups": groups,
        "matched": len(matched),
        "changed": changed,
        "moves": dict(sorted(moves.items(), key=lambda kv: -kv[1])),
        "only_in_a": sorted(k for k in old if k not in new),
        "only_in_b": sorted(k for k in new if k not in old),
    }


def _delta_text(c: Mapping[str, Any]) -> str:
    if c["delta"] is None:
        return "-"
    return (f"{100 * c['delta']:+.1f} [{100 * c['delta_lo']:+.1f}, "
            f"{100 * c['delta_hi']:+.1f}]")


def _verdict(c: Mapping[str, Any]) -> str:
    if c["delta"] is None:
        return "only in " + ("B" if c["before"] is None else "A")
    if c["beyond_intervals"]:
        return "up, beyond the intervals" if c["delta"] > 0 else "DOWN, beyond the intervals"
    if c["delta_lo"] > 0 or c["delta_hi"] < 0:
        return "up, likely" if c["delta"] > 0 else "down, likely"
    return ""


def _arrow(c: Mapping[str, Any], kind: str | None) -> str:
    """``21->23`` (or ``21`` when unchanged): a kind's count, or the trials when None."""
    def n(side: Mapping[str, Any] | None) -> str:
        if side is None:
            return "-"
        return str(side["trials"] if kind is None else side["counts"][kind])

    before, after = n(c["before"]), n(c["after"])
    return before if before == after else f"{before}->{after}"


def compare_lines(result: dict[str, Any], *, listed: int = LISTED) -> list[str]:
    """What ``planexec campaign compare A B`` prints: per group the kinds before->after,
    both success rates, the change in points with its 95% interval and whether it goes
    beyond the intervals; then the trials whose kind changed (at most ``listed``)."""
    a, b = result["a"], result["b"]
    lines = [f"A {a['folder']} ({a['id']}, {a['trials']} trials) -> "
             f"B {b['folder']} ({b['id']}, {b['trials']} trials): "
             f"{result['matched']} trials matched by key, {len(result['changed'])} changed kind"]
    shown = [k for k in KINDS if k in "abcde" or any(
        (c[s] or {}).get("counts", {}).get(k) for c in result["groups"]
        for s in ("before", "after"))]
    header = ["plan", "scene", "faults", "trials", *shown, "success A", "success B",
              "change pts [95%]", ""]

    def cells(label: Sequence[str], c: Mapping[str, Any]) -> list[str]:
        return [*label, _arrow(c, None), *(_arrow(c, k) for k in shown),
                rate_text(c["before"]["success"]) if c["before"] else "-",
                rate_text(c["after"]["success"]) if c["after"] else "-",
                _delta_text(c), _verdict(c)]

    rows = [cells((g["plan"], g["where"], g["faults"]), g) for g in result["groups"]]
    if len(result["groups"]) > 1:
        rows.append(cells(("all", "", ""), result["overall"]))
    lines += ["", *table(header, rows, right=range(3, 4 + len(shown)))]
    for side, name in (("only_in_a", "A"), ("only_in_b", "B")):
        if result[side]:
            lines.append(f"  {len(result[side])} trials only in {name} (not compared)")
    changed = result["changed"]
    if changed:
        moves = ", ".join(f"{k} {v}" for k, v in result["moves"].items())
        lines += ["", f"trials whose kind changed ({moves}):"]
        for t in changed[:listed]:
            lines.append(f"  seed {t['seed']}  {t['plan']}  {t['where']}  faults {t['faults']}: "
                         f"({t['before']['kind']}) -> ({t['after']['kind']})")
            lines.append(f"    A: {t['before']['reason']}")
            lines.append(f"    B: {t['after']['reason']}")
            if t.get("rerun"):
                lines.append(f"    {t['rerun']}")
        if len(changed) > listed:
            lines.append(f"  ... and {len(changed) - listed} more (--json)")
    return lines


__all__ = ["compare", "compare_lines", "newcombe"]
