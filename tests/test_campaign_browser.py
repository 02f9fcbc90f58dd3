"""report.html in a real browser: headless Chromium (Debian's ``chromium`` package)
driven by playwright. It never skips: without the browser it fails saying what to
install (.ci/run installs both).

Also a tool for the docs' picture:
``python tests/test_campaign_browser.py CAMPAIGN_DIR/report.html docs/images/campaign_report.png``
"""

from __future__ import annotations

import os
import shutil
import sys
import types
from pathlib import Path
from typing import Any

import pytest

INSTALL = ("apt-get install -y chromium (Debian's package) and pip install playwright "
           "(or pip install -e '.[test]')")


def chromium_path() -> str:
    """Debian's Chromium (or $PLANEXEC_CHROMIUM); fails the test when it is missing."""
    path = os.environ.get("PLANEXEC_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
    if not Path(path).is_file():
        pytest.fail(f"the browser test needs headless Chromium: {INSTALL}", pytrace=False)
    return path


def open_browser(playwright: Any) -> Any:
    # root in CI: Chromium's sandbox refuses to start as root
    return playwright.chromium.launch(executable_path=chromium_path(), args=["--no-sandbox"])


def screenshot(report_html: Path, out: Path, width: int = 1200, height: int = 1500) -> None:
    """A picture of the page's top (``height`` px) at ``width`` px wide."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = open_browser(p)
        page = browser.new_page(viewport={"width": width, "height": height})
        page.goto(report_html.resolve().as_uri())
        page.screenshot(path=str(out))
        browser.close()


@pytest.fixture()
def playwright_api():
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.fail(f"the browser test needs playwright: {INSTALL}", pytrace=False)
    with sync_playwright() as p:
        yield p


def test_the_report_opens_in_chromium_with_its_tables_and_plots(tmp_path, monkeypatch,
                                                                   playwright_api):
    from campaign_report_support import fake_rerun, fill_store, make_rows

    from planexec.campaign import figures, report

    monkeypatch.setitem(sys.modules, "planexec.campaign.runner",
                        types.SimpleNamespace(rerun_trial=fake_rerun))
    folder = fill_store(tmp_path, make_rows())
    path = report.write_report(folder, record=True)
    s = figures.summary(folder)
    e_count = s["overall"]["counts"]["e"]

    browser = open_browser(playwright_api)
    context = browser.new_context(viewport={"width": 1200, "height": 900})
    context.grant_permissions(["clipboard-read", "clipboard-write"])
    page = context.new_page()
    problems: list[str] = []
    page.on("console", lambda m: problems.append(f"console {m.type}: {m.text}")
            if m.type in ("error", "warning") else None)
    page.on("pageerror", lambda exc: problems.append(f"page error: {exc}"))
    requests: list[str] = []
    page.on("request", lambda r: requests.append(r.url))
    page.goto(path.resolve().as_uri())
    page.wait_for_load_state("load")

    assert page.locator("#summary-table tbody tr").count() == len(s["groups"]) + 1
    assert page.locator("#trials tbody tr").count() == 300
    images = page.evaluate("""() => [...document.images].map(i => ({
        cls: i.className, ok: i.complete && i.naturalWidth > 0}))""")
    assert [i["cls"] for i in images].count("plot") == 6
    assert [i["cls"] for i in images].count("frame") == 2 * report.RECORD_LIMIT
    assert all(i["ok"] for i in images), images
    assert page.locator(".trial").first.inner_text().startswith("(e)")

    copy = page.locator(".trial button.copy").first
    copy.click()
    page.wait_for_function("b => b.textContent !== 'copy'", arg=copy.element_handle())
    assert copy.inner_text() in ("copied", "select it and copy")
    if copy.inner_text() == "copied":
        assert page.evaluate("navigator.clipboard.readText()") == s["trials"][0]["rerun"]

    page.locator("#all-trials + details > summary").click()
    page.select_option("#kind-filter", "e")
    assert page.locator("#trials tbody tr:visible").count() == e_count

    page.screenshot(path=str(tmp_path / "report.png"), full_page=False)
    assert (tmp_path / "report.png").stat().st_size > 10_000
    browser.close()
    assert problems == []
    assert all(u.startswith(("file:", "data:")) for u in requests), requests


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: python tests/test_campaign_browser.py REPORT.html OUT.png")
    screenshot(Path(sys.argv[1]), Path(sys.argv[2]))
