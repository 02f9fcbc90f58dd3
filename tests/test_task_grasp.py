"""GRASP (thesis 5.2) end to end on the DART simulator: the real plan, skills and
perception; truth is read only here, to score the run."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from grasp_support import run_plan_on_sim
from sim_scenes import cube, scene

from planexec.hw.protocols import GripResult
from planexec.units import INCH

SCENES = Path(__file__).resolve().parents[1] / "planexec" / "data" / "scenes"


def _moved(name: str, x: str, y: str, yaw: str, size: str = "1.25 in") -> dict:
    other = cube("B", "1.50 in", "6 in", "-3 in", yaw="5 deg") if name == "A" else \
        cube("A", "1.25 in", "-6 in", "3 in", yaw="-5 deg")
    return scene(objects=[cube(name, size, x, y, yaw=yaw), other])


CASES = {
    "default-A": (SCENES / "default.yaml", "A", 0),
    "default-B": (SCENES / "default.yaml", "B", 1),
    "A-right-yaw-30": (_moved("A", "4 in", "3 in", "-30 deg"), "A", 2),
    "A-left-near-yaw-40": (_moved("A", "-5 in", "-3 in", "40 deg"), "A", 3),
    "B-far-yaw-0": (_moved("B", "-2 in", "6 in", "0 deg", "1.50 in"), "B", 4),
}


@pytest.mark.parametrize("case", list(CASES), ids=list(CASES))
def test_grasp_holds_the_cube_centred_without_pushing_it(case: str) -> None:
    where, name, seed = CASES[case]
    run = run_plan_on_sim("grasp", where, seed=seed, params={"cube": name})
    assert str(run.report.status) == "succeeded", run.report.failure
    assert run.sim.truth.held_cube() == name
    assert run.world.held == name and run.world.object(name).firmly_held
    assert run.true_grasp_error(name) < 0.1 * INCH
    # 5.2: the cube is moved by the grasp less than the feedback tolerance
    assert run.cube_moved(name) < 0.1 * INCH
    assert 1 <= run.loops("GRASP/feedback") <= 6


def test_journal_sets_wm1_before_the_close_and_wm12_only_after_it() -> None:
    run = run_plan_on_sim("grasp", SCENES / "default.yaml")
    (grip_seq,) = [r["seq"] for r in run.hardware("grip")]
    held = [seq for seq, e in run.ops("set_held") if e["args"]["object"] == "A"]
    firm = [seq for seq, e in run.ops("set_firmly_held") if e["args"]["value"]]
    assert held and held[0] < grip_seq
    assert firm and firm[0] > grip_seq
    assert [e["phase"] for _, e in run.ops("set_held")] == ["before"]


class _HalfGrip:
    """A hand whose grip closes on the cube but reports no force (a grip that fails
    halfway: the fingers moved, maybe the cube too)."""

    def __init__(self, hand: object) -> None:
        self._hand = hand

    def __getattr__(self, name: str) -> object:
        return getattr(self._hand, name)

    def grip(self, force_threshold: float) -> GripResult:
        res = self._hand.grip(force_threshold)  # type: ignore[attr-defined]
        self._hand.open_to(res.opening + 0.2 * INCH)  # type: ignore[attr-defined]
        return GripResult(False, res.opening + 0.2 * INCH)


def test_a_grip_that_fails_halfway_leaves_wm1_set_and_wm12_unset() -> None:
    run = run_plan_on_sim("grasp", SCENES / "default.yaml", hand=_HalfGrip)
    assert str(run.report.status) == "failed"
    assert run.report.failure["code"] == "hardware.grip_failed"
    assert run.world.held == "A"
    assert not run.world.object("A").firmly_held
    assert not run.ops("set_firmly_held") or all(
        not e["args"]["value"] for _, e in run.ops("set_firmly_held"))


MOTIONS = {"move_to", "move_incremental", "lift", "move_down_until_force", "open_to",
           "close_until_touch", "grip"}


@pytest.mark.parametrize(("seed", "step"), [(0, "GRASP/centring/centre"),
                                            (2, "GRASP/feedback/correct")],
                         ids=["centring", "feedback"])
def test_an_arm_stop_during_a_correcting_move_is_measured_again_not_repeated(
        seed: int, step: str) -> None:
    faults = {"faults": [{"kind": "arm_stop", "command": "move_incremental",
                          "occurrence": 1, "at_fraction": 0.5}]}
    run = run_plan_on_sim("grasp", SCENES / "default.yaml", seed=seed, faults=faults)
    assert run.sim.faults_injected, "the scene must need a correction for this test"
    assert str(run.report.status) == "succeeded", run.report.failure
    stopped = next(r for r in run.kinds("hardware") if r.get("error") == "hardware.arm_stopped")
    assert stopped["command"] == "move_incremental" and stopped["step"] == step
    later = [r for r in run.records if r["seq"] > stopped["seq"]]
    motions = [r for r in later if r["kind"] == "hardware" and r["command"] in MOTIONS]
    # not the same incremental move again: the hand opens and the error is measured anew
    assert motions[0]["command"] == "open_to"
    again = next((r["seq"] for r in motions if r["command"] == "move_incremental"), math.inf)
    assert any(r["kind"] in ("grasp_error", "hand_offset") and r["seq"] < again for r in later)
    decisions = [d for d in run.kinds("decision") if d["step"] == step]
    assert [d["action"] for d in decisions] == ["recover"]
    assert run.true_grasp_error("A") < 0.1 * INCH


def test_rule_iv_refuses_to_grasp_a_cube_that_supports_another() -> None:
    run = run_plan_on_sim("grasp", SCENES / "stacked.yaml", params={"cube": "B"})
    assert str(run.report.status) == "failed"
    broken = [r for r in run.kinds("guard") if r.get("rule") == "IV" and not r["ok"]]
    assert broken and broken[0]["violation"]["facts"] == {"objects.B.supports": "A"}
    assert not run.hardware("move_to"), "the arm must not move towards a supporting cube"
    assert run.sim.truth.held_cube() is None


def test_rule_iii_recovery_finds_the_square_corrections_then_grasps() -> None:
    run = run_plan_on_sim("grasp", SCENES / "default.yaml")
    recover = [d for d in run.kinds("decision") if "find_corrections" in str(d)]
    assert recover, "rule III must route to the find_corrections recovery"
    looks = [r for r in run.kinds("find_hand")]
    assert "FIND_CORRECTIONS" in looks[0]["step"] and not looks[0]["corrected"]
    # 5.1.5 b: later sightings over that square use the stored corrections
    assert looks[1:] and all(r["corrected"] for r in looks[1:])
    assert all(r["windows_read"] <= looks[0]["windows_read"] for r in looks[1:])
    x, y = (run.world.object("A").ctc.x, run.world.object("A").ctc.y)
    assert run.world.square(x, y).known
    assert str(run.report.status) == "succeeded"


REGRASP = """
plan: REGRASP
steps:
  - {id: first, plan: grasp}
  - {id: release, skill: UNGRASP}
  - {id: second, plan: grasp}
"""


def test_a_second_grasp_uses_the_stored_htc_and_corrections(tmp_path: Path) -> None:
    plan = tmp_path / "regrasp.yaml"
    plan.write_text(REGRASP, encoding="utf-8")
    run = run_plan_on_sim(plan, SCENES / "worst_case.yaml", seed=1)
    assert str(run.report.status) == "succeeded", run.report.failure
    a = run.world.object("A")
    assert a.htc_known and run.world.held == "A"
    moves = [r for r in run.kinds("moveto") if r["step"] == "REGRASP/second/GRASP/approach"]
    # 5.1.5 a: over the cube by its h.t.c. (where the corrected hand was), not its c.t.c.
    assert moves and abs(moves[0]["x"] - a.htc.x) < 1e-9 and abs(moves[0]["x"] - a.ctc.x) > 0
    # the hand arrives nearer the cube: the first sighting's offset is smaller
    offsets = {k: [r["error"] for r in run.kinds("hand_offset") if f"/{k}/" in r["step"]]
               for k in ("first", "second")}
    first = max(abs(v) for v in offsets["first"][0])
    second = max(abs(v) for v in offsets["second"][0])
    assert second < first / 2 and second < 0.2 * INCH
    assert len(offsets["second"]) <= len(offsets["first"])
    # 5.1.5 b: no recovery the second time, the corrections are known
    assert not [d for d in run.kinds("decision") if "/second/" in d["step"]]


class _BlindWhileHigh:
    """A camera whose window reads see nothing while the hand is still at its start
    height (the cube's corner hidden, say): LOCATE_CUBE at the start of GRASP fails."""

    def __init__(self, sim: object) -> None:
        self._sim = sim
        self._camera = sim.camera  # type: ignore[attr-defined]

    def __getattr__(self, name: str) -> object:
        return getattr(self._camera, name)

    def read_window(self, window: object, clips: object) -> object:
        out = self._camera.read_window(window, clips)
        if self._sim.truth.hand_pose().z > 6 * INCH:  # type: ignore[attr-defined]
            out = out * 0 + out.min()
        return out


def test_a_cube_not_found_again_keeps_its_estimate_and_is_grasped() -> None:
    run = run_plan_on_sim("grasp", SCENES / "default.yaml", camera=_BlindWhileHigh)
    failed = [f for f in run.kinds("failure") if f["step"] == "GRASP/locate"]
    assert failed and failed[0]["failure"]["code"] == "perception.not_found"
    assert any("keep_estimate" in d["reason"] for d in run.kinds("decision"))
    assert str(run.report.status) == "succeeded", run.report.failure
    assert run.true_grasp_error("A") < 0.1 * INCH


@pytest.mark.parametrize(("occurrence", "step"), [
    (1, "GRASP/approach/FIND_CORRECTIONS/over"), (2, "GRASP/approach")],
    ids=["recovery-move", "approach"])
def test_a_transient_arm_stop_during_moveto_is_retried(occurrence: int, step: str) -> None:
    faults = {"faults": [{"kind": "arm_stop", "command": "move_to",
                          "occurrence": occurrence, "at_fraction": 0.5}]}
    run = run_plan_on_sim("grasp", SCENES / "default.yaml", faults=faults)
    assert run.sim.faults_injected
    stopped = [r for r in run.kinds("hardware") if r.get("error") == "hardware.arm_stopped"]
    assert [r["step"] for r in stopped] == [step]
    retries = [d for d in run.kinds("decision") if d["step"] == step
               and d["failure"] == "hardware.arm_stopped"]
    assert [d["action"] for d in retries] == ["retry"]
    assert str(run.report.status) == "succeeded", run.report.failure
    assert run.true_grasp_error("A") < 0.1 * INCH
