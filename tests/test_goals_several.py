"""Goals that say what the user meant (docs/plans.md, "Goals"): several goals that must
all hold, goals relative to where things started (``start``, quantities with units), a
cube to be left alone (``unmoved``), and a stacked goal's faces fixed at the start."""

from __future__ import annotations

import math
import textwrap

import pytest

from planexec.errors import PlanError
from planexec.evaluator import (
    CubeTruth,
    Evaluator,
    Outcome,
    TruthSnapshot,
    check_goal,
    check_goals,
    fixed_faces,
)
from planexec.plan import load_plan
from planexec.plan.goal import GoalSpec
from planexec.units import INCH

S = 1.25 * INCH
CAMERA = (0.0, -25.0 * INCH)


def cube(name, x, y, z, yaw=0.0, support="table", size=S):
    return CubeTruth(name, size, (x, y, z), yaw, 0.0, support)


def world(*cubes):
    return TruthSnapshot(cubes={c.name: c for c in cubes}, held=None,
                         hand=(0.0, 14 * INCH, 8 * INCH), camera_xy=CAMERA)


def plan_file(tmp_path, goal_yaml: str, params: str = ""):
    f = tmp_path / "p.yaml"
    f.write_text(textwrap.dedent(f"""\
        plan: P
        params:
          cube: {{type: object, default: A}}
          other: {{type: object, default: B}}
        {params}
        goal: {goal_yaml}
        steps:
          - skill: LIFT
            args: {{height: "1 in"}}
        """))
    return f


def test_a_list_of_goals_loads_and_resolves_to_all_of_them(tmp_path):
    f = plan_file(tmp_path, '[{kind: stacked, object: "${cube}", on: "${other}"},'
                            ' {kind: unmoved, object: "${other}"}]')
    goal = load_plan(f).goal.resolve({"cube": "A", "other": "B"})
    assert [(g.kind, g.object) for g in goal.every] == [("stacked", "A"), ("unmoved", "B")]
    assert goal.every[1].tolerance == pytest.approx(0.05 * INCH)
    assert "A stacked on B" in goal.describe() and "B left where it was" in goal.describe()


def test_a_goal_reads_the_start_with_quantities(tmp_path):
    f = plan_file(tmp_path, '{kind: placed, object: "${cube}", at: '
                            '["${start.objects[cube].ctc.x - 4 in}", '
                            '"${start.objects[cube].ctc.y + 2.5 mm}"]}')
    plan = load_plan(f)
    assert plan.goal.reads_start
    pending = plan.goal.resolve(plan.param_values)
    assert pending.pending and "from where things start" in pending.describe()


def test_a_misspelt_start_field_is_a_load_error_at_its_line(tmp_path):
    f = plan_file(tmp_path, '{kind: placed, object: "${cube}", at: '
                            '["${start.objects[cube].ctx.x}", "0 in"]}')
    with pytest.raises(PlanError, match="ctx") as exc:
        load_plan(f)
    assert "p.yaml:6:" in str(exc.value)


def test_a_goal_in_a_list_with_a_wrong_key_is_located(tmp_path):
    f = plan_file(tmp_path, '[{kind: unmoved, object: B}, {kind: unmoved, objekt: B}]')
    with pytest.raises(PlanError, match="objekt"):
        load_plan(f)


TOWER = GoalSpec("stacked", object="A", on="B", offset=(0.0, 0.0)).with_also(
    (GoalSpec("stacked", object="C", on="A", offset=(0.0, 0.0)),))


def test_a_tower_holds_only_when_both_goals_hold():
    start = world(cube("A", -3 * INCH, 0, S / 2), cube("B", 0, 0, S / 2),
                  cube("C", 3 * INCH, 0, S / 2))
    good = world(cube("A", 0, 0, 1.5 * S, support="B"), cube("B", 0, 0, S / 2),
                 cube("C", 0, 0, 2.5 * S, support="A"))
    assert check_goals(TOWER, good, start).holds
    off = world(cube("A", 0.3 * INCH, 0, 1.5 * S, support="B"), cube("B", 0, 0, S / 2),
                cube("C", 0.3 * INCH, 0, 2.5 * S, support="A"))
    check = check_goals(TOWER, off, start)
    assert not check.holds  # C sits right on A, but A is 0.3 in off B
    assert any(w.startswith("A stacked on B") for w in check.why_not)
    assert not any(w.startswith("C stacked on A") for w in check.why_not)
    assert max(abs(e) for e in check.error) == pytest.approx(0.3 * INCH, abs=1e-6)


def test_unmoved_fails_when_the_cube_was_dragged():
    start = world(cube("A", 0, 0, 1.5 * S, support="B"), cube("B", 0, 0, S / 2))
    goal = GoalSpec("placed", object="A", at=(-4 * INCH, 0.0)).with_also(
        (GoalSpec("unmoved", object="B", tolerance=0.05 * INCH),))
    left = world(cube("A", -4 * INCH, 0, S / 2), cube("B", 0, 0, S / 2))
    assert check_goals(goal, left, start).holds
    dragged = world(cube("A", -4 * INCH, 0, S / 2), cube("B", -0.2 * INCH, 0, S / 2))
    check = check_goals(goal, dragged, start)
    assert not check.holds and any("B left where it was" in w for w in check.why_not)


def test_a_stacked_goals_faces_are_those_of_the_start():
    # B turned 40 deg at the start: the face towards -50 deg is its MVVF, -140 deg its
    # SVVF. Bumped to 50 deg by the end, the two swap by visibility: a judge re-deriving
    # them at the end would measure the offsets along the other faces.
    offset = (0.1 * INCH, 0.4 * INCH)
    goal = GoalSpec("stacked", object="A", on="B", offset=offset)
    b_start = cube("B", 0, 0, S / 2, yaw=math.radians(40))
    start = world(b_start, cube("A", -3 * INCH, 0, S / 2))
    (n1, n2), = fixed_faces(goal, start).values()
    b_end = cube("B", 0, 0, S / 2, yaw=math.radians(50))
    turn = math.radians(10)

    def rot(n):
        return (n[0] * math.cos(turn) - n[1] * math.sin(turn),
                n[0] * math.sin(turn) + n[1] * math.cos(turn))

    m1, m2 = rot(n1), rot(n2)  # B's start faces, turned with it
    h = S / 2
    corner = (h * (m1[0] + m2[0]), h * (m1[1] + m2[1]))
    want = (corner[0] - offset[0] * m1[0] - offset[1] * m2[0],
            corner[1] - offset[0] * m1[1] - offset[1] * m2[1])
    centre = (want[0] - h * (m1[0] + m2[0]), want[1] - h * (m1[1] + m2[1]))
    end = world(b_end, cube("A", *centre, 1.5 * S, yaw=math.radians(50), support="B"))
    assert check_goal(goal, end, start).holds
    assert not check_goal(goal, end).holds  # the faces re-derived at the end: the others


def test_a_place_relative_to_the_start_is_judged_on_the_simulator(tmp_path):
    from planexec.session import build_rig
    from planexec.trial import goal_of

    f = plan_file(tmp_path, '[{kind: placed, object: "${cube}", at: '
                            '["${start.objects[cube].ctc.x + dx}", '
                            '"${start.objects[cube].ctc.y}"]}, {kind: unmoved, object: B}]',
                  params="  dx: {type: length, default: '0 in'}")
    for dx, holds in ((0.0, True), (4 * INCH, False)):
        plan = load_plan(f, overrides={"dx": f"{dx / INCH} in"})
        rig = build_rig("default", seed=0)
        judge = Evaluator(rig.simulator, goal_of(plan),
                          goal_at_start=lambda start, plan=plan: goal_of(plan, start))
        verdict = judge.finish("succeeded")
        assert verdict.check.holds is holds
        err = max(abs(e) for e in verdict.check.error)
        if holds:  # A not moved: where it started, as the camera names it
            assert verdict.outcome is Outcome.A and err < 0.01 * INCH
        else:
            assert verdict.outcome is Outcome.E and err == pytest.approx(4 * INCH, abs=0.05 * INCH)


def test_with_several_goals_only_the_cube_whose_goal_fails_is_put_down_wrong():
    from planexec.evaluator import disturbances

    start = world(cube("A", -3 * INCH, 0, S / 2), cube("B", 0, 0, S / 2),
                  cube("C", 3 * INCH, 0, S / 2))
    end = world(cube("A", 0, 0, 1.5 * S, support="B"), cube("B", 0, 0, S / 2),
                cube("C", 0.3 * INCH, 0, 2.5 * S, support="A"))
    check = check_goals(TOWER, end, start)
    assert not check.holds
    said = disturbances(TOWER, start, end, check)
    assert any(s.startswith("C was put down") for s in said)
    assert not any(s.startswith("A was put down") for s in said)  # A's own goal holds
