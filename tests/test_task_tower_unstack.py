"""TOWER and UNSTACK (plans/tower.yaml, plans/unstack.yaml) end to end on the DART
simulator, judged against truth by every goal the plans state."""

from __future__ import annotations

from task_runs import DATA, judged

from planexec.units import INCH

THREE = DATA / "scenes" / "families" / "bases" / "three.yaml"
FOUR = DATA / "scenes" / "families" / "bases" / "four.yaml"
STACKED = DATA / "scenes" / "stacked.yaml"


def test_a_tower_of_three_on_the_default_like_scene() -> None:
    run, rig = judged("tower", THREE, seed=0)
    v = run.verdict
    assert str(v.outcome) == "a", v.reason
    assert [(g.object, g.on) for g in v.goal.every] == [("A", "B"), ("C", "A")]
    assert max(abs(e) for e in v.check.error) < 0.1 * INCH
    supports = {n: c.support for n, c in v.end.cubes.items()}
    assert supports == {"A": "B", "B": "table", "C": "A"}
    # both storeys were built and checked with the hand away (STACK_ERROR each time)
    finals = [r for r in run.records if r.get("kind") == "step_start"
              and r.get("skill") == "STACK_ERROR"]
    assert {r["step"].split("/")[1] for r in finals} == {"first", "second"}
    # every storey judged along the same faces (WM14): B's, stored at its first
    # measurement, passed on to A when its stack passed, and to C
    stored = {op["args"]["object"]: op["args"]["normals"] for r in run.records
              if r.get("kind") == "world" for op in r["ops"] if op["op"] == "set_normals"}
    assert set(stored) == {"A", "B", "C"}
    for name in ("A", "C"):
        for mine, bottoms in zip(stored[name], stored["B"], strict=True):
            assert sum(p * q for p, q in zip(mine, bottoms, strict=True)) > 0.99


def test_a_tower_with_its_names_as_parameters() -> None:
    # C at the bottom this time: the names are the plan's parameters
    run, _ = judged("tower", THREE, seed=0, bottom="B", middle="C", top="A")
    v = run.verdict
    assert str(v.outcome) == "a", v.reason
    assert {n: c.support for n, c in v.end.cubes.items()} == {"A": "C", "B": "table",
                                                              "C": "B"}


def test_a_tower_of_four_holds_every_storey() -> None:
    run, _ = judged("tower4", FOUR, seed=0)
    v = run.verdict
    assert str(v.outcome) == "a", v.reason
    assert [(g.object, g.on) for g in v.goal.every] == [("A", "B"), ("C", "A"), ("D", "C")]
    assert {n: c.support for n, c in v.end.cubes.items()} == {"A": "B", "B": "table",
                                                              "C": "A", "D": "C"}


def test_unstacking_puts_the_top_cube_at_the_spot_and_leaves_the_other() -> None:
    run, _ = judged("unstack", STACKED, seed=0, x="-4.5 in", y="-1 in")
    v = run.verdict
    assert str(v.outcome) == "a", v.reason
    assert [g.kind for g in v.goal.every] == ["placed", "unmoved"]
    a, b = v.end.cubes["A"], v.end.cubes["B"]
    assert a.support == "table" and b.support == "table"
    b0 = v.start.cubes["B"]
    assert abs(b.centre[0] - b0.centre[0]) < 0.05 * INCH
    assert abs(b.centre[1] - b0.centre[1]) < 0.05 * INCH
