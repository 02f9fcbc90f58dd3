"""report.html from a campaign's figures: one self-contained page.

Plots are PNGs embedded as ``data:`` URIs, the style sheet and the one small script
(copy buttons, a filter) are inlined from this package: the page loads nothing, so it
works from file://, offline, mailed or archived as one file.
"""

from __future__ import annotations

import base64
import html
from collections.abc import Iterable, Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import Any
from urllib.parse import quote

from planexec.campaign import figures
from planexec.campaign.html import plots

SHOWN_PER_KIND = 200
"""Most trials of each attention kind shown as cards (the rest are in the trial table)."""
TABLE_ROWS = 2000
"""Most rows of the all-trials table (``--json`` has every trial)."""
REASON_CHARS = 200


def _e(value: Any) -> str:
    return html.escape("" if value is None else str(value), quote=True)


def _asset(name: str) -> str:
    return resources.files("planexec.campaign.html").joinpath(name).read_text(encoding="utf-8")


def _img(png: bytes | None, alt: str, cls: str = "plot") -> str:
    if png is None:
        return ""
    data = base64.b64encode(png).decode("ascii")
    return f'<img class="{cls}" alt="{_e(alt)}" src="data:image/png;base64,{data}">'


def _badge(kind: str) -> str:
    text = f"({kind})" if kind in "abcde" else kind
    return f'<span class="badge k-{_e(kind)}" title="{_e(figures.KIND_NAMES[kind])}">{text}</span>'


def _table(header: Sequence[str], rows: Iterable[Sequence[str]], *, numeric: Iterable[int] = (),
           row_attrs: Iterable[str] | None = None, table_id: str = "", raw: bool = False
           ) -> str:
    """An HTML table; cells are escaped unless ``raw`` (then they are HTML already)."""
    numeric = set(numeric)
    cls = [' class="num"' if i in numeric else "" for i in range(len(header))]
    head = "".join(f"<th{cls[i]}>{_e(h)}</th>" for i, h in enumerate(header))
    attrs = iter(row_attrs) if row_attrs is not None else None
    body = []
    for row in rows:
        extra = next(attrs) if attrs is not None else ""
        cells = "".join(f"<td{cls[i]}>{c if raw else _e(c)}</td>" for i, c in enumerate(row))
        body.append(f"<tr{extra}>{cells}</tr>")
    ident = f' id="{table_id}"' if table_id else ""
    return (f'<div class="scroll"><table{ident}><thead><tr>{head}</tr></thead>'
            f"<tbody>{''.join(body)}</tbody></table></div>")


# --------------------------------------------------------------------- sections
def _headline(s: Mapping[str, Any]) -> str:
    camp = s.get("campaign") or {}
    total = camp.get("total")
    done = f"{s['finished']}" + (f" of {total}" if total is not None else "")
    meta = (f"{done} trials finished · created {_e(camp.get('created', '?'))} · planexec "
            f"{_e(camp.get('version', '?'))} · folder {_e(s['folder'])}")
    out = [f"<h1>Campaign {_e(camp.get('id', Path(s['folder']).name))}</h1>",
           f'<p class="meta">{meta}</p>']
    if not s["finished"]:
        return "".join(out) + '<p class="note">No trial has finished yet.</p>'
    o = s["overall"]
    counts = " · ".join(f"{_badge(k)} {o['counts'][k]}" for k in figures.shown_kinds(s))
    out.append(f"<p>{counts} · success {_e(figures.rate_text(o['success']))} (95% interval)</p>")
    e = o["counts"]["e"]
    if e:
        out.append(f'<p class="alarm"><b>{e} trial{"s" if e != 1 else ""} claimed success '
                   'in a wrong state (e)</b>: listed first under '
                   '<a href="#attention">Trials to look at</a>.</p>')
    else:
        out.append('<p class="calm">No trial claimed success in a wrong state (e).</p>')
    return "".join(out)


def _summary(s: Mapping[str, Any]) -> str:
    header, rows = figures.summary_rows(s)
    kinds = figures.shown_kinds(s)
    first, last = 3, 3 + len(kinds)
    bad = {header.index(k) for k in ("c", "e", "crash", "timeout") if k in header}
    html_rows = []
    for row in rows:
        html_rows.append([f'<span class="bad">{_e(c)}</span>' if i in bad and c not in ("0", "")
                          else _e(c) for i, c in enumerate(row)])
    attrs = ["" for _ in s["groups"]] + ([' class="all"'] if len(rows) > len(s["groups"])
                                         else [])
    return ("<h2 id='summary'>Summary</h2>"
            "<p class='note'>One row per plan × scene family (or scene) × fault set. "
            "success: the share of (a) with its Wilson 95% interval; true error: the "
            "successes' final error against the simulator's truth, max(|dx|, |dy|); "
            "tol: the plan goal's tolerance.</p>"
            + _table(header, html_rows, numeric=range(first, last + 1), row_attrs=attrs,
                     table_id="summary-table", raw=True)
            + "<h3>Outcomes per group</h3>"
            + _img(plots.outcome_bars(s), "outcome shares per group"))


def _frames(entry: Mapping[str, Any] | None, stored: str) -> str:
    if entry is None:
        return ""
    if entry.get("error"):
        return f'<p class="note">Re-running it failed: {_e(entry["error"])}</p>'
    pngs: list[Path] = list(entry.get("pngs") or [])
    result = entry.get("result") or {}
    again = result.get("outcome")
    note = ""
    if again is not None and again != stored:
        note = (f' <b class="bad">The re-run ended ({_e(again)}), not ({_e(stored)}) as '
                'stored: the trial did not repeat.</b>')
    if not pngs:
        return f'<p class="note">The re-run made no measurement frame.{note}</p>'
    figs = "".join(f"<figure>{_img(p.read_bytes(), p.name, 'frame')}"
                   f"<figcaption>{_e(p.name)}</figcaption></figure>" for p in pngs)
    return (f"<details open><summary>{len(pngs)} measurement frame"
            f"{'s' if len(pngs) != 1 else ''} (re-run){note}</summary>"
            f'<div class="frames">{figs}</div></details>')


def _card(t: Mapping[str, Any], frames: Mapping[str, Mapping[str, Any]]) -> str:
    ident = f"cmd-{int(t['idx'])}"
    facts = [f"seed {_e(t['seed'])}", _e(t["plan"]), _e(figures.where(t)),
             f"faults {_e(figures.faults_name(t))}"]
    if t.get("true_error_in") is not None:
        facts.append(f"true error {t['true_error_in']:.3f} in")
    if t.get("believed_error_in") is not None:
        facts.append(f"believed {t['believed_error_in']:.3f} in")
    if t.get("wall_s") is not None:
        facts.append(f"{t['wall_s']:.1f} s")
    out = [f'<div class="trial" id="trial-{int(t["idx"])}">',
           f"<div>{_badge(t['kind'])} {' · '.join(facts)}</div>",
           f'<div class="why">{_e(t["reason"])}</div>']
    if t.get("rerun"):
        out.append(f'<div class="cmd"><code id="{ident}">{_e(t["rerun"])}</code>'
                   f'<button class="copy" type="button" data-target="{ident}">copy</button>'
                   "</div>")
    links = [f'<a href="{_e(quote(t[k]))}">{label}</a>'
             for k, label in (("report_path", "report"), ("trace_path", "trace")) if t.get(k)]
    if links:
        out.append(f'<div class="note">{" · ".join(links)}'
                   + (f" · <code>planexec explain {_e(t['trace_path'])}</code> tells why"
                      if t.get("trace_path") else "") + "</div>")
    out.append(_frames(frames.get(t["key"]), t["kind"]) if frames else "")
    out.append("</div>")
    return "".join(out)


def _attention(s: Mapping[str, Any], frames: Mapping[str, Mapping[str, Any]]) -> str:
    out = ["<h2 id='attention'>Trials to look at</h2>"]
    shown = 0
    for kind in figures.ATTENTION:
        these = [t for t in s["trials"] if t["kind"] == kind]
        if not these:
            continue
        shown += len(these)
        out.append(f"<h3>{_badge(kind)} {_e(figures.KIND_NAMES[kind])}: {len(these)}</h3>")
        out += [_card(t, frames) for t in these[:SHOWN_PER_KIND]]
        if len(these) > SHOWN_PER_KIND:
            out.append(f'<p class="note">… and {len(these) - SHOWN_PER_KIND} more in the '
                       "trial table below.</p>")
    if not shown:
        out.append('<p class="calm">None: no (e), (c), crash or timeout.</p>')
    elif not frames:
        out.append('<p class="note"><code>planexec campaign report DIR --record</code> '
                   "re-runs the first of these trials and shows the camera frame of every "
                   "feedback measurement; or add <code>--record FOLDER</code> to a trial's "
                   "command.</p>")
    return "".join(out)


def _plans(s: Mapping[str, Any]) -> list[str]:
    return sorted({g["plan"] for g in s["groups"]})


def _errors(s: Mapping[str, Any]) -> str:
    out = ["<h2 id='errors'>True final error of the successes</h2>",
           "<p class='note'>Left: how many successes ended at each error; right: the share "
           "at or below each error. The dashed red line is the plan goal's tolerance: a "
           "curve that reaches 100% well left of it has margin.</p>"]
    for plan in _plans(s):
        groups = [g for g in s["groups"] if g["plan"] == plan]
        if any(g["true_error_in"]["n"] for g in groups):
            out.append(_img(plots.error_plot(plan, groups, s["trials"]),
                            f"{plan}: true error histogram and CDF"))
        else:
            out.append(f'<p class="note">{_e(plan)}: no success with a true error.</p>')
    return "".join(out)


def _loops(s: Mapping[str, Any]) -> str:
    out = ["<h2 id='loops'>Feedback loops</h2>",
           "<p class='note'>Iterations of each feedback loop's last run in each trial "
           "(thesis 5.2: one or two corrections are the norm); the tables give the median "
           "and the largest per group.</p>"]
    drawn = False
    for plan in _plans(s):
        groups = [g for g in s["groups"] if g["plan"] == plan]
        names = sorted({n for g in groups for n in g["loops"]})
        if not names:
            continue
        drawn = True
        out.append(_img(plots.loops_plot(plan, s["trials"]), f"{plan}: loop iterations"))
        rows = [[n.split("/", 1)[-1], *(f"{g['loops'][n]['median']:g} / {g['loops'][n]['max']}"
                                        if n in g["loops"] else "-" for g in groups)]
                for n in names]
        out.append(_table([f"{plan}: loop (median / max)",
                           *(f"{g['where']} · {g['faults']}" for g in groups)],
                          rows, numeric=range(1, len(groups) + 1), table_id=f"loops-{plan}"))
    if not drawn:
        out.append('<p class="note">No trial ran a feedback loop.</p>')
    return "".join(out)


def _wall(s: Mapping[str, Any]) -> str:
    png = plots.wall_plot(s["trials"])
    rows = [[plots.group_label(g), *(figures.number_text(g["wall_s"][k], ".2f")
                                     for k in ("median", "p95", "max"))] for g in s["groups"]]
    return ("<h2 id='wall'>Wall time per trial</h2>" + _img(png, "wall time per trial")
            + _table(["group", "median s", "p95 s", "max s"], rows, numeric=(1, 2, 3),
                     table_id="wall-table"))


def _trials(s: Mapping[str, Any]) -> str:
    trials = sorted(s["trials"], key=lambda t: t["idx"])
    options = "".join(f'<option value="{k}">({k}) {_e(figures.KIND_NAMES[k])}</option>'
                      if k in "abcde" else f'<option value="{k}">{k}</option>'
                      for k in figures.shown_kinds(s))
    rows, attrs = [], []
    for t in trials[:TABLE_ROWS]:
        reason = t["reason"]
        if len(reason) > REASON_CHARS:
            reason = reason[:REASON_CHARS - 1] + "…"
        num = figures.number_text
        rows.append([_e(t["idx"]), _e(t["seed"]), _e(t["plan"]), _e(figures.where(t)),
                     _e(figures.faults_name(t)), _badge(t["kind"]), num(t["true_error_in"]),
                     num(t["believed_error_in"]),
                     _e(t["loop_iterations"] if t["loop_iterations"] is not None else "-"),
                     num(t["wall_s"], ".1f"), _e(reason)])
        attrs.append(f' data-kind="{_e(t["kind"])}"')
    more = (f'<p class="note">The first {TABLE_ROWS} of {len(trials)} trials; '
            "<code>planexec campaign report DIR --json</code> lists them all.</p>"
            if len(trials) > TABLE_ROWS else "")
    return ("<h2 id='all-trials'>Every trial</h2><details><summary>"
            f"{len(trials)} trials in campaign order</summary>"
            f'<p><label>show <select id="kind-filter"><option value="">every kind</option>'
            f"{options}</select></label></p>"
            + _table(["#", "seed", "plan", "family/scene", "faults", "kind", "true err in",
                      "believed in", "loops", "wall s", "reason"], rows,
                     numeric=(0, 1, 6, 7, 8, 9), row_attrs=attrs, table_id="trials", raw=True)
            + more + "</details>")


def _how_to_read() -> str:
    kinds = "".join(f"<dt>{_badge(k)}</dt><dd>{_e(n)}</dd>" for k, n in figures.KIND_NAMES.items())
    return ("<h2 id='how'>How to read this</h2>"
            "<p>Every trial is judged by the evaluator against the simulator's truth into "
            "one of the thesis' five result kinds (6.1), or it got no verdict:</p>"
            f'<dl class="kinds">{kinds}</dl>'
            "<p>The interval after a success rate is the Wilson 95% score interval: made "
            "this way from this many trials, it holds the true rate in about 95 campaigns "
            "of 100. Two groups whose intervals do not overlap differ beyond chance; "
            "overlapping ones may or may not (<code>planexec campaign compare A B</code> "
            "gives the difference its own interval).</p>")


def render(summary: Mapping[str, Any], frames: Mapping[str, Mapping[str, Any]]) -> str:
    """The page for ``summary`` (:func:`planexec.campaign.figures.summary`); ``frames``:
    trial key -> re-run measurement frames (:func:`planexec.campaign.report.record_frames`)."""
    camp = summary.get("campaign") or {}
    body = [_headline(summary)]
    if summary["finished"]:
        body += [_summary(summary), _attention(summary, frames), _errors(summary),
                 _loops(summary), _wall(summary), _trials(summary)]
    body.append(_how_to_read())
    return ("<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
            "<meta name='viewport' content='width=device-width, initial-scale=1'>"
            f"<title>planexec campaign {_e(camp.get('id', ''))}</title>"
            f"<style>{_asset('report.css')}</style></head><body>"
            + "\n".join(body)
            + f"<script>{_asset('report.js')}</script></body></html>\n")


__all__ = ["render"]
