"""A campaign's progress on stderr: a live bar with the count of each outcome kind so
far and an ETA on a terminal (tqdm); elsewhere (a log, CI) one line per tenth of the
campaign; nothing when quiet.

tqdm rather than rich: a bar with a postfix and an ETA is all this needs, and tqdm
is one small pure-Python package with no dependencies of its own.
"""

from __future__ import annotations

import sys
import time
from typing import IO, Any

KINDS = ("a", "b", "c", "d", "e", "crash", "timeout", "-")
"""What a finished trial counts as: its result kind, or crash / timeout, or "-" (a plan
without a goal: no result kind)."""
LOOK = frozenset({"c", "e", "crash", "timeout"})
"""Trials worth a line of their own as they finish."""


def kind_of(row: dict[str, Any]) -> str:
    if row.get("status") in ("crash", "timeout"):
        return str(row["status"])
    return str(row.get("outcome") or "-")


class Progress:
    """Counts finished trials and shows them; ``done`` were finished before (resume)."""

    def __init__(self, total: int, *, done: int = 0, quiet: bool = False,
                 stream: IO[str] | None = None, counts: dict[str, int] | None = None) -> None:
        self.total = total
        self.done = done
        self.counts = {k: 0 for k in KINDS}
        self.counts.update(counts or {})
        self.stream = stream or sys.stderr
        self.quiet = quiet
        self._bar: Any = None
        self._every = max(1, (total - done) // 10)
        self._ran = 0
        self._t0 = time.monotonic()
        if not quiet and _is_tty(self.stream):
            from tqdm import tqdm

            self._bar = tqdm(total=total, initial=done, file=self.stream, unit="trial",
                             dynamic_ncols=True, smoothing=0.1)
            self._bar.set_postfix_str(self._tally(), refresh=True)

    def _tally(self) -> str:
        return " ".join(f"{k} {v}" for k, v in self.counts.items() if v or k in "abcde")

    def update(self, row: dict[str, Any]) -> None:
        kind = kind_of(row)
        self.counts[kind] = self.counts.get(kind, 0) + 1
        self.done += 1
        self._ran += 1
        if self.quiet:
            return
        if kind in LOOK:
            self.say(f"({kind}) {row.get('plan')} seed {row.get('seed')}"
                     f"{' ' + str(row['faults']) if row.get('faults') else ''}: "
                     f"{(row.get('outcome_reason') or '')[:120]}")
        if self._bar is not None:
            self._bar.set_postfix_str(self._tally(), refresh=False)
            self._bar.update(1)
        elif self._ran % self._every == 0 or self.done == self.total:
            rate = self._ran / max(1e-9, time.monotonic() - self._t0)
            left = (self.total - self.done) / rate if rate > 0 else 0.0
            print(f"[{self.done}/{self.total}] {self._tally()}  "
                  f"{rate * 60:.1f} trials/min, eta {_duration(left)}", file=self.stream,
                  flush=True)

    def say(self, line: str) -> None:
        if self.quiet:
            return
        if self._bar is not None:
            self._bar.write(line, file=self.stream)
        else:
            print(line, file=self.stream, flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def _is_tty(stream: IO[str]) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


def _duration(seconds: float) -> str:
    seconds = int(round(seconds))
    if seconds < 60:
        return f"{seconds} s"
    if seconds < 3600:
        return f"{seconds // 60} min {seconds % 60:02d} s"
    return f"{seconds // 3600} h {seconds % 3600 // 60:02d} min"


__all__ = ["KINDS", "Progress", "kind_of"]
