"""planexec.exec: the executor, the central failure handler, the trace.

``run_plan(plan, hardware=..., world=..., seed=...)`` runs a plan loaded by
``planexec.plan.load_plan`` and returns a :class:`RunReport`.
"""

from planexec.exec.handler import Decision, FailureHandler
from planexec.exec.report import RunReport, Status, failure_chain
from planexec.exec.routing import Budgets, Policy, load_policy, stack_matches
from planexec.exec.runner import Executor, run_plan
from planexec.exec.trace import JsonlSink, MemorySink, NullSink, Trace, read_trace

__all__ = [
    "Budgets", "Decision", "Executor", "FailureHandler", "JsonlSink", "MemorySink", "NullSink",
    "Policy", "RunReport", "Status", "Trace", "failure_chain", "load_policy", "read_trace",
    "run_plan", "stack_matches",
]
