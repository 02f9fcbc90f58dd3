"""The one skill registry: registration by ``__init_subclass__``, checks, lookups."""

from __future__ import annotations

import pytest
from pydantic import BaseModel, ConfigDict, Field

from planexec.skills.base import NoArgs, Registry, Skill, SkillArgs, registry


def test_subclasses_register_by_name_and_abstract_bases_are_skipped():
    class _Base(Skill):  # no name: an abstract base
        idempotent = False

    class _Concrete(_Base):
        name = "CONCRETE_REGISTRY_TEST"
        testing = True

    try:
        assert registry.get("CONCRETE_REGISTRY_TEST") is _Concrete
        assert _Concrete.idempotent is False  # inherited from the base
        assert all(registry.get(n) is not _Base for n in registry.names())
    finally:
        registry.unregister("CONCRETE_REGISTRY_TEST")


def test_a_name_used_by_two_different_classes_is_refused():
    class _One(Skill):
        name = "TWICE_REGISTRY_TEST"

    try:
        with pytest.raises(TypeError, match="'TWICE_REGISTRY_TEST' is used by"):
            class _Two(Skill):
                name = "TWICE_REGISTRY_TEST"
        assert registry.get("TWICE_REGISTRY_TEST") is _One
    finally:
        registry.unregister("TWICE_REGISTRY_TEST")


class _Loose(BaseModel):
    x: int = 0


@pytest.mark.parametrize(("attrs", "message"), [
    ({"name": "lower_registry_test"}, "must be upper-case"),
    ({"name": "LOOSE_REGISTRY_TEST", "Args": _Loose}, "must forbid extra keys"),
    ({"name": "NOTAMODEL_REGISTRY_TEST", "Args": dict}, "must be a pydantic model"),
], ids=["lower-case", "extra-allowed", "not-pydantic"])
def test_badly_declared_skills_are_refused(attrs, message):
    with pytest.raises(TypeError, match=message):
        type("_Bad", (Skill,), dict(attrs))
    assert attrs["name"] not in registry


def test_unknown_skill_lists_the_known_ones():
    with pytest.raises(KeyError, match="unknown skill 'NOPE'; known skills: .*NOOP"):
        registry.get("NOPE")


def test_the_package_modules_load_on_first_lookup():
    fresh = Registry()
    assert fresh.names() == []  # nothing registers into a separate registry...
    assert "NOOP" in registry  # ...while the package's skills are in the one registry
    assert "NOOP" not in registry.names(testing=False)


def test_default_args_forbid_unknown_keys():
    assert NoArgs.model_config["extra"] == "forbid"

    class _Args(BaseModel):
        model_config = ConfigDict(extra="forbid")
        object: str

    class _WithArgs(Skill):
        name = "ARGS_REGISTRY_TEST"
        Args = _Args

    try:
        assert registry.get("ARGS_REGISTRY_TEST").Args is _Args
    finally:
        registry.unregister("ARGS_REGISTRY_TEST")


def test_a_skills_args_and_result_come_from_its_parameters_and_must_agree():
    class _Args(SkillArgs):
        object: str = Field(description="The cube.")

    class _Found(BaseModel):
        model_config = ConfigDict(extra="forbid")
        x: float

    class _Typed(Skill[_Args, _Found]):
        name = "TYPED_REGISTRY_TEST"

    try:
        assert (_Typed.Args, _Typed.Result) == (_Args, _Found)
        with pytest.raises(TypeError, match="Args is not"):
            class _Mismatched(Skill[_Args, None]):
                Args = NoArgs
    finally:
        registry.unregister("TYPED_REGISTRY_TEST")


def test_every_argument_of_every_bundled_skill_is_described_for_planexec_skills():
    bundled = [n for n in registry.names()
               if registry.get(n).__module__.startswith("planexec.skills.")]
    assert {"LOCATE_CUBE", "UNGRASP", "CALIBRATE_FOCUS", "NOOP"} <= set(bundled)
    undescribed = [f"{name}.{field}" for name in bundled
                   for field, info in registry.get(name).Args.model_fields.items()
                   if not (info.description or "").strip()]
    assert undescribed == []
