"""Scene files: the shipped scenes load; bad ones are refused with file, line and reason."""

from __future__ import annotations

from pathlib import Path

import pytest
from sim_scenes import DEFAULT

from planexec.errors import SceneError
from planexec.hw.sim import Simulator, load_scene
from planexec.units import INCH

SCENES = sorted(DEFAULT.parent.glob("*.yaml"))


@pytest.mark.parametrize("path", SCENES, ids=[p.stem for p in SCENES])
def test_shipped_scenes_load(path: Path) -> None:
    scene = load_scene(path)
    assert scene.objects


def test_default_scene_is_the_thesis_setting() -> None:
    scene = load_scene(DEFAULT)
    sizes = {o.spec.name: round(o.spec.size / INCH, 3) for o in scene.objects}
    assert sizes == {"A": 1.25, "B": 1.5}
    assert scene.camera_true.lens_focal_lengths[scene.camera_true.lens] == pytest.approx(
        2 * INCH)
    assert scene.camera_believed != scene.camera_true.model


def _body(objects: str, camera_extra: str = "", top: str = "") -> str:
    text = DEFAULT.read_text(encoding="utf-8")
    head, rest = text.split("objects:\n", 1)
    _old, cam = rest.split("camera:\n", 1)
    return head + top + "objects:\n" + objects + "camera:\n" + camera_extra + cam


GOOD_A = "  - name: A\n    size: 1.25 in\n    position: [-1.5 in, 0.5 in]\n"

BAD = {
    "unknown-key": (_body(GOOD_A + "    colour: red\n"), "colour", "unknown key 'colour'"),
    "overlap": (_body(GOOD_A + "  - name: B\n    size: 1.5 in\n    position: [-1 in, 0.5 in]\n"),
                "[-1 in", "overlap"),
    "off-table": (_body("  - name: A\n    size: 1.25 in\n    position: [19.8 in, 0 in]\n"),
                  "19.8", "off the table"),
    "bad-quantity": (_body("  - name: A\n    size: 1.25 parsecs\n    position: [0, 0]\n"),
                     "parsecs", "unknown length unit"),
    "negative-size": (_body("  - name: A\n    size: -1 in\n    position: [0, 0]\n"),
                      "-1 in", "greater than"),
    "unknown-support": (_body(GOOD_A + "  - name: B\n    size: 1.5 in\n    position: [0, 0]\n"
                                       "    support: C\n"), "support: C", "'C'"),
    "duplicate-name": (_body(GOOD_A + "  - name: A\n    size: 1.5 in\n    position: [5 in, 0]\n"),
                       "name: A", "used twice"),
    "face-volts": (_body(GOOD_A + "    faces: [0.5, 0.5, 0.5, 0.5, 1.5, 0.5]\n"), "faces",
                   "between 0 and 1"),
    "camera-key": (_body(GOOD_A, "  lens_turret: 3\n"), "lens_turret",
                   "unknown key 'lens_turret'"),
}


@pytest.mark.parametrize(("text", "marker", "message"), BAD.values(), ids=BAD.keys())
def test_bad_scene_file_names_file_line_and_problem(tmp_path: Path, text: str, marker: str,
                                                    message: str) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(SceneError) as info:
        Simulator.from_scene(path)
    err = info.value
    assert err.file == str(path)
    assert message in err.message
    # the offending value is on the last line carrying the marker (the later object)
    expected = max(i for i, ln in enumerate(text.splitlines(), start=1) if marker in ln)
    assert err.line == expected


def test_camera_needs_believed_or_drift(tmp_path: Path) -> None:
    text = DEFAULT.read_text(encoding="utf-8").replace("  drift:", "  believed_not:")
    path = tmp_path / "cam.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(SceneError, match="believed_not"):
        load_scene(path)


def test_missing_file_is_a_scene_error(tmp_path: Path) -> None:
    with pytest.raises(SceneError, match="file not found"):
        load_scene(tmp_path / "nope.yaml")


def test_impossible_camera_parameter_is_refused(tmp_path: Path) -> None:
    text = DEFAULT.read_text(encoding="utf-8").replace("focus_range: 27 in", "focus_range: 1 in")
    path = tmp_path / "cam.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(SceneError, match="focal length") as info:
        load_scene(path)
    assert info.value.line is not None
