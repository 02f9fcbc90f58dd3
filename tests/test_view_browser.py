"""The replay page and the live view in a real browser: Debian's headless Chromium driven
by playwright, as in test_campaign_browser.py (never skipped: without the browser the
test fails saying what to install).

Also the tool for the docs' pictures:
``python tests/test_view_browser.py docs/images`` (the replay page of the test STACK run
at its first failure, and the live view of a GRASP half-way).
"""

from __future__ import annotations

import sys
import threading
from pathlib import Path
from typing import Any

from test_campaign_browser import open_browser, playwright_api  # noqa: F401 - a fixture
from view_support import stack_run

DATA = Path(__file__).resolve().parents[1] / "planexec" / "data"


def _watch(page: Any) -> list[str]:
    problems: list[str] = []
    page.on("console", lambda m: problems.append(f"console {m.type}: {m.text}")
            if m.type in ("error", "warning") else None)
    page.on("pageerror", lambda exc: problems.append(f"page error: {exc}"))
    return problems


def _status(page: Any, path: str) -> str:
    return page.locator(f'#tree li[data-path="{path}"]').first.get_attribute("data-status")


def open_replay(playwright: Any, html: Path, width: int = 1400, height: int = 1200) -> Any:
    browser = open_browser(playwright)
    page = browser.new_page(viewport={"width": width, "height": height})
    return browser, page


def test_the_replay_page_shows_the_tree_a_failure_its_route_and_that_moments_world(
        playwright_api):  # noqa: F811 - the fixture
    run = stack_run()
    recs = run["records"]
    browser, page = open_replay(playwright_api, run["html"])
    problems = _watch(page)
    requests: list[str] = []
    page.on("request", lambda r: requests.append(r.url))
    page.goto(run["html"].resolve().as_uri())
    page.wait_for_load_state("load")

    # at the start: the plan is running, nothing else has run
    assert _status(page, "STACK") == "running"
    assert _status(page, "STACK/grasp/GRASP/approach") == "not run"
    assert page.locator("#tree li").count() >= 30
    row = page.locator('#tree li[data-path="STACK/grasp/GRASP/approach"] > .row')
    assert "MOVETO" in row.inner_text() and "grasp.yaml:36" in row.inner_text()

    # the arrows step through the records; play runs them in simulated time
    page.keyboard.press("ArrowRight")
    page.keyboard.press("ArrowRight")
    assert page.evaluate("planexecViewer.cursor()") == 2
    page.select_option("#speed", "10")
    page.click("#play")
    page.wait_for_function("planexecViewer.cursor() > 20")
    page.click("#play")  # pause
    assert page.inner_text("#play").endswith("play")
    page.keyboard.press("Home")

    # to the failure: GRASP's approach breaks guard rule III; its route recovers
    page.click("#next-failure")
    failure = next(r for r in recs if r["kind"] == "failure")
    decision = next(r for r in recs if r["kind"] == "decision")
    cursor = page.evaluate("planexecViewer.cursor()")
    assert recs[cursor]["seq"] == decision["seq"]
    assert abs(float(page.input_value("#scrub")) - failure["t"]) < 1e-6
    box = page.locator("#failures .failure.current")
    assert "guard" in box.inner_text() and "STACK/grasp/GRASP/approach" in box.inner_text()
    # the route is shown as file:line (no machine-specific folder), the full path on hover
    source = decision["route"]["source"]
    file_line = ":".join(Path(source).name.split(":")[:2])
    assert box.locator(".route-src").inner_text() == file_line
    assert box.locator(".route-src").get_attribute("title") == source
    assert box.locator(".action").inner_text() == "recover"
    assert _status(page, "STACK/grasp/GRASP/approach") == "failed"
    assert _status(page, "STACK/grasp/GRASP/locate") == "ok"
    # the world model of that moment: A located (its c.t.c. fresh), nothing held, no
    # square's corrections known yet (why rule III failed)
    world = page.locator("#world").inner_text()
    assert "WM1 held: nothing" in world and "no square" in world
    assert "fresh" in world
    stack = page.locator("#stack").inner_text()
    assert "STACK/grasp/GRASP/approach" in stack and "MOVETO" in stack
    page.screenshot(path=str(run["folder"] / "replay.png"))
    assert (run["folder"] / "replay.png").stat().st_size > 20_000

    # at the end: the approach recovered (find_corrections, then the retry went through)
    page.keyboard.press("End")
    assert _status(page, "STACK/grasp/GRASP/approach") == "recovered"
    assert _status(page, "STACK/grasp/GRASP/approach/FIND_CORRECTIONS") == "ok"
    assert _status(page, "STACK/final") == "ok"
    assert _status(page, "STACK") == "recovered"
    faults = page.locator("#faults .fault").count()
    assert faults == sum(1 for r in recs if r["kind"] == "fault")
    assert "A believed" in page.locator("#table-view").inner_text()
    assert "A true" in page.locator("#table-view").inner_text()
    assert page.locator("#camera-view svg rect").count() >= 1  # the last windows read
    browser.close()
    assert problems == []
    assert all(u.startswith(("file:", "data:")) for u in requests), requests


class _Gate:
    """A trace sink that holds the run at its first ``step_end`` until released (so the
    test can look at the browser while the run is still going)."""

    def __init__(self) -> None:
        self.reached = threading.Event()
        self.release = threading.Event()
        self.at: int | None = None

    def write(self, record: dict[str, Any]) -> None:
        if self.at is None and record["kind"] == "step_end":
            self.at = record["seq"]
            self.reached.set()
            self.release.wait(60)

    def close(self) -> None:
        pass


def live_grasp(playwright: Any, shot: Path | None = None) -> dict[str, Any]:
    """A real GRASP run served live to Chromium, held at its first step's end."""
    from task_runs import DEFAULT, PLANS, rig_for

    from planexec.exec import MemorySink
    from planexec.plan import load_plan
    from planexec.trial import goal_of, run_judged
    from planexec.view.live import LiveView
    from planexec.view.observe import RunObserver

    plan = load_plan(PLANS / "grasp.yaml")
    rig = rig_for(DEFAULT, seed=0)
    live = LiveView(plan, port=0)
    url = live.start()
    browser = open_browser(playwright)
    page = browser.new_page(viewport={"width": 1400, "height": 1100})
    problems = _watch(page)
    page.goto(url)
    page.wait_for_function("document.getElementById('live-state').textContent === 'live'")
    assert page.evaluate("planexecViewer.records.length") == 0  # nothing ran yet

    gate, memory = _Gate(), MemorySink()
    observer = RunObserver(rig.world, rig.simulator, goal=goal_of(plan), frames=True)
    out: dict[str, Any] = {}
    thread = threading.Thread(target=lambda: out.setdefault("run", run_judged(
        plan, rig, sinks=[live, gate, memory], watchers=[observer])))
    thread.start()
    try:
        assert gate.reached.wait(60)
        # the run is held: what the browser has came while it was running
        page.wait_for_function(f"planexecViewer.records.length >= {gate.at + 1}")
        out["while_running"] = {
            "alive": thread.is_alive(),
            "root": _status(page, "GRASP"), "open": _status(page, "GRASP/open"),
            "outcome": page.locator("#outcome").inner_text()}
        if shot is not None:
            page.screenshot(path=str(shot))
    finally:
        gate.release.set()
        thread.join(120)
    page.wait_for_function("planexecViewer.records.some(r => r.kind === 'run_end')")
    page.wait_for_function("document.getElementById('live-state').textContent === 'run over'")
    out["seqs"] = page.evaluate("planexecViewer.records.map(r => r.seq)")
    out["root_end"] = _status(page, "GRASP")
    out["records"] = memory.records
    out["served"] = live.served
    browser.close()
    live.stop()
    out["problems"] = problems
    return out


def test_the_live_page_receives_the_records_as_the_run_produces_them(
        playwright_api):  # noqa: F811 - the fixture
    got = live_grasp(playwright_api)
    held = got["while_running"]
    assert held["alive"] and held["outcome"] == "running…"
    assert held["root"] == "running" and held["open"] == "ok"
    assert got["run"].report.ok
    # every record arrived, once, in order (the run's last records came after the gate)
    assert got["seqs"] == [r["seq"] for r in got["records"]]
    failed = any(r["kind"] == "failure" for r in got["records"])  # rule III, recovered
    assert got["root_end"] == ("recovered" if failed else "ok") and got["served"] >= 1
    assert got["problems"] == []


def _pictures(out_dir: Path) -> None:
    from playwright.sync_api import sync_playwright

    out_dir.mkdir(parents=True, exist_ok=True)
    run = stack_run()
    with sync_playwright() as p:
        browser, page = open_replay(p, run["html"], 1400, 1300)
        page.goto(run["html"].resolve().as_uri())
        page.click("#next-failure")
        page.screenshot(path=str(out_dir / "viewer_replay.png"))
        browser.close()
        live_grasp(p, out_dir / "viewer_live.png")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python tests/test_view_browser.py OUT_DIR")
    _pictures(Path(sys.argv[1]))
