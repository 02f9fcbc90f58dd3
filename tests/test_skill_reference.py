"""The skill reference: ``planexec skills SKILL`` shows one skill in full, from the
registry (each argument's type, unit, default and description, guards, idempotence,
failure codes, world-model reads and writes); docs/skills.md is generated from the same
registry and must be current."""

from __future__ import annotations

import inspect
import json
from pathlib import Path

from planexec.cli import main
from planexec.skills.base import registry

ROOT = Path(__file__).resolve().parent.parent


def test_one_skill_in_full(capsys):
    assert main(["skills", "GRIP"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("GRIP  (planexec.skills.manipulation)\n  5.2 f: WM1 := the cube")
    assert "thesis: 5.2 f" in out
    assert "  object: str, required\n      The cube gripped." in out
    assert "  force: force (N; '4 N' also), default 5 N\n      Opposing force (N)" in out
    assert "guards: I, IV" in out and "idempotent: yes" in out
    assert "  hardware.grip_failed: Closing to force did not produce a grip" in out
    assert "world model writes: WM1 (the object in the hand); WM12 (firmly held); " \
           "WM4 (its pose in the hand)" in out


def test_lengths_show_their_unit_and_default_in_inches_and_mm(capsys):
    assert main(["skills", "putdown"]) == 0  # any case
    out = capsys.readouterr().out
    assert "  max_travel: length (m; '1.5 in', '30 mm' also), default 1 in (25.4 mm)" in out
    assert "world model writes: WM10 (its support); WM11 (stable); WM9 (what it supports)" \
        in out


def test_json_has_the_whole_doc(capsys):
    assert main(["skills", "PUTDOWN", "--json"]) == 0
    facts = json.loads(capsys.readouterr().out)
    assert facts["doc"] == inspect.cleandoc(registry.get("PUTDOWN").__doc__)
    assert main(["skills", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert all(r["doc"] == inspect.cleandoc(registry.get(r["name"]).__doc__) for r in rows)


def test_the_table_gives_types_and_defaults_not_question_marks(capsys):
    assert main(["skills"]) == 0
    out = capsys.readouterr().out
    row = next(line for line in out.splitlines() if line.startswith("MOVETO "))
    assert "x: length = none" in row and "?" not in row
    assert "planexec skills NAME shows one in full" in out


def test_an_unknown_skill_is_exit_2_with_did_you_mean(capsys):
    assert main(["skills", "GRPI"]) == 2
    assert "unknown skill 'GRPI' (did you mean 'GRIP'?)" in capsys.readouterr().err


def test_every_real_skill_argument_is_described():
    from planexec.plan.skill_reference import all_skill_facts

    missing = [f"{f['name']}.{a['name']}" for f in all_skill_facts(include_testing=False)
               for a in f["args"] if a["description"] == "(no description)"]
    assert missing == []


def test_docs_skills_md_is_current(capsys):
    """docs/skills.md is ``planexec skills --markdown``: regenerate it when a skill
    changes (``planexec skills --markdown > docs/skills.md``). Skills other tests
    register (as a --skills module would) are not planexec's and stay out of it."""
    assert main(["skills", "--markdown"]) == 0
    assert (ROOT / "docs" / "skills.md").read_text(encoding="utf-8") == \
        capsys.readouterr().out
