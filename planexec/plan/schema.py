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


def quantity_schema(dimension: str) -> dict[str, Any]:
    """A number (SI) or a string with a unit of ``dimension``."""
    unit_alt = "|".join(sorted(DIMENSIONS[dimension], key=len, reverse=True))
    return {"anyOf": [
        {"type": "number"},
        {"type": "string",
         "pattern": rf"^\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*({unit_alt})?\s*$"},
    ], "description": f"a {dimension}: a number in SI units or a string such as '0.1 in'"}


def _dimension_of(field: Any) -> str | None:
    meta = list(getattr(field, "metadata", ()))
    for dim, typ in _QUANTITY_TYPES.items():
        marker = get_args(typ)[1]  # Annotated[float, marker]
        if any(m is marker for m in meta):
            return dim
    return None


def args_schema(model: type[BaseModel]) -> dict[str, Any]:
    """Schema of a skill's Args where every value may also be an expression."""
    schema = model.model_json_schema()
    props = schema.get("properties", {})
    for name, field in model.model_fields.items():
        if name not in props:
            continue
        dim = _dimension_of(field)
        base = quantity_schema(dim) if dim else props[name]
        desc = field.description or props[name].get("description")
        props[name] = {"anyOf": [base, EXPRESSION]}
        if desc:
            props[name]["description"] = desc
    return schema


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
            "then": {"properties": {"args": s},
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
    codes = {"enum": sorted(failure_codes())}
    defs["RouteMatch"]["properties"]["failure"] = {
        "anyOf": [codes, {"type": "array", "items": codes, "minItems": 1, "uniqueItems": True},
                  {"type": "null"}],
        "description": "a failure code, or a list of them (the route once per code); a "
                       "parent code matches its children",
    }
    schema["properties"]["let"].update(
        propertyNames={"pattern": r"^[A-Za-z_][A-Za-z0-9_]*$"},
        additionalProperties={"type": "string", "description": "an expression"})
    for model, key in (("Route", "backoff"), ("Route", "backoff_max"),
                       ("Limits", "max_sim_time"), ("Limits", "max_wall_time")):
        desc = defs[model]["properties"][key].get("description")
        defs[model]["properties"][key] = {
            "anyOf": [quantity_schema("time"), {"type": "null"}],
            **({"description": desc} if desc else {})}
    schema["$schema"] = SCHEMA_DIALECT
    schema["title"] = "planexec plan file"
    return schema
