"""Hand-eye coordination memory across runs (thesis 5.1.5): ``planexec run --world-state``.

The same plan twice, on fresh simulators of the same scene (the same arm and camera;
other repeatability noise and scene analysis): the second run starts from the
square corrections and the h.t.c. the first one learned and needs fewer feedback loops.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
import yaml
from memory_support import GRASP_RELEASE, RunStats, memory_scene, run_once, stack_runs
from sim_scenes import scene

from planexec import memory
from planexec.errors import WorldStateError
from planexec.hw.sim import Simulator
from planexec.perception.calibration import model_disagreement
from planexec.units import INCH
from planexec.world import ObjectState, Pose, WorldModel

DATA = Path(__file__).resolve().parents[1] / "planexec" / "data"
CALIBRATE = DATA / "plans" / "calibrate.yaml"
DRIFTED = DATA / "scenes" / "drifted.yaml"
FIELD_SEED = 4
"""A coordination error of about 0.33 in at cube A: the first grasp needs a correction."""


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, object]:
    folder = tmp_path_factory.mktemp("memory")
    plan = folder / "plan.yaml"
    plan.write_text(GRASP_RELEASE, encoding="utf-8")
    scene_file = folder / "scene.yaml"
    scene_file.write_text(yaml.safe_dump(memory_scene(FIELD_SEED)), encoding="utf-8")
    state = folder / "world.json"
    first = run_once(plan, scene_file, 40, state, folder / "first.jsonl")
    saved = json.loads(state.read_text(encoding="utf-8"))
    second = run_once(plan, scene_file, 41, state, folder / "second.jsonl")
    return {"first": first, "second": second, "saved": saved}


def test_the_second_run_needs_fewer_feedback_cycles(runs: dict[str, object]) -> None:
    first, second = runs["first"], runs["second"]
    assert first.exit_code == 0 and second.exit_code == 0
    assert first.corrections >= 1
    assert second.corrections < first.corrections
    assert second.loops < first.loops          # the brief's measure: loop iterations
    assert second.first_error_in < 0.1 < first.first_error_in


def test_the_first_run_saves_the_htc_of_the_released_cube(runs: dict[str, object]) -> None:
    a = runs["saved"]["objects"]["A"]
    assert a["htc_known"] and not runs["saved"]["held"]
    # the h.t.c. differ from the c.t.c. by the coordination error the feedback removed
    assert math.hypot(a["htc"]["x"] - a["ctc"]["x"], a["htc"]["y"] - a["ctc"]["y"]) > 0.1 * INCH


def test_the_second_run_moves_by_the_saved_htc(runs: dict[str, object]) -> None:
    htc = runs["saved"]["objects"]["A"]["htc"]
    x, y = runs["second"].approach
    assert (x, y) == pytest.approx((htc["x"], htc["y"]), abs=1e-6)


def test_the_saved_square_corrections_spare_the_rule_iii_recovery(
        runs: dict[str, object]) -> None:
    known = [k for k, sq in runs["saved"]["squares"].items() if sq["known"]]
    assert known
    assert runs["first"].recoveries >= 1      # FIND_CORRECTIONS over the cube's square
    assert runs["second"].recoveries == 0
    assert runs["second"].skill_calls < runs["first"].skill_calls


# ------------------------------------------------------------------ memory.adopt


def world_with_a(ctc: tuple[float, float], htc: tuple[float, float] | None = None,
                 status: str = "fresh") -> WorldModel:
    obj = ObjectState(name="A", size=1.25 * INCH, ctc=Pose(x=ctc[0], y=ctc[1]),
                      ctc_status=status, htc=Pose(x=htc[0], y=htc[1]) if htc else None,
                      htc_known=htc is not None)
    return WorldModel.from_objects([obj])


@pytest.mark.parametrize(("now", "taken"), [
    ((0.02 * INCH, 0.0), True),          # the same place, seen by the same camera
    ((2.0 * INCH, 0.0), False),          # moved since
], ids=["in-place", "moved"])
def test_an_htc_a_whole_coordination_error_away_is_kept_in_place(
        now: tuple[float, float], taken: bool) -> None:
    saved = world_with_a((0.0, 0.0), htc=(0.55 * INCH, 0.0))
    world = world_with_a(now)
    with world.transaction("run", "start"):
        got = memory.adopt(world, saved)
    assert (got == ["A"]) is taken
    assert world.object("A").htc_known is taken


def test_without_a_fresh_saved_ctc_the_htc_is_compared_within_the_coordination_error() -> None:
    saved = world_with_a((5 * INCH, 0.0), htc=(0.5 * INCH, 0.0), status="unknown")
    near, far = world_with_a((0.0, 0.0)), world_with_a((3 * INCH, 0.0))
    with near.transaction("run", "start"), far.transaction("run", "start"):
        assert memory.adopt(near, saved) == ["A"]
        assert memory.adopt(far, saved) == []


def test_square_corrections_are_adopted() -> None:
    saved = world_with_a((0.0, 0.0))
    with saved.transaction("t", "t"):
        saved.set_square_correction(3, 4, 1.5, -2.0)
    world = world_with_a((0.0, 0.0))
    with world.transaction("run", "start"):
        memory.adopt(world, saved)
    sq = world.state.squares["3,4"]
    assert sq.known and (sq.dx, sq.dy) == (1.5, -2.0)


# ------------------------------------------------------------- the camera model


def drifted_sim(seed: int = 0) -> Simulator:
    data = scene()
    data["camera"]["drift"] = {"pan_pot_offset": "12 mrad", "tilt_pot_offset": "-10 mrad"}
    return Simulator.from_scene(data, seed=seed)


def test_the_camera_model_round_trips_next_to_the_world_state(tmp_path: Path) -> None:
    sim = drifted_sim()
    state = tmp_path / "ws.json"
    assert memory.load(state) is None
    memory.save(state, WorldModel.empty(), sim.truth.camera_params())
    assert memory.camera_path(state).name == "ws.json.camera.json"
    mem = memory.load(state)
    assert mem is not None and mem.camera == sim.truth.camera_params()


def test_a_bad_camera_file_names_itself(tmp_path: Path) -> None:
    path = tmp_path / "ws.json.camera.json"
    path.write_text("{\"p\": 3}", encoding="utf-8")
    with pytest.raises(WorldStateError, match="ws.json.camera.json"):
        memory.load_camera(path)


def test_the_scene_analysis_is_restated_with_a_better_camera_model() -> None:
    sim = drifted_sim()
    better = memory.with_camera(sim.believed, sim.truth.camera_params(),
                                sim.camera.read_pots())
    assert better.camera.focal_length == sim.believed.camera.focal_length
    for old, new in zip(sim.believed.objects, better.objects, strict=True):
        true = sim.truth.cube_poses()[old.name].centre
        before = math.hypot(old.x - true[0], old.y - true[1])
        after = math.hypot(new.x - true[0], new.y - true[1])
        assert before > 0.3 * INCH and after < 0.05 * INCH


# ------------------------------------------------ stacking on a cube grasped before


@pytest.fixture(scope="module")
def stacks(tmp_path_factory: pytest.TempPathFactory) -> tuple[RunStats, RunStats, RunStats]:
    return stack_runs(tmp_path_factory.mktemp("stack"), field_seed=3, seed=3)


def test_stacking_on_a_cube_grasped_in_an_earlier_run_starts_closer(
        stacks: tuple[RunStats, RunStats, RunStats]) -> None:
    alone, learned, after = stacks
    assert alone.exit_code == 0 and learned.exit_code == 0 and after.exit_code == 0
    # 5.1.5 a: "the initial error in stacking is smaller if the supporting object has
    # already been grasped once"
    assert after.first_error("STACK/feedback/measure") < 0.1 \
        < alone.first_error("STACK/feedback/measure")
    assert after.loops_of("STACK/feedback") < alone.loops_of("STACK/feedback")


# --------------------------------------------- a calibrated camera model persists


@pytest.fixture(scope="module")
def after_calibration(tmp_path_factory: pytest.TempPathFactory) -> dict[str, object]:
    """calibrate.yaml on drifted.yaml (a camera some 20 raster units off, an arm accurate
    to 0.1 in), then GRASP_RELEASE from the state it saved, and GRASP_RELEASE from
    nothing, on fresh simulators of that scene."""
    folder = tmp_path_factory.mktemp("calibrated")
    plan = folder / "grasp_release.yaml"
    plan.write_text(GRASP_RELEASE, encoding="utf-8")
    state = folder / "world.json"
    calibrate = run_once(CALIBRATE, DRIFTED, 5, state, folder / "calibrate.jsonl",
                         ("-p", "focus=false"))
    camera = memory.load_camera(memory.camera_path(state))
    grasp = run_once(plan, DRIFTED, 6, state, folder / "grasp.jsonl")
    alone = run_once(plan, DRIFTED, 6, folder / "nothing.json", folder / "alone.jsonl")
    return {"calibrate": calibrate, "camera": camera, "grasp": grasp, "alone": alone,
            "sim": Simulator.from_scene(DRIFTED, seed=6)}


def test_the_calibrated_camera_model_is_saved_with_the_world_state(
        after_calibration: dict[str, object]) -> None:
    assert after_calibration["calibrate"].exit_code == 0
    camera = after_calibration["camera"]
    sim = after_calibration["sim"]
    assert camera is not None
    assert model_disagreement(sim.believed.camera, sim.truth.camera_params()) > 15
    assert model_disagreement(camera, sim.truth.camera_params()) < 4    # 6.3.1


def test_the_next_run_sees_the_cubes_through_the_calibrated_model(
        after_calibration: dict[str, object]) -> None:
    grasp, alone = after_calibration["grasp"], after_calibration["alone"]
    assert grasp.exit_code == 0 and alone.exit_code == 0
    assert alone.first_error_in > 0.2            # the drifted camera misplaces the cube
    assert grasp.first_error_in < 0.5 * alone.first_error_in
    assert grasp.corrections < alone.corrections
