"""The replay page: one self-contained HTML file (script, style, camera frames and the
trace inlined; no network, works from file://). The live view serves the same page."""

from __future__ import annotations

import logging
from collections.abc import Iterable, Sequence
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

from planexec.view.files import atomic_output
from planexec.view.replay import load_run_plan, page_data, to_script_json

log = logging.getLogger(__name__)

TEMPLATE = """<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title}</title>
<style>{css}</style>
</head>
<body>
<header><h1 id="title"></h1>
<div class="sub"><span id="goal"></span> · <span id="outcome"></span>
 · <span id="live-state"></span></div></header>
<div id="controls">
 <button id="prev" title="previous record (←)">◄</button>
 <button id="play" title="play / pause (space)">► play</button>
 <button id="next" title="next record (→)">►</button>
 <select id="speed" title="simulated seconds per second">
  <option value="1">1×</option><option value="2" selected>2×</option>
  <option value="5">5×</option><option value="10">10×</option></select>
 <input id="scrub" type="range" min="0" max="1" value="0" step="any"
  aria-label="simulated time">
 <button id="next-failure" title="the next failure">next failure</button>
 <span id="clock"></span>
 <span class="muted">← → records · ↑ ↓ steps · space play</span>
</div>
<svg id="timeline" role="img" aria-label="the run's timeline: failures red, faults orange"></svg>
<main>
 <div class="col">
  <section><h2>Plan</h2>
   <div class="legend"><span><span class="badge b-notrun">not run</span></span>
    <span><span class="badge b-running">running</span></span>
    <span><span class="badge b-ok">ok</span></span>
    <span><span class="badge b-failed">failed</span></span>
    <span><span class="badge b-recovered">recovered</span></span></div>
   <div id="tree"></div></section>
 </div>
 <div class="col">
  <div class="grid2">
   <section><h2>Now</h2><div id="now"></div>
    <h2 style="margin-top:8px">Call stack</h2><ol id="stack"></ol>
    <h2>Skill</h2><div id="skill"></div></section>
   <section><h2>Failures and the routes that decided them</h2><div id="failures"></div>
    <h2 style="margin-top:8px">Faults injected so far</h2><div id="faults"></div></section>
  </div>
  <section><h2>World model (WM1-WM14) at this moment</h2><div id="world"></div></section>
  <div class="grid2">
   <section id="camera"><h2>Camera: the frame last read</h2>
    <div class="legend"><span><i class="swatch" style="background:#ffb300"></i>window read</span>
     <span><i class="swatch" style="background:#00e5ff"></i>predicted</span>
     <span><i class="swatch" style="background:#ff1744"></i>found</span>
     <span><i class="swatch" style="background:#00e676"></i>corner sides</span>
     <span><i class="swatch" style="background:#ff00ff"></i>not found</span></div>
    <div id="camera-view"></div><div id="camera-caption" class="muted"></div></section>
   <section id="table"><h2>The table from above</h2>
    <div class="legend"><span><i class="swatch" style="background:#1565c0"></i>believed
     (world model, arm)</span>
     <span><i class="swatch" style="background:#8e24aa"></i>truth (simulator, dashed)</span>
     <span><i class="swatch" style="background:#2e7d32"></i>goal target (truth)</span>
     <span><i class="swatch" style="background:#e8f5e9;height:10px"></i>corrections
     known</span></div>
    <div id="table-view"></div></section>
  </div>
  <section id="events"><h2>Records</h2>
   <table><thead><tr><th>seq</th><th>t (s)</th><th>kind</th><th>step</th><th>what</th></tr>
   </thead><tbody id="events-body"></tbody></table></section>
 </div>
</main>
<script id="data" type="application/json">{data}</script>
<script>{js}</script>
</body>
</html>
"""


@cache
def _asset(name: str) -> str:
    return resources.files("planexec.view").joinpath(name).read_text(encoding="utf-8")


def render_page(data: dict[str, Any]) -> str:
    """The page's HTML for ``data`` (:func:`planexec.view.replay.page_data`)."""
    import re
    from html import escape

    parts = {"title": escape(str(data.get("title", "run"))), "css": _asset("viewer.css"),
             "js": _asset("viewer.js"), "data": to_script_json(data)}
    return re.sub(r"\{(title|css|js|data)\}", lambda m: parts[m.group(1)], TEMPLATE)


def write_page(path: str | Path, records: Iterable[dict[str, Any]], plan: Any = None) -> Path:
    """Write the replay page of ``records`` to ``path`` (through a temporary file and a
    rename: no half-written page)."""
    html = render_page(page_data(records, plan))
    with atomic_output(path) as f:
        f.write(html)
    log.info("replay page written to %s (%d bytes)", path, len(html.encode("utf-8")))
    return Path(path)


def write_trace_page(trace: str | Path, out: str | Path, plan_file: str | None = None,
                     library_dirs: Sequence[str] = ()) -> Path:
    """``planexec view TRACE -o out``: the replay page of a trace file."""
    from planexec.exec.trace import read_trace

    records = list(read_trace(trace))
    plan = load_run_plan(records, plan_file, library_dirs)
    return write_page(out, records, plan)


__all__ = ["render_page", "write_page", "write_trace_page"]
