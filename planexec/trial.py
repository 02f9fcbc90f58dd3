"""One judged run: a loaded plan on a rig, scored by the evaluator.

What ``planexec run`` and ``bench/tasks.py`` share: run the plan with a progress
sink collecting loops and measurements, let the evaluator (outside the wall)
judge the truth, and build the report JSON (:func:`planexec.progress.build_report`).

The harness owns both the simulator and the trace, so it is what writes a ``fault``
record when an injected fault takes effect and when a transient one ends (the robot
never reads them; the evaluator, ``explain`` and reports do).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from planexec.errors import PlanError
from planexec.progress import ProgressSink, build_report
from planexec.skills.run_state import RunState


@dataclass
class JudgedRun:
    """A run's executor report, the evaluator's verdict and the full report JSON."""

    report: Any
    """planexec.exec.RunReport"""
    run_state: RunState
    """What the run's skills learned (planexec.skills.run_state: a calibrated camera
    model, the height shift), for ``--world-state``."""
    verdict: Any
    """planexec.evaluator.Verdict, or None without a simulator."""
    data: dict[str, Any]
    """The ``--report`` JSON."""


def goal_of(plan: Any, start: Any = None) -> Any:
    """The plan's goal with the run's parameter values and the scene at the start
    (``start``, a planexec.plan.goal.StartState; before the run None: values read from
    it are placeholders) as a GoalSpec, or None."""
    if plan.goal is None:
        return None
    try:
        return plan.goal.resolve(plan.param_values, start)
    except ValueError as exc:
        raise PlanError(f"goal: {exc}",
                        file=str(plan.source.file) if plan.source else None) from None


FAULT_FIELDS = ("command", "call", "start", "end", "persistence", "disables")
"""What every ``fault`` trace record carries besides ``event`` and ``fault`` (its kind);
the kind's own facts (finger, factor, reads...) follow in ``details``."""


def fault_record(event: str, entry: dict[str, Any]) -> dict[str, Any]:
    """The ``fault`` trace record's fields for a ``sim.faults_injected`` entry: event
    ``start`` (it took effect) or ``end`` (a transient is over), the fault's kind,
    command, call, start and end (simulated s; end None while unknown or lasting),
    persistence, what it disables, and its details."""
    skip = {"kind", "time", *FAULT_FIELDS}
    return {"event": event, "fault": entry.get("kind"),
            **{k: entry.get(k) for k in FAULT_FIELDS},
            "details": {k: v for k, v in entry.items() if k not in skip}}


def _watched_trace(sinks: list[Any], watchers: Sequence[Any]) -> Any:
    """A Trace that calls each watcher's ``after(kind, data, emit)`` once every sink has
    the record, so a watcher's own records follow the one they note, in order (a
    watcher's records are not watched)."""
    from planexec.exec import Trace

    class WatchedTrace(Trace):
        watching = False

        def emit(self, kind: str, **data: Any) -> None:
            super().emit(kind, **data)
            if self.watching:
                return
            self.watching = True
            try:
                for watcher in watchers:
                    watcher.after(kind, data, self.emit)
            finally:
                self.watching = False

    return WatchedTrace(sinks) if watchers else Trace(sinks)


def run_judged(plan: Any, rig: Any, *, seed: int = 0, policy: Any = None,
               sinks: Sequence[Any] = (), progress: ProgressSink | None = None,
               scene: str | None = None, settle: float | None = None,
               limits: Any = None, watchers: Sequence[Any] = ()) -> JudgedRun:
    """Run ``plan`` on ``rig`` (planexec.exec.hardware.Rig) and judge it.

    ``sinks`` get the trace besides ``progress`` (made quiet if not given); the
    evaluator snapshots the truth before the run and after it (``settle`` seconds
    on, default :data:`planexec.evaluator.SETTLE_TIME`). ``limits``: the run's budget
    over the plan's own (planexec.plan.models.Limits). ``watchers`` are harness
    observers that add records after others (planexec.view.observe.RunObserver);
    one with a ``tap(hardware)`` method also wraps the hardware the robot gets.
    """
    from planexec.exec import Executor

    judge = None
    if rig.simulator is not None:
        from planexec.evaluator import SETTLE_TIME, Evaluator

        reads_start = plan.goal is not None and plan.goal.reads_start
        judge = Evaluator(rig.simulator, goal_of(plan),
                          settle=SETTLE_TIME if settle is None else settle,
                          goal_at_start=(lambda start: goal_of(plan, start))
                          if reads_start else None)
    progress = progress or ProgressSink()
    trace = _watched_trace([progress, *sinks], watchers)
    hardware = rig.hardware
    for watcher in watchers:
        tap = getattr(watcher, "tap", None)
        if tap is not None:
            hardware = tap(hardware)
    stop_listening = None
    if rig.simulator is not None:
        stop_listening = rig.simulator.on_fault(
            lambda event, entry: trace.emit("fault", **fault_record(event, entry)))
    wall = time.perf_counter()
    try:
        ex = Executor(hardware=hardware, world=rig.world, seed=seed, trace=trace,
                      policy=policy, believed=rig.believed, limits=limits,
                      run_state=rig.run_state)
        report = ex.run(plan)
    finally:
        wall = time.perf_counter() - wall
        if stop_listening is not None:
            rig.simulator.expire_faults()  # a transient over during the last command
            stop_listening()
        trace.close()
    run_state = ex.ctx.run
    camera = run_state.camera or getattr(rig.believed, "camera", None)
    verdict = (judge.finish(str(report.status), report.chain, camera,
                            failed_step=progress.facts.failed_step)
               if judge is not None else None)
    data = build_report(report.to_json(), progress.facts, verdict, wall_s=wall,
                        params=plan.param_values, scene=scene)
    return JudgedRun(report, run_state, verdict, data)


__all__ = ["FAULT_FIELDS", "JudgedRun", "fault_record", "goal_of", "run_judged"]
