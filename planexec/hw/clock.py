"""A simulated clock: every motion and window read advances it."""

from __future__ import annotations


class SimClock:
    """Monotonic simulated time in seconds."""

    def __init__(self) -> None:
        self._now = 0.0

    @property
    def now(self) -> float:
        return self._now

    def advance(self, seconds: float) -> None:
        if seconds < 0:
            raise ValueError(f"time cannot run backwards ({seconds} s)")
        self._now += seconds
