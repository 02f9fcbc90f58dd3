"""A campaign's report: the table a person reads in a terminal (``planexec campaign
report DIR``) and ``report.html``, both made of the figures of
:mod:`planexec.campaign.figures`.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from planexec.campaign.figures import (
    ATTENTION,
    KIND_NAMES,
    faults_name,
    shown_kinds,
    summary,
    summary_rows,
    table,
    where,
)
from planexec.errors import MissingComponentError, PlanexecError
from planexec.fileio import write_atomic

log = logging.getLogger(__name__)

LISTED = 20
"""Trials of each attention kind the terminal table lists (the rest: --json, the HTML)."""
REPORT_NAME = "report.html"
RECORD_LIMIT = 12
"""Most trials ``write_report(record=True)`` re-runs (the first (e), then (c)...)."""
FRAMES_DIR = "frames"
"""Where re-run measurement frames go, one folder per trial (``frames/00042``)."""


def summary_lines(summary: dict[str, Any], *, listed: int = LISTED) -> list[str]:
    """The table ``planexec campaign report DIR`` prints: per group the count of each
    kind, the success rate with its interval, the successes' true error, the wall time;
    then the (e), (c), crashed and timed-out trials (at most ``listed`` of each kind),
    each with its reason and the command that repeats it."""
    camp = summary.get("campaign") or {}
    total = camp.get("total")
    head = (f"campaign {camp.get('id', '?')}: {summary['finished']}"
            + (f" of {total}" if total is not None else "") + f" trials ({summary['folder']})")
    if not summary["finished"]:
        return [head, "  no trial has finished yet"]
    header, rows = summary_rows(summary)
    kinds = shown_kinds(summary)
    right = range(3, 4 + len(kinds))
    lines = [head, "", *table(header, rows, right)]
    lines.append("  success: kind (a), with its Wilson 95% interval; true error: of the "
                 "successes, max(|dx|, |dy|)")
    for kind in ATTENTION:
        these = [t for t in summary["trials"] if t["kind"] == kind]
        if not these:
            continue
        lines += ["", f"({kind}) {KIND_NAMES[kind]}: {len(these)} trial"
                  + ("s" if len(these) != 1 else "")]
        for t in these[:listed]:
            lines.append(f"  seed {t['seed']}  {t['plan']}  {where(t)}  "
                         f"faults {faults_name(t)}: {t['reason']}")
            if t.get("rerun"):
                lines.append(f"    {t['rerun']}")
        if len(these) > listed:
            lines.append(f"  ... and {len(these) - listed} more (--json, or report.html)")
    return lines


# --------------------------------------------------------------------- report.html
def write_report(folder: Path, *, record: bool = False,
                 say: Callable[[str], None] | None = None) -> Path:
    """Write ``folder/report.html`` (a temporary file renamed into place, mode 0644)
    and return its path: self-contained (plots embedded as PNG, no network), readable
    from file://. ``record=True`` re-runs the first :data:`RECORD_LIMIT` (e) and (c)
    trials recording the camera frame of every feedback measurement, and embeds the
    frames (kept in ``folder/frames/IDX``; delete one to re-run it again). ``say``
    gets one line per re-run (progress on long work)."""
    from planexec.campaign.html.page import render

    folder = Path(folder)
    figures = summary(folder)
    frames = record_frames(folder, figures["trials"], say=say) if record else {}
    text = render(figures, frames)
    target = folder / REPORT_NAME
    write_atomic(target, text.encode("utf-8"))
    return target


def record_frames(folder: Path, trials: Sequence[Mapping[str, Any]], *,
                  say: Callable[[str], None] | None = None) -> dict[str, dict[str, Any]]:
    """key -> {"pngs": [paths], "result": rerun's dict or None, "error": message or None}
    for the first :data:`RECORD_LIMIT` attention trials, re-run through the runner's
    ``rerun_trial(folder, key, record_dir=...)``, which writes the PNGs into record_dir
    and returns a dict whose ``outcome`` the page checks against the stored one (frames
    already recorded are reused)."""
    chosen = [t for t in trials if t["kind"] in ATTENTION][:RECORD_LIMIT]
    if not chosen:
        return {}
    try:
        from planexec.campaign.runner import rerun_trial
    except ImportError as exc:
        raise MissingComponentError(
            f"--record needs planexec.campaign.runner.rerun_trial ({exc})") from None
    out: dict[str, dict[str, Any]] = {}
    for i, t in enumerate(chosen, 1):
        record_dir = folder / FRAMES_DIR / f"{int(t['idx']):05d}"
        pngs = sorted(record_dir.glob("*.png")) if record_dir.is_dir() else []
        entry: dict[str, Any] = {"pngs": pngs, "result": None, "error": None}
        if not pngs:
            if say is not None:
                say(f"re-running trial {i} of {len(chosen)} ({t['kind']}, seed {t['seed']}) "
                    f"to record its frames")
            try:
                entry["result"] = rerun_trial(folder, t["key"], record_dir=record_dir)
            except PlanexecError as exc:
                entry["error"] = str(exc)
            entry["pngs"] = sorted(record_dir.glob("*.png")) if record_dir.is_dir() else []
        out[t["key"]] = entry
    return out


__all__ = ["FRAMES_DIR", "LISTED", "RECORD_LIMIT", "REPORT_NAME", "record_frames",
           "summary_lines", "write_report"]
