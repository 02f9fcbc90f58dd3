"""The campaign report: its figures, the terminal table, report.html, compare."""

from __future__ import annotations

import json
import os
import re
import statistics
import sys
import types

import numpy as np
import pytest
from campaign_report_support import SPECIAL, fake_rerun, fill_store, make_rows

from planexec.campaign import figures, report
from planexec.campaign.compare import compare, compare_lines, newcombe
from planexec.errors import CampaignError, MissingComponentError


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """One fixture campaign with its report.html (read, never changed, by the tests)."""
    folder = fill_store(tmp_path_factory.mktemp("campaign"), make_rows())
    return folder, figures.summary(folder), report.write_report(folder)


# Newcombe (1998), Statistics in Medicine 17:857, table I (Wilson score, no correction)
@pytest.mark.parametrize(("k", "n", "lo", "hi"), [
    (81, 263, 0.2553, 0.3662), (15, 148, 0.0624, 0.1605), (0, 20, 0.0, 0.1611),
    (1, 29, 0.0061, 0.1718)])
def test_wilson_interval_matches_published_values(k, n, lo, hi):
    assert figures.wilson(k, n) == pytest.approx((lo, hi), abs=5e-5)


def test_the_difference_interval_matches_newcombes_example():
    # Newcombe (1998), Statistics in Medicine 17:873, example (a): 56/70 - 48/80
    assert newcombe(48, 80, 56, 70) == pytest.approx((0.0524, 0.3339), abs=5e-5)


def test_summary_figures_of_a_group_follow_its_trials(written):
    folder, s, _ = written
    rows = [r for r in make_rows() if (r["plan"], r["family"], r["faults"])
            == ("stack", "tabletop", "arm_stop")]
    g = next(g for g in s["groups"] if (g["plan"], g["where"], g["faults"])
             == ("stack", "tabletop", "arm_stop"))
    kinds = [r["outcome"] or r["status"] for r in rows]
    assert g["trials"] == len(rows) == 25
    assert {k: g["counts"][k] for k in "abcde"} == {k: kinds.count(k) for k in "abcde"}
    assert g["success"]["k"] == kinds.count("a")
    assert (g["success"]["lo"], g["success"]["hi"]) == pytest.approx(
        figures.wilson(kinds.count("a"), 25), abs=1e-4)
    errs = [r["true_error_in"] for r in rows if r["outcome"] == "a"]
    assert g["true_error_in"]["median"] == pytest.approx(statistics.median(errs), abs=1e-4)
    assert g["true_error_in"]["max"] == pytest.approx(max(errs))
    assert sum(g["true_error_in"]["histogram"]["counts"]) == len(errs)
    assert g["true_error_in"]["histogram"]["edges"][-1] == pytest.approx(0.1)  # the tolerance
    assert g["tolerance_in"] == pytest.approx(0.1)
    feedback = [r["loops"]["STACK/feedback"] for r in rows if r["loops"]]
    assert g["loops"]["STACK/feedback"] == {"trials": len(feedback),
                                            "median": statistics.median(feedback),
                                            "max": max(feedback)}
    walls = [r["wall_s"] for r in rows]
    assert g["wall_s"]["p95"] == pytest.approx(np.percentile(walls, 95), abs=1e-4)
    assert s["overall"]["trials"] == len(s["trials"]) == 300
    json.dumps(s)  # what --json prints


def test_the_goal_tolerance_follows_the_plans_parameters(tmp_path):
    def wider(row):
        if row["plan"] == "stack" and row["faults"] == "slip":
            row["params"] = {**row["params"], "threshold": "0.2 in"}

    s = figures.summary(fill_store(tmp_path, make_rows(change=wider)))
    tol = {(g["plan"], g["faults"]): g["tolerance_in"] for g in s["groups"]}
    assert tol[("stack", "slip")] == pytest.approx(0.2)
    assert tol[("stack", "none")] == tol[("place", "slip")] == pytest.approx(0.1)
    assert s["overall"]["tolerance_in"] is None  # two tolerances: no single line to draw


def test_e_and_c_trials_come_first_with_reason_and_rerun(written):
    _, s, _ = written
    kinds = [t["kind"] for t in s["trials"]]
    n = {k: kinds.count(k) for k in figures.ATTENTION}
    assert n["e"] == 2 and n["c"] > 0 and n["crash"] == n["timeout"] == 1
    head = sum(n.values())
    assert kinds[:head] == ["e"] * n["e"] + ["c"] * n["c"] + ["crash", "timeout"]
    assert [t["idx"] for t in s["trials"][:2]] == sorted(i for i, k in SPECIAL.items()
                                                         if k == "e")
    first = s["trials"][0]
    assert "claimed success" in first["reason"]
    assert first["rerun"].startswith("planexec run stack --seed")
    lines = report.summary_lines(s)
    text = "\n".join(lines)
    assert text.index("(e) wrong state, claimed success: 2 trials") < text.index("(c) quit")
    assert first["rerun"] in lines[lines.index(next(x for x in lines if "claimed success: 2"
                                                     in x)) + 2]


def test_summary_table_columns_line_up(written):
    _, s, _ = written
    lines = report.summary_lines(s)
    header = next(x for x in lines if x.startswith("plan "))
    start = lines.index(header)
    col = header.index("success")
    rows = lines[start + 2:start + 2 + len(s["groups"]) + 1]
    assert rows[-1].startswith("all ")
    assert all(re.match(r"\d+\.\d% \[", r[col:]) for r in rows)
    assert all(r[col - 2:col] == "  " for r in rows)


def test_report_html_is_self_contained_and_small(written):
    folder, s, path = written
    assert path == folder / "report.html"
    assert os.stat(path).st_mode & 0o777 == 0o644
    assert not [p.name for p in folder.iterdir() if p.name.startswith(".report.html")]
    text = path.read_text(encoding="utf-8")
    assert not re.search(r"(src|href)\s*=\s*[\"']?(https?:)?//", text)
    assert "http://" not in text and "https://" not in text
    assert "<link" not in text and not re.search(r"<script[^>]*\ssrc=", text)
    assert path.stat().st_size < 1_500_000
    plots = re.findall(r'<img class="plot" alt="[^"]*" src="data:image/png;base64,', text)
    assert len(plots) == 6  # outcomes, error x 2 plans, loops x 2 plans, wall
    cards = re.findall(r'<div class="trial" id="trial-(\d+)"><div><span class="badge k-(\w+)"',
                       text)
    assert [k for _, k in cards] == [t["kind"] for t in s["trials"]
                                     if t["kind"] in figures.ATTENTION]
    assert [int(i) for i, _ in cards[:2]] == [7, 40]  # the (e) cards first
    assert text.count("<tr data-kind=") == 300


def test_a_failed_write_leaves_the_old_report_whole(tmp_path, monkeypatch):
    from planexec.campaign.html import page

    folder = fill_store(tmp_path, make_rows())
    (folder / "report.html").write_text("the old report")
    monkeypatch.setattr(page, "render", lambda summary, frames: "the new report")
    monkeypatch.setattr(os, "fsync", lambda fd: (_ for _ in ()).throw(OSError("disk full")))
    with pytest.raises(OSError, match="disk full"):
        report.write_report(folder)
    assert (folder / "report.html").read_text() == "the old report"
    assert [p.name for p in folder.iterdir() if p.name.startswith(".")] == []
    monkeypatch.undo()
    monkeypatch.setattr(page, "render", lambda summary, frames: "the new report")
    assert report.write_report(folder).read_text() == "the new report"


def _runner(monkeypatch, calls):
    def rerun_trial(folder, key, *, record_dir):
        calls.append(key)
        return fake_rerun(folder, key, record_dir=record_dir)

    monkeypatch.setitem(sys.modules, "planexec.campaign.runner",
                        types.SimpleNamespace(rerun_trial=rerun_trial))


def test_record_reruns_the_e_and_c_trials_and_embeds_their_frames(tmp_path, monkeypatch):
    folder = fill_store(tmp_path, make_rows())
    calls: list[str] = []
    _runner(monkeypatch, calls)
    said: list[str] = []
    text = report.write_report(folder, record=True, say=said.append).read_text()
    s = figures.summary(folder)
    expected = [t["key"] for t in s["trials"] if t["kind"] in figures.ATTENTION]
    assert calls == expected[:report.RECORD_LIMIT]
    assert len(said) == len(calls) and "seed" in said[0]
    assert text.count('<img class="frame"') == 2 * len(calls)
    assert (folder / "frames" / "00007" / "measurement_001.png").is_file()
    calls.clear()
    from planexec.campaign.html import page

    monkeypatch.setattr(page, "render", lambda summary, frames: str(sorted(frames)))
    report.write_report(folder, record=True)  # frames already recorded are reused
    assert calls == []


def test_record_without_the_runner_is_a_one_line_error(tmp_path, monkeypatch):
    folder = fill_store(tmp_path, make_rows())
    monkeypatch.setitem(sys.modules, "planexec.campaign.runner", None)
    with pytest.raises(MissingComponentError, match="--record needs") as err:
        report.write_report(folder, record=True)
    assert "\n" not in str(err.value)
    assert not (folder / "report.html").exists()


def test_a_campaign_with_no_trial_yet_reports_so(tmp_path):
    folder = fill_store(tmp_path, [])
    s = figures.summary(folder)
    assert s["finished"] == 0 and s["groups"] == []
    assert report.summary_lines(s)[-1] == "  no trial has finished yet"
    assert "No trial has finished yet" in report.write_report(folder).read_text()


def test_a_folder_without_results_is_a_clear_error(tmp_path):
    with pytest.raises(CampaignError, match="no campaign results here"):
        figures.summary(tmp_path)


def test_compare_finds_exactly_the_trials_whose_kind_changed(tmp_path):
    before = make_rows()
    changed = {r["key"] for r in before if r["plan"] == "place" and r["faults"] == "slip"
               and r["outcome"] in ("b", "c", "d")}
    changed |= {before[7]["key"]}  # the first (e) becomes (a)

    def fix(row):
        if row["key"] in changed:
            row.update(outcome="a", status="succeeded", outcome_reason="fixed in B")

    after = make_rows("c2", change=fix)
    extra = {**after[0], "key": "only-in-b", "idx": 300}
    a = fill_store(tmp_path / "a", before)
    b = fill_store(tmp_path / "b", [*after, extra], "c2")
    result = compare(a, b)
    assert {t["key"] for t in result["changed"]} == changed
    assert result["matched"] == 300 and result["only_in_b"] == ["only-in-b"]
    first = result["changed"][0]
    assert first["after"]["kind"] == "a" and first["after"]["reason"] == "fixed in B"
    slip = [g for g in result["groups"] if g["plan"] == "place" and g["faults"] == "slip"]
    assert all(g["delta"] > 0 and g["beyond_intervals"] for g in slip)
    assert all(g["after"]["counts"]["a"] == 25 for g in slip)
    untouched = next(g for g in result["groups"] if (g["plan"], g["faults"]) ==
                     ("place", "none") and g["where"] == "tabletop")
    assert untouched["delta"] == 0 and not untouched["beyond_intervals"]
    lines = compare_lines(result)
    assert f"{len(changed)} changed kind" in lines[0]
    assert sum("beyond the intervals" in x for x in lines) == len(slip)
    assert sum(x.startswith("  seed ") for x in lines) == len(changed)
    json.dumps(result)
