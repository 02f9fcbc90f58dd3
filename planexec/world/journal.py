"""Journal entries and the undo log behind world-model transactions."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from pydantic import BaseModel

_MISSING = object()


def jsonable(value: Any) -> Any:
    """A JSON-able copy of a world-model value (models become dicts)."""
    if isinstance(value, BaseModel):
        return value.model_dump(mode="json")
    if isinstance(value, tuple):
        return [jsonable(v) for v in value]
    return value


@dataclass(frozen=True, slots=True)
class Change:
    """One field's change: dotted path (``objects.A.firmly_held``), old and new value."""

    field: str
    old: Any
    new: Any

    def to_json(self) -> dict[str, Any]:
        return {"field": self.field, "old": jsonable(self.old), "new": jsonable(self.new)}


@dataclass(frozen=True, slots=True)
class JournalEntry:
    """One named operation: which step and phase made it, with what, and what changed."""

    step: str
    phase: str
    op: str
    args: dict[str, Any]
    diff: tuple[Change, ...]

    def to_json(self) -> dict[str, Any]:
        return {"step": self.step, "phase": self.phase, "op": self.op,
                "args": {k: jsonable(v) for k, v in self.args.items()},
                "diff": [c.to_json() for c in self.diff]}


class UndoLog:
    """Old values to restore, newest last; undo pops back to a mark."""

    __slots__ = ("_items", "size")

    def __init__(self) -> None:
        self._items: list[tuple[Any, Any, Any, bool]] = []
        self.size = self._items.__len__
        """How many old values are kept (a bound C method: a transaction asks twice)."""

    def __len__(self) -> int:
        return len(self._items)

    def set_attr(self, obj: Any, attr: str, value: Any) -> Any:
        """Set ``obj.attr`` (a pydantic model's field, written without re-validation:
        the named operations validate) and remember the old value; returns it."""
        d = obj.__dict__
        old = d[attr]
        self._items.append((obj, attr, old, False))
        d[attr] = value
        return old

    def set_item(self, mapping: dict[Any, Any], key: Any, value: Any) -> Any:
        """Set (or, with ``value`` _MISSING, delete) ``mapping[key]``; returns the old value."""
        old = mapping.get(key, _MISSING)
        self._items.append((mapping, key, old, True))
        if value is _MISSING:
            mapping.pop(key, None)
        else:
            mapping[key] = value
        return old

    def undo_to(self, mark: int) -> None:
        """Restore every change made after ``mark`` (newest first)."""
        items = self._items
        while len(items) > mark:
            target, key, old, is_item = items.pop()
            if is_item:
                if old is _MISSING:
                    target.pop(key, None)
                else:
                    target[key] = old
            else:
                target.__dict__[key] = old

    def forget_to(self, mark: int) -> None:
        """Drop the entries after ``mark`` (the changes stay)."""
        del self._items[mark:]
