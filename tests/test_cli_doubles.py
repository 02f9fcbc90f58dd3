"""``--hardware none`` tries a plan's control flow on test doubles: the world model starts
from the scene's believed estimates (the robot's own scene analysis, never the truth), or
from ``--world FILE``; a bundled plan runs to an end instead of failing at once with
"no 'A' in the world model"."""

from __future__ import annotations

import json

from planexec.cli import main
from planexec.world import WorldModel


def _records(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_a_bundled_plan_runs_on_test_doubles_from_the_scenes_believed_objects(tmp_path,
                                                                              capsys):
    trace = tmp_path / "t.jsonl"
    assert main(["run", "stack", "--hardware", "none", "--trace", str(trace)]) == 1
    cap = capsys.readouterr()
    assert "on test doubles (world: default.yaml's believed objects)" in cap.err
    assert "no object" not in cap.out and "world model" not in cap.out
    records = _records(trace)
    start = next(r for r in records if r["kind"] == "world_start")
    assert sorted(start["state"]["objects"]) == ["A", "B"]
    ends = {r["step"]: r for r in records if r["kind"] == "step_end"}
    assert ends["STACK/check"]["outcome"] == "ok"  # CHECK_TASK judged A onto B
    assert records[-1]["kind"] == "run_end"  # the control flow ran to its end
    assert "root cause: [skill_error] this run has no believed camera model" in cap.out


def test_another_scene_gives_its_own_believed_objects(tmp_path, capsys):
    trace = tmp_path / "t.jsonl"
    main(["run", "-q", "insert", "--hardware", "none", "--scene", "insert",
          "--trace", str(trace)])
    start = next(r for r in _records(trace) if r["kind"] == "world_start")
    assert "C" in start["state"]["objects"]


def test_world_file_gives_the_doubles_world(tmp_path, capsys):
    world = tmp_path / "w.json"
    WorldModel.from_objects([{"name": "B", "size": 0.0381}]).save(world)
    assert main(["run", "-q", "stack", "--hardware", "none", "--world", str(world)]) == 2
    assert "parameter 'top' (its default): 'A' is not an object in the scene; its " \
           "objects: B" in capsys.readouterr().err
    assert main(["run", "-q", "stack", "--world", str(world)]) == 2
    assert "--world is for --hardware none" in capsys.readouterr().err


def test_the_shipped_believed_objects_are_the_simulators_scene_analysis():
    """planexec/data/believed/*.yaml are what the simulator's scene analysis gives for each
    bundled scene (regenerate with write_believed_files() when a scene changes)."""
    from planexec.bundled import BELIEVED, DEFAULT_SCENE
    from planexec.session import believed_file_text

    scenes = sorted(p.stem for p in DEFAULT_SCENE.parent.glob("*.yaml"))
    assert sorted(p.stem for p in BELIEVED.glob("*.yaml")) == scenes
    for scene in scenes:
        assert (BELIEVED / f"{scene}.yaml").read_text() == believed_file_text(scene), scene
