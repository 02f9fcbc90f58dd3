"""Safe expressions for conditions and ``"${expr}"`` arguments.

An expression is parsed once at load time and checked against an AST whitelist:
names, constants, attribute access (no ``_`` names), subscripts, arithmetic,
comparisons, ``and``/``or``/``not``, ``x if c else y``, tuples/lists, and calls
of ``abs``, ``max``, ``min``, ``len`` only. Names it uses must be defined in the
plan's scope (parameters, saved results, ``world``, ``attempt``, the plan's lets):
an undefined name is a load error. Attribute names are checked against the pydantic
model a name stands for when it is known (a skill's ``Result``, the world state).
Evaluation uses simpleeval on the pre-parsed tree (no ``eval``).

Cost is bounded before anything is computed: an expression is at most
:data:`MAX_LENGTH` characters and :data:`MAX_DEPTH` levels deep; ``**``, ``*`` and
``+`` refuse a result above :data:`MAX_INT_BITS` bits or :data:`MAX_ITEMS` items (and
``%`` on strings, formatting, is refused). Constant parts are folded at load, so
``4000000**4000000`` is a load error; with names it fails when evaluated.

A *let* (:class:`Let`, the plan's ``let:`` section) is a named expression. A name
that is a let is replaced by the let's expression (its own lets replaced in turn)
when the expression is compiled, and the whole is checked where it is used: the
names the let reads must be defined there, and the bounds hold for the expression
with its lets written out (at most :data:`MAX_NODES` parts), so a chain of lets that
doubles at each step is refused at load. A let is thus worked out again at each
use, with the names bound where it is used.
"""

from __future__ import annotations

import ast
import copy
import math
import operator
import types
import typing
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import simpleeval
from pydantic import BaseModel

from planexec.errors import PlanError, did_you_mean
from planexec.units import brief

FUNCTIONS: dict[str, Any] = {"abs": abs, "max": max, "min": min, "len": len}
"""The only functions an expression may call."""

_ALLOWED = (
    ast.Expression, ast.BoolOp, ast.And, ast.Or, ast.BinOp, ast.Add, ast.Sub, ast.Mult,
    ast.Div, ast.FloorDiv, ast.Mod, ast.Pow, ast.UnaryOp, ast.Not, ast.USub, ast.UAdd,
    ast.Compare, ast.Eq, ast.NotEq, ast.Lt, ast.LtE, ast.Gt, ast.GtE, ast.In, ast.NotIn,
    ast.Is, ast.IsNot, ast.Call, ast.Name, ast.Load, ast.Constant, ast.Attribute,
    ast.Subscript, ast.Tuple, ast.List, ast.IfExp,
)

MAX_LENGTH = 1_000
"""Characters in one expression (the bundled plans' longest is under 100)."""
MAX_DEPTH = 40
"""Levels of the expression's syntax tree."""
MAX_INT_BITS = 4_096
"""Bits of an integer result (about 1200 digits)."""
MAX_ITEMS = 10_000
"""Characters of a string, or items (nested ones counted) of a list or tuple, an
operator may build."""
MAX_NODES = 10_000
"""Parts (syntax-tree nodes) of an expression with its lets written out; a written
expression of :data:`MAX_LENGTH` characters has at most about 3,000."""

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


class ExpressionTooCostly(ArithmeticError):
    """An operation whose result would exceed the expression bounds (refused unrun)."""


def _items(value: Any, cap: int = MAX_ITEMS) -> int:
    """The size of a string, list or tuple with nested ones counted, stopping past
    ``cap`` (0 for anything else)."""
    if isinstance(value, str):
        return len(value)
    if not isinstance(value, list | tuple):
        return 0
    total = len(value)
    for v in value:
        if total > cap:
            break
        if isinstance(v, str | list | tuple):
            total += _items(v, cap - total)
    return total


def _int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _too_big(what: str) -> ExpressionTooCostly:
    return ExpressionTooCostly(f"{what}; expressions are limited to {MAX_INT_BITS}-bit "
                               f"integers and {MAX_ITEMS} items")


def _pow(a: Any, b: Any) -> Any:
    if _int(a) and _int(b) and b > 0 and abs(a) > 1:
        bits = b * math.log2(abs(a))
        if bits > MAX_INT_BITS:
            raise _too_big(f"{brief(a)} ** {brief(b)} would have about {bits:.3g} bits")
    return a ** b


def _mult(a: Any, b: Any) -> Any:
    if _int(a) and _int(b) and a.bit_length() + b.bit_length() > MAX_INT_BITS:
        raise _too_big(f"{brief(a)} * {brief(b)} would have more than {MAX_INT_BITS} bits")
    for seq, n in ((a, b), (b, a)):
        if (isinstance(seq, str | list | tuple) and _int(n) and n > 1
                and (n > MAX_ITEMS or _items(seq) * n > MAX_ITEMS)):
            raise _too_big(f"repeating {brief(seq)} {brief(n)} times")
    return a * b


def _add(a: Any, b: Any) -> Any:
    if (isinstance(a, str | list | tuple) and isinstance(b, str | list | tuple)
            and _items(a) + _items(b) > MAX_ITEMS):
        raise _too_big(f"joining {brief(a)} and {brief(b)}")
    return a + b


def _mod(a: Any, b: Any) -> Any:
    if isinstance(a, str):
        raise TypeError("string formatting (str % ...) is not allowed in expressions")
    return a % b


_OPERATORS: dict[type, Callable[..., Any]] = {
    **simpleeval.DEFAULT_OPERATORS, ast.Add: _add, ast.Mult: _mult, ast.Pow: _pow,
    ast.Mod: _mod, ast.Sub: operator.sub,
}
"""simpleeval's operators with ours for those that can build big values."""


_UNKNOWN = object()
_FOLDABLE_UNARY: dict[type, Callable[[Any], Any]] = {
    ast.USub: operator.neg, ast.UAdd: operator.pos, ast.Not: operator.not_}


def _fold(node: ast.AST) -> Any:
    """The value of a part that uses no names, computed with the bounded operators so
    a too costly constant fails at load; ``_UNKNOWN`` when it depends on a name or on
    something not folded here. Every part is visited (a costly ``2**10**10`` inside a
    call or comparison is found too)."""
    if isinstance(node, ast.Constant):
        return node.value
    parts = [_fold(child) for child in ast.iter_child_nodes(node)
             if isinstance(child, ast.expr)]
    if any(p is _UNKNOWN for p in parts):
        return _UNKNOWN
    try:
        if isinstance(node, ast.BinOp) and type(node.op) in _OPERATORS:
            return _OPERATORS[type(node.op)](_fold(node.left), _fold(node.right))
        if isinstance(node, ast.UnaryOp) and type(node.op) in _FOLDABLE_UNARY:
            return _FOLDABLE_UNARY[type(node.op)](_fold(node.operand))
        if isinstance(node, ast.Tuple | ast.List):
            values = [_fold(e) for e in node.elts]
            return tuple(values) if isinstance(node, ast.Tuple) else values
    except ExpressionTooCostly:
        raise
    except Exception:  # 1/0 and the like: left for run time, where it is reported
        return _UNKNOWN
    return _UNKNOWN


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


@dataclass(frozen=True, slots=True)
class Let:
    """A named expression of a plan's ``let:`` section, parsed (checked where used)."""

    name: str
    text: str
    tree: ast.AST


def _parse(src: str) -> ast.Expression:
    try:
        return ast.parse(src, mode="eval")
    except SyntaxError as exc:
        raise ExpressionSyntaxError(f"invalid expression {src!r}: {exc.msg}",
                                    exc.offset) from None
    except (RecursionError, MemoryError):
        raise ExpressionSyntaxError(f"expression nested more than {MAX_DEPTH} deep") from None


def _stripped(text: str) -> str:
    if not isinstance(text, str) or not text.strip():
        raise ExpressionSyntaxError("an expression must be a non-empty string")
    src = text.strip()
    if len(src) > MAX_LENGTH:
        raise ExpressionSyntaxError(f"an expression of {len(src)} characters; at most "
                                    f"{MAX_LENGTH} are allowed")
    return src


def parse_let(name: str, text: str) -> Let:
    """A let's expression, parsed (its names are checked where it is used)."""
    src = _stripped(text)
    return Let(name, src, _parse(src).body)


def let_cycle(lets: Mapping[str, Let]) -> list[str] | None:
    """The first chain of lets that refers back to itself (``[a, b, a]``), or None."""
    refs = {n: [m.id for m in ast.walk(let.tree) if isinstance(m, ast.Name) and m.id in lets]
            for n, let in lets.items()}
    state: dict[str, bool] = {}
    """A let's name -> True while on the path searched, False once done."""
    for root in lets:
        if root in state:
            continue
        path, todo = [root], [iter(refs[root])]
        state[root] = True
        while path:  # depth first, without recursion (a file may hold many lets)
            ref = next(todo[-1], None)
            if ref is None:
                state[path.pop()] = False
                todo.pop()
            elif state.get(ref):
                return [*path[path.index(ref):], ref]
            elif ref not in state:
                state[ref] = True
                path.append(ref)
                todo.append(iter(refs[ref]))
    return None


class _Checker:
    """Walks the tree, lets written out: whitelist, defined names, known attribute
    names, depth and size."""

    def __init__(self, scope: Scope, lets: Mapping[str, Let]) -> None:
        self.scope = scope
        self.lets = lets
        self.names: set[str] = set()
        self.used: set[str] = set()
        """The lets the expression uses (directly or through others)."""
        self._active: list[str] = []
        """The lets being written out, outermost first (a cycle check)."""
        self.nodes = 0

    def fail(self, node: ast.AST, message: str) -> ExpressionSyntaxError:
        col = getattr(node, "col_offset", None)
        return ExpressionSyntaxError(message, None if col is None else col + 1)

    def check(self, node: ast.AST, depth: int = 1) -> type[BaseModel] | None:
        """Check ``node`` (``depth`` levels down); return the model its value is known to
        be (or None)."""
        if depth > MAX_DEPTH:
            lets = " (with its lets written out)" if self.used else ""
            raise self.fail(node, f"expression nested more than {MAX_DEPTH} deep{lets}")
        self.nodes += 1
        if self.nodes > MAX_NODES:
            raise self.fail(node, f"the expression with its lets written out has more than "
                            f"{MAX_NODES} parts")
        depth += 1
        if not isinstance(node, _ALLOWED):
            raise self.fail(node, f"{_not_allowed(node)} are not allowed in expressions")
        if isinstance(node, ast.Name):
            if node.id in self.lets and node.id not in self.scope:
                return self._let(node, depth)
            if node.id not in self.scope:
                defined = [*self.scope, *self.lets]
                hint = did_you_mean(node.id, defined)
                known = ", ".join(sorted(defined)) or "none"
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
                self.check(a, depth)
            return None
        if isinstance(node, ast.Attribute):
            if node.attr.startswith("_"):
                raise self.fail(node, f"attribute {node.attr!r} is not allowed")
            model = self.check(node.value, depth)
            if model is None:
                return None
            fields = model.model_fields
            if node.attr not in fields:
                known = ", ".join(fields) or "none"
                raise self.fail(node, f"{model.__name__} has no attribute {node.attr!r}; "
                                f"it has: {known}")
            return _field_model(fields[node.attr].annotation, False)
        if isinstance(node, ast.Subscript):
            self.check(node.slice, depth)
            model = self.check(node.value, depth)
            if model is not None:
                return None
            return self._subscript_model(node.value)
        for child in ast.iter_child_nodes(node):
            self.check(child, depth)
        return None

    def _let(self, node: ast.Name, depth: int) -> type[BaseModel] | None:
        """Check the let ``node`` names where it is used, as if written out there."""
        name = node.id
        if name in self._active:
            chain = " -> ".join([*self._active[self._active.index(name):], name])
            raise self.fail(node, f"let {name!r} refers to itself ({chain})")
        self.used.add(name)
        self._active.append(name)
        try:
            return self.check(self.lets[name].tree, depth)
        except ExpressionSyntaxError as exc:
            if len(self._active) > 1:
                raise
            col = node.col_offset + 1
            raise ExpressionSyntaxError(f"in let {name!r}: {exc}", col, exc.name) from None
        finally:
            self._active.pop()

    def _subscript_model(self, value: ast.AST) -> type[BaseModel] | None:
        # world.objects["A"] -> ObjectState: look at the annotation of the subscripted field
        if isinstance(value, ast.Attribute):
            parent = self._static(value.value)
            if parent is not None and value.attr in parent.model_fields:
                return _field_model(parent.model_fields[value.attr].annotation, True)
        return None

    def _static(self, node: ast.AST) -> type[BaseModel] | None:
        if isinstance(node, ast.Name):
            if node.id in self.lets and node.id not in self.scope \
                    and node.id not in self._active:
                self._active.append(node.id)
                try:
                    return self._static(self.lets[node.id].tree)
                finally:
                    self._active.pop()
            return self.scope.get(node.id)
        if isinstance(node, ast.Attribute):
            parent = self._static(node.value)
            if parent is not None and node.attr in parent.model_fields:
                return _field_model(parent.model_fields[node.attr].annotation, False)
        if isinstance(node, ast.Subscript):
            return self._subscript_model(node.value)
        return None


_EVALUATOR = simpleeval.EvalWithCompoundTypes(operators=_OPERATORS, functions=FUNCTIONS)


@dataclass(frozen=True, slots=True)
class Expression:
    """A checked expression, ready to evaluate against a mapping of names."""

    text: str
    """As written."""
    tree: ast.AST
    """The syntax tree evaluated: lets written out."""
    names: frozenset[str]
    """The plan-scope names it reads (through its lets too)."""
    where: str = ""
    """``file:line:column`` of the expression, for run-time errors."""
    shown: str = ""
    """The expression with its lets written out, for traces and messages (the text
    itself when it uses none)."""

    def __post_init__(self) -> None:
        if not self.shown:
            object.__setattr__(self, "shown", self.text)

    def evaluate(self, names: Mapping[str, Any]) -> Any:
        """The value with ``names`` bound. A failure raises PlanError naming the expression."""
        ev = _EVALUATOR
        ev.names = names
        try:
            value = ev.eval(self.text, previously_parsed=self.tree)
        except Exception as exc:  # simpleeval and Python errors alike
            msg = f"evaluating {self.text!r} failed: {type(exc).__name__}: {exc}"
            raise PlanError(f"{self.where}: {msg}" if self.where else msg) from exc
        finally:
            ev.names = {}
        if isinstance(value, float) and not math.isfinite(value):
            msg = f"{self.text!r} evaluated to {value}, not a finite number"
            raise PlanError(f"{self.where}: {msg}" if self.where else msg)
        return value

    def __str__(self) -> str:
        return self.text


class _WriteOut(ast.NodeTransformer):
    """A copy of a tree with every let's name replaced by its expression."""

    def __init__(self, lets: Mapping[str, Let]) -> None:
        self.lets = lets

    def visit_Name(self, node: ast.Name) -> ast.AST:
        let = self.lets.get(node.id)
        return node if let is None else self.visit(copy.deepcopy(let.tree))


def compile_expression(text: str, scope: Scope, where: str = "",
                       lets: Mapping[str, Let] | None = None) -> Expression:
    """Parse and check ``text`` (with ``lets`` written out where it names them); raise
    :class:`ExpressionSyntaxError` with a column."""
    src = _stripped(text)
    module = _parse(src)
    lets = lets or {}
    checker = _Checker(scope, lets)
    checker.check(module)  # also bounds the depth, before _fold and simpleeval recurse
    tree = module.body
    shown = src
    if checker.used:
        used = {n: lets[n] for n in checker.used}
        tree = _WriteOut(used).visit(copy.deepcopy(tree))
        shown = ast.unparse(tree)
    try:
        if "*" in shown or "+" in shown:  # only **, * and + can be too costly
            _fold(tree)
    except ExpressionTooCostly as exc:
        raise ExpressionSyntaxError(f"{src!r} would be too costly to evaluate: {exc}") from None
    return Expression(src, tree, frozenset(checker.names), where, shown)


def embedded(value: Any) -> str | None:
    """The expression inside a ``"${expr}"`` string (the whole string), else None."""
    if isinstance(value, str):
        s = value.strip()
        if s.startswith("${") and s.endswith("}"):
            return s[2:-1]
    return None
