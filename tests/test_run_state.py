"""The typed run state: what skills learn is traced, and --world-state carries it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from eye_doubles import TRUE_CAMERA

from planexec import memory
from planexec.errors import WorldStateError
from planexec.geometry.camera import centre_angles, foc_for_range
from planexec.geometry.tilt_error import as_on_table
from planexec.perception.predict import View
from planexec.session import build_rig
from planexec.skills.base import SkillContext
from planexec.skills.locate import to_table_frame
from planexec.skills.run_state import HeightShift, RunState
from planexec.units import INCH
from planexec.world import WorldModel

_PAN, _TILT, _RANGE = centre_angles(TRUE_CAMERA, (0.1, 0.2, 0.035))
VIEW = View(TRUE_CAMERA, _PAN, _TILT, foc_for_range(TRUE_CAMERA.focal_length, _RANGE))


def test_a_learned_height_shift_is_traced_and_moves_measurements_at_a_height() -> None:
    # a shift per height without tilt evidence (as files written before it have)
    records: list[tuple[str, dict]] = []
    ctx = SkillContext(recorder=lambda kind, **data: records.append((kind, data)))
    before = to_table_frame(ctx, VIEW, [0.1, 0.2, 0.0], 0.04)
    ctx.run.learn_height_shift(HeightShift(x=0.5, y=-0.25), ctx.record)
    after = to_table_frame(ctx, VIEW, [0.1, 0.2, 0.0], 0.04)
    assert records == [("run_state", {"field": "height_shift", "value": {
        "x": 0.5, "y": -0.25, "source": "top_edges", "tilt_sum": 0.0, "tilt_info": 0.0}})]
    assert before[:2].tolist() == [0.1, 0.2]
    assert after[:2] == pytest.approx([0.1 - 0.02, 0.2 + 0.01])


def test_pooled_tilt_evidence_moves_measurements_by_the_angle_and_adds_up() -> None:
    ctx = SkillContext()
    one = HeightShift(x=0.0, y=0.0, tilt_sum=0.008 * 1e6, tilt_info=1e6)  # 1 mrad sigma
    ctx.run.learn_height_shift(one)
    error, sigma = one.tilt()  # type: ignore[misc]
    assert error == pytest.approx(0.008, rel=0.02) and sigma < 0.0011
    at = to_table_frame(ctx, VIEW, np.array([0.1, 0.2, 0.07]), 0.07)
    assert at[:2] == pytest.approx(as_on_table(TRUE_CAMERA, VIEW.pan, VIEW.tilt, VIEW.foc,
                                               [0.1, 0.2, 0.07], error))
    assert np.hypot(*(at[:2] - [0.1, 0.2])) > 1e-4
    both = one.pooled(HeightShift(x=0.0, y=0.0, source="vertical_edge",
                                  tilt_sum=0.004 * 1e6, tilt_info=1e6))
    assert both.source == "vertical_edge"
    assert both.tilt()[0] == pytest.approx(0.006, rel=0.02)  # type: ignore[index]
    assert both.tilt()[1] < sigma  # type: ignore[index]
    assert HeightShift(x=0.0, y=0.0).tilt() is None


def test_world_state_saves_the_height_shift_and_the_next_run_starts_from_it(
        tmp_path: Path) -> None:
    state = tmp_path / "w.json"
    shift = HeightShift(x=0.03 * INCH / 0.038, y=0.0)
    memory.save(state, WorldModel.empty(), None, height_shift=shift)
    assert memory.height_shift_path(state).exists()
    rig = build_rig(hardware="none", world_state=state)
    assert rig.run_state == RunState(height_shift=shift)
    assert build_rig(hardware="none").run_state == RunState()


def test_a_bad_height_shift_file_names_itself(tmp_path: Path) -> None:
    state = tmp_path / "w.json"
    memory.save(state, WorldModel.empty(), None)
    memory.height_shift_path(state).write_text('{"x": 1}', encoding="utf-8")
    with pytest.raises(WorldStateError, match="height_shift.json"):
        memory.load(state)
