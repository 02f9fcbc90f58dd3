"""Read-only views of the world model for plan expressions (``world.held`` ...).

The views are live (no copy, so they cost nothing per step) and refuse writes;
:meth:`Facts.snapshot` gives a frozen copy when a value must outlive the step.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any

from pydantic import BaseModel


class ReadOnly:
    """Attribute access to a pydantic record's fields; writes raise."""

    __slots__ = ("_rec",)

    def __init__(self, rec: BaseModel) -> None:
        object.__setattr__(self, "_rec", rec)

    def __getattr__(self, name: str) -> Any:
        rec = object.__getattribute__(self, "_rec")
        if name.startswith("_") or name not in type(rec).model_fields:
            raise AttributeError(f"{type(rec).__name__} has no fact {name!r}")
        return _wrap(getattr(rec, name))

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("world facts are read-only; use the world-model operations")

    def __eq__(self, other: object) -> bool:
        if isinstance(other, ReadOnly):
            other = object.__getattribute__(other, "_rec")
        return object.__getattribute__(self, "_rec") == other

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"ReadOnly({object.__getattribute__(self, '_rec')!r})"


class ReadOnlyMap(Mapping[str, Any]):
    """A mapping of records (objects, squares) seen through :class:`ReadOnly`."""

    __slots__ = ("_map",)

    def __init__(self, m: Mapping[str, Any]) -> None:
        self._map = m

    def __getitem__(self, key: str) -> Any:
        try:
            return _wrap(self._map[key])
        except KeyError:
            known = ", ".join(sorted(self._map)[:20]) or "none"
            raise KeyError(f"no {key!r} in the world model (known: {known})") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._map)

    def __len__(self) -> int:
        return len(self._map)


def _wrap(v: Any) -> Any:
    if isinstance(v, BaseModel):
        return v if v.model_config.get("frozen") else ReadOnly(v)
    if isinstance(v, dict):
        return ReadOnlyMap(v)
    return v


class Facts(ReadOnly):
    """The world model as expressions see it: ``held``, ``objects``, ``squares``."""

    __slots__ = ()

    def snapshot(self) -> Facts:
        """A frozen copy that later updates do not change."""
        return Facts(object.__getattribute__(self, "_rec").model_copy(deep=True))

    def square_at(self, x: float, y: float) -> Any:
        """WM2/WM3 of the square under table point (x, y)."""
        from planexec.geometry.table import table_square
        from planexec.world.state import square_key

        rec = object.__getattribute__(self, "_rec")
        return _wrap(rec.squares[square_key(*table_square(x, y))])
