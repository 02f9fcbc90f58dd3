"""Safe expressions for conditions and ``"${expr}"`` arguments.

An expression is parsed once at load time and checked against an AST whitelist:
names, constants, attribute access (no ``_`` names), subscripts, arithmetic,
comparisons, ``and``/``or``/``not``, ``x if c else y``, tuples/lists, and calls
of ``abs``, ``max``, ``min``, ``len`` only. Names it uses must be defined in the
plan's scope (parameters, saved results, ``world``, ``attempt``): an undefined
name is a load error. Attribute names are checked against the pydantic model a
name stands for when it is known (a skill's ``Result``, the world state).
Evaluation uses simpleeval on the pre-parsed tree (no ``eval``).
"""

from __future__ import annotations

import ast
import difflib
import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import simpleeval
from pydantic import BaseModel

from planexec.errors import PlanError

FUNCTIONS: dict[str, Any] = {"abs": abs, "max": max, "min": min, "len": len}
"""The only functions an expression may call."""

_ALLOWED = (
    ast.Expression, ast.BoolOp, ast.And, ast.Or, ast.BinOp, ast.Add, ast.Sub, ast.Mult,
    ast.Div, ast.FloorDiv, ast.Mod, ast.Pow, ast.UnaryOp, ast.Not, ast.USub, ast.UAdd,
    ast.Compare, ast.Eq, ast.NotEq, ast.Lt, ast.LtE, ast.Gt, ast.GtE, ast.In, ast.NotIn,
    ast.Is, ast.IsNot, ast.Call, ast.Name, ast.Load, ast.Constant, ast.Attribute,
    ast.Subscript, ast.Tuple, ast.List, ast.IfExp,
)

Scope = Mapping[str, type[BaseModel] | None]
"""Names an expression may use -> the pydantic model each stands for (None: unchecked)."""


class ExpressionSyntaxError(ValueError):
    """An expression is malformed or uses something not allowed (column is 1-based)."""

    def __init__(self, message: str, column: int | None = None,
                 name: str | None = None) -> None:
        super().__init__(message)
        self.column = column
        self.name = name
        """The undefined name, for an undefined-name error."""


def _not_allowed(node: ast.AST) -> str:
    kinds = {ast.Lambda: "lambdas", ast.ListComp: "comprehensions",
             ast.GeneratorExp: "comprehensions", ast.DictComp: "comprehensions",
             ast.SetComp: "comprehensions", ast.NamedExpr: "assignments",
             ast.JoinedStr: "f-strings", ast.Starred: "* arguments", ast.Dict: "dict literals",
             ast.Set: "set literals", ast.Slice: "slices", ast.Await: "await"}
    return kinds.get(type(node), type(node).__name__)


def _field_model(annotation: Any, subscript: bool) -> type[BaseModel] | None:
    """The model class an annotation leads to (through Optional and, for a subscript,
    through dict/list/tuple values)."""
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if origin in (typing.Union, types.UnionType):
        found = [m for a in args if a is not type(None)
                 if (m := _field_model(a, subscript)) is not None]
        return found[0] if len(found) == 1 else None
    if subscript:
        if origin is dict and len(args) == 2:
            return _field_model(args[1], False)
        if origin in (list, tuple) and args:
            return _field_model(args[0], False)
        return None
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    return None


class _Checker:
    """Walks the tree: whitelist, defined names, known attribute names."""

    def __init__(self, scope: Scope) -> None:
        self.scope = scope
        self.names: set[str] = set()

    def fail(self, node: ast.AST, message: str) -> ExpressionSyntaxError:
        col = getattr(node, "col_offset", None)
        return ExpressionSyntaxError(message, None if col is None else col + 1)

    def check(self, node: ast.AST) -> type[BaseModel] | None:
        """Check ``node``; return the model its value is known to be (or None)."""
        if not isinstance(node, _ALLOWED):
            raise self.fail(node, f"{_not_allowed(node)} are not allowed in expressions")
        if isinstance(node, ast.Name):
            if node.id not in self.scope:
                close = difflib.get_close_matches(node.id, list(self.scope), n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                known = ", ".join(sorted(self.scope)) or "none"
                err = self.fail(node, f"undefined name {node.id!r}{hint}; defined: {known}")
                err.name = node.id
                raise err
            self.names.add(node.id)
            return self.scope[node.id]
        if isinstance(node, ast.Call):
            if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
                raise self.fail(node, "only abs, max, min and len may be called")
            if node.keywords:
                raise self.fail(node, "keyword arguments are not allowed")
            for a in node.args:
                self.check(a)
            return None
        if isinstance(node, ast.Attribute):
            if node.attr.startswith("_"):
                raise self.fail(node, f"attribute {node.attr!r} is not allowed")
            model = self.check(node.value)
            if model is None:
                return None
            fields = model.model_fields
            if node.attr not in fields:
                known = ", ".join(fields) or "none"
                raise self.fail(node, f"{model.__name__} has no attribute {node.attr!r}; "
                                f"it has: {known}")
            return _field_model(fields[node.attr].annotation, False)
        if isinstance(node, ast.Subscript):
            self.check(node.slice)
            model = self.check(node.value)
            if model is not None:
                return None
            return self._subscript_model(node.value)
        for child in ast.iter_child_nodes(node):
            self.check(child)
        return None

    def _subscript_model(self, value: ast.AST) -> type[BaseModel] | None:
        # world.objects["A"] -> ObjectState: look at the annotation of the subscripted field
        if isinstance(value, ast.Attribute):
            parent = self._static(value.value)
            if parent is not None and value.attr in parent.model_fields:
                return _field_model(parent.model_fields[value.attr].annotation, True)
        return None

    def _static(self, node: ast.AST) -> type[BaseModel] | None:
        if isinstance(node, ast.Name):
            return self.scope.get(node.id)
        if isinstance(node, ast.Attribute):
            parent = self._static(node.value)
            if parent is not None and node.attr in parent.model_fields:
                return _field_model(parent.model_fields[node.attr].annotation, False)
        if isinstance(node, ast.Subscript):
            return self._subscript_model(node.value)
        return None


_EVALUATOR = simpleeval.EvalWithCompoundTypes(functions=FUNCTIONS)


@dataclass(frozen=True, slots=True)
class Expression:
    """A checked expression, ready to evaluate against a mapping of names."""

    text: str
    tree: ast.AST
    names: frozenset[str]
    """The plan-scope names it reads."""
    where: str = ""
    """``file:line:column`` of the expression, for run-time errors."""

    def evaluate(self, names: Mapping[str, Any]) -> Any:
        """The value with ``names`` bound. A failure raises PlanError naming the expression."""
        ev = _EVALUATOR
        ev.names = names
        try:
            return ev.eval(self.text, previously_parsed=self.tree)
        except Exception as exc:  # simpleeval and Python errors alike
            msg = f"evaluating {self.text!r} failed: {type(exc).__name__}: {exc}"
            raise PlanError(f"{self.where}: {msg}" if self.where else msg) from exc
        finally:
            ev.names = {}

    def __str__(self) -> str:
        return self.text


def compile_expression(text: str, scope: Scope, where: str = "") -> Expression:
    """Parse and check ``text``; raise :class:`ExpressionSyntaxError` with a column."""
    if not isinstance(text, str) or not text.strip():
        raise ExpressionSyntaxError("an expression must be a non-empty string")
    src = text.strip()
    try:
        module = ast.parse(src, mode="eval")
    except SyntaxError as exc:
        raise ExpressionSyntaxError(f"invalid expression {src!r}: {exc.msg}",
                                    exc.offset) from None
    checker = _Checker(scope)
    checker.check(module)
    return Expression(src, module.body, frozenset(checker.names), where)


def embedded(value: Any) -> str | None:
    """The expression inside a ``"${expr}"`` string (the whole string), else None."""
    if isinstance(value, str):
        s = value.strip()
        if s.startswith("${") and s.endswith("}"):
            return s[2:-1]
    return None
