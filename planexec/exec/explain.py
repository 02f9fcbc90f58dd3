"""``planexec explain TRACE``: why a run ended the way it did, for a person.

Reads a JSONL trace and tells: the outcome (or, for the trace of a run that was
killed or is still going, where it ends); the failure chain from the root
cause up to the run; every decision of the failure handler with the route that
made it (file:line) and what was skipped; and for each guard violation the
world-model facts that broke the rule.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from planexec.errors import InputError


def _route(decision: dict[str, Any]) -> str:
    route = decision.get("route")
    if not route:
        return "no route matched"
    match = ", ".join(f"{k}={v}" for k, v in route.get("match", {}).items()) or "any failure"
    return f"route at {route.get('source')} (match {match})"


def _facts(facts: dict[str, Any]) -> list[str]:
    return [f"        {k} = {v!r}" for k, v in facts.items()]


def _unfinished(recs: list[dict[str, Any]], cut: bool) -> list[str]:
    """What an unfinished trace shows: where it ends and the step the run was in."""
    last = recs[-1]
    lines = [f"  The trace ends at record {last.get('seq', len(recs) - 1)} without run_end: "
             "the run was killed or is still running."]
    if cut:
        lines.append("  Its last line was cut in the middle of a record and is left out.")
    ended = {r.get("step") for r in recs if r["kind"] == "step_end"}
    step = next((r for r in reversed(recs) if r["kind"] == "step_start"), None)
    if step is not None:
        what = (f"{step.get('step')} ({step.get('skill')}, attempt {step.get('attempt')})")
        state = ("its last step, {}, had ended" if step.get("step") in ended
                 else "it was in step {}").format(what)
        lines.append(f"  At the last record (t = {last.get('t', 0.0):.2f} s simulated) "
                     f"{state}.")
    failures = [r for r in recs if r["kind"] == "failure"]
    if failures:
        lines.append("  Failures so far:")
        for f in failures:
            failure = f.get("failure") or {}
            lines.append(f"    t={f.get('t', 0.0):.2f} {f.get('step')}: "
                         f"[{failure.get('code')}] {failure.get('message')}")
    return lines


def explain(records: Iterable[dict[str, Any]], *, cut: bool = False) -> str:
    """The explanation of one run's trace records, as text; ``cut``: the trace file's
    last line was cut mid-record (see :func:`planexec.exec.trace.load_trace`)."""
    recs = list(records)
    if not recs:
        raise InputError("the trace has no whole record: the run was killed before it "
                         "wrote one, or this is not a planexec trace")
    start = next((r for r in recs if r["kind"] == "run_start"), None)
    end = next((r for r in reversed(recs) if r["kind"] == "run_end"), None)
    if start is None:
        raise InputError("the trace has no run_start record: not a planexec run trace")
    lines = [f"Run of plan {start.get('plan')} (seed {start.get('seed')}, "
             f"file {start.get('file')})"]
    if end is None:
        lines.extend(_unfinished(recs, cut))
        status = "unfinished"
    else:
        status = end.get("status", "?")
        lines.append(f"  Outcome: {status} after {end.get('steps')} skill calls, "
                     f"t = {end.get('t', 0.0):.2f} s simulated.")
    failures = [r for r in recs if r["kind"] == "failure"]
    decisions = [r for r in recs if r["kind"] == "decision"]
    guards = [r for r in recs if r["kind"] == "guard" and not r.get("ok", True)]
    halts = [r for r in recs if r["kind"] == "halt"]
    chain = end.get("chain", []) if end else []
    if chain:
        lines.append("")
        lines.append("Failure chain, root cause first:")
        root = failures[-1] if failures else None
        for i, link in enumerate(chain, 1):
            code = link.get("code", link.get("type"))
            lines.append(f"  {i}. [{code}] {link.get('message')}")
            if i == 1 and root is not None:
                lines.append(f"     at {root.get('step')} (phase {root.get('phase')}, "
                             f"attempt {root.get('attempt')}, stack "
                             f"{'/'.join(root.get('stack', []))})")
    if decisions:
        lines.append("")
        lines.append("Decisions of the failure handler:")
        for d in decisions:
            unit = d.get("unit")
            what = f"{d.get('action')} {unit}" if unit else "fail the run"
            lines.append(f"  t={d.get('t', 0.0):.2f} {d.get('step')} attempt "
                         f"{d.get('attempt')}: {d.get('failure')} -> {what} "
                         f"({d.get('reason')})")
            for src in d.get("escalated_by", []):
                lines.append(f"      escalated by the route at {src}")
            if d.get("route") or not d.get("escalated_by"):
                lines.append(f"      decided by {_route(d)}")
            for s in d.get("skipped", []):
                lines.append(f"      skipped route at {s.get('source')}: {s.get('why')}")
    if guards:
        lines.append("")
        lines.append("Guard violations (thesis 5.1.6):")
        for g in guards:
            v = g.get("violation", {})
            lines.append(f"  {g.get('step')}: rule {v.get('rule', g.get('rule'))}: "
                         f"{v.get('message')}")
            facts = v.get("facts") or {}
            if facts:
                lines.append("      the facts that broke it:")
                lines.extend(_facts(facts))
    if halts:
        lines.append("")
        lines.append("Safe stop:")
        for h in halts:
            what = h.get("action") or "halt"
            detail = h.get("object") or h.get("skill") or ""
            extra = ""
            if h.get("violation"):
                extra = f": {h['violation'].get('message')}"
            if h.get("error"):
                extra = f": {h['error']}"
            lines.append(f"  {what} {detail}{extra}".rstrip())
    if status == "succeeded" and not decisions:
        lines.append("  No failures.")
    return "\n".join(lines)
