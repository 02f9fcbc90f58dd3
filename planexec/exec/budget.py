"""A run's budget: the most steps, simulated seconds and wall seconds it may take.

A plan that never ends (a ``loop`` with ``max: 1000000000`` whose condition never
holds, a retry backoff of hours) must still end, safely: the executor checks the
budget before every skill call, every loop iteration and every backoff wait, and
when one is used up it stops the run through its abort path (halt; keep the grip
on an object that is not known to be stable) with failure code ``budget``.

The defaults are far above any real run (a STACK is about 40 skill calls, 30 s
simulated and 1-2 s of wall time); a plan's ``limits:`` and the command line's
``--max-steps`` / ``--max-sim-time`` / ``--max-wall-time`` change them.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

from planexec.errors import BudgetExceeded
from planexec.plan.models import Limits

DEFAULT_MAX_STEPS = 10_000
"""Skill calls and loop iterations (a STACK makes about 50)."""
DEFAULT_MAX_SIM_TIME = 3_600.0
"""Simulated seconds (a STACK takes about 30)."""
DEFAULT_MAX_WALL_TIME = 600.0
"""Seconds of real time (a STACK takes 1-2)."""


def merged(*limits: Limits | None) -> Limits:
    """The first value given for each limit, in the order passed (the command line's,
    then the plan's), as one :class:`Limits`."""
    out: dict[str, object] = {}
    for lim in limits:
        if lim is None:
            continue
        for name in Limits.model_fields:
            value = getattr(lim, name)
            if value is not None and name not in out:
                out[name] = value
    return Limits.model_validate(out)


@dataclass
class RunBudget:
    """The limits of one run and what it used; :meth:`charge` raises BudgetExceeded."""

    max_steps: int
    max_sim_time: float
    max_wall_time: float
    now: Callable[[], float]
    """Simulated seconds (the hardware's clock)."""
    steps: int = 0
    started: float = 0.0
    """``time.monotonic()`` when the run started."""

    @classmethod
    def start(cls, limits: Limits | None, now: Callable[[], float]) -> RunBudget:
        lim = limits or Limits()
        return cls(lim.max_steps or DEFAULT_MAX_STEPS,
                   lim.max_sim_time or DEFAULT_MAX_SIM_TIME,
                   lim.max_wall_time or DEFAULT_MAX_WALL_TIME, now,
                   started=time.monotonic())

    def charge(self, steps: int = 1, wait: float = 0.0) -> None:
        """Count ``steps`` more (a skill call or a loop iteration) about to happen, or
        a ``wait`` of simulated seconds; BudgetExceeded if that goes over a limit."""
        if self.steps + steps > self.max_steps:
            raise BudgetExceeded(
                f"the run's budget of {self.max_steps} steps (skill calls and loop "
                "iterations) is used up", limit="max_steps", value=self.max_steps)
        now = self.now()
        if now + wait > self.max_sim_time:
            what = f"waiting {wait:g} s more would pass" if wait else "the run passed"
            raise BudgetExceeded(
                f"{what} its budget of {self.max_sim_time:g} s of simulated time",
                limit="max_sim_time", value=self.max_sim_time)
        if time.monotonic() - self.started > self.max_wall_time:
            raise BudgetExceeded(
                f"the run passed its budget of {self.max_wall_time:g} s of wall time",
                limit="max_wall_time", value=self.max_wall_time)
        self.steps += steps
