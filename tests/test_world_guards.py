"""Guard rules I-V (thesis 5.1.6): when each holds, and the facts a violation names."""

from __future__ import annotations

import pytest

from planexec.geometry.table import table_square
from planexec.units import INCH
from planexec.world import RULES, GuardSubject, Pose, WorldModel, check_rule, check_rules

CUBE = 1.5 * INCH


def world() -> WorldModel:
    wm = WorldModel.from_objects([
        {"name": "A", "size": CUBE, "ctc": {"x": 0.0, "y": 0.0}, "ctc_status": "fresh"},
        {"name": "B", "size": CUBE, "ctc": {"x": 0.2, "y": 0.0}, "ctc_status": "fresh"},
        {"name": "C", "size": CUBE},
    ])
    return wm


def test_rules_are_the_five_of_the_thesis() -> None:
    assert RULES == ("I", "II", "III", "IV", "V")
    with pytest.raises(ValueError, match="unknown guard rule 'VI'"):
        check_rule("VI", world(), GuardSubject())


@pytest.mark.parametrize(("status", "holds"), [("fresh", True), ("stale", False),
                                               ("unknown", False)])
def test_rule_i_needs_current_ctc(status: str, holds: bool) -> None:
    wm = world()
    with wm.transaction("t", "p"):
        if status == "stale":
            wm.mark_ctc_stale("A")
        elif status == "unknown":
            wm.mark_ctc_unknown("A")
    v = check_rule("I", wm, GuardSubject(object="A"))
    assert (v is None) == holds
    if v is not None:
        assert v.facts["objects.A.ctc_status"] == status


def test_rule_i_looks_at_the_stack_target_and_at_unknown_objects() -> None:
    wm = world()
    assert check_rule("I", wm, GuardSubject(object="C", target="B")) is None
    v = check_rule("I", wm, GuardSubject(object="A", target="C"))
    assert v is not None and "C" in v.message
    v = check_rule("I", wm, GuardSubject(object="Z"))
    assert v is not None and "not in the world model" in v.message
    v = check_rule("I", wm, GuardSubject())
    assert v is not None and "needs an object" in v.message


def _hold(wm: WorldModel, name: str, *, support: str | None, stable: bool) -> None:
    with wm.transaction("t", "p"):
        wm.set_held(name)
        wm.set_support(name, support)
        wm.set_stable(name, stable)


def test_rule_ii_holds_when_nothing_is_held() -> None:
    assert check_rule("II", world(), GuardSubject()) is None


@pytest.mark.parametrize(("support", "stable", "stack_ctc", "broken"), [
    ("table", True, "fresh", None),
    ("table", False, "fresh", "not known to be stable"),
    (None, False, "fresh", "not known to be stable"),
    ("B", True, "fresh", None),
    ("B", True, "unknown", "its c.t.c. are not known"),
], ids=["on-table", "unstable", "in-the-air", "stacked-checked", "stacked-unchecked"])
def test_rule_ii_release_only_when_stable(support: str | None, stable: bool,
                                         stack_ctc: str, broken: str | None) -> None:
    wm = world()
    _hold(wm, "A", support=support, stable=stable)
    if stack_ctc == "unknown":
        with wm.transaction("t", "p"):
            wm.mark_ctc_unknown("A")
    v = check_rule("II", wm, GuardSubject())
    if broken is None:
        assert v is None
    else:
        assert v is not None and broken in v.message
        assert v.facts["held"] == "A" and v.facts["objects.A.stable"] is stable


def test_rule_iii_needs_the_square_corrections() -> None:
    wm = world()
    pos = (6 * INCH, -9 * INCH)
    v = check_rule("III", wm, GuardSubject(position=pos))
    i, j = table_square(*pos)
    assert v is not None and v.facts == {f"squares.{i},{j}.known": False,
                                         "position": list(pos)}
    with wm.transaction("FIND_HAND", "after_success"):
        wm.set_square_correction(i, j, 1.0, 2.0)
    assert check_rule("III", wm, GuardSubject(position=pos)) is None
    neighbour = (pos[0] + 4 * INCH, pos[1])
    assert check_rule("III", wm, GuardSubject(position=neighbour)) is not None


def test_rule_iv_an_object_that_supports_another_cannot_be_grasped() -> None:
    wm = world()
    assert check_rule("IV", wm, GuardSubject(object="B")) is None
    with wm.transaction("PUTDOWN", "before"):
        wm.set_supported("B", "A")
    v = check_rule("IV", wm, GuardSubject(object="B"))
    assert v is not None and v.facts == {"objects.B.supports": "A"}
    v = check_rule("IV", wm, GuardSubject(object="C", target="B"))
    assert v is not None and v.rule == "IV"


def test_rule_iv_lets_a_putdown_resumed_after_an_arm_stop_set_the_same_cube_down() -> None:
    wm = world()
    with wm.transaction("PUTDOWN", "before"):  # kept though the descent stopped (5.1.7)
        wm.set_supported("B", "A")
    assert check_rule("IV", wm, GuardSubject(object="A", target="B")) is None
    assert check_rule("IV", wm, GuardSubject(object="B")) is not None  # B still can't go


@pytest.mark.parametrize(("x", "clearance", "free"), [
    (0.2 - 3.0 * INCH, None, True),     # centres 3 in apart: > 2 half-diagonals + margin
    (0.2 - 2.0 * INCH, None, False),    # 2 in: the cubes could touch
    (0.2 - 2.0 * INCH, 1.0 * INCH, True),
    (0.2 - 3.0 * INCH, 4.0 * INCH, False),
])
def test_rule_v_the_place_must_be_clear(x: float, clearance: float | None, free: bool) -> None:
    wm = world()  # B at (0.2, 0); A is the cube being placed, C has no known position
    v = check_rule("V", wm, GuardSubject(object="A", position=(x, 0.0), clearance=clearance))
    assert (v is None) == free
    if v is not None:
        assert v.facts["objects.B.position"] == [0.2, 0.0]
        assert v.facts["distance"] == pytest.approx(0.2 - x)


def test_rule_v_ignores_the_moving_cube_and_uses_htc_when_ctc_is_unknown() -> None:
    wm = world()
    assert check_rule("V", wm, GuardSubject(object="A", position=(0.0, 0.0))) is None
    with wm.transaction("t", "p"):
        wm.mark_ctc_unknown("B")
    assert check_rule("V", wm, GuardSubject(object="A", position=(0.2, 0.0))) is None
    with wm.transaction("t", "p"):
        wm.set_htc("B", Pose(x=0.2, y=0.0))
    assert check_rule("V", wm, GuardSubject(object="A", position=(0.2, 0.0))) is not None


def test_check_rules_reports_the_first_broken_rule_in_order() -> None:
    wm = world()
    v = check_rules(("I", "III", "IV"), wm, GuardSubject(object="A", position=(0.0, 0.0)))
    assert v is not None and v.rule == "III"
    assert v.to_json()["rule"] == "III"
