"""``planexec explain TRACE``: why a run ended the way it did, for a person.

Reads a JSONL trace and tells: the outcome (or, for the trace of a run that was
killed or is still going, where it ends); the failure chain from the root
cause up to the run; every decision of the failure handler with the route that
made it (file:line) and what was skipped; and for each guard violation the
world-model facts that broke the rule.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from typing import Any

from planexec.errors import InputError
from planexec.units import INCH

FaultJudge = Callable[[Mapping[str, Any], str, str, float], tuple[bool, str]]
"""``(fault, root code, failed step, quit time) -> (justifies the quit, why)``: how the
harness (outside the wall) judges an injected fault against a failure
(planexec.evaluator.judge_fault); ``explain`` itself never judges the truth."""

LENGTH_FACTS = ("position", "distance", "clearance", "ctc", "htc", "point")
"""Guard facts (by the last part of their name) that are lengths in metres: shown in
inches and mm, as the rest of the output."""


def _route(decision: dict[str, Any]) -> str:
    route = decision.get("route")
    if not route:
        return "no route matched"
    match = ", ".join(f"{k}={v}" for k, v in route.get("match", {}).items()) or "any failure"
    return f"route at {route.get('source')} (match {match})"


def length_text(value: Any) -> str:
    """Metres (a number or a list of them) as ``-1.578 in (-40.09 mm)`` or
    ``(-1.578, 0.650) in = (-40.09, 16.51) mm``."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return f"{value / INCH:.3f} in ({value * 1e3:.2f} mm)"
    if isinstance(value, list | tuple) and value and all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in value):
        inch = ", ".join(f"{v / INCH:.3f}" for v in value)
        mm = ", ".join(f"{v * 1e3:.2f}" for v in value)
        return f"({inch}) in = ({mm}) mm"
    return repr(value)


def _facts(facts: dict[str, Any]) -> list[str]:
    return [f"        {k} = {length_text(v) if k.split('.')[-1] in LENGTH_FACTS else repr(v)}"
            for k, v in facts.items()]


def _fault_entry(record: Mapping[str, Any]) -> dict[str, Any]:
    """A ``fault`` trace record as the report's ``faults_injected`` entry."""
    out = {k: v for k, v in record.items() if k not in ("seq", "t", "kind", "event",
                                                       "fault", "details")}
    return {"kind": record.get("fault"), **out, **(record.get("details") or {})}


def _span(entry: Mapping[str, Any]) -> str:
    start, end = entry.get("start"), entry.get("end")
    if start is None:
        return ""
    if end is None:
        return f"from {start:.2f} s"
    return f"at {start:.2f} s" if abs(end - start) < 1e-9 else f"{start:.2f}-{end:.2f} s"


def _faults(recs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Each injected fault once, as it stood last (a transient's end known)."""
    by_key: dict[tuple[Any, ...], dict[str, Any]] = {}
    for r in recs:
        if r["kind"] == "fault":
            key = (r.get("fault"), r.get("command"), r.get("call"), r.get("start"))
            by_key[key] = _fault_entry(r)
    return list(by_key.values())


def _fault_lines(faults: list[dict[str, Any]], chain: list[dict[str, Any]],
                 root: dict[str, Any] | None, quit_at: float,
                 judge: FaultJudge | None) -> tuple[list[str], list[str]]:
    """(the line under the chain's root naming the fault behind it, the faults section)."""
    code = str(chain[0].get("code", chain[0].get("type", ""))) if chain else ""
    where = str(root.get("step", "")) if root else ""
    judged = [judge(f, code, where, quit_at) if judge and chain else (False, "")
              for f in faults]
    section = ["", "Faults injected (the simulator's truth; the robot never reads it):"]
    for f, (_, why) in zip(faults, judged, strict=True):
        call = f"call {f['call']}, " if f.get("call") is not None else ""
        section.append(f"  {f.get('kind')} on {f.get('command')} ({call}{_span(f)}, "
                       f"{f.get('persistence')})")
        if why:
            section.append(f"      {why.split(': ', 1)[-1]}")
    behind = next((why for ok, why in judged if ok), None)
    if behind is not None:
        return [f"     behind it, the injected fault {behind}"], section
    if chain and faults and judge is not None:
        return ["     no injected fault explains it (see Faults injected below)"], section
    return [], section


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


def explain(records: Iterable[dict[str, Any]], *, cut: bool = False,
            judge: FaultJudge | None = None) -> str:
    """The explanation of one run's trace records, as text; ``cut``: the trace file's
    last line was cut mid-record (see :func:`planexec.exec.trace.load_trace`); ``judge``
    names the injected fault behind the root cause (without it faults are only listed)."""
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
        chose = next((d for d in reversed(recs) if d["kind"] == "decision"
                      and d.get("action") == "abort"), None) if status == "aborted" else None
        if chose is not None:
            route = chose.get("route") or {}
            said = f": {route['message']}" if route.get("message") else ""
            lines.append(f"  The plan's own decision: its route at {route.get('source')} "
                         f"aborted the run{said}")
    failures = [r for r in recs if r["kind"] == "failure"]
    decisions = [r for r in recs if r["kind"] == "decision"]
    guards = [r for r in recs if r["kind"] == "guard" and not r.get("ok", True)]
    halts = [r for r in recs if r["kind"] == "halt"]
    chain = end.get("chain", []) if end else []
    faults = _faults(recs)
    root_fail = failures[-1] if failures else None
    quit_at = float((end or recs[-1]).get("t", 0.0) or 0.0)
    behind, fault_section = _fault_lines(faults, chain, root_fail, quit_at, judge)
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
            if i == 1:
                lines.extend(behind)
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
            if (d.get("route") or {}).get("message"):
                lines.append(f"      the route says: {d['route']['message']}")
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
    if faults:
        lines.extend(fault_section)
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
