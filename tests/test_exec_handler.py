"""The central failure handler (thesis 7.2.5): routes, R4/R5, answers, budgets, abort."""

from __future__ import annotations

import pytest
from exec_support import kinds, load, run, world, write_plans

from planexec.errors import PlanError
from planexec.exec import Budgets, load_policy
from planexec.exec.explain import explain
from planexec.exec.routing import stack_matches
from planexec.plan import load_plan
from planexec.skills.testing import EmptyResult


@pytest.mark.parametrize(("pattern", "stack", "hit"), [
    ("STACK/*/MOVETO", ("STACK", "GRASP", "MOVETO"), True),
    ("STACK/*/MOVETO", ("STACK", "PLACE", "GRASP", "MOVETO"), False),
    ("STACK/**/MOVETO", ("STACK", "PLACE", "GRASP", "MOVETO"), True),
    ("GRASP/FIND_HAND", ("STACK", "GRASP", "FIND_HAND"), True),
    ("/GRASP/FIND_HAND", ("STACK", "GRASP", "FIND_HAND"), False),
    ("/STACK/GRASP/FIND_*", ("STACK", "GRASP", "FIND_HAND"), True),
    ("R4/R2/R1", ("R5", "R2", "R1"), False),
], ids=lambda v: "/".join(v) if isinstance(v, tuple) else str(v))
def test_stack_globs(pattern, stack, hit):
    assert stack_matches(pattern, stack) is hit


# ------------------------------------------------------------------------ guards


RECOVER_STABLE = """
    plan: REL
    steps:
      - {skill: GRIP_TEST, args: {object: A}}
      - skill: LIFT_TEST
      - id: release
        skill: RELEASE_TEST
    on_failure:
      - match: {failure: guard, rule: II}
        action: recover
        plan: putdown
        then: retry
"""
PUTDOWN = """
    plan: PUTDOWN
    steps:
      - {id: down, skill: PUTDOWN_TEST, args: {onto: table}}
"""


def test_a_guard_violation_goes_through_the_handler_to_a_recovery(tmp_path):
    plan = load(tmp_path, RECOVER_STABLE, putdown=PUTDOWN)
    wm = world("A")
    report, records, hw = run(plan, wm=wm)
    assert report.ok
    decision = kinds(records, "decision")[0]
    assert decision["failure"] == "guard" and decision["action"] == "recover"
    assert decision["route"]["source"].endswith("main.yaml:8:5")
    assert [r["plan"] for r in kinds(records, "recover")] == ["PUTDOWN"]
    assert wm.held is None and wm.object("A").stable
    assert hw.hand.commands == ["grip", "open_to"]


RELEASE_UNSTABLE = """
    plan: REL
    steps:
      - {skill: GRIP_TEST, args: {object: A}}
      - skill: LIFT_TEST
      - skill: RELEASE_TEST
"""


def test_an_unrouted_guard_violation_fails_the_run_with_the_facts(tmp_path):
    plan = load(tmp_path, RELEASE_UNSTABLE)
    report, records, _ = run(plan, wm=world("A"))
    assert report.status == "failed"
    root = report.chain[0]
    assert root["code"] == "guard" and root["details"]["rule"] == "II"
    assert root["details"]["facts"]["objects.A.stable"] is False
    assert kinds(records, "decision")[0]["reason"] == "no route matched: the run fails"


# ------------------------------------------------------------------------ R4 / R5

R1 = """
    plan: R1
    steps:
      - {id: look, skill: CHECK_EMPTY_TEST, args: {feature: true}}
      - {id: find, skill: CHECK_EMPTY_TEST}
"""
R2 = """
    plan: R2
    steps:
      - {id: call_r1, plan: r1}
    on_failure:
      - match: {failure: perception.not_found}
        action: recover
        plan: a2
        then: resume
"""
ACTIONS = {f"a{n}": f"plan: A{n}\nsteps:\n  - {{id: a{n}, skill: NOOP}}\n" for n in (2, 4, 5)}


def _caller(name: str, action: str) -> str:
    return f"""
        plan: {name}
        steps:
          - {{id: call_r2, plan: r2}}
        on_failure:
          - match: {{failure: perception.not_found, stack: "{name}/R2/R1/CHECK_EMPTY_TEST"}}
            action: recover
            plan: {action}
            then: resume
    """


@pytest.mark.parametrize(("top", "expected"), [("R2", "A2"), ("R4", "A4"), ("R5", "A5")])
def test_r4_r5_the_caller_decides_what_a_deep_failure_means(tmp_path, top, expected):
    """7.2.5: R4 and R5 both call R2, which calls R1. R4 wants A4 when R1 fails, R5 wants
    A5, R2 alone does A2; R2 is not rewritten, the callers' stack routes decide."""
    paths = write_plans(tmp_path, r1=R1, r2=R2, r4=_caller("R4", "a4"),
                        r5=_caller("R5", "a5"), **ACTIONS)
    report, records, _ = run(load_plan(paths[top.lower()]))
    assert report.ok
    recovered = [r["plan"] for r in kinds(records, "recover")]
    assert recovered == [expected]  # A2 never runs under R4 or R5
    decision = kinds(records, "decision")[0]
    assert decision["unit"].endswith("R1/find")
    src = decision["route"]["source"]
    assert src == f"{tmp_path / top.lower()}.yaml:5:5"  # the route that decided


def test_a_deep_unrouted_failure_fails_the_run_with_the_whole_chain(tmp_path):
    paths = write_plans(tmp_path, r1=R1, top="plan: TOP\nsteps:\n  - {id: sub, plan: r1}\n")
    report, records, _ = run(load_plan(paths["top"]))
    assert report.status == "failed"
    assert [link["code"] for link in report.chain] == ["perception.not_found"] * 2
    assert "SLICE" in report.chain[0]["message"]
    assert report.chain[1]["message"] == "plan R1 failed (step 'sub' of TOP)"


# --------------------------------------------------------------- failure as answer


@pytest.mark.parametrize(("feature", "empty"), [(False, True), (True, False)])
def test_a_failure_can_be_the_answer(tmp_path, feature, empty):
    plan = load(tmp_path, f"""
        plan: EMPTY
        steps:
          - id: check
            skill: CHECK_EMPTY_TEST
            args: {{feature: {str(feature).lower()}}}
            save: space
            on_failure:
              - match: {{failure: perception.not_found, skill: CHECK_EMPTY_TEST}}
                action: answer
                value: {{empty: true}}
          - id: after
            loop:
              until: "space.empty == {empty}"
              max: 1
              steps: [{{skill: NOOP}}]
    """)
    report, records, _ = run(plan)
    assert report.ok
    assert report.saved["space"] == EmptyResult(empty=empty)
    assert bool(kinds(records, "decision")) is empty


# ------------------------------------------------------------ retries, idempotence


def test_retry_of_a_non_idempotent_skill_is_refused_at_load(tmp_path):
    with pytest.raises(PlanError, match="not idempotent") as err:
        load(tmp_path, """
            plan: P
            steps:
              - skill: MOVE_INCREMENTAL_TEST
                on_failure:
                  - {match: {failure: hardware.arm_stopped}, action: retry}
        """)
    assert err.value.line == 5


def test_the_default_policy_retries_a_transient_of_an_idempotent_skill(tmp_path):
    plan = load(tmp_path, "plan: P\nsteps:\n  - {skill: FAIL, args: {times: 2}}\n")
    report, records, hw = run(plan)
    assert report.ok and report.steps == 3
    assert [d["route"]["source"] for d in kinds(records, "decision")] == [
        "planexec/data/policy.yaml:14:5"] * 2
    # the backoff grows: 0.5 s, then 1 s (simulated time)
    assert [w["seconds"] for w in kinds(records, "wait")] == [0.5, 1.0]
    assert hw.clock.now == pytest.approx(1.5)


def test_the_policy_never_repeats_an_incremental_move(tmp_path):
    plan = load(tmp_path, """
        plan: P
        steps:
          - {skill: MOVE_INCREMENTAL_TEST, args: {dx: 0.1 in, fail: hardware.arm_stopped}}
    """)
    report, records, hw = run(plan)
    assert report.status == "failed"
    assert hw.arm.commands == ["move_incremental"]
    skipped = kinds(records, "decision")[0]["skipped"]
    assert "not idempotent" in skipped[0]["why"]


def test_a_step_route_on_a_plan_call_retries_the_whole_call(tmp_path):
    plan = load(tmp_path, """
        plan: TOP
        steps:
          - id: sub
            plan: sub
            on_failure:
              - {match: {failure: perception}, action: retry, max: 1}
    """, sub="""
        plan: SUB
        steps:
          - {id: first, skill: NOOP}
          - {id: flaky, skill: FAIL, args: {code: perception.not_found, times: 1}}
    """)
    report, records, _ = run(plan)
    assert report.ok
    starts = [r["step"] for r in kinds(records, "step_start") if "skill" in r]
    assert starts == ["TOP/sub/SUB/first", "TOP/sub/SUB/flaky"] * 2


def test_an_explicit_escalate_skips_the_policy(tmp_path):
    plan = load(tmp_path, """
        plan: P
        steps:
          - skill: FAIL
            args: {times: 5}
            on_failure:
              - {match: {failure: hardware}, action: escalate}
    """)
    report, records, _ = run(plan)
    assert report.status == "failed" and report.steps == 1
    assert kinds(records, "decision")[0]["action"] == "escalate"


ALWAYS_FAILS = """
    plan: P
    steps:
      - id: one
        skill: FAIL
        args: {code: perception.focus, times: null}
      - id: two
        skill: FAIL
        args: {code: perception.focus, times: null}
    on_failure:
      - {match: {failure: perception}, action: retry, max: 50}
"""


@pytest.mark.parametrize(("budgets", "calls", "why"), [
    (Budgets(run=3, skill=100), 4, "the run's retry budget of 3 is used up"),
    (Budgets(run=100, skill=2), 3, "the retry budget of 2 for FAIL is used up"),
    (Budgets(run=100, skill=100), 51, "the route's max of 50 is used up"),
], ids=["per-run", "per-skill", "route-max"])
def test_retry_budgets_stop_retry_storms(tmp_path, budgets, calls, why):
    report, records, _ = run(load(tmp_path, ALWAYS_FAILS), budgets=budgets)
    assert report.status == "failed"
    assert report.steps == calls
    assert kinds(records, "decision")[-1]["skipped"][0]["why"] == why


def test_attempt_ranges_pick_the_route(tmp_path):
    plan = load(tmp_path, """
        plan: P
        steps:
          - id: f
            skill: FAIL
            args: {code: perception.focus, times: 3}
            on_failure:
              - {match: {attempt: 3}, action: answer}
              - {match: {attempt: {min: 1, max: 2}}, action: retry}
    """)
    report, records, _ = run(plan)
    assert report.ok
    assert [d["action"] for d in kinds(records, "decision")] == ["retry", "retry", "answer"]


# --------------------------------------------------------------------------- abort

def _abort_plan(lift: bool) -> str:
    middle = "  - skill: LIFT_TEST\n" if lift else ""
    return ("plan: P\nsteps:\n  - {skill: GRIP_TEST, args: {object: A}}\n" + middle
            + "  - {skill: FAIL, args: {code: hardware.touch}}\non_failure:\n"
            "  - {match: {failure: hardware.touch}, action: abort}\n")


def test_abort_never_releases_an_unstable_object(tmp_path):
    plan = load(tmp_path, _abort_plan(lift=True))
    wm = world("A")
    report, records, hw = run(plan, wm=wm)
    assert report.status == "aborted" and report.exit_code == 1
    assert "open_to" not in hw.hand.commands
    assert wm.held == "A" and wm.object("A").firmly_held
    keep = [h for h in kinds(records, "halt") if h.get("action") == "keep_grip"]
    assert keep and keep[0]["violation"]["rule"] == "II"
    assert "keep_grip A: A is not known to be stable" in explain(records)
    assert "halt" in hw.arm.commands


def test_abort_releases_an_object_known_to_be_stable(tmp_path):
    plan = load(tmp_path, _abort_plan(lift=False))
    wm = world("A")
    report, records, hw = run(plan, wm=wm)
    assert report.status == "aborted"
    assert hw.hand.commands == ["grip", "open_to"]
    assert wm.held is None and not wm.object("A").firmly_held
    assert [h.get("action") for h in kinds(records, "halt")] == [None, "released"]
    text = explain(records)
    assert "Safe stop:\n  halt FAIL\n  released A" in text
    assert "hardware.touch -> abort P/fail_1" in text


def test_a_failed_recovery_says_what_it_was_recovering_from(tmp_path):
    plan = load(tmp_path, RECOVER_STABLE, putdown="""
        plan: PUTDOWN
        steps:
          - {id: down, skill: FAIL, args: {code: hardware.touch}}
    """)
    report, records, _ = run(plan, wm=world("A"))
    assert report.status == "failed"
    assert report.chain[0]["code"] == "hardware.touch"
    assert report.chain[-1]["message"].startswith(
        "recovery plan PUTDOWN failed (recovering REL/release from guard:")


def test_a_policy_can_recover_with_a_plan_found_next_to_it(tmp_path):
    write_plans(tmp_path, putdown=PUTDOWN)
    (tmp_path / "policy.yaml").write_text(
        "policy: mine\non_failure:\n"
        "  - {match: {failure: guard, rule: II}, action: recover, plan: putdown}\n",
        encoding="utf-8")
    policy = load_policy(tmp_path / "policy.yaml")
    wm = world("A")
    report, records, _ = run(load(tmp_path, RELEASE_UNSTABLE), wm=wm, policy=policy)
    assert report.ok and wm.held is None
    assert kinds(records, "decision")[0]["route"]["source"].endswith("policy.yaml:3:5")


@pytest.mark.parametrize(("text", "message"), [
    ("policy: p\non_failure:\n  - {match: {failure: nope}, action: escalate}\n",
     "policy.yaml:3:23: unknown failure code 'nope'"),
    ("policy: p\non_failure:\n  - {action: recover, plan: missing}\n",
     "policy.yaml:3:29: unknown plan 'missing'"),
    ("policy: p\non_failure:\n  - {action: recover, plan: putdown, args: {x: '${y}'}}\n",
     "policy.yaml:3:48: policy routes take literal recovery arguments only"),
], ids=["unknown-code", "unknown-plan", "expression-args"])
def test_a_bad_policy_is_a_located_error(tmp_path, text, message):
    write_plans(tmp_path, putdown=PUTDOWN)
    (tmp_path / "policy.yaml").write_text(text, encoding="utf-8")
    with pytest.raises(PlanError) as err:
        load_policy(tmp_path / "policy.yaml")
    assert str(err.value).startswith(f"{tmp_path}/{message}"), str(err.value)


def test_the_packaged_policys_recovery_plans_resolve_on_first_use():
    routes = [r for r in load_policy().on_failure if r.action == "recover"]
    assert routes  # the packaged policy recovers (REOPEN_HAND) ...
    for route in routes:
        plan = route.recovery_plan()  # ... with plans that load and link
        assert plan is not None and plan.name == route.plan.upper()
        assert route.recovery_plan() is plan  # resolved once
