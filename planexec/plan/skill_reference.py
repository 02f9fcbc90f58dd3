"""The skill reference, from the registry (a view of the skills, as the schema is of
plans): ``planexec skills SKILL`` (one skill in full) and docs/skills.md (``planexec
skills --markdown``, checked by a test to be current).

Everything shown comes from the skill classes themselves: the doc, the thesis sections
it cites, each argument's type, unit, default and ``Field(description=...)``, the
guards, idempotence, what a retry resumes after, the failure codes, the Result, and the
world-model items (WM1-WM14, thesis 5.1.6) its phases read and write, found in the
skill's own methods.
"""

from __future__ import annotations

import ast
import inspect
import re
import textwrap
import typing
from dataclasses import dataclass
from typing import Any

from pydantic import BaseModel
from pydantic_core import PydanticUndefined

from planexec.plan.schema import dimension_of
from planexec.units import INCH

UNITS = {"length": "m; '1.5 in', '30 mm' also", "angle": "rad; '5 deg' also",
         "time": "s; '0.5 s', '2 min' also", "force": "N; '4 N' also",
         "mass": "kg; '1 lb' also"}
"""How each quantity is written in a plan (SI as a number, or a string with a unit)."""

WRITES = {
    "set_held": "WM1 (the object in the hand)", "clear_held": "WM1 (the object in the hand)",
    "set_firmly_held": "WM12 (firmly held)", "set_in_hand": "WM4 (its pose in the hand)",
    "set_ctc": "WM6/WM7 (c.t.c. and whether fresh)",
    "mark_ctc_stale": "WM7 (c.t.c. stale)", "mark_ctc_unknown": "WM7 (c.t.c. unknown)",
    "set_htc": "WM8 (h.t.c.)", "forget_htc": "WM8 (h.t.c.)",
    "set_supported": "WM9 (what it supports)", "set_support": "WM10 (its support)",
    "set_stable": "WM11 (stable)", "set_visibility": "WM13 (visibility)",
    "set_normals": "WM14 (face normals)",
    "set_square_correction": "WM2/WM3 (image corrections of a table square)",
    "add_object": "the objects (adds one)", "remove_object": "the objects (removes one)",
}
"""World-model operations (planexec.world.WorldModel) -> the thesis' items they change."""
READS = {"object": "an object's record (WM5-WM14)", "has_object": "which objects exist",
         "square": "WM2/WM3 (image corrections of a table square)",
         "held": "WM1 (the object in the hand)", "facts": "the facts plans read"}
"""World-model reads -> what they look at."""

_SECTION = re.compile(r"(?<![\w.])(?:[1-7]\.\d+(?:\.\d+)?(?: [a-h](?![\w]))?|[A-C]\.\d+)"
                      r"(?![\w.]\d)|\b[Aa]ppendix [A-C]\b")


@dataclass(frozen=True)
class Argument:
    """One argument as the reference shows it."""

    name: str
    type: str
    unit: str | None
    default: str | None
    """None when required."""
    description: str


def _type_name(annotation: Any) -> str:
    if typing.get_origin(annotation) is typing.Literal:
        return " | ".join(repr(a) for a in typing.get_args(annotation))
    text = getattr(annotation, "__name__", None) or str(annotation)
    text = re.sub(r"typing\.|Annotated\[(\w+), [^\]]*\]", lambda m: m.group(1) or "", text)
    return text.replace("NoneType", "None").replace("Optional[", "optional[")


def _default_text(value: Any, dimension: str | None) -> str:
    if value is None:
        return "none"
    if dimension == "length" and isinstance(value, int | float):
        return f"{value / INCH:g} in ({value * 1e3:g} mm)"
    if dimension == "angle" and isinstance(value, int | float):
        return f"{value * 180 / 3.141592653589793:g} deg"
    if dimension is not None and isinstance(value, tuple | list) and all(
            isinstance(v, int | float) for v in value) and dimension == "length":
        return "(" + ", ".join(f"{v / INCH:g}" for v in value) + ") in"
    symbol = {"force": "N", "time": "s", "mass": "kg"}.get(dimension or "")
    if symbol and isinstance(value, int | float):
        return f"{value:g} {symbol}"
    if isinstance(value, BaseModel):
        return repr(value.model_dump())
    return repr(value)


def arguments(args_model: type[BaseModel]) -> list[Argument]:
    """Each argument of a skill's Args: type, unit, default, description."""
    out = []
    for name, field in args_model.model_fields.items():
        dim = dimension_of(field)
        required = field.is_required()
        default = None
        if not required:
            value = field.default
            if value is PydanticUndefined and field.default_factory is not None:
                value = field.default_factory()  # type: ignore[call-arg]
            default = _default_text(value, dim)
        kind = dim or _type_name(field.annotation)
        if dim and "tuple" in str(field.annotation):
            kind = f"tuple of {dim}s"
        desc = " ".join((field.description or "(no description)").split())
        out.append(Argument(name, kind, UNITS.get(dim or ""), default, desc))
    return out


def thesis_sections(doc: str) -> list[str]:
    """The thesis sections a doc cites (``5.2 f``, ``5.1.6``, ``A.1``), in order."""
    seen: list[str] = []
    for m in _SECTION.finditer(" ".join(doc.split())):
        if m.group(0) not in seen:
            seen.append(m.group(0))
    return seen


def _methods(cls: type) -> list[Any]:
    """The functions of the skill class and its parents below Skill."""
    from planexec.skills.base import Skill

    out: list[Any] = []
    for klass in cls.__mro__:
        if klass in (Skill, object) or not issubclass(klass, Skill):
            continue
        out.extend(v for v in vars(klass).values() if inspect.isfunction(v))
    return out


def world_access(cls: type) -> tuple[list[str], list[str]]:
    """(reads, writes) of the world model in the skill's own methods, as WM items."""
    reads: list[str] = []
    writes: list[str] = []
    for fn in _methods(cls):
        try:
            tree = ast.parse(textwrap.dedent(inspect.getsource(fn)))
        except (OSError, TypeError, SyntaxError):  # pragma: no cover - no source
            continue
        for node in ast.walk(tree):
            if not isinstance(node, ast.Attribute):
                continue
            receiver = ast.unparse(node.value)
            if "world" not in receiver:
                continue
            table, found = (WRITES, writes) if node.attr in WRITES else (READS, reads)
            item = table.get(node.attr)
            if item is not None and item not in found:
                found.append(item)
    return sorted(reads), sorted(writes)


def _first_line(cls: type) -> str:
    return " ".join((cls.__doc__ or "").split("\n\n")[0].split())


def skill_facts(cls: type) -> dict[str, Any]:
    """Everything the reference shows of one skill, as JSON-able data."""
    reads, writes = world_access(cls)
    doc = inspect.cleandoc(cls.__doc__ or "")
    return {
        "name": cls.name,  # type: ignore[attr-defined]
        "module": cls.__module__,
        "doc": doc,
        "thesis": thesis_sections(doc),
        "args": [a.__dict__ for a in arguments(cls.Args)],  # type: ignore[attr-defined]
        "result": (None if cls.Result is None  # type: ignore[attr-defined]
                   else {"name": cls.Result.__name__,  # type: ignore[attr-defined]
                         "fields": list(cls.Result.model_fields)}),  # type: ignore[attr-defined]
        "guards": list(cls.guards),  # type: ignore[attr-defined]
        "idempotent": bool(cls.idempotent),  # type: ignore[attr-defined]
        "resumes_after": [f.code for f in cls.resumes_after],  # type: ignore[attr-defined]
        "failure_codes": [{"code": f.code, "means": _first_line(f)}
                          for f in cls.failure_codes],  # type: ignore[attr-defined]
        "world_reads": reads,
        "world_writes": writes,
        "testing": bool(cls.testing),  # type: ignore[attr-defined]
    }


def _wrap(text: str, indent: str, width: int = 92) -> list[str]:
    return textwrap.wrap(text, width, initial_indent=indent, subsequent_indent=indent) or [
        indent.rstrip()]


def render_text(facts: dict[str, Any]) -> str:
    """One skill in full, for the terminal (``planexec skills SKILL``)."""
    lines = [f"{facts['name']}  ({facts['module']})"]
    for para in facts["doc"].split("\n\n"):
        lines += _wrap(" ".join(para.split()), "  ")
    lines.append("")
    lines.append(f"thesis: {', '.join(facts['thesis']) or '-'}")
    lines.append("arguments:" if facts["args"] else "arguments: none")
    for a in facts["args"]:
        unit = f" ({a['unit']})" if a["unit"] else ""
        need = "required" if a["default"] is None else f"default {a['default']}"
        lines.append(f"  {a['name']}: {a['type']}{unit}, {need}")
        lines += _wrap(a["description"], "      ")
    result = facts["result"]
    lines.append(f"result: {result['name']} ({', '.join(result['fields'])}); save: NAME "
                 "binds it" if result else "result: none (nothing to save)")
    lines.append(f"guards: {', '.join(facts['guards']) or 'none'} (rules of 5.1.6, checked "
                 "before the command)")
    resumes = (f"; a retry after {', '.join(facts['resumes_after'])} resumes it"
               if facts["resumes_after"] else "")
    lines.append(f"idempotent: {'yes' if facts['idempotent'] else 'no'}{resumes}")
    lines.append("failure codes:" if facts["failure_codes"] else "failure codes: none")
    for f in facts["failure_codes"]:
        lines += _wrap(f"{f['code']}: {f['means']}", "  ")
    lines.append(f"world model reads: {'; '.join(facts['world_reads']) or 'nothing'}")
    lines.append(f"world model writes: {'; '.join(facts['world_writes']) or 'nothing'}")
    return "\n".join(lines) + "\n"


def _md_cell(text: str) -> str:
    return text.replace("|", "\\|")


def render_markdown(all_facts: list[dict[str, Any]]) -> str:
    """docs/skills.md: every skill (the test doubles last), generated from the registry."""
    real = [f for f in all_facts if not f["testing"]]
    doubles = [f for f in all_facts if f["testing"]]
    out = ["# Skills", "",
           "Generated from the skill registry by `planexec skills --markdown > docs/skills.md`"
           " (a test checks it is current); `planexec skills NAME` prints one in the terminal."
           " Quantities are SI numbers or strings with a unit (`\"1.5 in\"`); an argument"
           " given as `\"${expr}\"` is evaluated when the step runs (docs/plans.md).", ""]
    out += [", ".join(f"[{f['name']}](#{f['name'].lower()})" for f in real), ""]
    for facts in [*real, *doubles]:
        if facts is (doubles[0] if doubles else None):
            out += ["## Test doubles", "",
                    "Skills for tests and `--hardware none` (`planexec skills --all`).", ""]
        out += [f"### {facts['name']}", "", " ".join(facts["doc"].split("\n\n")[0].split()),
                ""]
        for para in facts["doc"].split("\n\n")[1:]:
            out += [" ".join(para.split()), ""]
        out.append(f"- thesis: {', '.join(facts['thesis']) or '-'}")
        out.append(f"- guards: {', '.join(facts['guards']) or 'none'}; idempotent: "
                   f"{'yes' if facts['idempotent'] else 'no'}"
                   + (f" (a retry after {', '.join(facts['resumes_after'])} resumes it)"
                      if facts["resumes_after"] else ""))
        result = facts["result"]
        out.append(f"- result: {result['name']} ({', '.join(result['fields'])})" if result
                   else "- result: none")
        codes = ", ".join(f"`{f['code']}`" for f in facts["failure_codes"]) or "none"
        out.append(f"- failure codes: {codes}")
        out.append(f"- world model reads: {'; '.join(facts['world_reads']) or 'nothing'}")
        out.append(f"- world model writes: {'; '.join(facts['world_writes']) or 'nothing'}")
        out.append("")
        if facts["args"]:
            out += ["| argument | type | default | description |", "|---|---|---|---|"]
            for a in facts["args"]:
                unit = f" ({a['unit']})" if a["unit"] else ""
                out.append(f"| `{a['name']}` | {_md_cell(a['type'] + unit)} | "
                           f"{_md_cell(a['default'] or 'required')} | "
                           f"{_md_cell(a['description'])} |")
            out.append("")
    return "\n".join(out).rstrip() + "\n"


def all_skill_facts(include_testing: bool = True, *, own: bool = False) -> list[dict[str, Any]]:
    """The facts of every registered skill, by name; ``own``: only planexec's own (not
    those a ``--skills`` module or a test registered), as docs/skills.md documents."""
    from planexec.skills.base import registry

    classes = [registry.get(n) for n in registry.names(testing=include_testing)]
    return [skill_facts(c) for c in classes
            if not own or c.__module__.startswith("planexec.skills.")]


__all__ = ["Argument", "all_skill_facts", "arguments", "render_markdown", "render_text",
           "skill_facts", "thesis_sections", "world_access"]
