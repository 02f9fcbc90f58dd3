"""Campaign files and scene families as a user writes them: every mistake is one
``file:line:column`` line (exit 2), expansion is deterministic with stable keys, the
schema accepts the documented example, a family draws the same scene for the same seed."""

from __future__ import annotations

import contextlib
import io
import json
import textwrap
from pathlib import Path

import pytest

from planexec.campaign.spec import expand, load_campaign
from planexec.cli import main
from planexec.errors import InputError
from planexec.families import load_family


def _write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(textwrap.dedent(text).lstrip(), encoding="utf-8")
    return path


def _run(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


@pytest.mark.parametrize(("text", "where", "message"), [
    ("plans: [stack]\nseeds: 2\nscene: [default]\n", "3:1", "unknown key 'scene'"),
    ("plans: [stakc]\nseeds: 2\n", "1:9", "plan 'stakc' not found"),
    ("plans:\n  - plan: grasp\n    params: {cube: B, colour: red}\nseeds: 2\n", "3:23",
     "plan GRASP has no parameter 'colour'"),
    ("plans: [stack]\nseeds: 0\n", "2:8", "greater than or equal to 1"),
    ("plans: [stack]\nseeds: {range: [5, 5]}\n", "2:8", "stop > first"),
    ("plans: [stack]\nseeds: 2\ntimeout: 5 parsecs\n", "3:10", "unknown time unit"),
    ("plans: [stack]\nseeds: 2\nscenes:\n  - family: nowhere\n", "4:13",
     "no scene family 'nowhere'"),
    ("plans: [stack]\nseeds: 2\nscenes: [{file: a.yaml, family: default}]\n", "3:10",
     "either file: or family:"),
    ("plans: [stack]\nseeds: 2\nfaults:\n  - templates: [{kind: arm_stop}]\n"
     "    triggers: [{occurrence: 1}, {ocurrence: 2}]\n", "5:34", "ocurrence: unknown key"),
    ("plans: [stack]\nseeds: 2\nfaults:\n  - templates: [{kind: arm_stop, at_fraction: 2}]\n",
     "4:47", "at_fraction: Input should be less than 1"),
    ("plans: [stack, stack]\nseeds: 2\n", "1:16", "plan stack (with these parameters) is "
     "listed twice"),
    ("plans: [stack]\nseeds: 2\nfaults: [none, transient_arm_stop, null]\n", "3:36",
     "fault set none is listed twice"),
    ("plans: [stack]\nseeds: 2\nengine: spark\n", "3:9", "engine"),
    ("plans:\n  - plan: grasp\n    params: {cube: C}\nseeds: 2\nscenes: [{file: default}]\n",
     "2:11", "plan grasp on scene default: parameter 'cube' (given as -p cube=C): 'C' is not an "
     "object in the scene"),
    ("plans:\n  - plan: stack\n    params: {top: a}\nseeds: 2\nscenes: [{family: light}]\n",
     "2:11", "on scene family light (seed 0): parameter 'top' (given as -p top=a): 'a' is "
     "not an object in the scene (did you mean 'A'?)"),
])
def test_a_mistake_is_one_located_line_and_exit_2(tmp_path, text, where, message):
    path = _write(tmp_path, "bad.yaml", text)
    code, out, err = _run("campaign", "run", str(path), "-q", "--out", str(tmp_path / "o"))
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"{path}:{where}: "), err
    assert message in err
    assert not (tmp_path / "o").exists()  # nothing ran, nothing written


def test_short_form_flags_with_a_campaign_file_are_refused(tmp_path):
    path = _write(tmp_path, "c.yaml", "plans: [stack]\nseeds: 2\n")
    code, _, err = _run("campaign", "run", str(path), "--trials", "5")
    assert code == 2 and "--trials are for the short form" in err


def test_the_short_form_needs_a_trial_count():
    code, _, err = _run("campaign", "run", "stack")
    assert code == 2 and "needs --trials N" in err


def test_expansion_is_seed_major_deterministic_with_stable_keys(tmp_path):
    path = _write(tmp_path, "c.yaml", """
        campaign: keys
        plans:
          - stack
          - {plan: grasp, params: {cube: B}}
        scenes: [{family: default}, {file: stacked}]
        faults:
          - none
          - templates: [{kind: arm_stop, command: move_to}]
            triggers: [{occurrence: 1}, {occurrence: 3}]
        seeds: {count: 2, base: 40}
        """)
    jobs = expand(load_campaign(path).prepared, "x", tmp_path)
    again = expand(load_campaign(path).prepared, "y", tmp_path / "elsewhere")
    assert len(jobs) == 2 * 2 * 2 * 3
    assert [j.idx for j in jobs] == list(range(len(jobs)))
    assert [j.seed for j in jobs[:12]] == [40] * 12  # every cell of seed 40 first
    assert [j.key for j in jobs] == [j.key for j in again]  # the key is what defines it
    assert len({j.key for j in jobs}) == len(jobs)
    faults = {j.faults for j in jobs}
    assert faults == {None, "arm_stop@occurrence=1", "arm_stop@occurrence=3"}
    drawn = [j for j in jobs if j.family == "default"]
    assert all(j.scene_seed == j.seed and j.scene_file == f"scenes/default-{j.seed}.yaml"
               for j in drawn)
    assert {j.scene_file for j in jobs if j.family is None} == {"scenes/stacked.yaml"}


def test_the_schema_accepts_the_documented_campaign_and_rejects_a_typo(tmp_path):
    jsonschema = pytest.importorskip("jsonschema")
    import yaml

    doc = (Path(__file__).resolve().parents[1] / "docs" / "campaigns.md").read_text("utf-8")
    example = doc.split("```yaml\n", 1)[1].split("```", 1)[0]
    code, out, _ = _run("campaign", "schema")
    schema = json.loads(out)
    assert code == 0
    data = yaml.safe_load(example)
    jsonschema.validate(data, schema)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({**data, "seed": 3}, schema)
    load_campaign(_write(tmp_path, "doc.yaml", example))  # and planexec takes it


def test_a_family_draws_the_same_scene_for_the_same_seed_and_others_for_others():
    family = load_family("default")
    a, b = family.draw(1000), family.draw(1000)
    assert a.scene == b.scene
    assert family.draw(1001).scene["objects"] != a.scene["objects"]
    positions = [o["position"] for o in a.scene["objects"]]
    assert all(-4 * 0.0254 <= x <= 4 * 0.0254 and -2 * 0.0254 <= y <= 3 * 0.0254
               for x, y in positions)


def test_a_family_with_lighting_and_clutter_draws_them(tmp_path):
    from planexec.hw.sim.scene import load_scene

    path = _write(tmp_path, "wide.yaml", """
        family: wide
        base: default
        cubes: {x: [-6 in, 6 in], y: [-3 in, 4 in], yaw: [-45 deg, 45 deg], apart: 3 in}
        lighting: [0.75, 1.25]
        clutter: {count: [1, 2], size: [1 in, 1.25 in]}
        """)
    family = load_family(path)
    for seed in range(5):
        scene = family.draw(seed).scene
        assert 0.75 <= scene["lighting"] <= 1.25
        assert 3 <= len(scene["objects"]) <= 4
        load_scene(scene)  # a valid scene: on the table, nothing overlapping


@pytest.mark.parametrize(("text", "where", "message"), [
    ("family: f\ncubes: {x: [4 in, -4 in], y: [0, 1 in]}\n", "2:12", "above its high end"),
    ("family: f\ncubes: {x: [-4 in, 4 in], y: [0, 1 in], colour: red}\n", "2:41",
     "unknown key 'colour'"),
    ("family: f\nbase: nowhere\n", "2:7", "base scene 'nowhere' not found"),
    ("family: f\nclutter: {count: [0, 3]}\n", "2:10", "clutter needs a cubes section"),
])
def test_family_mistakes_are_located_in_the_family_file(tmp_path, text, where, message):
    path = _write(tmp_path, "fam.yaml", text)
    with pytest.raises(InputError) as info:
        load_family(path)
    assert str(info.value).startswith(f"{path.resolve()}:{where}: "), str(info.value)
    assert message in str(info.value)


def test_ray_without_its_extra_is_one_line_before_anything_runs(tmp_path, monkeypatch):
    monkeypatch.setitem(__import__("sys").modules, "ray", None)  # import ray fails
    code, _, err = _run("campaign", "run", "stack", "--trials", "2", "--engine", "ray",
                        "--out", str(tmp_path / "o"))
    assert code == 2
    assert err == "planexec: --engine ray needs Ray: pip install 'planexec[ray]'\n"
    assert not (tmp_path / "o").exists()


def test_the_documented_family_loads_and_draws_valid_scenes(tmp_path):
    from planexec.hw.sim.scene import load_scene

    readme = (Path(__file__).resolve().parents[1] / "scenes" / "README.md").read_text("utf-8")
    section = readme.split("# Scene families", 1)[1]
    example = section.split("```yaml\n", 1)[1].split("```", 1)[0]
    family = load_family(_write(tmp_path, "wide.yaml", example))
    for seed in range(3):
        load_scene(family.draw(seed).scene)
