"""The typed run state: what skills learn is traced, and --world-state carries it."""

from __future__ import annotations

from pathlib import Path

import pytest

from planexec import memory
from planexec.errors import WorldStateError
from planexec.session import build_rig
from planexec.skills.base import SkillContext
from planexec.skills.locate import to_table_frame
from planexec.skills.run_state import HeightShift, RunState
from planexec.units import INCH
from planexec.world import WorldModel


def test_a_learned_height_shift_is_traced_and_moves_measurements_at_a_height() -> None:
    records: list[tuple[str, dict]] = []
    ctx = SkillContext(recorder=lambda kind, **data: records.append((kind, data)))
    before = to_table_frame(ctx, [0.1, 0.2, 0.0], 0.04)
    ctx.run.learn_height_shift(HeightShift(x=0.5, y=-0.25), ctx.record)
    after = to_table_frame(ctx, [0.1, 0.2, 0.0], 0.04)
    assert records == [("run_state", {"field": "height_shift",
                                      "value": {"x": 0.5, "y": -0.25, "source": "top_edges"}})]
    assert before[:2].tolist() == [0.1, 0.2]
    assert after[:2] == pytest.approx([0.1 - 0.02, 0.2 + 0.01])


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
