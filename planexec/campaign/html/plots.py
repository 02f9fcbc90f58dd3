"""The report's plots, drawn with matplotlib's Agg canvas into PNG bytes.

No pyplot: each plot is its own ``Figure`` on its own Agg canvas, so nothing global
(backend choice, open figures) is touched and a report can be drawn in any process.
Every function takes the figures of :func:`planexec.campaign.figures.summary`.
"""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from typing import Any

KIND_COLOURS = {"a": "#2e7d32", "b": "#1565c0", "c": "#ef6c00", "d": "#6a1b9a",
                "e": "#c62828", "crash": "#424242", "timeout": "#8d6e63",
                "unjudged": "#bdbdbd"}
DPI = 100
LOOP_PANELS = 8
"""Most feedback loops drawn per plan (the busiest ones; the table lists them all)."""


def _figure(width: float, height: float) -> Any:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _png(fig: Any) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI, metadata={"Software": None})
    return buf.getvalue()


def group_label(g: Mapping[str, Any]) -> str:
    return f"{g['plan']} · {g['where']} · {g['faults']}"


def outcome_bars(summary: Mapping[str, Any]) -> bytes:
    """One horizontal bar per group: the share of each kind, (a) first from the left,
    with the success rate's Wilson 95% interval drawn over the end of the (a) part."""
    from matplotlib.patches import Patch

    from planexec.campaign.figures import KINDS

    groups = list(summary["groups"])
    fig = _figure(9.0, 1.0 + 0.38 * len(groups))
    ax = fig.add_subplot()
    ys = list(range(len(groups)))[::-1]
    drawn: set[str] = set()
    for y, g in zip(ys, groups, strict=True):
        left = 0.0
        for kind in KINDS:
            share = g["counts"][kind] / g["trials"]
            if share <= 0:
                continue
            ax.barh(y, share, left=left, color=KIND_COLOURS[kind], height=0.7)
            drawn.add(kind)
            left += share
        s = g["success"]
        ax.errorbar(s["rate"], y, xerr=[[s["rate"] - s["lo"]], [s["hi"] - s["rate"]]],
                    fmt="|", color="black", capsize=4, markersize=12, linewidth=1.5)
    ax.set_yticks(ys, [f"{group_label(g)} (n={g['trials']})" for g in groups])
    ax.set_xlim(0, 1)
    ax.set_ylim(-0.6, len(groups) - 0.4)
    ax.set_xlabel("share of trials (black: the success rate's 95% interval)")
    ax.xaxis.set_major_formatter(lambda v, _pos: f"{100 * v:.0f}%")
    handles = [Patch(color=KIND_COLOURS[k], label=f"({k})" if k in "abcde" else k)
               for k in KINDS if k in drawn]
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles),
               frameon=False)
    return _png(fig)


def _tolerance_lines(ax: Any, groups: Sequence[Mapping[str, Any]]) -> None:
    for tol in sorted({g["tolerance_in"] for g in groups if g["tolerance_in"]}):
        ax.axvline(tol, color="#c62828", linestyle="--", linewidth=1.2,
                   label=f"tolerance {tol:g} in")


def error_plot(plan: str, groups: Sequence[Mapping[str, Any]],
               trials: Sequence[Mapping[str, Any]]) -> bytes:
    """The true final error of ``plan``'s successes: a histogram (left) and the
    cumulative share (right), one line per group, against the goal's tolerance."""
    import numpy as np

    fig = _figure(10.0, 3.6)
    hist, cdf = fig.subplots(1, 2)
    tops = [g["tolerance_in"] or g["true_error_in"]["max"] or 0.0 for g in groups]
    top = max(tops, default=0.0) or 1.0
    edges = np.linspace(0.0, top, 21)
    stacked, labels = [], []
    for i, g in enumerate(groups):
        errs = np.sort([t["true_error_in"] for t in trials
                        if t["kind"] == "a" and t["true_error_in"] is not None
                        and t["plan"] == g["plan"] and _where(t) == g["where"]
                        and (t["faults"] or "none") == g["faults"]])
        if errs.size == 0:
            continue
        label = f"{g['where']} · {g['faults']} (n={errs.size})"
        stacked.append(np.minimum(errs, top))
        labels.append((f"C{i % 10}", label))
        cdf.step(np.concatenate([[0.0], errs]), np.arange(errs.size + 1) / errs.size,
                 where="post", linewidth=1.5, label=label, color=f"C{i % 10}")
    hist.hist(stacked, bins=edges, histtype="barstacked", color=[c for c, _ in labels],
              label=[n for _, n in labels])
    for ax in (hist, cdf):
        _tolerance_lines(ax, groups)
        ax.set_xlim(0, top * 1.05)
        ax.set_xlabel("true final error, max(|dx|, |dy|), in")
    hist.set_ylabel("successes")
    hist.set_title(f"{plan}: true error of the successes", fontsize=10)
    cdf.set_ylabel("share of successes at or below")
    cdf.set_ylim(0, 1.02)
    cdf.set_title(f"{plan}: cumulative", fontsize=10)
    cdf.legend(fontsize=8, loc="lower right")
    return _png(fig)


def _where(t: Mapping[str, Any]) -> str:
    from planexec.campaign.figures import where

    return where(t)


def loops_plot(plan: str, trials: Sequence[Mapping[str, Any]]) -> bytes | None:
    """For each feedback loop of ``plan`` (its last run in each trial), how many trials
    took 0, 1, 2... iterations; None when the plan's trials ran no loop."""
    runs: dict[str, list[int]] = {}
    for t in trials:
        if t["plan"] == plan:
            for name, n in (t["loops"] or {}).items():
                runs.setdefault(name, []).append(int(n))
    if not runs:
        return None
    names = sorted(runs, key=lambda n: -len(runs[n]))[:LOOP_PANELS]
    cols = min(4, len(names))
    rows = -(-len(names) // cols)
    fig = _figure(2.6 * cols + 0.4, 2.2 * rows + 0.3)
    axes = fig.subplots(rows, cols, squeeze=False)
    for ax, name in zip(axes.flat, names, strict=False):
        vals = runs[name]
        hi = max(vals)
        xs = list(range(hi + 1))
        ax.bar(xs, [vals.count(x) for x in xs], color="#1565c0", width=0.8)
        ax.set_title(_short(name), fontsize=8)
        ax.set_xticks(xs if hi <= 12 else xs[:: max(1, hi // 6)])
        ax.set_xlabel("iterations", fontsize=8)
        ax.tick_params(labelsize=8)
    fig.suptitle(f"{plan}: trials by iterations of each feedback loop", fontsize=10)
    for ax in list(axes.flat)[len(names):]:
        ax.set_visible(False)
    axes[0][0].set_ylabel("trials", fontsize=8)
    return _png(fig)


def _short(path: str, width: int = 30) -> str:
    """A loop's step path without the top plan's name, broken at slashes into lines of
    about ``width`` characters (panel titles are narrow)."""
    parts = (path.split("/", 1)[1] if "/" in path else path).split("/")
    lines = [parts[0]]
    for part in parts[1:]:
        if len(lines[-1]) + 1 + len(part) > width:
            lines.append(part)
        else:
            lines[-1] += "/" + part
    return "/\n".join(lines)


def wall_plot(trials: Sequence[Mapping[str, Any]]) -> bytes | None:
    """Wall seconds per trial, one histogram per plan, with each plan's median."""
    import numpy as np

    by: dict[str, list[float]] = {}
    for t in trials:
        if t["wall_s"] is not None:
            by.setdefault(t["plan"], []).append(float(t["wall_s"]))
    if not by:
        return None
    fig = _figure(9.0, 3.0)
    ax = fig.add_subplot()
    top = max(max(v) for v in by.values()) or 1.0
    edges = np.linspace(0.0, top * 1.02, 31)
    for i, (plan, vals) in enumerate(sorted(by.items())):
        colour = f"C{i % 10}"
        med = float(np.median(vals))
        ax.hist(vals, bins=edges, histtype="step", linewidth=1.5, color=colour,
                label=f"{plan} (median {med:.1f} s)")
        ax.axvline(med, color=colour, linestyle=":", linewidth=1.2)
    ax.set_xlabel("wall seconds per trial")
    ax.set_ylabel("trials")
    ax.legend(fontsize=8)
    return _png(fig)


__all__ = ["KIND_COLOURS", "error_plot", "group_label", "loops_plot", "outcome_bars",
           "wall_plot"]
