"""The world model: named, journaled, all-or-none updates; save and load (5.1.5-5.1.7)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from planexec.errors import GripFailed, WorldStateError
from planexec.geometry.table import table_square
from planexec.units import INCH
from planexec.world import InHand, ObjectState, Pose, WorldModel

CUBE = 1.5 * INCH


def world() -> WorldModel:
    return WorldModel.from_objects([
        {"name": "A", "size": CUBE},
        {"name": "B", "size": 1.25 * INCH, "ctc": {"x": 0.2, "y": 0.1}, "ctc_status": "fresh"},
    ])


def test_an_operation_outside_a_transaction_is_refused() -> None:
    wm = world()
    with pytest.raises(RuntimeError, match=r"set_held\(\) outside a transaction"):
        wm.set_held("A")
    assert wm.held is None and wm.journal == []


def test_a_failing_phase_leaves_nothing_half_changed() -> None:
    wm = world()
    before = wm.to_json()
    with pytest.raises(ZeroDivisionError), wm.transaction("STACK/LIFT", "before"):
        wm.set_support("A", None)
        wm.set_stable("A", False)
        wm.mark_ctc_stale("B")
        wm.add_object({"name": "C", "size": CUBE})
        wm.set_square_correction(2, 3, 1.0, -1.0)
        _ = 1 / 0
    assert wm.to_json() == before
    assert wm.journal == []
    assert not wm.has_object("C")


def test_journal_names_step_phase_operation_and_diff() -> None:
    wm = world()
    with wm.transaction("GRASP/grip", "before") as tx:
        wm.set_held("A")
    with wm.transaction("GRASP/grip", "after_success"):
        wm.set_firmly_held("A")
        wm.set_in_hand("A", InHand(along_x=0.001, along_y=-0.002))
    assert [(e.step, e.phase, e.op) for e in wm.journal] == [
        ("GRASP/grip", "before", "set_held"),
        ("GRASP/grip", "after_success", "set_firmly_held"),
        ("GRASP/grip", "after_success", "set_in_hand"),
    ]
    assert tx.entries == wm.journal[:1]
    assert wm.journal[0].diff[0].field == "held"
    assert (wm.journal[0].diff[0].old, wm.journal[0].diff[0].new) == (None, "A")
    entry = wm.journal[2].to_json()
    assert entry["diff"] == [{"field": "objects.A.in_hand", "old": None,
                              "new": {"along_x": 0.001, "along_y": -0.002}}]
    json.dumps([e.to_json() for e in wm.journal])


def test_failed_grip_keeps_wm1_and_leaves_wm12_unset() -> None:
    """5.1.6: WM1 is set before the close-hand command and kept if it fails; WM12 only
    after success. The phases are separate transactions, as the executor runs them."""
    wm = world()
    with wm.transaction("GRASP/grip", "before"):
        wm.set_held("A")
    with pytest.raises(GripFailed), wm.transaction("GRASP/grip", "command"):
        raise GripFailed("nothing between the fingers")
    assert wm.held == "A"
    assert wm.object("A").firmly_held is False


def test_failed_release_clears_wm12_but_keeps_wm1() -> None:
    wm = world()
    with wm.transaction("g", "after_success"):
        wm.set_held("A")
        wm.set_firmly_held("A")
    with wm.transaction("UNGRASP", "before"):
        wm.set_firmly_held("A", False)
    assert (wm.held, wm.object("A").firmly_held) == ("A", False)


def test_inner_transaction_rolls_back_alone_and_commits_into_the_outer() -> None:
    wm = world()
    with wm.transaction("outer", "before"):
        wm.set_held("A")
        with pytest.raises(KeyError), wm.transaction("inner", "before"):
            wm.set_stable("A", False)
            wm.set_stable("nobody", False)
        assert wm.object("A").stable is True
        with wm.transaction("inner2", "before"):
            wm.set_stable("A", False)
    assert wm.held == "A" and wm.object("A").stable is False
    assert [e.step for e in wm.journal] == ["outer", "inner2"]

    with pytest.raises(ValueError), wm.transaction("outer", "after_success"):
        with wm.transaction("inner", "after_success"):
            wm.clear_held()
        raise ValueError("late failure")
    assert wm.held == "A"  # the committed inner change went with the outer rollback


def test_ctc_is_copied_into_htc_only_until_a_grasp_gives_htc() -> None:
    wm = world()
    p1, p2, p3 = Pose(x=0.1, y=0.1), Pose(x=0.11, y=0.1), Pose(x=0.3, y=0.0)
    with wm.transaction("s", "after_success"):
        wm.set_ctc("A", p1)
    a = wm.object("A")
    assert (a.ctc, a.ctc_status, a.htc, a.htc_known) == (p1, "fresh", p1, False)
    with wm.transaction("s", "after_success"):
        wm.set_htc("A", p2)
        wm.set_ctc("A", p3)
    assert (a.ctc, a.htc, a.htc_known) == (p3, p2, True)


@pytest.mark.parametrize(("op", "status"), [("mark_ctc_stale", "stale"),
                                            ("mark_ctc_unknown", "unknown")])
def test_ctc_freshness(op: str, status: str) -> None:
    wm = world()
    with wm.transaction("s", "before"):
        getattr(wm, op)("B")
    assert wm.object("B").ctc_status == status
    assert wm.object("B").ctc == Pose(x=0.2, y=0.1)  # the old value stays, marked


def test_square_corrections_count_updates_and_keep_the_last() -> None:
    wm = world()
    x, y = 3 * INCH, -5 * INCH
    i, j = table_square(x, y)
    assert wm.square(x, y).known is False
    with wm.transaction("FIND_HAND", "after_success"):
        wm.set_square_correction(i, j, 4.0, -2.5)
    with wm.transaction("FIND_HAND", "after_success"):
        wm.set_square_correction(i, j, 3.0, -1.5)
    sq = wm.square(x, y)
    assert (sq.dx, sq.dy, sq.known, sq.updates) == (3.0, -1.5, True, 2)
    with pytest.raises(ValueError, match="no table square"), wm.transaction("s", "p"):
        wm.set_square_correction(10, 0, 1.0, 1.0)


@pytest.mark.parametrize(("op", "args", "fragment"), [
    ("set_held", ("Z",), "no object 'Z'"),
    ("set_support", ("A", "A"), "cannot support itself"),
    ("set_support", ("A", "Q"), "no object 'Q'"),
    ("set_supported", ("B", "B"), "cannot support itself"),
    ("set_normals", ("A", [(1.0, 0.0)]), "three components"),
    ("add_object", ({"name": "A", "size": 0.03},), "already exists"),
])
def test_bad_operations_raise_and_change_nothing(op: str, args: tuple, fragment: str) -> None:
    wm = world()
    before = wm.to_json()
    with pytest.raises((KeyError, ValueError), match=fragment), wm.transaction("s", "p"):
        getattr(wm, op)(*args)
    assert wm.to_json() == before


def test_removing_a_supporting_object_is_refused() -> None:
    wm = world()
    with wm.transaction("s", "p"):
        wm.set_support("A", "B")
        wm.set_supported("B", "A")
    with pytest.raises(ValueError, match="still referenced"), wm.transaction("s", "p"):
        wm.remove_object("B")


def test_save_and_load_carry_what_a_run_learned(tmp_path: Path) -> None:
    wm = world()
    with wm.transaction("s", "after_success"):
        wm.set_htc("A", Pose(x=0.05, y=0.06, z=0.0, yaw=0.1))
        wm.set_square_correction(4, 7, 2.0, -3.0)
        wm.set_normals("B", [(1.0, 0.0, 0.0), (0.0, -1.0, 0.0)])
    path = tmp_path / "sub" / "world.json"
    wm.save(path)
    assert [p.name for p in path.parent.iterdir()] == ["world.json"]  # no temp file left
    again = WorldModel.load(path)
    assert again.to_json() == wm.to_json()
    assert again.object("A").htc == Pose(x=0.05, y=0.06, z=0.0, yaw=0.1)
    assert again.state.squares["4,7"].known and again.journal == []


@pytest.mark.parametrize(("text", "fragment"), [
    ("{not json", "not valid JSON"),
    ('{"version": 1, "held": null, "objects": {}, "colour": 3}', "colour"),
    ('{"held": "A"}', "held: no object 'A'"),
    ('{"objects": {"A": {"name": "A", "size": -1}}}', "objects.A.size"),
    ('{"objects": {"A": {"name": "A", "size": 0.03, "support": "B"}}}', "no object 'B'"),
])
def test_bad_world_file_is_a_world_state_error_naming_the_file(
        tmp_path: Path, text: str, fragment: str) -> None:
    path = tmp_path / "w.json"
    path.write_text(text)
    with pytest.raises(WorldStateError, match=fragment) as info:
        WorldModel.load(path)
    assert info.value.file == str(path)


def test_missing_world_file(tmp_path: Path) -> None:
    with pytest.raises(WorldStateError, match="not found"):
        WorldModel.load(tmp_path / "none.json")


def test_facts_are_read_only_and_snapshots_do_not_follow_updates() -> None:
    wm = world()
    facts = wm.facts()
    snap = facts.snapshot()
    with pytest.raises(AttributeError, match="read-only"):
        facts.held = "A"
    with pytest.raises(AttributeError, match="read-only"):
        facts.objects["A"].stable = False
    with pytest.raises(AttributeError, match="no fact"):
        _ = facts.objects["A"].model_copy
    with wm.transaction("s", "p"):
        wm.set_held("A")
    assert facts.held == "A" and snap.held is None
    assert facts.square_at(0.0, 0.0).known is False


def test_from_objects_copies_its_input() -> None:
    a = ObjectState(name="A", size=CUBE)
    wm = WorldModel.from_objects([a])
    with wm.transaction("s", "p"):
        wm.set_stable("A", False)
    assert a.stable is True
    with pytest.raises(ValueError, match="given twice"):
        WorldModel.from_objects([a, a])


def test_a_later_run_adopts_corrections_and_htc_of_objects_still_in_place(
        tmp_path: Path) -> None:
    first = world()
    with first.transaction("run1", "after_success"):
        first.set_square_correction(5, 5, 2.0, -1.0)
        first.set_htc("A", Pose(x=0.001, y=0.002))
        first.set_htc("B", Pose(x=0.25, y=0.1))
    first.save(tmp_path / "w.json")

    second = WorldModel.from_objects([
        {"name": "A", "size": CUBE, "ctc": {"x": 0.0, "y": 0.0}, "ctc_status": "fresh"},
        {"name": "B", "size": CUBE, "ctc": {"x": 0.2, "y": 0.1}, "ctc_status": "fresh"},
    ])
    with second.transaction("start", "before"):
        taken = second.adopt_learned(WorldModel.load(tmp_path / "w.json"))
    assert taken == ["A"]  # B moved 5 cm since: its old h.t.c. would mislead the arm
    assert second.object("A").htc == Pose(x=0.001, y=0.002) and second.object("A").htc_known
    assert second.object("B").htc_known is False
    sq = second.state.squares["5,5"]
    assert (sq.dx, sq.dy, sq.known, sq.updates) == (2.0, -1.0, True, 1)
    assert second.state.squares["0,0"].known is False


def test_poses_may_be_given_as_mappings_but_must_be_finite() -> None:
    wm = world()
    with wm.transaction("s", "p"):
        wm.set_ctc("A", {"x": 0.1, "y": 0.2})
        wm.set_in_hand("A", {"along_x": 0.001})
    assert wm.object("A").ctc == Pose(x=0.1, y=0.2)
    assert wm.object("A").in_hand == InHand(along_x=0.001)
    with pytest.raises(ValueError, match="finite"), wm.transaction("s", "p"):
        wm.set_htc("A", Pose(x=float("nan"), y=0.0))
    assert wm.object("A").htc_known is False


def test_world_and_plan_stay_behind_the_wall() -> None:
    """The robot side never imports the simulator (DESIGN: the wall)."""
    import subprocess
    import sys

    code = ("import sys, planexec.plan, planexec.world, planexec.plan.schema;"
            "planexec.plan.plan_json_schema();"
            "bad = [m for m in sys.modules if m == 'dartpy' or m.startswith('planexec.hw.sim')];"
            "print(bad); sys.exit(1 if bad else 0)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0, out.stdout + out.stderr
