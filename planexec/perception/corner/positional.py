"""Positional constructors for the corner-finder's frozen, slotted result types.

A frozen dataclass's ``__init__`` sets every field through ``object.__setattr__`` to
get past its own refusing ``__setattr__``; with some 30 fields built per window (the
slicing, the boundary, its fit, the feature, the result) that is a tenth of the
compiled finder's time. :func:`positional` makes a constructor that fills the slots
through their descriptors instead: the same object (equal, hashable, still frozen) in
about half the time, for values the finder has already checked.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from types import MemberDescriptorType
from typing import Any, TypeVar

T = TypeVar("T")


def positional(cls: type[T]) -> Callable[..., T]:
    """A constructor of ``cls`` (a frozen dataclass with slots and no __post_init__)
    taking its fields positionally, in order, the trailing ones with plain defaults
    optional. The function is made once per class, as dataclass makes ``__init__``."""
    if not (dataclasses.is_dataclass(cls) and cls.__dataclass_params__.frozen):  # type: ignore[attr-defined]
        raise TypeError(f"{cls.__name__} is not a frozen dataclass")
    if hasattr(cls, "__post_init__"):
        raise TypeError(f"{cls.__name__} checks its fields in __post_init__: use its "
                        "constructor")
    fields = dataclasses.fields(cls)
    names = [f.name for f in fields]
    slots = {n: cls.__dict__.get(n) for n in names}
    if not all(isinstance(s, MemberDescriptorType) for s in slots.values()):
        raise TypeError(f"{cls.__name__} has no slots")
    space: dict[str, Any] = {"_new": object.__new__, "_cls": cls}
    space.update({f"_set_{n}": s.__set__ for n, s in slots.items()})  # type: ignore[union-attr]
    params = []
    for f in fields:
        if f.default is not dataclasses.MISSING:
            space[f"_default_{f.name}"] = f.default
            params.append(f"{f.name}=_default_{f.name}")
        elif params and "=" in params[-1]:
            raise TypeError(f"{cls.__name__}.{f.name} has a default_factory after "
                            "plain defaults: pass it positionally")
        else:
            params.append(f.name)
    sets = "".join(f"    _set_{n}(o, {n})\n" for n in names)
    exec(f"def new({', '.join(params)}):\n    o = _new(_cls)\n{sets}    return o\n", space)
    new: Callable[..., T] = space["new"]
    new.__qualname__ = new.__name__ = f"new_{cls.__name__}"
    new.__doc__ = f"A {cls.__name__} from all its fields, in order ({', '.join(names)})."
    return new
