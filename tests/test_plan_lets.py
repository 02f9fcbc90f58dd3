"""`let:` (named expressions) and `failure:` lists: each is short for what it stands
for, so a plan written with them runs exactly as the same plan written out."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest
import yaml
from exec_support import kinds, load, run

from planexec.bundled import BUILTIN_PLANS
from planexec.plan import load_plan, plan_json_schema, plan_to_mermaid

WITH_LETS = """
plan: FEEDBACK
params:
  threshold: {type: length, default: "0.1 in"}
  margin:    {type: length, default: "0.02 in"}
let:
  aim: "threshold - margin / 2"
  far: "err.max_abs >= aim"
goal: {kind: placed, object: A, at: ["${aim}", 0], tolerance: "${aim}"}
steps:
  - id: feedback
    loop:
      until: "not far"
      max: 6
      steps:
        - {id: measure, skill: MEASURE_TEST, args: {start: "0.5 in", factor: 0.3}, save: err}
        - {id: correct, skill: MOVE_INCREMENTAL_TEST, args: {dx: "${aim / 10}"}, when: far}
  - id: check
    skill: FAIL
    args: {code: perception.not_found}
    on_failure:
      - match: {failure: perception.not_found}
        action: recover
        plan: helper
        args: {width: "${aim * 2}"}
        then: resume
"""
WRITTEN_OUT = (WITH_LETS.replace('  aim: "threshold - margin / 2"\n', "")
               .replace('  far: "err.max_abs >= aim"\n', "").replace("let:\n", "")
               .replace('"not far"', '"not err.max_abs >= threshold - margin / 2"')
               .replace("when: far", 'when: "err.max_abs >= threshold - margin / 2"')
               .replace("aim", "(threshold - margin / 2)"))
HELPER = """
plan: HELPER
params:
  width: {type: length}
steps:
  - {skill: RELEASE_TEST, args: {opening: "${width}"}}
"""
WHERE = re.compile(r"\.yaml:\d+:\d+")


def _runs(tmp_path: Path, text: str) -> tuple[Any, list[dict[str, Any]]]:
    folder = tmp_path / str(len(list(tmp_path.iterdir())))
    folder.mkdir()
    plan = load(folder, text, helper=HELPER)
    report, records, _ = run(plan)
    text = WHERE.sub(".yaml", json.dumps(records, default=str).replace(str(folder), ""))
    return (plan, report), json.loads(text)


def test_a_plan_with_lets_runs_as_the_plan_written_out(tmp_path: Path) -> None:
    (plan, report), records = _runs(tmp_path, WITH_LETS)
    (plain, plain_report), plain_records = _runs(tmp_path, WRITTEN_OUT)
    assert report.ok and plain_report.ok
    # `far` reads the error saved in the loop: worked out again at each use
    skipped = [r["step"] for r in kinds(records, "step_skipped")]
    assert skipped == ["FEEDBACK/feedback/correct"]
    assert len([r for r in kinds(records, "step_start") if r["step"].endswith("correct")]) == 2
    # the trace shows a condition with its lets written out: the same records
    assert records == plain_records
    assert kinds(records, "loop")[0]["until"] == "not err.max_abs >= threshold - margin / 2"
    assert plan.goal.resolve(plan.param_values) == plain.goal.resolve(plain.param_values)


def test_the_graph_shows_the_lets_the_conditions_use(tmp_path: Path) -> None:
    text = plan_to_mermaid(load(tmp_path, WITH_LETS, helper=HELPER))
    assert '>"let aim = threshold - margin / 2; far = err.max_abs #gt;= aim"]' in text
    assert 'until not far"' in text


LIST_ROUTE = "      - match: {failure: [perception.not_found, perception.focus]}\n"
TWO_ROUTES = ("      - match: {failure: perception.not_found}\n"
              "        action: retry\n        max: 1\n"
              "      - match: {failure: perception.focus}\n")
ONE_EACH = f"""
plan: LOOK
steps:
  - id: look
    loop:
      until: "attempt > 0"
      max: 1
      steps:
        - {{id: find, skill: FAIL, args: {{code: perception.not_found, times: 1}}}}
        - {{id: focus, skill: FAIL, args: {{code: perception.focus, times: 1}}}}
    on_failure:
{LIST_ROUTE}        action: retry
        max: 1
"""


def test_a_failure_list_is_the_route_once_per_code_each_with_its_max(tmp_path: Path) -> None:
    (_, report), records = _runs(tmp_path, ONE_EACH)
    (_, two_report), two_records = _runs(tmp_path, ONE_EACH.replace(LIST_ROUTE, TWO_ROUTES))
    # the loop is retried once for the not-found and once for the focus failure: a max
    # of 1 shared by both codes would have failed the run at the second
    assert report.ok and two_report.ok
    decisions = [(d["step"], d["failure"], d["action"], d["route"]["match"])
                 for d in kinds(records, "decision")]
    assert decisions == [
        ("LOOK/look/find", "perception.not_found", "retry", {"failure": "perception.not_found"}),
        ("LOOK/look/focus", "perception.focus", "retry", {"failure": "perception.focus"})]
    assert decisions == [(d["step"], d["failure"], d["action"], d["route"]["match"])
                         for d in kinds(two_records, "decision")]


@pytest.mark.parametrize("path", sorted(BUILTIN_PLANS.glob("*.yaml")), ids=lambda p: p.stem)
def test_every_bundled_plan_loads_and_fits_the_schema(path: Path) -> None:
    jsonschema = pytest.importorskip("jsonschema")
    load_plan(path, require_params=False)
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    goal = data.get("goal") or {}
    if True in goal:  # YAML 1.1 reads a bare `on:` as true (the loader maps it back)
        goal["on"] = goal.pop(True)
    jsonschema.validate(data, plan_json_schema())


def test_the_schema_refuses_an_empty_failure_list_and_a_let_that_is_no_name() -> None:
    jsonschema = pytest.importorskip("jsonschema")
    base = {"plan": "P", "steps": [{"skill": "NOOP"}]}
    schema = plan_json_schema(testing=True)
    jsonschema.validate({**base, "let": {"aim": "1 + 1"}}, schema)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({**base, "let": {"an aim": "1 + 1"}}, schema)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({**base, "on_failure": [{"match": {"failure": []},
                                                      "action": "abort"}]}, schema)
