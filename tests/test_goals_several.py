"""Goals that say what the user meant (docs/plans.md, "Goals"): several goals that must
all hold, goals relative to where things started (``start``, quantities with units), a
cube to be left alone (``unmoved``), and a stacked goal's faces fixed at the start."""

from __future__ import annotations

import dataclasses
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


def _on_faces(bottom, normals, offset, size):
    """Where a cube of ``size`` stands on ``bottom`` at ``offset`` read along ``normals``."""
    (n1, n2), h = normals, bottom.size / 2
    corner = (bottom.centre[0] + h * (n1[0] + n2[0]), bottom.centre[1] + h * (n1[1] + n2[1]))
    want = (corner[0] - offset[0] * n1[0] - offset[1] * n2[0],
            corner[1] - offset[0] * n1[1] - offset[1] * n2[1])
    t = size / 2
    return want[0] - t * (n1[0] + n2[0]), want[1] - t * (n1[1] + n2[1])


@pytest.mark.parametrize(("turn_deg", "either"), [(0.5, True), (5.0, False)])
def test_a_face_seen_edge_on_at_the_start_may_be_read_either_way(turn_deg, either):
    # B square to the camera but for turn_deg: its SVVF (the -x or +x face) is seen
    # edge-on. A robot that saw the other side face as the SVVF put A at the offsets
    # along it; within AMBIGUOUS of edge-on the truth cannot say it was wrong.
    offset = (0.125 * INCH, 0.125 * INCH)
    yaw = math.radians(turn_deg)
    b = cube("B", 0, 0, S / 2, yaw=yaw)
    goal = GoalSpec("stacked", object="A", on="B", offset=offset)
    start = world(b, cube("A", -3 * INCH, 0, S / 2, yaw=yaw))
    (n1, n2), = fixed_faces(goal, start).values()
    other = (n1, (-n2[0], -n2[1]))
    for normals, holds in ((( n1, n2), True), (other, either)):
        x, y = _on_faces(b, normals, offset, S)
        end = world(b, cube("A", x, y, 1.5 * S, yaw=yaw, support="B"))
        check = check_goal(goal, end, start)
        assert check.holds is holds, check.why_not
        assert check_goals(goal, end, start).holds is holds


def test_a_tower_reads_an_ambiguous_face_alike_for_every_storey():
    # A on B and C on A, B's SVVF edge-on: the robot may read it either way, but the
    # same way for both storeys (C judged by A's faces, which are B's)
    offset = (0.125 * INCH, 0.25 * INCH)
    yaw = math.radians(0.5)
    big = 1.5 * INCH
    b = cube("B", 0, 0, big / 2, yaw=yaw, size=big)
    goal = GoalSpec("stacked", object="A", on="B", offset=offset, also=(
        GoalSpec("stacked", object="C", on="A", offset=offset),))
    start = world(b, cube("A", -3 * INCH, 0, S / 2, yaw=yaw),
                  cube("C", 3 * INCH, 0, S / 2, yaw=yaw))
    n1, n2 = fixed_faces(goal, start)["B"]
    readings = [(n1, n2), (n1, (-n2[0], -n2[1]))]

    def tower(first, second):
        ax, ay = _on_faces(b, first, offset, S)
        a = cube("A", ax, ay, big + S / 2, yaw=yaw, support="B")
        cx, cy = _on_faces(a, second, offset, S)
        return world(b, a, cube("C", cx, cy, big + 1.5 * S, yaw=yaw, support="A"))

    for r in readings:
        assert check_goals(goal, tower(r, r), start).holds
    # read one way for A and the other for C: either C (0.5 in) or A (0.25 in) is off
    mixed = check_goals(goal, tower(readings[0], readings[1]), start)
    assert not mixed.holds
    assert max(abs(e) for e in mixed.error) == pytest.approx(0.5 * INCH, abs=0.01 * INCH)


def test_the_faces_are_judged_from_where_the_lens_stands_centred_on_the_cube():
    # the lens stands off the head's axes: from the head B's -x face is the SVVF, from
    # the lens centred on B (which is what the robot sees from) the +x face is
    offset = (0.125 * INCH, 0.125 * INCH)
    yaw = math.radians(4.0)                   # -x face seen 4 deg from edge-on at the head
    b = cube("B", 0, 0, S / 2, yaw=yaw)
    lens = (3.5 * INCH, -25 * INCH)           # 8 deg round: the +x face seen, 4 deg
    goal = GoalSpec("stacked", object="A", on="B", offset=offset)

    def snap(*cubes, lens_at):
        return dataclasses.replace(world(*cubes), lens_at=lens_at)

    start = snap(b, cube("A", -3 * INCH, 0, S / 2, yaw=yaw), lens_at={"B": lens})
    (n1, n2), = fixed_faces(goal, start).values()
    assert n2[0] > 0.9                        # the +x face, seen from the lens
    x, y = _on_faces(b, (n1, n2), offset, S)
    end = snap(b, cube("A", x, y, 1.5 * S, yaw=yaw, support="B"), lens_at={"B": lens})
    assert check_goals(goal, end, start).holds
    head_only = dataclasses.replace(start, lens_at={})
    assert not check_goals(goal, dataclasses.replace(end, lens_at={}), head_only).holds
