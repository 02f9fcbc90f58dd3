"""Plan files: good ones load into resolved plans, bad ones fail with a located message.

The plans use the test skills of planexec.skills.testing; the bad files under
tests/plans/bad/ each say on their first line which line the error must name and a
fragment of its message.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from planexec.errors import PlanError
from planexec.plan import (
    CallNode,
    LoopNode,
    SkillNode,
    load_plan,
    plan_json_schema,
    plan_to_mermaid,
)
from planexec.skills.testing import RELEASE_TEST, EmptyResult, ErrorResult
from planexec.units import INCH
from planexec.world import WorldModel

PLANS = Path(__file__).parent / "plans"
BAD = sorted((PLANS / "bad").glob("*.yaml"))
GOOD = PLANS / "good"


def _expectation(path: Path) -> tuple[int, str]:
    m = re.match(r"# expect line (\d+): (.*)", path.read_text().splitlines()[0])
    assert m, f"{path.name} has no '# expect line N: message' header"
    return int(m.group(1)), m.group(2).strip()


@pytest.mark.parametrize("path", BAD, ids=[p.stem for p in BAD])
def test_bad_plan_is_rejected_with_file_line_and_message(path: Path) -> None:
    line, fragment = _expectation(path)
    with pytest.raises(PlanError) as info:
        load_plan(path)
    err = info.value
    assert fragment in err.message
    assert err.line == line, str(err)
    assert err.file is not None and Path(err.file).name.endswith(".yaml")
    assert str(err).startswith(f"{err.file}:{line}")


def test_there_are_at_least_ten_distinct_bad_files() -> None:
    assert len({_expectation(p)[1] for p in BAD}) >= 10


def test_cycle_error_names_the_file_where_the_cycle_closes() -> None:
    with pytest.raises(PlanError) as info:
        load_plan(PLANS / "bad" / "plan_cycle.yaml")
    assert info.value.file is not None and info.value.file.endswith("cycle_b.yaml")


def test_column_points_at_the_offending_key() -> None:
    with pytest.raises(PlanError) as info:
        load_plan(PLANS / "bad" / "unknown_key.yaml")
    assert info.value.column == 5


def test_good_plan_resolves_skills_subplans_and_ids() -> None:
    plan = load_plan(GOOD / "grasp_like.yaml")
    assert plan.name == "GRASP_LIKE"
    assert [s.id for s in plan.steps] == ["open", "correct", "helper_1", "helper_2"]
    loop = plan.steps[1]
    assert isinstance(loop, LoopNode)
    assert [s.id for s in loop.loop.steps] == ["look", "move_incremental_test_1"]
    call, by_path = plan.steps[2], plan.steps[3]
    assert isinstance(call, CallNode) and isinstance(by_path, CallNode)
    assert call.target is by_path.target  # one file, loaded once
    assert call.target.name == "HELPER"
    assert plan.on_failure[1].recovery is call.target
    assert isinstance(plan.steps[0], SkillNode) and plan.steps[0].skill_class is RELEASE_TEST


def test_steps_and_routes_carry_their_source_line() -> None:
    plan = load_plan(GOOD / "grasp_like.yaml")
    assert plan.steps[0].source is not None and plan.steps[0].source.line == 8
    look = plan.steps[1].loop.steps[0]  # type: ignore[union-attr]
    assert look.source.line == 17
    assert plan.on_failure[0].source.line == 31
    assert str(plan.steps[0].source).endswith("grasp_like.yaml:8:5")


def test_param_defaults_are_converted_to_si() -> None:
    plan = load_plan(GOOD / "grasp_like.yaml")
    assert plan.param_values == {"cube": "A", "threshold": pytest.approx(0.1 * INCH),
                                 "tries": 3}


@pytest.mark.parametrize(("overrides", "expected"), [
    ({"threshold": "0.2 in"}, {"threshold": pytest.approx(0.2 * INCH)}),
    ({"threshold": "0.004"}, {"threshold": pytest.approx(0.004)}),
    ({"tries": "7", "cube": "B"}, {"tries": 7, "cube": "B"}),
    ({"threshold": 0.01}, {"threshold": 0.01}),
], ids=["inches", "bare-metres", "int-and-object", "typed-value"])
def test_overrides_are_parsed_by_type(overrides: dict, expected: dict) -> None:
    plan = load_plan(GOOD / "grasp_like.yaml", overrides=overrides)
    for k, v in expected.items():
        assert plan.param_values[k] == v


@pytest.mark.parametrize(("overrides", "fragment"), [
    ({"tries": "many"}, "parameter 'tries': expected an integer"),
    ({"treshold": "1 in"}, "unknown parameter 'treshold'"),
    ({"threshold": "1 lightyear"}, "unknown length unit"),
], ids=["bad-int", "unknown-name", "bad-unit"])
def test_bad_override_is_a_plan_error(overrides: dict, fragment: str) -> None:
    with pytest.raises(PlanError) as info:
        load_plan(GOOD / "grasp_like.yaml", overrides=overrides)
    assert fragment in str(info.value)
    assert info.value.file is not None and info.value.file.endswith("grasp_like.yaml")


def test_missing_required_param_names_it() -> None:
    with pytest.raises(PlanError, match="parameter 'cube' .* has no default"):
        load_plan(GOOD / "needs_param.yaml")
    assert "cube" not in load_plan(GOOD / "needs_param.yaml",
                                   require_params=False).param_values
    plan = load_plan(GOOD / "needs_param.yaml", overrides={"cube": "B", "fast": "yes"})
    assert plan.param_values["fast"] is True
    assert plan.param_values["turn"] == pytest.approx(3 * 3.141592653589793 / 180)


def test_literal_args_are_validated_once_and_expressions_at_run_time() -> None:
    plan = load_plan(GOOD / "grasp_like.yaml")
    open_step = plan.steps[0]
    assert isinstance(open_step, SkillNode)
    assert open_step.make_args() is open_step.make_args()
    assert open_step.make_args().opening == pytest.approx(2.4 * INCH)
    move = plan.steps[1].loop.steps[1]  # type: ignore[union-attr]
    args = move.make_args({"err": ErrorResult(max_abs=0.01, dx=0.003, dy=-0.001)})
    assert (args.dx, args.dy) == (pytest.approx(-0.003), pytest.approx(0.001))



def test_expression_value_of_the_wrong_type_fails_naming_the_step(tmp_path: Path) -> None:
    text = ("plan: T\nparams: {cube: {type: object}}\nsteps:\n"
            "  - {id: mv, skill: MOVE_INCREMENTAL_TEST, args: {dx: '${cube}'}}\n")
    step = load_plan(tmp_path / "t.yaml", text=text, overrides={"cube": "A"}).steps[0]
    assert isinstance(step, SkillNode)
    with pytest.raises(PlanError,
                       match="t.yaml:4:5: step 'mv': argument dx of MOVE_INCREMENTAL_TEST"):
        step.make_args({"cube": "A"})


def test_loop_condition_reads_saved_results_params_and_world() -> None:
    plan = load_plan(GOOD / "needs_param.yaml", overrides={"cube": "A"})
    cond = plan.steps[1].loop.condition  # type: ignore[union-attr]
    wm = WorldModel.from_objects([{"name": "A", "size": 0.03}])
    names = {**plan.param_values, "world": wm.facts(), "attempt": 1,
             "seen": EmptyResult(empty=False)}
    assert cond.evaluate(names) is False
    with wm.transaction("t", "before"):
        wm.set_held("A")
    assert cond.evaluate(names) is True
    assert cond.names == {"seen", "world", "cube", "attempt"}


def test_plan_text_can_be_given_without_a_file(tmp_path: Path) -> None:
    text = "plan: INLINE\nsteps:\n  - skill: RELEASE_TEST\n    args: {opening: 3}\n"
    plan = load_plan(tmp_path / "inline.yaml", text=text)
    assert plan.steps[0].make_args().opening == 3.0  # type: ignore[union-attr]


def test_plan_found_in_library_dir(tmp_path: Path) -> None:
    lib = tmp_path / "lib"
    lib.mkdir()
    (lib / "tool.yaml").write_text("plan: TOOL\nsteps: [{skill: NOOP}]\n")
    top = tmp_path / "top.yaml"
    top.write_text("plan: TOP\nsteps: [{plan: tool}]\n")
    with pytest.raises(PlanError, match="unknown plan 'tool'"):
        load_plan(top)
    assert load_plan(top, library_dirs=[lib]).steps[0].target.name == "TOOL"


def test_mermaid_shows_steps_loops_calls_and_routes() -> None:
    text = plan_to_mermaid(load_plan(GOOD / "grasp_like.yaml"))
    assert text.startswith("flowchart TD")
    assert '"open: RELEASE_TEST / guards II"' in text
    assert "until abs(err.dx) #lt; threshold and abs(err.dy) #lt; threshold" in text
    assert '[["helper_1: plan helper"]]' in text
    assert ('-. "hardware.arm_stopped, skill RELEASE_TEST, stack GRASP_LIKE/*, '
            'attempt #gt;= 2" .->') in text
    assert "recover: helper, then resume" in text
    assert text.count("subgraph") == text.count("\n  end")


def test_schema_is_json_and_describes_plan_files() -> None:
    schema = plan_json_schema(testing=True)
    json.dumps(schema)
    assert schema["$schema"].startswith("https://json-schema.org/")
    step = schema["$defs"]["SkillStep"]
    assert "RELEASE_TEST" in step["properties"]["skill"]["enum"]
    assert "hardware.arm_stopped" in json.dumps(schema["$defs"]["RouteMatch"])


def _yaml(path: Path) -> object:
    import yaml

    return yaml.safe_load(path.read_text())


@pytest.mark.parametrize("name", ["grasp_like", "helper", "needs_param"])
def test_schema_accepts_the_good_plans(name: str) -> None:
    jsonschema = pytest.importorskip("jsonschema")
    jsonschema.validate(_yaml(GOOD / f"{name}.yaml"), plan_json_schema(testing=True))


@pytest.mark.parametrize("name", ["unknown_key", "wrong_arg_type", "unknown_skill",
                                  "loop_without_max"])
def test_schema_rejects_bad_plans_an_editor_can_see(name: str) -> None:
    jsonschema = pytest.importorskip("jsonschema")
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(_yaml(PLANS / "bad" / f"{name}.yaml"),
                            plan_json_schema(testing=True))


LOOP_OPEN_MOVE = ("  - loop: {until: 'attempt > 1', max: 2, steps: "
                  "[{skill: RELEASE_TEST, args: {opening: 1 in}}, "
                  "{skill: MOVE_INCREMENTAL_TEST}]}\n")
RETRY_CASES = {
    "guard-on-incremental-move": (
        "steps:\n  - skill: MOVE_INCREMENTAL_TEST\n"
        "    on_failure: [{match: {failure: guard}, action: retry}]\n", None),
    "skill-outside-loops": (
        "steps:\n  - {skill: RELEASE_TEST, args: {opening: 1 in}}\n"
        "  - {skill: MOVE_INCREMENTAL_TEST}\n"
        "on_failure: [{match: {skill: RELEASE_TEST}, action: retry}]\n", None),
    "skill-inside-a-loop-with-a-move": (
        f"steps:\n{LOOP_OPEN_MOVE}"
        "on_failure: [{match: {skill: RELEASE_TEST}, action: retry}]\n",
        "could repeat MOVE_INCREMENTAL_TEST (inside step 'loop_1'"),
    "guard-escalated-to-a-loop": (
        f"steps:\n{LOOP_OPEN_MOVE}on_failure: [{{match: {{failure: guard}}, action: retry}}]\n",
        "could repeat MOVE_INCREMENTAL_TEST (inside step 'loop_1'"),
}


@pytest.mark.parametrize("case", RETRY_CASES)
def test_retry_is_refused_only_where_it_could_repeat_a_move(tmp_path: Path, case: str) -> None:
    body, fragment = RETRY_CASES[case]
    text = f"plan: R\n{body}"
    if fragment is None:
        load_plan(tmp_path / "r.yaml", text=text)
    else:
        with pytest.raises(PlanError, match=re.escape(fragment)):
            load_plan(tmp_path / "r.yaml", text=text)
