"""YAML files with positions: every error in a plan, scene or fault file names
file, line and column (1-based), so users never get a bare traceback.

``load_yaml`` returns the plain data plus a :class:`Marks` table from JSON-like
paths (``("steps", 2, "args", "opening")``) to the position of that value;
``validation_error`` turns a pydantic ``ValidationError`` into the caller's
:class:`~planexec.errors.InputError` subclass pointing at the offending value.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydantic import ValidationError
from pydantic_core import ErrorDetails

from planexec.errors import InputError

E = TypeVar("E", bound=InputError)
"""The kind of input error a file's problem is raised as (PlanError, SceneError...)."""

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

    def error(self, cls: type[E], message: str,
              path: Sequence[str | int] = (), *, key: bool = False) -> E:
        """An ``cls`` error located at ``path`` in this file."""
        pos = self.find(path, key=key)
        line, col = pos if pos else (None, None)
        return cls(message, file=self.file, line=line, column=col)


_BaseLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
"""libyaml's parser when available: three times faster on big plans, same marks."""

MAX_ALIAS_VALUES = 100_000
"""The most values aliases may expand to in one file. The bundled plans, scenes and
fault files use none; a "billion laughs" file of a few hundred bytes would expand to
hundreds of millions (GBs): it is refused before anything is built."""
MAX_BYTES = 1 << 20
"""The largest YAML file read (1 MiB): the bundled ones are under 10 KB, and a 1 MiB
plan already takes some 70 MB and a second to load."""
MAX_DEPTH = 100
"""The deepest nesting of mappings and lists in one file (the bundled plans nest at most
about 15 deep; 100 allows some 30 nested loops)."""


class _MarkedLoader(_BaseLoader):  # type: ignore[misc, valid-type]
    """A safe loader whose nodes we walk ourselves to keep every value's position."""


def _at(node: yaml.Node, file: str, cls: type[InputError], message: str) -> InputError:
    return cls(message, file=file, line=node.start_mark.line + 1,
               column=node.start_mark.column + 1)


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    return list(node.value)


def _measure(root: yaml.Node, file: str, cls: type[InputError]) -> None:
    """Refuse a node graph that aliases make cyclic, too deep or too big once expanded.

    Works on the composed graph, where an alias is the same node object met again:
    each node's expanded size and height are worked out once (iteratively, with a
    memo), so an alias bomb is refused after visiting its few hundred nodes, never
    expanded.
    """
    if isinstance(root, yaml.ScalarNode):
        return
    memo: dict[int, tuple[int, int]] = {}
    """Node id -> (expanded size, height), for every node measured (scalars too)."""
    on_path = {id(root)}
    stack: list[tuple[yaml.Node, list[yaml.Node], int]] = [(root, _children(root), 0)]
    while stack:
        node, kids, i = stack[-1]
        if i < len(kids):
            stack[-1] = (node, kids, i + 1)
            child = kids[i]
            key = id(child)
            if isinstance(child, yaml.ScalarNode):
                if len(stack) >= MAX_DEPTH:
                    raise _at(child, file, cls, f"values nest more than {MAX_DEPTH} deep")
                memo[key] = (1, 1)
            elif key in on_path:  # located at the value holding the alias
                raise _at(node, file, cls, "a recursive alias: this value contains itself "
                          "(an alias refers to an anchor that encloses it)")
            elif key in memo:
                if len(stack) + memo[key][1] > MAX_DEPTH:
                    raise _at(node, file, cls, f"values nest more than {MAX_DEPTH} deep "
                              "once aliases are expanded")
            elif len(stack) >= MAX_DEPTH:
                raise _at(child, file, cls, f"values nest more than {MAX_DEPTH} deep")
            else:
                on_path.add(key)
                stack.append((child, _children(child), 0))
            continue
        stack.pop()
        on_path.discard(id(node))
        size, height = 1, 0
        for k in kids:
            s, h = memo[id(k)]
            size += s
            height = max(height, h)
        memo[id(node)] = (size, height + 1)
        if size - len(memo) > MAX_ALIAS_VALUES:
            raise _at(node, file, cls, f"aliases here expand to {size} values, more "
                      f"than the {MAX_ALIAS_VALUES} allowed in a file (an alias bomb?)")


def _show(path: PathKey) -> str:
    return ".".join(str(p).lower() if isinstance(p, bool) else str(p) for p in path)


def _not_finite(path: PathKey, text: str) -> str:
    where = f"{_show(path)}: " if path else ""
    return f"{where}{text} is not a finite number (NaN and infinity are never valid here)"


def check_finite(data: Any, marks: Marks, error_cls: type[InputError]) -> None:
    """Refuse a NaN or infinite float anywhere in already-parsed ``data`` (a scene given
    as a dict, as scene families are), as :func:`load_yaml` does for files."""
    todo: list[tuple[PathKey, Any]] = [((), data)]
    while todo:
        path, value = todo.pop()
        if isinstance(value, float) and not math.isfinite(value):
            raise marks.error(error_cls, _not_finite(path, repr(value)), path)
        if isinstance(value, dict):
            todo.extend(((*path, k), v) for k, v in value.items())
        elif isinstance(value, list | tuple):
            todo.extend(((*path, i), v) for i, v in enumerate(value))


def _scalar(node: yaml.Node, path: PathKey, marks: Marks, loader: _MarkedLoader,
            error_cls: type[InputError]) -> Any:
    try:
        value = loader.construct_object(node, deep=True)
    except (ValueError, OverflowError) as exc:  # e.g. an int of more than 4300 digits
        raise _at(node, marks.file, error_cls, f"{node.value[:20]!r}...: cannot read this "
                  f"number ({exc})") from None
    if isinstance(value, float) and not math.isfinite(value):
        raise _at(node, marks.file, error_cls, _not_finite(path, repr(node.value)))
    return value


def _walk(node: yaml.Node, path: PathKey, marks: Marks, loader: _MarkedLoader,
          error_cls: type[InputError]) -> Any:
    marks.values[path] = (node.start_mark.line + 1, node.start_mark.column + 1)
    if len(path) >= MAX_DEPTH and not isinstance(node, yaml.ScalarNode):
        raise _at(node, marks.file, error_cls, f"values nest more than {MAX_DEPTH} deep")
    if isinstance(node, yaml.MappingNode):
        out: dict[Any, Any] = {}
        for knode, vnode in node.value:
            if not isinstance(knode, yaml.ScalarNode):
                raise _at(knode, marks.file, error_cls, "a mapping key must be a plain value")
            k = _scalar(knode, path, marks, loader, error_cls)
            if k in out:
                raise _at(knode, marks.file, error_cls, f"duplicate key {k!r}")
            kp = (*path, k)
            marks.keys[kp] = (knode.start_mark.line + 1, knode.start_mark.column + 1)
            out[k] = _walk(vnode, kp, marks, loader, error_cls)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_walk(v, (*path, i), marks, loader, error_cls) for i, v in enumerate(node.value)]
    return _scalar(node, path, marks, loader, error_cls)


def read_text(path: str | Path, error_cls: type[InputError] = InputError,
               what: str = "file", max_bytes: int | None = None) -> str:
    """The text of a file a user named; a missing or unreadable one is ``error_cls``
    naming it (never a bare OSError traceback), and so is one over ``max_bytes``."""
    try:
        if max_bytes is not None and Path(path).stat().st_size > max_bytes:
            size = Path(path).stat().st_size
            raise error_cls(f"the {what} has {size} bytes, more than the {max_bytes} allowed",
                            file=str(path))
        return Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error_cls(f"{what} not found", file=str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise error_cls(f"cannot read {what}: {exc}", file=str(path)) from None


def load_yaml(source: str | Path, *, text: str | None = None,
              error_cls: type[InputError] = InputError,
              max_bytes: int = MAX_BYTES) -> tuple[Any, Marks]:
    """Parse one YAML document; return (data, marks). Errors raise ``error_cls``.

    ``source`` names the file (and is read unless ``text`` is given). Files over
    ``max_bytes``, aliases expanding to more than :data:`MAX_ALIAS_VALUES` values,
    recursive aliases, nesting deeper than :data:`MAX_DEPTH` and NaN or infinite
    numbers are refused, located.
    """
    name = str(source)
    if text is None:
        text = read_text(source, error_cls, max_bytes=max_bytes)
    elif len(text) > max_bytes:
        raise error_cls(f"the file has {len(text)} characters, more than the {max_bytes} "
                        "allowed", file=name)
    marks = Marks(name)
    loader = _MarkedLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            raise error_cls("the file is empty", file=name, line=1, column=1)
        if "&" in text:  # no anchor, no alias: nothing to expand (_walk bounds the depth)
            _measure(node, name, error_cls)
        data = _walk(node, (), marks, loader, error_cls)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = exc.problem or exc.context or "invalid YAML"
        raise error_cls(f"YAML syntax error: {problem}", file=name,
                        line=mark.line + 1 if mark else None,
                        column=mark.column + 1 if mark else None) from None
    except yaml.YAMLError as exc:
        raise error_cls(f"YAML error: {exc}", file=name) from None
    except RecursionError:  # the pure-Python composer, on nesting libyaml would refuse
        raise error_cls(f"values nest more than {MAX_DEPTH} deep", file=name) from None
    finally:
        loader.dispose()
    return data, marks


def _describe(err: ErrorDetails) -> str:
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


def validation_error(exc: ValidationError, marks: Marks, cls: type[E],
                     prefix: Sequence[str | int] = ()) -> E:
    """The first pydantic error as ``cls`` located in the YAML file.

    ``prefix`` is where the validated object sits in the document. Union tags
    and other non-key location parts pydantic adds are skipped when locating.
    """
    errors = exc.errors()

    def located(err: ErrorDetails) -> list[str | int]:
        # pydantic puts discriminated-union tags and function names into loc: keep
        # the parts that name a real path in the document
        path: list[str | int] = list(prefix)
        for p in err.get("loc", ()):
            if isinstance(p, int | str) and (*path, p) in marks.values:
                path.append(p)
        return path

    def order(err: ErrorDetails) -> tuple[int, int, int]:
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
