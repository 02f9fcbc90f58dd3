"""JSON Schema of plan files, for editors (``planexec schema``).

The pydantic schema of :class:`~planexec.plan.models.Plan`, sharpened with what
the linker knows: the registered skill names, each skill's own argument schema
(an ``if skill == X then args`` clause), the failure codes routes can match (one, or
a list), the names a ``let:`` may have, quantities written as strings (``"0.1 in"``)
and ``"${expr}"`` arguments.
"""

from __future__ import annotations

import copy
from typing import Any, get_args

from pydantic import BaseModel

from planexec import units
from planexec.plan.link import failure_codes
from planexec.plan.models import Plan
from planexec.units import DIMENSIONS

SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"

EXPRESSION = {"type": "string", "pattern": r"^\s*\$\{.*\}\s*$",
              "description": "an expression evaluated at run time"}

_QUANTITY_TYPES = {
    "length": units.Length, "angle": units.Angle, "time": units.Duration,
    "force": units.Force, "mass": units.Mass,
}


EXAMPLES = {"length": "0.1 in", "angle": "3 deg", "time": "0.5 s", "force": "2 N",
            "mass": "1 lb"}

_NUMBER = r"(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?"


def quantity_schema(dimension: str, sign: str = "any") -> dict[str, Any]:
    """A number (SI) or a string with a unit of ``dimension`` (as
    :func:`planexec.units.parse_quantity` reads them); ``sign`` ``"positive"`` (over 0)
    or ``"non-negative"`` narrows both, as the models' bounds do."""
    unit_alt = "|".join(sorted(DIMENSIONS[dimension], key=len, reverse=True))
    tail = rf"\s*({unit_alt})?\s*$"
    number: dict[str, Any] = {"type": "number"}
    if sign == "any":
        pattern = rf"^\s*[-+]?{_NUMBER}{tail}"
    else:
        pattern = rf"^\s*\+?{_NUMBER}{tail}"
        if sign == "positive":  # no zero: 0, 0.0, .0, 0e5 with any unit
            pattern = rf"^(?!\s*\+?(0+\.?0*|\.0+)([eE][-+]?\d+)?{tail})" + pattern[1:]
            number["exclusiveMinimum"] = 0
        else:
            number["minimum"] = 0
    return {"anyOf": [number, {"type": "string", "pattern": pattern}],
            "description": f"a {dimension}: a number in SI units or a string such as "
                           f"'{EXAMPLES[dimension]}'"}


def dimension_of(field: Any) -> str | None:
    """The quantity a field holds: from its own metadata (``x: Length``) or a member of
    its union (``x: Length | None``, a tuple of lengths)."""
    meta = list(getattr(field, "metadata", ()))
    todo = [getattr(field, "annotation", None)]
    while todo:  # the Annotated members of unions and tuples
        ann = todo.pop()
        meta.extend(getattr(ann, "__metadata__", ()))
        todo.extend(a for a in get_args(ann) if a is not Ellipsis)
    for dim, typ in _QUANTITY_TYPES.items():
        marker = get_args(typ)[1]  # Annotated[float, marker]
        if any(m is marker for m in meta):
            return dim
    return None


def _with_units(schema: Any, dim: str) -> Any:
    """``schema`` with each plain number in it (the value, a union member, a tuple's
    items) also a string with a unit of ``dim``."""
    if isinstance(schema, list):
        return [_with_units(s, dim) for s in schema]
    if not isinstance(schema, dict):
        return schema
    if schema.get("type") == "number":
        return quantity_schema(dim)
    return {k: _with_units(v, dim) if k in ("anyOf", "oneOf", "items", "prefixItems")
            else v for k, v in schema.items()}


def args_schema(model: type[BaseModel]) -> dict[str, Any]:
    """Schema of a skill's Args where every value may also be an expression."""
    schema = model.model_json_schema()
    props = schema.get("properties", {})
    for name, field in model.model_fields.items():
        if name not in props:
            continue
        dim = dimension_of(field)
        base = _with_units(props[name], dim) if dim else props[name]
        desc = field.description or props[name].get("description")
        props[name] = {"anyOf": [base, EXPRESSION]}
        if desc:
            props[name]["description"] = desc
    return schema


def _when(key: str, value: Any, then: dict[str, Any], *, negate: bool = False
          ) -> dict[str, Any]:
    test: dict[str, Any] = {"const": value}
    return {"if": {"properties": {key: {"not": test} if negate else test},
                   "required": [key]}, "then": then}


def _route_clauses() -> list[dict[str, Any]]:
    """What Route's validators say, as schema: a recover route names its plan; each key
    only with the actions it applies to; a growing backoff starts and is bounded."""
    applies = {"plan": ("recover",), "then": ("recover",), "args": ("recover",),
               "value": ("answer",), "backoff": ("retry", "recover"),
               "growth": ("retry", "recover"), "backoff_max": ("retry", "recover"),
               "max": ("retry", "recover")}
    out = [_when("action", "recover", {"required": ["plan"]})]
    for key, actions in applies.items():
        out.append({"if": {"properties": {"action": {"not": {"enum": list(actions)}}},
                           "required": ["action"]},
                    "then": {"not": {"required": [key]}}})
    out.append({"dependentRequired": {"growth": ["backoff"], "backoff_max": ["backoff"]}})
    out.append({"if": {"properties": {"growth": {"exclusiveMinimum": 1}},
                       "required": ["growth"]}, "then": {"required": ["backoff_max"]}})
    return out


_DEFAULTS = {"length": quantity_schema("length"), "angle": quantity_schema("angle"),
             "number": {"type": "number"}, "int": {"type": "integer"},
             "bool": {"type": "boolean"}, "string": {"type": "string", "minLength": 1},
             "object": {"type": "string", "minLength": 1}}


def _param_clauses() -> list[dict[str, Any]]:
    """A parameter's default is a value of its type (or null: the caller gives it)."""
    return [_when("type", kind, {"properties": {"default": {"anyOf": [s, {"type": "null"}]}}})
            for kind, s in _DEFAULTS.items()]


def _result_clause(cls: Any, defs: dict[str, Any]) -> dict[str, Any]:
    """A skill without a Result has nothing to ``save``; an ``answer`` route of the step
    (not narrowed to another skill) gives a valid Result."""
    if cls.Result is None:
        return {"not": {"required": ["save"]}}
    result = copy.deepcopy(cls.Result.model_json_schema())
    for k, v in result.pop("$defs", {}).items():
        defs.setdefault(k, v)
    answer = {"if": {"properties": {"action": {"const": "answer"},
                                    "value": {"type": "object"},
                                    "match": {"not": {"required": ["skill"]}}},
                     "required": ["action", "value"]},
              "then": {"properties": {"value": result}}}
    return {"properties": {"on_failure": {"items": answer}}}


def _skill_clauses(registry: Any, testing: bool
                   ) -> tuple[list[str], list[dict[str, Any]], dict[str, Any]]:
    names = registry.names(testing=testing)
    clauses: list[dict[str, Any]] = []
    defs: dict[str, Any] = {}
    for name in names:
        cls = registry.get(name)
        s = args_schema(cls.Args)
        for k, v in s.pop("$defs", {}).items():
            defs.setdefault(k, v)
        doc = (cls.__doc__ or "").strip().splitlines()
        clauses.append({
            "if": {"properties": {"skill": {"const": name}}, "required": ["skill"]},
            "then": {"properties": {"args": s}, "allOf": [_result_clause(cls, defs)],
                     **({"description": doc[0]} if doc else {})},
        })
    return names, clauses, defs


def plan_json_schema(registry: Any = None, *, testing: bool = False) -> dict[str, Any]:
    """The JSON Schema (2020-12) of plan files; ``testing`` adds the test-double skills."""
    if registry is None:
        from planexec.skills.base import registry as default_registry

        registry = default_registry
    schema = copy.deepcopy(Plan.model_json_schema())
    defs = schema["$defs"]
    names, clauses, extra = _skill_clauses(registry, testing)
    for k, v in extra.items():
        defs.setdefault(k, v)
    skill_step = defs["SkillStep"]
    skill_step["properties"]["skill"] = {
        "type": "string", "description": "the skill to call (`planexec skills` lists them)",
        **({"enum": names} if names else {}),
    }
    if clauses:
        skill_step["allOf"] = clauses
    codes = {"enum": sorted(c for c in failure_codes() if c != "budget")}  # never routed
    defs["RouteMatch"]["properties"]["failure"] = {
        "anyOf": [codes, {"type": "array", "items": codes, "minItems": 1, "uniqueItems": True},
                  {"type": "null"}],
        "description": "a failure code, or a list of them (the route once per code); a "
                       "parent code matches its children",
    }
    schema["properties"]["let"].update(
        propertyNames={"pattern": r"^[A-Za-z_][A-Za-z0-9_]*$"},
        additionalProperties={"type": "string", "description": "an expression"})
    for model, key, sign in (("Route", "backoff", "non-negative"),
                             ("Route", "backoff_max", "positive"),
                             ("Limits", "max_sim_time", "positive"),
                             ("Limits", "max_wall_time", "positive")):
        desc = defs[model]["properties"][key].get("description")
        defs[model]["properties"][key] = {
            "anyOf": [quantity_schema("time", sign), {"type": "null"}],
            **({"description": desc} if desc else {})}
    defs["Route"]["allOf"] = _route_clauses()
    defs["ParamSpec"]["allOf"] = _param_clauses()
    schema["$schema"] = SCHEMA_DIALECT
    schema["title"] = "planexec plan file"
    return schema
