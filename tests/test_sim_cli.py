"""``python -m planexec.hw.sim snapshot``: a picture of the scene as the camera sees it."""

from __future__ import annotations

from pathlib import Path

import cv2
import pytest
from sim_scenes import DEFAULT

from planexec.hw.sim.__main__ import main


@pytest.mark.parametrize("extra", [[], ["--hand-over", "B"]], ids=["scene", "hand-over-B"])
def test_snapshot_writes_the_camera_view(tmp_path: Path, extra: list[str],
                                         capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "view.png"
    assert main(["snapshot", str(DEFAULT), str(out), *extra]) == 0
    img = cv2.imread(str(out), cv2.IMREAD_GRAYSCALE)
    assert img.shape == (512, 666)  # 256 x 333 at scale 2
    assert img.max() > 200 and img.min() < 40  # bright cubes on the dark table
    assert "wrote" in capsys.readouterr().out


def test_snapshot_of_a_bad_scene_says_why(tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("seed: 0\nobjects: []\n", encoding="utf-8")
    assert main(["snapshot", str(bad), str(tmp_path / "x.png")]) == 2
    assert "camera" in capsys.readouterr().err
