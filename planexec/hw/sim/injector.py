"""The fault injector: decides, command by command during a simulation, which of a
fault file's faults fire, and records each one that takes effect (thesis 5.1.6).

Apart from the fault specs (``planexec.hw.sim.faults``, pydantic models) so that a
simulation without a fault file imports no spec model: the injector only reads the
faults' fields and methods.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

log = logging.getLogger(__name__)

TRANSIENT, LASTING = "transient", "lasting"
"""A fault's persistence: it ends by itself, or it stays until fixed from outside."""

FaultListener = Callable[[str, dict[str, Any]], None]
"""Called with ("start" | "end", the fault's entry) when a fault takes effect or a
transient one ends (the harness turns these into trace records)."""


class FaultInjector:
    """Decides, command by command, which faults fire; records every one that takes
    effect (``injected``) with its start and, for a transient, its end."""

    def __init__(self, faults: Sequence[Any], seed: int, now: Callable[[], float]) -> None:
        """``faults``: a fault file's specs; ``seed``: of the probability triggers (the
        file's own, else the scene's); ``now()``: the simulated time."""
        self._faults = list(faults)
        self._rng = np.random.default_rng(seed)
        self._now = now
        self._calls: dict[str, int] = {}
        self._fired = [0] * len(self._faults)
        self._open: list[dict[str, Any]] = []
        """Transient entries whose end has not been announced yet."""
        self.injected: list[dict[str, Any]] = []
        self.listeners: list[FaultListener] = []

    def fire(self, command: str, applicable: Any = None) -> list[Any]:
        """Faults that fire on this call of ``command``.

        ``applicable(fault) -> bool`` says whether a fault can take effect now
        (a slip needs a held cube); a fault that cannot is not consumed.
        """
        self._calls[command] = self._calls.get(command, 0) + 1
        out = []
        for i, f in enumerate(self._faults):
            if self._fired[i] >= f.times or command not in f.commands():
                continue
            if applicable is not None and not applicable(f):
                continue
            if f.occurrence is not None:
                calls = sum(self._calls.get(c, 0) for c in f.commands())
                ok = calls >= f.occurrence
            elif f.probability is not None:
                ok = bool(self._rng.random() < f.probability)
            elif f.at_time is not None:
                ok = self._now() >= f.at_time
            else:
                ok = True
            if ok:
                self._fired[i] += 1
                out.append(f)
        return out

    def unfire(self, fault: Any) -> None:
        """Give back a fault that fired but could not take effect on this call (a stop
        planned past where a force ended the move): it waits for a later call."""
        i = next(i for i, f in enumerate(self._faults) if f is fault)
        self._fired[i] -= 1
        log.debug("fault %s could not take effect; it waits for a later call", fault.kind)

    def record(self, fault: Any, command: str, **details: Any) -> dict[str, Any]:
        """Note a fault that took effect (for ``Simulator.faults_injected``): kind,
        command, call number, start and end (simulated s; end None while unknown or for
        a lasting fault), persistence, what it disables, details. The entry is returned
        so its effect can be added once measured."""
        now = round(self._now(), 6)
        end = fault.end_after(now)
        entry = {"kind": fault.kind, "command": command, "call": self._calls.get(command, 0),
                 "time": now, "start": now, "end": None if end is None else round(end, 6),
                 "persistence": fault.persistence, "disables": list(fault.disables),
                 **details}
        self.injected.append(entry)
        log.info("fault injected: %s", entry)
        self._tell("start", entry)
        if entry["persistence"] == TRANSIENT:
            self._open.append(entry)
            self.expire()
        return entry

    def close(self, entry: dict[str, Any]) -> None:
        """A transient that ends by use (its window reads have failed) ends now."""
        entry["end"] = round(self._now(), 6)
        self.expire()

    def expire(self) -> None:
        """Announce the end of every transient whose end has come."""
        now = self._now()
        for entry in [e for e in self._open if e["end"] is not None and e["end"] <= now + 1e-6]:
            self._open.remove(entry)
            self._tell("end", entry)

    def _tell(self, event: str, entry: dict[str, Any]) -> None:
        for listener in self.listeners:
            listener(event, entry)
