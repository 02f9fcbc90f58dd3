"""The evaluator's verdicts (thesis 6.1 result kinds a-e) and the plan's ``goal:``.

Hand-made truth snapshots for the classification, a few simulated worlds for what
only the simulator can show (a cube released unstable falls while settling).
"""

from __future__ import annotations

import math
import textwrap

import pytest
from sim_scenes import cube, scene

from planexec.errors import PlanError
from planexec.evaluator import (
    CubeTruth,
    Evaluator,
    Outcome,
    TruthSnapshot,
    check_goal,
    classify,
    disturbances,
    near_corner,
    visible_normals,
)
from planexec.hw.sim import Simulator
from planexec.plan import load_plan
from planexec.plan.goal import GoalSpec
from planexec.units import INCH

A, B = 1.25 * INCH, 1.50 * INCH
CAMERA = (0.5 * INCH, -25.0 * INCH)
CENTRED = (0.125 * INCH, 0.125 * INCH)
"""Offsets that centre A on B (both yaw 0)."""


def snap(a: tuple[float, float, float] = (-1.5 * INCH, 0.5 * INCH, A / 2), a_on: str = "table",
         b: tuple[float, float, float] = (1.5 * INCH, 0.0, B / 2), *, held: str | None = None,
         a_tilt: float = 0.0, hand: tuple[float, float, float] = (0.0, 14 * INCH, 8 * INCH),
         seen_at=None) -> TruthSnapshot:
    """A hand-made truth: A and B (yaw 0) where told."""
    cubes = {"A": CubeTruth("A", A, a, 0.0, a_tilt, "none" if held == "A" else a_on),
             "B": CubeTruth("B", B, b, 0.0, 0.0, "table")}
    return TruthSnapshot(cubes=cubes, held=held, hand=hand, camera_xy=CAMERA, seen_at=seen_at)


START = snap()


def on_b(dx: float = 0.0, dy: float = 0.0, **kw) -> TruthSnapshot:
    """A resting on B at (0, 0) + (dx, dy), B at the origin."""
    return snap((dx, dy, B + A / 2), "B", (0.0, 0.0, B / 2), **kw)


STACK = GoalSpec("stacked", object="A", on="B", offset=CENTRED)
ROOT_TOLERANCE = [{"type": "ToleranceNotReached", "code": "tolerance", "message": "max"}]


def verdict(status: str, end: TruthSnapshot, goal: GoalSpec = STACK, chain=(), faults=(),
            start: TruthSnapshot | None = None) -> Outcome | None:
    check = check_goal(goal, end)
    moved = disturbances(goal, start or snap(b=(0.0, 0.0, B / 2)), end, check)
    return classify(status, list(chain), goal, check, moved, list(faults), end)[0]


# ------------------------------------------------------------------ geometry


@pytest.mark.parametrize(("yaw_deg", "normals"), [
    (0.0, ((0.0, -1.0), (1.0, 0.0))),     # -y face to the camera, then +x (camera x > 0)
    (90.0, ((0.0, -1.0), (1.0, 0.0))),    # a cube's faces repeat every 90 deg
    (30.0, ((0.5, -math.sqrt(3) / 2), (-math.sqrt(3) / 2, -0.5))),
], ids=["yaw0", "yaw90", "yaw30"])
def test_mvvf_and_svvf_face_the_camera(yaw_deg, normals):
    c = CubeTruth("B", B, (0.0, 0.0, B / 2), math.radians(yaw_deg), 0.0, "table")
    n1, n2 = visible_normals(c, CAMERA)
    assert n1 == pytest.approx(normals[0], abs=1e-9)
    assert n2 == pytest.approx(normals[1], abs=1e-9)


def test_near_corner_is_the_edge_shared_by_the_two_visible_faces():
    c = CubeTruth("B", B, (0.0, 0.0, B / 2), 0.0, 0.0, "table")
    assert near_corner(c, CAMERA) == pytest.approx((0.75 * INCH, -0.75 * INCH))


@pytest.mark.parametrize(("offset", "dx", "holds"), [
    (CENTRED, 0.0, True),
    ((0.0, 0.0), 0.0, False),             # corners together: A's centre is 0.125 in off
    ((0.0, 0.0), 0.125 * INCH, True),     # ... unless A sits there
], ids=["centred", "corner-offset-missed", "corner-offset-met"])
def test_stacking_offsets_are_inward_from_the_bottom_cubes_visible_faces(offset, dx, holds):
    goal = GoalSpec("stacked", object="A", on="B", offset=offset)
    end = on_b(dx, -dx)
    assert check_goal(goal, end).holds is holds


def test_the_top_cubes_corner_pairs_with_the_bottom_cubes_when_the_svvf_is_edge_on():
    # the camera almost square to the -y faces: B's SVVF is its -x face, A's would be +x
    cam = (-0.01 * INCH, -25.0 * INCH)
    bottom = CubeTruth("B", B, (0.0, 0.0, B / 2), math.radians(0.05), 0.0, "table")
    top = CubeTruth("A", A, (0.0, 0.0, B + A / 2), math.radians(-0.05), 0.0, "B")
    assert near_corner(bottom, cam)[0] < 0 < near_corner(top, cam)[0]
    assert near_corner(top, cam, like=bottom)[0] < 0
    end = TruthSnapshot(cubes={"A": top, "B": bottom}, held=None, hand=(0.0, 0.0, 0.2),
                        camera_xy=cam)
    assert check_goal(STACK, end).holds


def test_final_error_is_true_minus_required_in_table_x_and_y():
    check = check_goal(STACK, on_b(0.05 * INCH, -0.2 * INCH))
    assert check.error == pytest.approx((0.05 * INCH, -0.2 * INCH))
    assert not check.holds
    assert any("not within 0.10 in" in w for w in check.why_not)


# ------------------------------------------------------------------ the five kinds


def test_a_goal_holds_and_the_plan_says_so():
    assert verdict("succeeded", on_b(0.02 * INCH)) == Outcome.A


def test_e_wrong_state_claimed_as_success():
    assert verdict("succeeded", on_b(0.3 * INCH)) == Outcome.E


def test_e_when_the_cube_is_still_held_at_a_claimed_success():
    assert verdict("succeeded", on_b(held="A")) == Outcome.E


def test_d_stacked_out_of_tolerance_and_the_plan_failed():
    assert verdict("failed", on_b(0.3 * INCH), chain=ROOT_TOLERANCE) == Outcome.D


def test_d_a_cube_fell_and_the_plan_failed():
    end = snap((0.0, 1.0 * INCH, A / 2), "table", (0.0, 0.0, B / 2), a_tilt=0.5)
    assert verdict("failed", end, chain=ROOT_TOLERANCE) == Outcome.D


def test_d_the_bottom_cube_was_bumped_and_the_plan_failed():
    end = snap((-1.5 * INCH, 0.5 * INCH, 0.5), held="A", b=(0.2 * INCH, 0.0, B / 2))
    assert verdict("failed", end, chain=ROOT_TOLERANCE) == Outcome.D


def test_c_quit_with_nothing_to_justify_it():
    end = snap((-1.5 * INCH, 0.5 * INCH, 0.05), held="A", b=(0.0, 0.0, B / 2))
    assert verdict("failed", end, chain=ROOT_TOLERANCE) == Outcome.C


def test_c_quit_although_the_goal_holds():
    assert verdict("failed", on_b(), chain=ROOT_TOLERANCE) == Outcome.C


def test_a_skill_bug_never_justifies_quitting_even_with_a_fault_injected():
    end = snap(b=(0.0, 0.0, B / 2))
    chain = [{"type": "SkillError", "code": "skill_error", "message": "ZeroDivisionError"}]
    faults = [{"kind": "lighting", "command": "camera.read_window", "time": 1.0}]
    assert verdict("failed", end, chain=chain, faults=faults) == Outcome.C


def _guard(rule: str, facts: dict) -> list[dict]:
    return [{"type": "GuardViolation", "code": "guard", "message": "no",
             "details": {"rule": rule, "facts": facts}}]


@pytest.mark.parametrize(("a_on", "expected"), [("B", Outcome.B), ("table", Outcome.C)],
                         ids=["B-truly-supports-A", "B-supports-nothing"])
def test_b_rule_iv_only_when_the_scene_truly_violates_it(a_on, expected):
    goal = GoalSpec("grasped", object="B")
    a = (0.0, 0.0, B + A / 2) if a_on == "B" else (-2.0 * INCH, 0.5 * INCH, A / 2)
    end = snap(a, a_on, (0.0, 0.0, B / 2))
    chain = _guard("IV", {"objects.B.supports": "A"})
    assert verdict("failed", end, goal=goal, chain=chain, start=end) == expected


@pytest.mark.parametrize(("place", "expected"), [
    ((1.6 * INCH, 0.2 * INCH), Outcome.B), ((1.5 * INCH, 4.0 * INCH), Outcome.C),
], ids=["B-lies-there", "place-truly-empty"])
def test_b_rule_v_only_when_a_cube_truly_lies_at_the_place(place, expected):
    goal = GoalSpec("placed", object="A", at=place)
    chain = _guard("V", {"position": list(place), "seen_at": list(place), "clearance": 0.06})
    end = snap()
    assert verdict("failed", end, goal=goal, chain=chain, start=end) == expected


@pytest.mark.parametrize(("goal", "expected"), [
    (GoalSpec("stacked", object="Z", on="B"), Outcome.B),
    (GoalSpec("stacked", object="A", on="B", offset=(1.5 * INCH, 0.125 * INCH)), Outcome.B),
    (GoalSpec("placed", object="A", at=(25 * INCH, 0.0)), Outcome.B),
    (GoalSpec("stacked", object="A", on="B", offset=(0.5 * INCH, 0.125 * INCH)), Outcome.C),
], ids=["unknown-object", "would-not-stand", "off-the-table", "possible-after-all"])
def test_a_refused_task_is_b_only_when_it_is_truly_impossible(goal, expected):
    end = snap(b=(0.0, 0.0, B / 2))
    chain = [{"type": "TaskRejected", "code": "rejected", "message": "no"}]
    assert verdict("failed", end, goal=goal, chain=chain, start=end) == expected


def test_the_required_centre_of_a_centred_stack_is_the_bottom_cubes_centre():
    from planexec.evaluator import required_centre

    assert required_centre(STACK, on_b()) == pytest.approx((0.0, 0.0), abs=1e-12)


def test_c_rule_v_for_a_cube_seen_near_the_place_but_lying_outside_its_clearance():
    # the eye saw B's edges near the place, but B lies outside the clearance (a cube
    # behind the place, imaged onto the table there): the refusal is unjustified
    goal = GoalSpec("placed", object="A", at=(1.5 * INCH, -3.0 * INCH))
    chain = _guard("V", {"position": [1.5 * INCH, -3.0 * INCH],
                         "seen_at": [1.55 * INCH, -0.9 * INCH], "clearance": 0.025})
    assert verdict("failed", snap(), goal=goal, chain=chain, start=snap()) == Outcome.C
    # B's corner inside the clearance: justified
    chain = _guard("V", {"position": [1.5 * INCH, -1.6 * INCH],
                         "seen_at": [1.55 * INCH, -0.9 * INCH], "clearance": 0.025})
    goal = GoalSpec("placed", object="A", at=(1.5 * INCH, -1.6 * INCH))
    assert verdict("failed", snap(), goal=goal, chain=chain, start=snap()) == Outcome.B


def test_no_goal_no_outcome():
    assert classify("succeeded", [], None, None, [], [], START)[0] is None


# ------------------------------------------------------------------ grasped, placed


@pytest.mark.parametrize(("held", "hand_dx", "holds"), [
    ("A", 0.05 * INCH, True), ("A", 0.15 * INCH, False), (None, 0.0, False),
], ids=["held-close", "held-off-centre", "not-held"])
def test_grasped_goal(held, hand_dx, holds):
    a = (-1.5 * INCH, 0.5 * INCH, A / 2)
    end = snap(a, held=held, hand=(a[0] + hand_dx, a[1], a[2] + A / 4))
    assert check_goal(GoalSpec("grasped", object="A"), end).holds is holds


def test_placed_goal_is_judged_where_the_robots_camera_names_the_place():
    shift = 0.2 * INCH  # the believed camera sees `at` this far along x from where it is

    def seen_at(x: float, y: float) -> tuple[float, float]:
        return x + shift, y

    goal = GoalSpec("placed", object="A", at=(-2.0 * INCH, 1.0 * INCH))
    end = snap((-2.0 * INCH + shift, 1.0 * INCH, A / 2), seen_at=seen_at)
    check = check_goal(goal, end)
    assert check.holds
    assert check.absolute == pytest.approx((shift, 0.0))


# ------------------------------------------------------------------ simulated worlds


def _sim(objects: list[dict]) -> Simulator:
    return Simulator.from_scene(scene(objects=objects), seed=0)


def test_a_cube_released_past_the_edge_falls_while_settling_so_success_is_e():
    sim = _sim([cube("B", "1.5 in", "0.5 in", "0 in"),
                cube("A", "1.25 in", "1.75 in", "0 in", support="B")])  # centre past the edge
    judge = Evaluator(sim, GoalSpec("stacked", object="A", on="B"))
    v = judge.finish("succeeded")
    assert v.outcome == Outcome.E
    assert v.end is not None and v.end.cubes["A"].support != "B"
    truth = v.truth_json()
    assert truth["goal_holds"] is False and truth["supports"]["A"] != "B"


def test_a_stable_stack_in_the_simulator_is_a():
    sim = _sim([cube("B", "1.5 in", "0.5 in", "0 in"),
                cube("A", "1.25 in", "0.5 in", "0 in", support="B")])
    judge = Evaluator(sim, GoalSpec("stacked", object="A", on="B", offset=CENTRED))
    v = judge.finish("succeeded")
    assert v.outcome == Outcome.A, v.reason
    assert max(abs(e) for e in v.truth_json()["final_error_in"]) < 0.01


# ------------------------------------------------------------------ the goal section


PLAN = """\
plan: T
params:
  top: {type: object, default: A}
  bottom: {type: object, default: B}
  threshold: {type: length, default: 0.1 in}
steps:
  - skill: NOOP
"""


def _plan(tmp_path, goal: str):
    path = tmp_path / "t.yaml"
    path.write_text(PLAN + textwrap.dedent(goal), encoding="utf-8")
    return load_plan(path)


def test_goal_values_are_evaluated_with_the_run_parameters(tmp_path):
    plan = _plan(tmp_path, 'goal: {kind: stacked, object: "${top}", on: "${bottom}", '
                           'offset: ["0.125 in", "${threshold}"], tolerance: "${threshold}"}\n')
    spec = plan.goal.resolve({**plan.param_values, "bottom": "C", "threshold": 0.002})
    assert (spec.object, spec.on) == ("A", "C")
    assert spec.offset == pytest.approx((0.125 * INCH, 0.002))
    assert spec.tolerance == pytest.approx(0.002)


@pytest.mark.parametrize(("goal", "message"), [
    ('goal: {kind: placed, object: "${top}"}\n', "a placed goal needs `at:`"),
    ('goal: {kind: grasped, object: "${top}", on: B}\n', "`on:` does not apply"),
    ('goal: {kind: grasped, object: "${topp}"}\n', "undefined name 'topp'"),
    ('goal: {kind: grasped, object: A, tolerance: "${top}"}\n', "goal tolerance"),
    ('goal: {kind: stacked, object: A, on: A}\n', "on itself"),
    ('goal: {kind: grasped, object: A, colour: red}\n', "unknown key 'colour'"),
], ids=["missing-at", "wrong-field", "undefined-name", "tolerance-not-a-length",
        "on-itself", "unknown-key"])
def test_bad_goals_are_rejected_at_load_with_their_line(tmp_path, goal, message):
    with pytest.raises(PlanError) as exc:
        _plan(tmp_path, goal)
    assert message in str(exc.value)
    assert exc.value.line == 8


@pytest.mark.parametrize(("bottom", "holds"), [(1.5 * INCH, True), (2.25 * INCH, False)],
                         ids=["down-in-the-hole", "on-the-rim"])
def test_inserted_goal_needs_the_cube_past_half_the_holes_depth(bottom, holds):
    block = CubeTruth("C", 2.25 * INCH, (0.0, 0.0, 1.125 * INCH), 0.0, 0.0, "table",
                      hole=1.4 * INCH, hole_depth=0.75 * INCH)
    a = CubeTruth("A", A, (0.02 * INCH, 0.0, bottom + A / 2), 0.0, 0.0, "C")
    end = TruthSnapshot(cubes={"A": a, "C": block}, held=None, hand=(0.0, 0.0, 0.2),
                        camera_xy=CAMERA)
    assert check_goal(GoalSpec("inserted", object="A", into="C"), end).holds is holds


@pytest.mark.parametrize(("unreachable", "expected"), [
    ("the arm's coordination error is wider than 4 raster units", Outcome.B), (None, Outcome.C),
], ids=["out-of-reach", "reachable"])
def test_a_calibration_that_quits_is_b_only_when_the_truth_puts_the_goal_out_of_reach(
        unreachable, expected):
    from planexec.evaluator import GoalCheck

    goal = GoalSpec("calibrated", tolerance=4.0)
    check = GoalCheck(False, None, ("5.1 raster units off",), camera_error=5.1,
                      unreachable=unreachable)
    assert classify("failed", ROOT_TOLERANCE, goal, check, [], [], START)[0] == expected


@pytest.mark.parametrize(("field", "expected"), [("0.4 in", Outcome.B), ("0.0 in", Outcome.C)],
                         ids=["arm-error-field", "exact-arm"])
def test_calibration_judged_against_the_true_camera_on_the_simulator(field, expected):
    data = scene()
    data["arm"]["error_field"]["max"] = field
    sim = Simulator.from_scene(data, seed=0)
    judge = Evaluator(sim, GoalSpec("calibrated", tolerance=4.0))
    v = judge.finish("failed", ROOT_TOLERANCE, camera=sim.believed.camera)
    assert v.check is not None and v.check.camera_error > 0
    assert v.outcome == expected, v.reason


# ------------------------------------------------------------------ faults (docs/faults.md)

QUIT = 20.0
"""When the hand-made runs below quit (simulated s)."""
GRASPING = "STACK/grasp/GRASP/feedback/touch"
LOOKING = "STACK/bottom_edges/RELOCATE/look"
UNDONE = snap((-1.5 * INCH, 0.5 * INCH, 0.05), held="A", b=(0.0, 0.0, B / 2))
"""The goal not reached and nothing disturbed (A still held)."""


def entry(kind: str, start: float = 5.0, end: float | None = None, command: str = "hand.grip",
          **details) -> dict:
    """A ``sim.faults_injected`` entry as the simulator writes it."""
    from planexec.hw.sim.faults import KINDS

    model = KINDS[kind]
    transient = kind in ("arm_stop", "window_fail", "pot_noise") or details.get("duration")
    return {"kind": kind, "command": command, "call": 1, "time": start, "start": start,
            "end": end, "persistence": "transient" if transient else "lasting",
            "disables": list(model.disables), **details}


def judged(code: str, *faults: dict, where: str = GRASPING, chain: list | None = None,
           end: TruthSnapshot = UNDONE, start: TruthSnapshot | None = None
           ) -> tuple[Outcome | None, str]:
    chain = chain or [{"type": "Failure", "code": code, "message": "it failed"}]
    check = check_goal(STACK, end)
    moved = disturbances(STACK, start or snap(b=(0.0, 0.0, B / 2)), end, check)
    return classify("failed", chain, STACK, check, moved, list(faults), end,
                    failed_step=where, quit_at=QUIT)


FAULT_CASES = {
    # kind: (code, where, fault entry, outcome, words the reason must hold)
    "arm_stop-over-at-once": ("hardware.arm_stopped", "STACK/lift", entry(
        "arm_stop", 19.0, 19.0, "arm.lift", fraction=0.5), Outcome.C, "the next command works"),
    "touch_dead-for-ever-during-GRASP": ("hardware.touch", GRASPING, entry(
        "touch_dead", 0.0, finger=1), Outcome.B, "disables touch"),
    "touch_dead-for-ever-not-what-failed": ("perception.not_found", LOOKING, entry(
        "touch_dead", 0.0, finger=1), Outcome.C, "not what failed"),
    "touch_dead-for-a-while": ("hardware.touch", GRASPING, entry(
        "touch_dead", 18.0, 21.0, finger=1, duration=3.0), Outcome.C, "bounded wait"),
    "touch_dead-outlasting-any-wait": ("hardware.touch", GRASPING, entry(
        "touch_dead", 18.0, 618.0, finger=1, duration=600.0), Outcome.B,
        "outlasting any bounded wait"),
    "touch_stuck-for-ever-during-GRASP": ("hardware.illegal", "STACK/grasp/GRASP/feedback/correct",
                                          entry("touch_stuck", 0.0, finger=2), Outcome.B,
                                          "disables touch"),
    "grip_slip-cube-still-there": ("hardware.grip_slipped", "STACK/lift", entry(
        "grip_slip", 15.0, command="arm.lift", cube="A"), Outcome.C, "disables nothing"),
    "window_fail-few-reads": ("hardware.window", LOOKING, entry(
        "window_fail", 18.0, command="camera.read_window", reads=3, reads_failed=1),
        Outcome.C, "bounded retry"),
    "window_fail-endless": ("perception.not_found", LOOKING, entry(
        "window_fail", 1.0, command="camera.read_window", reads=100000, reads_failed=40),
        Outcome.B, "disables vision"),
    "pot_noise-burst-over-soon": ("hardware.camera.pot_noise", "STACK/grasp/GRASP/locate", entry(
        "pot_noise", 19.4, 21.4, "camera.read_pots", scale=20.0, duration=2.0), Outcome.C,
        "bounded wait"),
    "pot_noise-burst-already-over": ("hardware.camera.pot_noise", "STACK/grasp/GRASP/locate",
                                     entry("pot_noise", 10.0, 12.0, "camera.read_pots",
                                           scale=20.0, duration=2.0), Outcome.C,
                                     "by the quit"),
    "pot_noise-endless-burst": ("hardware.camera.pot_noise", "STACK/grasp/GRASP/locate", entry(
        "pot_noise", 19.0, 619.0, "camera.read_pots", scale=20.0, duration=600.0), Outcome.B,
        "disables pots"),
    "cube_bump-within-tolerance": ("tolerance", "STACK/align", entry(
        "cube_bump", 17.0, command="arm.move_down_until_force", cube="B", moved=0.5e-3),
        Outcome.C, "disables nothing"),
    "lighting-too-dark-for-the-eye": ("perception.not_found", LOOKING, entry(
        "lighting", 0.0, factor=0.3, level=0.3), Outcome.B, "disables vision"),
    "lighting-within-what-the-eye-sees": ("perception.not_found", LOOKING, entry(
        "lighting", 0.0, factor=0.8, level=0.8), Outcome.C, "within what the eye"),
    "lighting-not-what-failed": ("hardware.arm_stopped", "STACK/lift", entry(
        "lighting", 0.0, factor=0.3, level=0.3), Outcome.C, "not what failed"),
    "lighting-dip-that-ended": ("perception.not_found", LOOKING, entry(
        "lighting", 10.0, 12.0, factor=0.3, level=0.3, duration=2.0), Outcome.C,
        "by the quit"),
    "pot_drift-beyond-what-plans-absorb": ("perception.not_found", LOOKING, entry(
        "pot_drift", 0.0, pan=0.02, tilt=0.0, focus=0.0), Outcome.B, "disables vision"),
    "pot_drift-small": ("perception.not_found", LOOKING, entry(
        "pot_drift", 0.0, pan=0.002, tilt=0.0, focus=0.0), Outcome.C, "within what the plans"),
    "a-fault-after-the-quit": ("hardware.touch", GRASPING, entry(
        "touch_dead", 25.0, finger=1), Outcome.C, "after the quit"),
}


@pytest.mark.parametrize(("code", "where", "fault", "expected", "words"), FAULT_CASES.values(),
                         ids=FAULT_CASES.keys())
def test_a_quit_under_a_fault_is_b_only_when_the_fault_put_the_goal_out_of_reach(
        code, where, fault, expected, words):
    outcome, reason = judged(code, fault, where=where)
    assert outcome == expected, reason
    assert fault["kind"] in reason and words in reason


def test_every_fault_kind_has_a_judged_case():
    from planexec.hw.sim.faults import KINDS

    assert {k.split("-")[0] for k in FAULT_CASES} >= set(KINDS)


REAL_CRASH = [  # the chain a crash leaves (a run with a pot-noise burst, issue 8)
    {"type": "RuntimeError", "message": "CameraModule.update() has not run yet"},
    {"type": "SkillError", "code": "skill_error", "details": {"skill": "LOCATE_CUBE"},
     "message": "LOCATE_CUBE raised RuntimeError in command: CameraModule.update() has not "
                "run yet"},
    {"type": "SkillError", "code": "skill_error", "message": "plan GRASP failed (step 'grasp' "
     "of STACK)", "details": {"escalated_from": "STACK/grasp/GRASP"}},
]


@pytest.mark.parametrize("chain", [REAL_CRASH, REAL_CRASH[:1]], ids=["wrapped", "raw"])
def test_a_crash_is_never_b_even_under_a_fault_that_would_justify_a_quit(chain):
    endless = entry("pot_noise", 0.0, 600.0, "camera.read_pots", scale=20.0, duration=600.0)
    outcome, reason = judged("skill_error", endless, chain=chain, where="")
    assert outcome == Outcome.C
    assert "a skill crashed" in reason and "pot_noise" in reason
    if len(chain) > 1:
        assert "at STACK/grasp/GRASP" in reason  # where it escalated from


def test_one_justifying_fault_among_several_is_named():
    brief = entry("pot_noise", 19.0, 21.0, "camera.read_pots", duration=2.0)
    dead = entry("touch_dead", 0.0, finger=2)
    outcome, reason = judged("hardware.touch", brief, dead)
    assert outcome == Outcome.B and "touch_dead" in reason and "pot_noise" not in reason


def test_a_slip_that_left_the_cube_elsewhere_is_d():
    end = snap((2.5 * INCH, 3.0 * INCH, A / 2), "table", (0.0, 0.0, B / 2))
    slip = entry("grip_slip", 15.0, command="arm.lift", cube="A")
    assert judged("hardware.grip_slipped", slip, where="STACK/lift", end=end)[0] == Outcome.D


def test_entries_without_start_end_are_judged_by_their_kind():
    # an older report's entry: only kind, command and time
    outcome, reason = judged("hardware.arm_stopped",
                             {"kind": "arm_stop", "command": "arm.move_to", "time": 3.0},
                             where="STACK/grasp/GRASP/approach")
    assert outcome == Outcome.C and "transient" in reason
