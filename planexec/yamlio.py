"""YAML files with positions: every error in a plan, scene or fault file names
file, line and column (1-based), so users never get a bare traceback.

``load_yaml`` returns the plain data plus a :class:`Marks` table from JSON-like
paths (``("steps", 2, "args", "opening")``) to the position of that value;
``validation_error`` turns a pydantic ``ValidationError`` into the caller's
:class:`~planexec.errors.InputError` subclass pointing at the offending value.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from planexec.errors import InputError

PathKey = tuple[str | int, ...]


@dataclass
class Marks:
    """Positions of values (and of mapping keys) in one YAML document."""

    file: str
    values: dict[PathKey, tuple[int, int]] = field(default_factory=dict)
    keys: dict[PathKey, tuple[int, int]] = field(default_factory=dict)

    def find(self, path: Sequence[str | int], *, key: bool = False) -> tuple[int, int] | None:
        """Line and column of ``path`` (or of its nearest known ancestor)."""
        p = tuple(path)
        while True:
            if key and p in self.keys:
                return self.keys[p]
            if p in self.values:
                return self.values[p]
            if not p:
                return None
            p = p[:-1]

    def error(self, cls: type[InputError], message: str,
              path: Sequence[str | int] = (), *, key: bool = False) -> InputError:
        """An ``cls`` error located at ``path`` in this file."""
        pos = self.find(path, key=key)
        line, col = pos if pos else (None, None)
        return cls(message, file=self.file, line=line, column=col)


_BaseLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
"""libyaml's parser when available: three times faster on big plans, same marks."""


class _MarkedLoader(_BaseLoader):  # type: ignore[misc, valid-type]
    """A safe loader whose nodes we walk ourselves to keep every value's position."""


def _walk(node: yaml.Node, path: PathKey, marks: Marks, loader: _MarkedLoader,
          error_cls: type[InputError]) -> Any:
    marks.values[path] = (node.start_mark.line + 1, node.start_mark.column + 1)
    if isinstance(node, yaml.MappingNode):
        out: dict[Any, Any] = {}
        for knode, vnode in node.value:
            k = loader.construct_object(knode, deep=True)
            if isinstance(k, list | dict):
                raise error_cls("a mapping key must be a plain value", file=marks.file,
                                line=knode.start_mark.line + 1,
                                column=knode.start_mark.column + 1)
            if k in out:
                raise error_cls(f"duplicate key {k!r}", file=marks.file,
                                line=knode.start_mark.line + 1,
                                column=knode.start_mark.column + 1)
            kp = (*path, k)
            marks.keys[kp] = (knode.start_mark.line + 1, knode.start_mark.column + 1)
            out[k] = _walk(vnode, kp, marks, loader, error_cls)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_walk(v, (*path, i), marks, loader, error_cls) for i, v in enumerate(node.value)]
    return loader.construct_object(node, deep=True)


def read_text(path: str | Path, error_cls: type[InputError] = InputError,
               what: str = "file") -> str:
    """The text of a file a user named; a missing or unreadable one is ``error_cls``
    naming it (never a bare OSError traceback)."""
    try:
        return Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error_cls(f"{what} not found", file=str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise error_cls(f"cannot read {what}: {exc}", file=str(path)) from None


def load_yaml(source: str | Path, *, text: str | None = None,
              error_cls: type[InputError] = InputError) -> tuple[Any, Marks]:
    """Parse one YAML document; return (data, marks). Errors raise ``error_cls``.

    ``source`` names the file (and is read unless ``text`` is given).
    """
    name = str(source)
    if text is None:
        text = read_text(source, error_cls)
    marks = Marks(name)
    loader = _MarkedLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            raise error_cls("the file is empty", file=name, line=1, column=1)
        data = _walk(node, (), marks, loader, error_cls)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = exc.problem or exc.context or "invalid YAML"
        raise error_cls(f"YAML syntax error: {problem}", file=name,
                        line=mark.line + 1 if mark else None,
                        column=mark.column + 1 if mark else None) from None
    except yaml.YAMLError as exc:
        raise error_cls(f"YAML error: {exc}", file=name) from None
    finally:
        loader.dispose()
    return data, marks


def _describe(err: dict[str, Any]) -> str:
    kind = err.get("type", "")
    loc = err.get("loc", ())
    last = loc[-1] if loc else ""
    if kind == "extra_forbidden":
        return f"unknown key {last!r}"
    if kind == "missing":
        return f"missing required key {last!r}"
    msg = str(err.get("msg", "invalid value"))
    msg = msg.removeprefix("Value error, ")
    return f"{'.'.join(str(p) for p in loc)}: {msg}" if loc else msg


def validation_error(exc: ValidationError, marks: Marks, cls: type[InputError],
                     prefix: Sequence[str | int] = ()) -> InputError:
    """The first pydantic error as ``cls`` located in the YAML file.

    ``prefix`` is where the validated object sits in the document. Union tags
    and other non-key location parts pydantic adds are skipped when locating.
    """
    errors = exc.errors()

    def located(err: dict[str, Any]) -> list[str | int]:
        # pydantic puts discriminated-union tags and function names into loc: keep
        # the parts that name a real path in the document
        path: list[str | int] = list(prefix)
        for p in err.get("loc", ()):
            if isinstance(p, int | str) and (*path, p) in marks.values:
                path.append(p)
        return path

    def order(err: dict[str, Any]) -> tuple[int, int, int]:
        # an unknown key (a typo) explains a "missing" one: report it first
        pos = marks.find(located(err)) or (0, 0)
        return (err.get("type") != "extra_forbidden", pos[0], pos[1])

    err = min(errors, key=order)
    path = located(err)
    is_key = err.get("type") == "extra_forbidden"
    message = _describe(err)
    if len(errors) > 1:
        message += f" (and {len(errors) - 1} more problem{'s' if len(errors) > 2 else ''})"
    return marks.error(cls, message, path, key=is_key)
