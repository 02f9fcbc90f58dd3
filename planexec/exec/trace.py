"""The run trace: JSON lines, one record per event, in the order things happened.

Every record has ``seq`` (0, 1, ...), ``t`` (simulated seconds) and ``kind``;
there is no wall-clock time in a record, so the same plan, world and seed give
the same trace byte for byte. Kinds: run_start, step_start, phase, world,
hardware, saved, failure, decision, guard, halt, step_end, run_end (plus
whatever a skill records with ``ctx.record``).
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, Any, Protocol

from planexec.errors import InputError
from planexec.yamlio import read_text


class TraceSink(Protocol):
    """Where trace records go."""

    def write(self, record: dict[str, Any]) -> None: ...

    def close(self) -> None: ...


def _default(value: Any) -> Any:
    """JSON for the odd values skills record: models, dataclasses, numpy, tuples."""
    dump = getattr(value, "model_dump", None)
    if dump is not None:
        return dump(mode="json")
    if hasattr(value, "__dataclass_fields__"):
        return {f: getattr(value, f) for f in value.__dataclass_fields__}
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, set | frozenset):
        return sorted(value, key=str)
    return str(value)


_encode = json.JSONEncoder(default=_default, separators=(",", ":"),
                           ensure_ascii=False).encode


class JsonlSink:
    """Writes one JSON object per line to a file (buffered)."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._file: IO[str] = self.path.open("w", encoding="utf-8", buffering=1 << 16)

    def write(self, record: dict[str, Any]) -> None:
        self._file.write(_encode(record) + "\n")

    def close(self) -> None:
        self._file.close()


class MemorySink:
    """Keeps records as JSON round-tripped dicts (what a file reader would see)."""

    def __init__(self) -> None:
        self.lines: list[str] = []

    def write(self, record: dict[str, Any]) -> None:
        self.lines.append(_encode(record))

    def close(self) -> None:
        pass

    @property
    def records(self) -> list[dict[str, Any]]:
        return [json.loads(line) for line in self.lines]


class NullSink:
    """Drops everything."""

    def write(self, record: dict[str, Any]) -> None:
        pass

    def close(self) -> None:
        pass


class Trace:
    """Numbers and time-stamps records (simulated time) and hands them to sinks."""

    def __init__(self, sinks: list[TraceSink] | None = None,
                 now: Callable[[], float] = lambda: 0.0) -> None:
        self.sinks: list[TraceSink] = list(sinks or [])
        self.now = now
        self.seq = 0

    def emit(self, kind: str, **data: Any) -> None:
        record = {"seq": self.seq, "t": round(self.now(), 9), "kind": kind}
        record.update(data)
        self.seq += 1
        for sink in self.sinks:
            sink.write(record)

    def close(self) -> None:
        for sink in self.sinks:
            sink.close()


def read_trace(path: str | Path) -> Iterator[dict[str, Any]]:
    """Records of a JSONL trace file; a bad line is an InputError at that line."""
    text = read_text(path, InputError, "trace")
    for n, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except json.JSONDecodeError as exc:
            raise InputError(f"not a JSON trace line: {exc.msg}", file=str(path), line=n,
                             column=exc.colno) from None
        if not isinstance(record, dict) or "kind" not in record:
            raise InputError("not a planexec trace record (no 'kind')", file=str(path),
                             line=n, column=1)
        yield record
