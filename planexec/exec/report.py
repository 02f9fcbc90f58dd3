"""The outcome of one run, as the CLI prints it and ``--report`` writes it."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import Any

from planexec.errors import RobotFailure


def failure_chain(failure: BaseException) -> list[dict[str, Any]]:
    """The cause chain, root cause first: each link's type, code and message."""
    links: list[dict[str, Any]] = []
    seen: set[int] = set()
    exc: BaseException | None = failure
    while exc is not None and id(exc) not in seen:
        seen.add(id(exc))
        link: dict[str, Any] = {"type": type(exc).__name__, "message": str(exc)}
        if isinstance(exc, RobotFailure):
            link["message"] = exc.message
            link["code"] = exc.code
            if exc.details:
                link["details"] = exc.details
        links.append(link)
        exc = exc.__cause__
    return links[::-1]


class Status(StrEnum):
    """How a run ended (the run lifecycle's final states)."""

    SUCCEEDED = "succeeded"
    """Every step succeeded, or its failure was routed to an answer, a retry that
    worked or a recovery (thesis 6.1 kind (a) as far as the robot knows)."""
    FAILED = "failed"
    """A failure escalated to the top: no route took it (exit code 1)."""
    ABORTED = "aborted"
    """A route aborted the run; the halt actions ran (exit code 1)."""


@dataclass
class RunReport:
    """How a run ended: ``status`` is succeeded, failed or aborted."""

    status: Status
    plan: str
    seed: int
    steps: int
    """Skill calls made (retries included)."""
    sim_time: float
    """Simulated seconds the run took."""
    failure: dict[str, Any] | None = None
    chain: list[dict[str, Any]] = field(default_factory=list)
    """The failure's cause chain, root cause first."""
    saved: dict[str, Any] = field(default_factory=dict)
    """Results the top plan saved (``save:``)."""
    decision: str | None = None
    """Why the run ended the way it did, as the failure handler put it."""
    decided_by: dict[str, Any] | None = None
    """The route that ended the run (an ``abort``, an ``escalate`` to the top), as the
    trace describes routes (with its ``message:``); None when no route matched."""

    @property
    def ok(self) -> bool:
        return self.status == Status.SUCCEEDED

    @property
    def exit_code(self) -> int:
        """0 succeeded, 1 failed or aborted (the CLI's exit code)."""
        return 0 if self.ok else 1

    def to_json(self) -> dict[str, Any]:
        from planexec.exec.trace import _default

        return json.loads(json.dumps({
            "status": str(self.status), "plan": self.plan, "seed": self.seed, "steps": self.steps,
            "sim_time": self.sim_time, "failure": self.failure, "chain": self.chain,
            "saved": self.saved, "decision": self.decision, "decided_by": self.decided_by,
        }, default=_default))

    def write(self, path: str | Path) -> None:
        Path(path).write_text(json.dumps(self.to_json(), indent=1) + "\n", encoding="utf-8")

    def summary(self) -> str:
        """One or two lines for a person."""
        head = f"{self.plan}: {self.status} after {self.steps} skill calls, " \
               f"{self.sim_time:.2f} s simulated (seed {self.seed})"
        if self.ok or not self.chain:
            return head
        root = self.chain[0]
        return f"{head}\n  root cause: [{root.get('code', root['type'])}] {root['message']}"
