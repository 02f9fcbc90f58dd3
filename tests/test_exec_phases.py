"""World-model update timing per phase (thesis 5.1.6-5.1.7) and the phase machine."""

from __future__ import annotations

import pytest
from exec_support import kinds, load, run, world
from pydantic import BaseModel, ConfigDict

from planexec.errors import ArmStopped
from planexec.exec.phases import PhaseCursor, RunLifecycle
from planexec.skills.base import Skill, registry


def test_failed_grip_leaves_wm1_set_and_wm12_unset(tmp_path):
    plan = load(tmp_path, """
        plan: GRIP
        steps:
          - {id: grip, skill: GRIP_TEST, args: {object: A, fail: true}}
    """)
    wm = world("A")
    report, records, _ = run(plan, wm=wm)
    assert report.status == "failed"
    assert wm.held == "A"  # the cube may have moved: WM1 stays (5.1.6)
    assert wm.object("A").firmly_held is False  # WM12 only after success
    phases = [(r["phase"], [o["op"] for o in r["ops"]]) for r in kinds(records, "world")]
    assert phases == [("before", ["set_held"])]


def test_successful_grip_sets_wm12_after_the_command(tmp_path):
    plan = load(tmp_path, """
        plan: GRIP
        steps:
          - {id: grip, skill: GRIP_TEST, args: {object: A}}
    """)
    wm = world("A")
    report, records, hw = run(plan, wm=wm)
    assert report.ok and wm.held == "A" and wm.object("A").firmly_held
    order = [r["kind"] if r["kind"] != "world" else f"world:{r['phase']}"
             for r in records if r["kind"] in ("world", "hardware")]
    assert order == ["world:before", "hardware", "world:after_success"]
    assert hw.hand.commands == ["grip"]


def test_failed_release_clears_wm12_but_keeps_wm1(tmp_path):
    plan = load(tmp_path, """
        plan: REL
        steps:
          - {skill: GRIP_TEST, args: {object: A}}
          - {skill: RELEASE_TEST, args: {fail: true}}
    """)
    wm = world("A")
    report, _, _ = run(plan, wm=wm)
    assert report.status == "failed"
    assert wm.held == "A" and wm.object("A").firmly_held is False


class _HalfBefore(Skill):
    """Makes one update, then breaks: the phase must apply all or none."""

    name = "HALF_BEFORE_TEST"
    testing = True

    def before(self, args, world, ctx):
        world.set_held("A")
        raise RuntimeError("broken halfway")


class _AfterBreaks(Skill):
    name = "AFTER_BREAKS_TEST"
    testing = True

    def before(self, args, world, ctx):
        world.set_stable("A", False)

    def after_success(self, args, result, world, ctx):
        world.set_held("A")
        raise RuntimeError("after_success broke")

    def after_failure(self, args, failure, world, ctx):
        world.set_visibility("A", 0.5)


def test_a_phase_that_raises_halfway_changes_nothing(tmp_path):
    plan = load(tmp_path, "plan: P\nsteps:\n  - skill: HALF_BEFORE_TEST\n")
    wm = world("A")
    report, records, _ = run(plan, wm=wm)
    assert report.status == "failed"
    assert wm.held is None and wm.journal == []
    assert report.chain[-1]["code"] == "skill_error"
    assert report.chain[0]["type"] == "RuntimeError"  # the cause is chained


def test_after_success_failure_undoes_its_updates_and_runs_after_failure(tmp_path):
    plan = load(tmp_path, "plan: P\nsteps:\n  - skill: AFTER_BREAKS_TEST\n")
    wm = world("A")
    report, records, _ = run(plan, wm=wm)
    assert report.status == "failed"
    assert wm.object("A").stable is False  # before: kept
    assert wm.held is None  # after_success: undone
    assert wm.object("A").visibility == 0.5  # after_failure ran
    end = kinds(records, "step_end")[-1]
    assert end["phases"] == ["guards", "before", "command", "after_success", "after_failure"]


def test_a_guard_failure_never_reaches_before_or_the_hardware(tmp_path):
    plan = load(tmp_path, """
        plan: P
        steps:
          - {skill: GRIP_TEST, args: {object: A}}
          - skill: LIFT_TEST
          - skill: RELEASE_TEST
    """)
    wm = world("A")
    report, records, hw = run(plan, wm=wm)
    assert report.status == "failed" and report.chain[0]["code"] == "guard"
    assert wm.object("A").firmly_held is True  # RELEASE_TEST.before did not run
    assert hw.hand.commands == ["grip"]  # no open command
    assert kinds(records, "step_end")[-1]["phases"] == ["guards"]


def test_phase_cursor_refuses_an_illegal_transition():
    cursor = PhaseCursor()
    cursor.fire("call")
    with pytest.raises(RuntimeError, match="no phase transition 'call' from 'guards'"):
        cursor.fire("call")


def test_run_lifecycle_ends_once():
    life = RunLifecycle()
    life.start()
    life.succeed()
    assert life.state == "succeeded" and life.finished
    with pytest.raises(Exception, match="Can't trigger event fail"):
        life.fail()


class _Args(BaseModel):
    model_config = ConfigDict(extra="forbid")
    object: str


class _Flaky(Skill):
    name = "FLAKY_GRIP_TEST"
    testing = True
    Args = _Args

    def __init__(self):
        self.n = 0

    def before(self, args, world, ctx):
        if world.held != args.object:
            world.set_held(args.object)

    def command(self, args, ctx):
        self.n += 1
        if self.n == 1:
            raise ArmStopped("transient")


def test_retried_step_reapplies_before_updates_and_journals_each_phase(tmp_path):
    plan = load(tmp_path, "plan: P\nsteps:\n  - {id: g, skill: FLAKY_GRIP_TEST, "
                "args: {object: A}}\n")
    wm = world("A")
    report, _, _ = run(plan, wm=wm)
    assert report.ok and report.steps == 2
    assert [(e.step, e.phase, e.op) for e in wm.journal] == [("P/g", "before", "set_held")]


def test_skills_defined_here_are_registered():
    assert registry.get("FLAKY_GRIP_TEST") is _Flaky


LOOP = """
    plan: LOOP
    params:
      threshold: {{type: length, default: "0.1 in"}}
    steps:
      - id: correct
        loop:
          until: "err.max_abs < threshold and world.held == None"
          max: 4
          steps:
            - {{id: measure, skill: MEASURE_TEST, args: {{start: 0.5 in, factor: {factor}}},
               save: err}}
        {routes}
"""


@pytest.mark.parametrize(("factor", "calls"), [(0.1, 2), (0.3, 3), (0.5, 4)])
def test_a_loop_stops_when_until_holds(tmp_path, factor, calls):
    report, records, _ = run(load(tmp_path, LOOP.format(factor=factor, routes="")))
    assert report.ok and report.steps == calls
    assert [r["done"] for r in kinds(records, "loop")] == [False] * (calls - 1) + [True]
    assert report.saved["err"].max_abs < 0.1 * 0.0254


def test_a_loop_that_runs_out_of_max_raises_tolerance_not_reached(tmp_path):
    report, _, _ = run(load(tmp_path, LOOP.format(factor=1.0, routes="")))
    assert report.status == "failed" and report.steps == 4
    assert report.chain[0]["code"] == "tolerance"
    assert "max of 4 iterations" in report.chain[0]["message"]


def test_a_tolerance_failure_is_routed_like_any_other(tmp_path):
    routes = "on_failure: [{match: {failure: tolerance}, action: answer}]"
    report, records, _ = run(load(tmp_path, LOOP.format(factor=1.0, routes=routes)))
    assert report.ok and report.steps == 4
    assert kinds(records, "decision")[0]["action"] == "answer"


class _Lies(Skill):
    """Declares a Result but returns nothing: caught before after_success runs."""

    name = "LIES_TEST"
    testing = True

    class Result(BaseModel):
        model_config = ConfigDict(extra="forbid")
        value: float

    def after_success(self, args, result, world, ctx):
        world.set_held("A")


def test_a_command_that_returns_the_wrong_result_fails_as_a_skill_error(tmp_path):
    plan = load(tmp_path, "plan: P\nsteps:\n  - skill: LIES_TEST\n")
    wm = world("A")
    report, _, _ = run(plan, wm=wm)
    assert report.status == "failed" and report.chain[0]["code"] == "skill_error"
    assert "returned NoneType, not its Result Result" in report.chain[0]["message"]
    assert wm.held is None
