"""The two state machines of a run, as plain data checked by ``transitions``.

The run lifecycle (loaded -> running -> succeeded | failed | aborted) is a
``transitions`` machine on the run object: a handful of events per run.

The per-call phase machine (guards -> before -> command -> after_success, or
after_failure -> handler; thesis 5.1.7) fires five events per skill call, and a
``transitions`` trigger costs about 8 us here, so the machine is built once with
``transitions`` (which validates the configuration) and compiled into a lookup
table that the executor steps through at dictionary speed.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache
from typing import Any

from transitions import Machine

RUN_STATES = ("loaded", "running", "succeeded", "failed", "aborted")
RUN_TRANSITIONS: list[dict[str, str]] = [
    {"trigger": "start", "source": "loaded", "dest": "running"},
    {"trigger": "succeed", "source": "running", "dest": "succeeded"},
    {"trigger": "fail", "source": "running", "dest": "failed"},
    {"trigger": "abort", "source": "running", "dest": "aborted"},
]

PHASES = ("idle", "guards", "before", "command", "after_success", "after_failure", "handler")
PHASE_TRANSITIONS: list[dict[str, str]] = [
    {"trigger": "call", "source": "idle", "dest": "guards"},
    {"trigger": "ok", "source": "guards", "dest": "before"},
    {"trigger": "ok", "source": "before", "dest": "command"},
    {"trigger": "ok", "source": "command", "dest": "after_success"},
    {"trigger": "ok", "source": "after_success", "dest": "idle"},
    # a failed guard never reaches the hardware, so there is nothing to undo
    {"trigger": "fail", "source": "guards", "dest": "handler"},
    {"trigger": "fail", "source": "before", "dest": "handler"},
    {"trigger": "fail", "source": "command", "dest": "after_failure"},
    {"trigger": "fail", "source": "after_success", "dest": "after_failure"},
    {"trigger": "ok", "source": "after_failure", "dest": "handler"},
    {"trigger": "fail", "source": "after_failure", "dest": "handler"},
    {"trigger": "ok", "source": "handler", "dest": "idle"},
]


class RunLifecycle:
    """The run's lifecycle state; ``state`` is kept by ``transitions``."""

    state: str
    # the triggers ``transitions`` adds to the model (RUN_TRANSITIONS)
    start: Callable[[], bool]
    succeed: Callable[[], bool]
    fail: Callable[[], bool]
    abort: Callable[[], bool]

    def __init__(self) -> None:
        Machine(model=self, states=list(RUN_STATES), transitions=RUN_TRANSITIONS,
                initial="loaded", auto_transitions=False)

    @property
    def finished(self) -> bool:
        return self.state in ("succeeded", "failed", "aborted")


@cache
def phase_table() -> dict[tuple[str, str], str]:
    """(phase, event) -> next phase, from a ``transitions`` machine built once."""
    holder: Any = type("PhaseHolder", (), {})()
    machine = Machine(model=holder, states=list(PHASES), transitions=PHASE_TRANSITIONS,
                      initial="idle", auto_transitions=False)
    table: dict[tuple[str, str], str] = {}
    for trigger, event in machine.events.items():
        for source, transitions in event.transitions.items():
            dest = transitions[0].dest  # None: an internal transition, staying put
            table[(source, trigger)] = source if dest is None else dest
    return table


class PhaseCursor:
    """Where one skill call is in the phase machine; refuses illegal steps."""

    __slots__ = ("phase", "visited", "_table")

    def __init__(self) -> None:
        self._table = phase_table()
        self.phase = "idle"
        self.visited: list[str] = []

    def fire(self, event: str) -> str:
        try:
            self.phase = self._table[(self.phase, event)]
        except KeyError:
            raise RuntimeError(f"no phase transition {event!r} from {self.phase!r}") from None
        if self.phase != "idle":
            self.visited.append(self.phase)
        return self.phase
