"""Schema = loader: ``planexec schema`` accepts what the loader accepts (quantities as
strings with units, ``${...}`` expressions) and refuses what it refuses, as far as a JSON
Schema can say it. Every bundled and test plan is checked with jsonschema against it, and
every bad-plan file fails the loader, and the schema too unless it is one of the files
whose fault only the linker can see (named below, each with why)."""

from __future__ import annotations

import textwrap
from pathlib import Path
from typing import Any

import jsonschema
import pytest

from planexec.bundled import BUILTIN_PLANS
from planexec.errors import InputError
from planexec.plan import load_plan, plan_json_schema
from planexec.yamlio import load_yaml

TESTS = Path(__file__).resolve().parent / "plans"
EXPRESSIONS = "expressions (their names, types and cost) are checked by the linker"
OTHER_FILES = "it takes the plans it calls, in other files"
LINKER_ONLY = {
    **{name: EXPRESSIONS for name in (
        "bad_attribute", "forbidden_call", "huge_exponent", "huge_repetition", "let_blowup",
        "let_cycle", "let_goal_reads_world", "let_saved_later", "let_shadows_param",
        "let_unknown_name", "param_wrong_type", "undefined_arg_name", "undefined_name",
        "used_before_saved")},
    **{name: OTHER_FILES for name in ("call_bad_param", "plan_cycle", "unknown_plan",
                                      "retry_plan_level")},
    "duplicate_id": "JSON Schema cannot say that a value is unique across the steps",
    "huge_length": "a string's magnitude ('1e308 in') is past what a pattern can bound",
    "retry_nonidempotent": "whether a retry repeats a move depends on the failure and on "
                           "whether the skill resumes after it (the linker's check)",
}
"""Bad plans the schema accepts, and why only the linker can refuse them."""
NOT_YAML = {"alias_bomb", "empty_file", "infinite_default", "nan_argument", "recursive_alias",
            "yaml_syntax"}
"""Bad plans that are not a YAML document an editor could check (the loader refuses them
while reading)."""


def _yaml12(data: Any) -> Any:
    """``data`` as an editor's YAML 1.2 reads it: a bare ``on`` key is the string."""
    if isinstance(data, dict):
        return {("on" if k is True else k): _yaml12(v) for k, v in data.items()}
    if isinstance(data, list):
        return [_yaml12(v) for v in data]
    return data


@pytest.fixture(scope="module")
def validators() -> dict[str, jsonschema.Draft202012Validator]:
    out = {}
    for testing in (False, True):
        schema = plan_json_schema(testing=testing)
        jsonschema.Draft202012Validator.check_schema(schema)
        out["testing" if testing else "real"] = jsonschema.Draft202012Validator(schema)
    return out


def _errors(validator: jsonschema.Draft202012Validator, path: Path) -> list[str]:
    data, _ = load_yaml(path)
    return [e.message for e in validator.iter_errors(_yaml12(data))]


@pytest.mark.parametrize("path", sorted(BUILTIN_PLANS.glob("*.yaml")), ids=lambda p: p.stem)
def test_every_bundled_plan_is_valid_under_the_schema(path, validators):
    assert _errors(validators["real"], path) == []


@pytest.mark.parametrize("path", sorted((TESTS / "good").glob("*.yaml")), ids=lambda p: p.stem)
def test_every_good_test_plan_is_valid_under_the_schema(path, validators):
    load_plan(path, require_params=False)
    assert _errors(validators["testing"], path) == []


BAD = sorted((TESTS / "bad").glob("*.yaml"))


@pytest.mark.parametrize("path", BAD, ids=lambda p: p.stem)
def test_every_bad_plan_fails_the_loader_and_the_schema(path, validators):
    with pytest.raises(InputError):
        load_plan(path, require_params=False)
    if path.stem in NOT_YAML:
        with pytest.raises(InputError):
            load_yaml(path)
        return
    errors = _errors(validators["testing"], path)
    if path.stem in LINKER_ONLY:
        assert errors == [], f"the schema now refuses it: drop it from LINKER_ONLY ({errors})"
    else:
        assert errors, "the loader refuses it, the schema accepts it"


def test_the_tables_name_real_files():
    names = {p.stem for p in BAD}
    assert set(LINKER_ONLY) <= names and names >= NOT_YAML


VALID = [  # each is accepted by the loader, so the schema must accept it
    "{skill: MOVETO, args: {x: '1 in', y: '14 in', z: 8 in}}",  # was 'a number' (issue 13)
    "{skill: PLACE_ERROR, args: {object: A, onto: B, offset: ['0.125 in', 3 mm]}, save: e}",
    "{skill: MOVETO_TEST, args: {x: '1 in', y: '+0.5in', z: .2}}",
    "{skill: MOVETO_TEST, args: {x: '25.4 mm', y: '1e-2 m', z: '2 inches'}}",
    "{skill: MOVETO_TEST, args: {x: '${-attempt}', y: 0, z: ' ${1 + 2} '}, when: 'attempt > 0'}",
    "{skill: FAIL, on_failure: [{match: {failure: [hardware, perception]}, action: retry, "
    "backoff: 0.5 s, growth: 2, backoff_max: 4 s, max: 3}]}",
    "{skill: FAIL, on_failure: [{match: {attempt: {min: 2, max: 3}}, action: abort, "
    "message: stop here}]}",
    "{skill: MEASURE_TEST, save: m, on_failure: [{action: answer, value: {dx: 0.0, dy: 0.0, "
    "max_abs: 0.0}}]}",
]
INVALID = [  # each is refused by the loader, so the schema must refuse it
    "{skill: MOVETO_TEST, args: {x: '1 deg', y: 0, z: 0}}",
    "{skill: MOVETO_TEST, args: {x: '1 in in', y: 0, z: 0}}",
    "{skill: FAIL, on_failure: [{action: retry, backoff: -1 s}]}",
    "{skill: FAIL, on_failure: [{action: retry, growth: 2}]}",
    "{skill: FAIL, on_failure: [{action: retry, backoff: 1 s, growth: 2}]}",
    "{skill: FAIL, on_failure: [{action: abort, max: 2}]}",
    "{skill: FAIL, on_failure: [{action: escalate, value: 1}]}",
    "{skill: FAIL, on_failure: [{action: abort, message: ''}]}",
    "{skill: NOOP, save: nothing}",
]


def _plan(step: str, params: str = "") -> str:
    return f"plan: P\n{params}steps:\n  - {step}\n"


@pytest.mark.parametrize("step", VALID)
def test_what_the_loader_accepts_the_schema_accepts(step, validators, tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text(_plan(step), encoding="utf-8")
    load_plan(path)
    assert _errors(validators["testing"], path) == []


@pytest.mark.parametrize("step", INVALID)
def test_what_the_loader_refuses_the_schema_refuses(step, validators, tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text(_plan(step), encoding="utf-8")
    with pytest.raises(InputError):
        load_plan(path)
    assert _errors(validators["testing"], path)


@pytest.mark.parametrize(("params", "ok"), [
    ("{t: {type: length, default: 0.1 in}}", True),
    ("{t: {type: length, default: 3 parsecs}}", False),
    ("{t: {type: int, default: 2.5}}", False),
    ("{t: {type: bool, default: yes}}", True),
    ("{t: {type: object}}", True),
    ("{t: {type: angle, default: 1 in}}", False),
], ids=["length", "parsecs", "int", "bool", "object-no-default", "angle-in-inches"])
def test_parameter_defaults_agree(params, ok, validators, tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text(textwrap.dedent(_plan("{skill: NOOP}", f"params: {params}\n")),
                    encoding="utf-8")
    if ok:
        load_plan(path, require_params=False)
        assert _errors(validators["testing"], path) == []
    else:
        with pytest.raises(InputError):
            load_plan(path, require_params=False)
        assert _errors(validators["testing"], path)
