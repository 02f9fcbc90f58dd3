"""The replay page, the harness' viewer records, the MCAP log and the corner-finder's
picture of one window, from one real STACK run (tests/view_support.py)."""

from __future__ import annotations

import json
import sys
from collections import Counter

import numpy as np
import pytest
from view_support import first, page_json, run_cli, stack_run

from planexec.bundled import BUILTIN_PLANS
from planexec.view.mcap_log import LOG_KINDS, TOPICS


def _approach_route() -> int:
    """The line of GRASP's approach route that recovers the square's corrections (rule III),
    which decides the first failure of a STACK run on the default scene."""
    lines = (BUILTIN_PLANS / "grasp.yaml").read_text(encoding="utf-8").splitlines()
    return 1 + next(i for i, line in enumerate(lines)
                    if "match: {failure: guard, rule: III}" in line)

def test_the_run_writes_a_self_contained_page_of_its_whole_trace():
    run = stack_run()
    assert run["code"] == 0, run["err"]
    assert f"replay page: {run['html']}" in run["out"]
    html = run["html"].read_text(encoding="utf-8")
    assert len(html.encode("utf-8")) < 2_000_000
    # nothing fetched from anywhere: no external script, style, image or font
    assert not any(s in html for s in ('src="http', "href=\"http", "<link", "@import", "url("))
    data = page_json(html)
    assert data["records"] == run["records"]
    assert data["goal"].startswith("A stacked on B")
    tree = data["tree"]
    assert tree["id"] == "STACK" and tree["src"] == "stack.yaml:1"
    grasp = next(c for c in tree["children"] if c["id"] == "STACK/grasp")
    approach = next(c for c in grasp["children"] if c["id"] == "STACK/grasp/GRASP/approach")
    assert (approach["kind"], approach["label"], approach["src"]) == ("skill", "MOVETO",
                                                                      "grasp.yaml:36")
    assert any(r["src"] == f"grasp.yaml:{_approach_route()}" and r["action"].startswith("recover")
               for r in approach["routes"])


def test_the_harness_records_what_the_page_needs():
    recs = stack_run()["records"]
    kinds = [r["kind"] for r in recs]
    assert kinds[:2] == ["run_start", "world_start"]
    start = recs[1]["state"]
    assert set(start["objects"]) == {"A", "B"} and len(start["squares"]) == 100
    truths = [r for r in recs if r["kind"] == "truth"]
    assert truths[0]["sizes"] == pytest.approx({"A": 1.25 * 0.0254, "B": 1.5 * 0.0254})
    assert all(set(t["cubes"]) == {"A", "B"} and len(t["hand"]) == 4 for t in truths)
    assert truths[-1]["held"] is None and len(truths[-1]["target"]) == 2
    # A truly ends near the goal's target (the run succeeded within 0.1 in)
    end = truths[-1]
    assert np.hypot(*np.subtract(end["cubes"]["A"][:2], end["target"])) < 0.1 * 0.0254 * 1.5
    frames = [r for r in recs if r["kind"] == "frame"]
    reads = [r for r in recs if r["kind"] == "hardware" and r["command"] == "read_window"]
    windows = [r for r in recs if r["kind"] == "window"]
    assert frames and frames[0]["width"] == 333 and set(frames[0]["cubes"]) <= {"A", "B"}
    failed = sum(1 for r in reads if "error" in r)
    assert len(windows) == len(reads) - failed and failed >= 1  # lost reads have no pixels
    assert all(len(w["pixels"]) == w["width"] * w["height"] for w in windows)
    assert first(recs, "step_end", step="STACK/grasp/GRASP/locate")["result"]["x"] < 0


def test_view_rebuilds_the_same_page_from_the_trace_file(tmp_path):
    run = stack_run()
    code, out, err = run_cli("view", str(run["trace"]), "-o", str(tmp_path / "again.html"))
    assert code == 0, err
    again = page_json((tmp_path / "again.html").read_text(encoding="utf-8"))
    assert again == page_json(run["html"].read_text(encoding="utf-8"))


def test_view_without_the_plan_file_draws_the_tree_from_the_trace(tmp_path):
    recs = [dict(r) for r in stack_run()["records"]]
    recs[0]["file"] = str(tmp_path / "moved.yaml") + ":1:1"
    trace = tmp_path / "t.jsonl"
    trace.write_text("".join(json.dumps(r) + "\n" for r in recs), encoding="utf-8")
    code, out, err = run_cli("view", str(trace))
    assert code == 0, err
    data = page_json((tmp_path / "t.html").read_text(encoding="utf-8"))
    assert data["tree"] is None and len(data["records"]) == len(recs)
    code, out, err = run_cli("view", str(trace), "--plan", str(tmp_path / "nope.yaml"))
    assert code == 2 and "nope.yaml" in err and "Traceback" not in err


def test_the_mcap_log_reads_back_with_foxglove_schemas_in_simulated_time():
    from mcap.reader import make_reader

    run = stack_run()
    recs = run["records"]
    with run["mcap"].open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        schemas = {s.id: s for s in summary.schemas.values()}
        channels = {c.topic: c for c in summary.channels.values()}
        assert set(channels) == set(TOPICS)
        names = {topic: schemas[c.schema_id].name for topic, c in channels.items()}
        assert names["/scene/truth"] == names["/scene/believed"] == "foxglove.SceneUpdate"
        assert names["/camera/image"] == "foxglove.CompressedImage"
        assert names["/camera/annotations"] == "foxglove.ImageAnnotations"
        assert names["/log"] == "foxglove.Log"
        assert all(c.message_encoding == "json" for c in channels.values())
        assert all(s.encoding == "jsonschema" for s in schemas.values())
        messages = [(ch.topic, m.log_time, json.loads(m.data))
                    for _, ch, m in reader.iter_messages(log_time_order=False)]
    counts = Counter(topic for topic, _, _ in messages)
    kinds = Counter(r["kind"] for r in recs)
    assert counts["/planexec/trace"] == len(recs)
    assert counts["/log"] == sum(kinds[k] for k in LOG_KINDS)
    assert counts["/camera/image"] == kinds["frame"]
    assert counts["/scene/truth"] == kinds["truth"]
    assert counts["/planexec/world"] == kinds["world"] + kinds["world_start"]
    trace_msgs = [(t, m) for topic, t, m in messages if topic == "/planexec/trace"]
    assert [m["seq"] for _, m in trace_msgs] == [r["seq"] for r in recs]
    assert [t for t, _ in trace_msgs] == [round(r["t"] * 1e9) for r in recs]
    decision = next(m for topic, _, m in messages if topic == "/log"
                    and m["message"].startswith("decision for STACK/grasp/GRASP/approach"))
    assert decision["file"].endswith("grasp.yaml") and decision["line"] == _approach_route()
    assert decision["level"] == 3
    image = next(m for topic, _, m in messages if topic == "/camera/image")
    assert image["format"] == "png" and image["data"].startswith("iVBOR")  # a PNG, base64
    truth = next(m for topic, _, m in messages if topic == "/scene/truth")
    assert {e["id"] for e in truth["entities"]} >= {"cube A", "cube B", "hand"}


def test_export_writes_the_same_log_from_the_trace(tmp_path):
    from mcap.reader import make_reader

    run = stack_run()
    code, out, err = run_cli("export", str(run["trace"]), "--mcap", str(tmp_path / "x.mcap"))
    assert code == 0, err

    def counts(path):
        with path.open("rb") as f:
            stats = make_reader(f).get_summary().statistics
            return dict(stats.channel_message_counts), stats.message_count

    assert counts(tmp_path / "x.mcap") == counts(run["mcap"])


def test_without_the_viz_extra_mcap_is_one_line_of_advice(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "mcap", None)
    code, out, err = run_cli("export", str(stack_run()["trace"]), "--mcap",
                             str(tmp_path / "x.mcap"))
    assert code == 2 and err.count("\n") == 1 and "planexec[viz]" in err
    assert not (tmp_path / "x.mcap").exists()
    code, out, err = run_cli("run", "stack", "--hardware", "none", "--mcap",
                             str(tmp_path / "y.mcap"))
    assert code == 2 and "planexec[viz]" in err and out == ""  # said before the run


def test_window_draws_one_read_as_the_corner_finder_saw_it(tmp_path):
    import cv2

    from planexec.view.window_picture import window_pair

    run = stack_run()
    recs = run["records"]
    reads = [r for r in recs if r["kind"] == "hardware" and r["command"] == "read_window"]
    assert reads[0]["step"] == "STACK/before"  # B located before the grasp (the height shift)
    assert window_pair(recs, 1)[0] == [1, 2] and window_pair(recs, 2)[0] == [1, 2]
    out = tmp_path / "win.png"
    code, text, err = run_cli("view", str(run["trace"]), "--window", "2", "-o", str(out))
    assert code == 0, err
    img = cv2.imread(str(out))
    assert img.shape[1] == 18 * 24 and img.shape[0] > 18 * 24  # the 18 x 18 window, 24 px
    # the boundary points are drawn (orange-ish) and a fitted line (green)
    assert ((img[:, :, 0] > 200) & (img[:, :, 1] > 120) & (img[:, :, 2] < 60)).any()
    assert ((img[:, :, 1] > 150) & (img[:, :, 0] < 60) & (img[:, :, 2] < 60)).any()
    code, text, err = run_cli("view", str(run["trace"]), "--window", str(len(reads) + 1))
    assert code == 2 and f"has {len(reads)} window reads" in err


def test_a_trace_without_pixels_says_how_to_get_them(tmp_path):
    plain = [r for r in stack_run()["records"] if r["kind"] not in ("frame", "window")]
    trace = tmp_path / "plain.jsonl"
    trace.write_text("".join(json.dumps(r) + "\n" for r in plain), encoding="utf-8")
    code, out, err = run_cli("view", str(trace), "--window", "1")
    assert code == 2 and "--frames" in err and err.count("\n") == 1


def test_a_run_on_test_doubles_records_the_world_model_but_no_truth(tmp_path):
    trace = tmp_path / "doubles.jsonl"
    run_cli("run", "stack", "--hardware", "none", "-q", "--trace", str(trace))
    kinds = [json.loads(line)["kind"] for line in trace.read_text(encoding="utf-8").splitlines()]
    assert kinds[:2] == ["run_start", "world_start"] and "truth" not in kinds


def test_record_adds_legend_labels_top_down_views_and_a_time_bar():
    from PIL import Image

    rec = stack_run()["record"]
    pngs = sorted(rec.glob("measurement_*.png"))
    tops = sorted(rec.glob("topdown_*.png"))
    assert pngs and [p.name[-7:] for p in tops] == [p.name[-7:] for p in pngs]
    bars = []
    with Image.open(rec / "run.gif") as gif:
        for i in (0, gif.n_frames - 1):
            gif.seek(i)
            bottom = np.asarray(gif.convert("RGB"))[-3]
            bars.append(int(((bottom[:, 0] > 200) & (bottom[:, 1] > 150)
                             & (bottom[:, 2] < 80)).sum()))
        width = gif.size[0]
    assert bars[0] < bars[1] and bars[1] > 0.9 * width  # the bar fills with time


def test_the_viewer_records_keep_a_seed_s_trace_the_same():
    from task_runs import DEFAULT, PLANS, rig_for

    from planexec.exec import MemorySink
    from planexec.plan import load_plan
    from planexec.trial import goal_of, run_judged
    from planexec.view.observe import RunObserver

    def traced() -> list[str]:
        plan = load_plan(PLANS / "grasp.yaml")
        rig = rig_for(DEFAULT, seed=3)
        sink = MemorySink()
        run_judged(plan, rig, seed=3, sinks=[sink], watchers=[
            RunObserver(rig.world, rig.simulator, goal=goal_of(plan), frames=True)])
        return sink.lines

    first_run, second_run = traced(), traced()
    assert first_run == second_run
    kinds = Counter(json.loads(line)["kind"] for line in first_run)
    assert kinds["truth"] > 3 and kinds["frame"] > 1 and kinds["window"] > 10
