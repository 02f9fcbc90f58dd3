"""INSERT (thesis 5.4, last part) on the DART simulator, and the holed block it needs."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml
from task_runs import DATA, judged, skills_called

from planexec.errors import SceneError
from planexec.hw.sim import Simulator
from planexec.hw.sim.scene import load_scene
from planexec.hw.sim.world import block_parts
from planexec.units import INCH

INSERT_SCENE = DATA / "scenes" / "insert.yaml"


def scene_dict() -> dict:
    return copy.deepcopy(yaml.safe_load(INSERT_SCENE.read_text(encoding="utf-8")))


def test_a_holed_block_is_a_floor_and_four_walls_around_the_pocket() -> None:
    s, hole, depth = 2.25 * INCH, 1.45 * INCH, 0.6 * INCH
    parts = block_parts(s, hole, depth)
    assert len(parts) == 5
    volume = sum(float(np.prod(e)) for e, _ in parts)
    assert volume == pytest.approx(s ** 3 - hole ** 2 * depth)
    for extent, offset in parts:               # all inside the block's outline
        assert np.all(np.abs(offset) + np.asarray(extent) / 2 <= s / 2 + 1e-12)
    assert block_parts(s) == [((s, s, s), (0.0, 0.0, 0.0))]


@pytest.mark.parametrize(("key", "value", "words"), [
    ("hole", "2.2 in", "walls"), ("hole_depth", "2.2 in", "floor")])
def test_a_hole_that_leaves_no_block_is_a_scene_error(key: str, value: str,
                                                      words: str) -> None:
    data = scene_dict()
    data["objects"][1][key] = value
    with pytest.raises(SceneError, match=words):
        load_scene(data)


def test_a_cube_dropped_over_the_hole_falls_into_it() -> None:
    """The pocket is real in DART: a cube let go above its centre ends on its floor."""
    data = scene_dict()
    data["objects"][0].update(position=["2.5 in", "0 in"], support="C", yaw="-12 deg")
    data["objects"].reverse()                  # a support is listed before what it holds
    sim = Simulator.from_scene(data, seed=0)
    sim.step(1.0)
    bottom = sim.truth.cube_poses()["A"].centre[2] - 0.625 * INCH
    assert bottom == pytest.approx(2.25 * INCH - 0.6 * INCH, abs=0.02 * INCH)


def test_insert_on_the_insert_scene() -> None:
    run, rig = judged("insert", INSERT_SCENE, seed=0)
    assert str(run.verdict.outcome) == "a", run.verdict.reason
    err = run.verdict.check.error
    assert abs(err[0]) < 0.1 * INCH and abs(err[1]) < 0.1 * INCH
    a = rig.world.object("A")
    assert rig.world.held is None and a.support == "C" and a.stable
    called = [s for _, s in skills_called(run)]
    # every PUTDOWN on the block is followed by the check of how far it lowered
    downs = [i for i, s in enumerate(called) if s == "PUTDOWN" and i > called.index("GRIP")]
    assert downs and all(called[i + 1] == "LOWERED" for i in downs)


@pytest.mark.parametrize(("params", "words"), [
    ({"into": "Q"}, "no object 'Q'"), ({"top": "C", "into": "A"}, "cannot go into")])
def test_impossible_inserts_are_refused_before_the_arm_moves(params: dict[str, str],
                                                            words: str) -> None:
    run, _ = judged("insert", INSERT_SCENE, seed=0, **params)
    root = run.report.chain[0]
    assert root["code"] == "rejected" and words in root["message"]
    assert [s for _, s in skills_called(run)] == ["CHECK_TASK"]
