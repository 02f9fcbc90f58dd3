"""What ``planexec run`` shows a person: one progress line per skill step, and the
run's summary (outcome, loops per feedback loop, final error believed and true).

:class:`ProgressSink` is a trace sink: it reads the same records the JSON-lines
trace gets, so the progress shown is exactly what the trace holds. It also keeps
what the summary needs (feedback-loop iterations, the last measured error).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from planexec.units import INCH


def _inch_mm(metres: float) -> str:
    return f"{metres / INCH:+.3f} in ({metres * 1e3:+.2f} mm)"


def result_dict(value: Any) -> dict[str, Any] | None:
    """A saved Result as a dict (trace sinks get the model itself, files get JSON)."""
    dump = getattr(value, "model_dump", None)
    if dump is not None:
        value = dump(mode="json")
    return value if isinstance(value, dict) else None


def _short(path: str) -> str:
    """A step path without the top plan's name (``grasp/GRASP/feedback/look``)."""
    return path.split("/", 1)[1] if "/" in path else path


PATH_WIDTH = 56
"""Characters a progress line gives a step's path: a recovery's deep path keeps its first
step and its last ones (``final/.../STACK_CHECK/check/measure``), so the line stays short."""


def _fit(path: str) -> str:
    """:func:`_short`, its middle steps elided where it is longer than :data:`PATH_WIDTH`."""
    short = _short(path)
    if len(short) <= PATH_WIDTH:
        return short
    first, *rest = short.split("/")
    tail: list[str] = []
    for part in reversed(rest):
        if tail and len(first) + 5 + len("/".join([part, *tail])) > PATH_WIDTH:
            break
        tail.insert(0, part)
    return "/".join([first, "...", *tail])


@dataclass
class RunFacts:
    """What the summary and the report need from the trace."""

    loops: dict[str, int] = field(default_factory=dict)
    """Feedback loop (step path) -> iterations of its last run."""
    loop_runs: list[dict[str, Any]] = field(default_factory=list)
    """Every run of every loop: path, iterations, outcome."""
    measurement: dict[str, Any] | None = None
    """The last saved Result with ``max_abs`` (the believed remaining error, metres)."""
    measured_by: str | None = None
    measurements: int = 0
    failed_step: str | None = None
    """The step of the first failure that reached the top (the last failure recorded)."""

    def believed_error(self) -> list[float] | None:
        """[dx, dy] of the last measurement (metres, table x and y)."""
        m = self.measurement
        if m is None or "dx" not in m or "dy" not in m:
            return None
        return [float(m["dx"]), float(m["dy"])]


class ProgressSink:
    """A trace sink printing one short line per skill step (and per failure decision
    and finished feedback loop) through ``out``; ``facts`` collects the summary's data."""

    def __init__(self, out: Callable[[str], None] | None = None) -> None:
        self.out = out
        self.facts = RunFacts()
        self._starts: dict[str, dict[str, Any]] = {}
        self._errors: dict[str, dict[str, Any]] = {}

    def _say(self, t: float, text: str) -> None:
        if self.out is not None:
            self.out(f"{t:7.1f} s  {text}")

    def write(self, record: dict[str, Any]) -> None:
        kind = record.get("kind")
        t = float(record.get("t", 0.0))
        if kind == "step_start":
            self._starts[record["step"]] = record
        elif kind == "saved":
            value = result_dict(record.get("value"))
            if value is not None and "max_abs" in value:
                self.facts.measurement = value
                self.facts.measured_by = record.get("step")
                self.facts.measurements += 1
                self._errors[str(record.get("step"))] = value
        elif kind == "failure":
            self.facts.failed_step = record.get("step")
        elif kind == "step_end":
            self._step_end(t, record)
        elif kind == "decision":
            self._say(t, f"  ! {_fit(record.get('step', ''))}: {record.get('failure')} -> "
                      f"{record.get('action')}" + (f" ({record['reason']})"
                                                   if record.get("reason") else ""))
        elif kind == "recover":
            self._say(t, f"  ! recovering with plan {record.get('plan')}")

    def _step_end(self, t: float, record: dict[str, Any]) -> None:
        path = record["step"]
        start = self._starts.pop(path, {})
        outcome = record.get("outcome", "?")
        if "loop" in start:
            n = int(record.get("iterations") or 0)
            self.facts.loops[path] = n
            self.facts.loop_runs.append({"loop": path, "iterations": n, "outcome": outcome})
            self._say(t, f"{_fit(path)}: feedback loop {outcome} after {n} "
                      f"iteration{'s' if n != 1 else ''}")
            return
        skill = start.get("skill")
        if skill is None:
            return  # a plan call: its steps have their own lines
        extra = ""
        err = self._errors.pop(path, None)
        if err is not None:
            extra = f"  error {float(err['max_abs']) / INCH:.3f} in " \
                    f"({float(err['max_abs']) * 1e3:.2f} mm)"
        attempt = int(start.get("attempt", 1) or 1)
        again = f" (attempt {attempt})" if attempt > 1 else ""
        self._say(t, f"{skill:<16} {outcome:<8}{_fit(path)}{again}{extra}")

    def close(self) -> None:
        pass


def _json_safe(value: Any) -> Any:
    import json

    from planexec.exec.trace import _default

    return json.loads(json.dumps(value, default=_default))


def build_report(base: dict[str, Any], facts: RunFacts, verdict: Any, *, wall_s: float,
                 params: dict[str, Any] | None = None, scene: str | None = None
                 ) -> dict[str, Any]:
    """The ``--report`` JSON: the executor's report (``RunReport.to_json()``) plus the
    evaluator's outcome and truth, loops per feedback loop, the believed final error
    (inches and mm), faults injected and times. ``verdict`` is an evaluator Verdict or
    None (no simulator)."""
    out = dict(base)
    believed = facts.believed_error()
    m = facts.measurement or {}
    out.update({
        "outcome": str(verdict.outcome) if verdict is not None and verdict.outcome else None,
        "outcome_reason": _outcome_reason(base, verdict),
        "loops": dict(facts.loops),
        "loop_runs": list(facts.loop_runs),
        "believed_error_in": [round(v / INCH, 4) for v in believed] if believed else None,
        "believed_error_mm": [round(v * 1e3, 3) for v in believed] if believed else None,
        "believed_max_abs_in": (round(float(m["max_abs"]) / INCH, 4) if "max_abs" in m
                                else None),
        "measured_by": facts.measured_by,
        "measurements": facts.measurements,
        "failed_step": facts.failed_step if base.get("status") != "succeeded" else None,
        "truth": verdict.truth_json() if verdict is not None else None,
        "faults_injected": list(verdict.faults) if verdict is not None else [],
        "times": {"sim_s": round(float(base.get("sim_time", 0.0)), 3),
                  "wall_s": round(wall_s, 3)},
        "params": params or {},
        "scene": scene,
    })
    return _json_safe(out)


def _outcome_reason(base: dict[str, Any], verdict: Any) -> str:
    """The evaluator's reason, with the plan's own decision when a route of it ended the
    run (an abort the plan chose is its decision, not an unexplained quit)."""
    reason = verdict.reason if verdict is not None else "no simulator: no truth"
    decided = plan_decision(base)
    return f"{reason}; {decided}" if decided else reason


def summary_lines(report: dict[str, Any]) -> list[str]:
    """The summary a person reads after a run, from the run's report (JSON form)."""
    lines = [f"{report['plan']}: {report['status']} after {report['steps']} skill calls"]
    outcome = report.get("outcome")
    if outcome is not None:
        lines[0] += f"; outcome ({outcome}): {report.get('outcome_reason')}"
    truth = report.get("truth") or {}
    if truth.get("goal"):
        holds = truth.get("goal_holds")
        lines.append(f"  goal: {truth['goal']} -- {'holds' if holds else 'does not hold'}")
    loops = report.get("loops") or {}
    if loops:
        lines.append("  feedback loops: " + ", ".join(f"{_short(k)} {v}"
                                                     for k, v in loops.items()))
    believed = report.get("believed_error_in")
    if believed:
        lines.append("  final error believed: " + ", ".join(
            f"{a} {_inch_mm(v * INCH)}" for a, v in zip(("dx", "dy"), believed, strict=False)))
    true = truth.get("final_error_in")
    if true:
        lines.append("  final error true:     " + ", ".join(
            f"{a} {_inch_mm(v * INCH)}" for a, v in zip(("dx", "dy"), true, strict=False)))
    for why in truth.get("why_not") or []:
        lines.append(f"  truth: {why}")
    for what in truth.get("disturbed") or []:
        lines.append(f"  truth: {what}")
    faults = report.get("faults_injected") or []
    if faults:  # kind, command, call, start-end, transient or lasting
        from planexec.evaluator import describe_fault

        lines.append("  faults injected: " + ", ".join(describe_fault(f) for f in faults))
    times = report.get("times") or {}
    lines.append(f"  time: {times.get('sim_s', report.get('sim_time', 0.0)):.1f} s simulated, "
                 f"{times.get('wall_s', 0.0):.1f} s wall (seed {report.get('seed')})")
    chain = report.get("chain") or []
    if report["status"] != "succeeded" and chain:
        root = chain[0]
        lines.append(f"  root cause: [{root.get('code', root.get('type'))}] {root.get('message')}")
    decided = plan_decision(report)
    if decided:
        lines.append(f"  {decided}")
    return lines


def plan_decision(report: dict[str, Any]) -> str | None:
    """How the plan's own route ended the run, in words (``the plan's decision: abort
    (route at stack.yaml:40:9): the cube is not where it should be``), or None when no
    route ended it or it said nothing (a route with neither ``abort`` nor ``message:``)."""
    route = report.get("decided_by") or {}
    if not route or (route.get("action") != "abort" and not route.get("message")):
        return None
    message = route.get("message")
    return (f"the plan's decision: {route.get('action')} (route at {route.get('source')})"
            + (f": {message}" if message else ""))


__all__ = ["ProgressSink", "RunFacts", "build_report", "plan_decision", "summary_lines"]
