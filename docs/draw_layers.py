"""Draw docs/images/layers.png: planexec's packages on the floors their imports put them.

The picture is measured, not drawn by hand: the import graph is the one `lint-imports`
checks (grimp, from the code's own imports, those inside functions included). Each box
is a package or top-level module (``hw/sim`` apart from the rest of ``hw``), drawn in the
band of the layer docs/architecture.md gives it, the layers stacked from the ground floor
up; inside a band a box stands one row above the highest box of its band it imports, so
an arrow that keeps the layers runs down. An arrow implied by a longer path is left out (the
transitive reduction), which keeps the picture readable without hiding any floor. An
import against the layers (a lower layer importing a higher one, or the robot side
importing what stands outside the wall) is drawn red and listed in the JSON.

    python docs/draw_layers.py [--out docs/images/layers.png]

Prints one JSON object: the boxes with their floor (one above the highest box they
import, whatever its layer) and lines, every arrow between boxes,
the arrows that break a layer (none expected) and the import circles between boxes.
"""

from __future__ import annotations

import argparse
import io
import json
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

LAYERS: dict[str, tuple[str, ...]] = {
    "harness (outside the wall)": ("cli", "campaign", "view", "recording", "session",
                                   "trial", "progress", "families", "evaluator", "memory",
                                   "harness"),
    "robot": ("exec", "plan", "skills"),
    "what the robot knows and sees": ("world", "perception"),
    "hardware": ("hw", "hw/sim"),
    "ground floor": ("geometry", "units", "errors", "fileio", "yamlio", "bundled", "planexec"),
}
"""The layers from the top down, as docs/architecture.md names them."""
ROBOT_SIDE = frozenset({"exec", "plan", "skills", "world", "perception"})
OUTSIDE_WALL = frozenset(LAYERS["harness (outside the wall)"]) | {"hw/sim"}
COLOURS = ("#f3d9dc", "#d6e4f0", "#dcefdc", "#efe3cf", "#e4e4e4")


def box_of(module: str) -> str:
    """The box a module is drawn in: ``planexec.hw.sim.arm`` -> ``hw/sim``."""
    parts = module.split(".")
    if len(parts) == 1:
        return "planexec"
    if parts[1] == "hw" and len(parts) > 2 and parts[2] == "sim":
        return "hw/sim"
    return parts[1]


def layer_of(box: str) -> int:
    for i, boxes in enumerate(LAYERS.values()):
        if box in boxes:
            return i
    raise KeyError(f"{box} is in no layer: add it to LAYERS")


def measure() -> tuple[dict[str, set[str]], dict[str, int]]:
    """Arrows between boxes (importer -> imported) and each box's lines of code."""
    import grimp

    graph = grimp.build_graph("planexec", cache_dir=None)
    arrows: dict[str, set[str]] = defaultdict(set)
    lines: dict[str, int] = defaultdict(int)
    for module in graph.modules:
        a = box_of(module)
        arrows.setdefault(a, set())
        for imported in graph.find_modules_directly_imported_by(module):
            b = box_of(imported)
            if a != b:
                arrows[a].add(b)
        rel = Path(*module.split("."))
        path = ROOT / rel.with_suffix(".py")
        if not path.is_file():
            path = ROOT / rel / "__init__.py"
        lines[a] += len(path.read_text(encoding="utf-8").splitlines())
    return dict(arrows), dict(lines)


def circles(arrows: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected groups of two or more boxes (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in arrows.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                found.append(sorted(group))

    for v in sorted(arrows):
        if v not in index:
            visit(v)
    return found


def floors(arrows: dict[str, set[str]]) -> dict[str, int]:
    """Floor 0 imports no other box; every box stands one above the highest it imports."""
    memo: dict[str, int] = {}

    def floor(v: str, seen: frozenset[str]) -> int:
        if v not in memo:
            below = [floor(w, seen | {v}) for w in arrows.get(v, ()) if w not in seen]
            memo[v] = 1 + max(below) if below else 0
        return memo[v]

    for v in arrows:
        floor(v, frozenset())
    return memo


def reduced(arrows: dict[str, set[str]]) -> set[tuple[str, str]]:
    """The arrows no longer path implies."""

    def reaches(a: str, b: str, skip: tuple[str, str]) -> bool:
        todo, seen = [a], {a}
        while todo:
            v = todo.pop()
            for w in arrows.get(v, ()):
                if (v, w) == skip or w in seen:
                    continue
                if w == b:
                    return True
                seen.add(w)
                todo.append(w)
        return False

    return {(a, b) for a, bs in arrows.items() for b in bs if not reaches(a, b, (a, b))}


def against_layers(arrows: dict[str, set[str]]) -> list[str]:
    """Arrows from a lower layer up, or from the robot side through the wall."""
    bad = []
    for a, bs in sorted(arrows.items()):
        for b in sorted(bs):
            if layer_of(b) < layer_of(a) or (a in ROBOT_SIDE and b in OUTSIDE_WALL):
                bad.append(f"{a} -> {b}")
    return bad


def rows_of(arrows: dict[str, set[str]]) -> dict[str, int]:
    """Each box's row from the bottom: the layers stacked from the ground floor up, and
    inside a layer each box one row above the highest box of its layer it imports."""
    row: dict[str, int] = {}
    base = 0
    for i in reversed(range(len(LAYERS))):
        inside = {b for b in arrows if layer_of(b) == i}
        local = floors({b: arrows[b] & inside for b in inside})
        for b, f in local.items():
            row[b] = base + f
        base += max(local.values(), default=-1) + 1
    return row


def draw(arrows: dict[str, set[str]], lines: dict[str, int], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyArrowPatch, FancyBboxPatch, Rectangle

    level = rows_of(arrows)
    top = max(level.values())
    rows: dict[int, list[str]] = defaultdict(list)
    for box in sorted(level):
        rows[level[box]].append(box)
    # order each row by where the boxes it imports stand (fewer crossings), bottom up
    x: dict[str, float] = {}
    for f in range(top + 1):
        row = rows[f]

        def centre(b: str) -> float:
            xs = [x[w] for w in arrows.get(b, ()) if w in x]
            return sum(xs) / len(xs) if xs else 0.5

        row.sort(key=centre)
        for i, b in enumerate(row):
            x[b] = 0.1 + 0.9 * (i + 1) / (len(row) + 1)
    width, height = 0.14, 0.5
    fig, ax = plt.subplots(figsize=(12, 0.62 * (top + 1) + 1.0), dpi=110)
    ax.set_xlim(0, 1)
    ax.set_ylim(-0.6, top + 0.6)
    ax.axis("off")
    for i, name in enumerate(LAYERS):
        ys = [level[b] for b in level if layer_of(b) == i]
        if not ys:
            continue
        ax.add_patch(Rectangle((0.0, min(ys) - 0.45), 1.0, max(ys) - min(ys) + 0.9,
                               fc=COLOURS[i], ec="none", alpha=0.45, zorder=0))
        ax.text(0.008, (min(ys) + max(ys)) / 2, name.replace(" (", "\n("), va="center",
                fontsize=8.5, color="#37474f", weight="bold")
    bad = set(against_layers(arrows))
    for a, b in sorted(reduced(arrows)):
        red = f"{a} -> {b}" in bad
        up = 1 if level[b] > level[a] else -1  # an arrow against the layers runs up
        ax.add_patch(FancyArrowPatch(
            (x[a], level[a] + up * height / 2), (x[b], level[b] - up * height / 2),
            arrowstyle="-|>", mutation_scale=10, lw=2.0 if red else 0.8,
            color="#c62828" if red else "#4f5b66", alpha=0.95 if red else 0.6,
            connectionstyle="arc3,rad=0.05", shrinkA=1, shrinkB=1, zorder=1))
    for b, f in level.items():
        ax.add_patch(FancyBboxPatch((x[b] - width / 2, f - height / 2), width, height,
                                    boxstyle="round,pad=0.004,rounding_size=0.015",
                                    fc="white", ec="#37474f", lw=0.9, zorder=2))
        label = "planexec/__init__" if b == "planexec" else b
        ax.text(x[b], f + 0.08, label, ha="center", va="center", fontsize=9.5,
                weight="bold", zorder=3)
        ax.text(x[b], f - 0.14, f"{lines.get(b, 0):,} lines", ha="center", va="center",
                fontsize=7, color="#455a64", zorder=3)
    ax.set_title("planexec's packages by layer (arrow = imports, lazy imports included; "
                 "an arrow a longer path implies is not drawn; red = against the layers)",
                 fontsize=9.5)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    from planexec.fileio import write_atomic

    out.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(out, buf.getvalue())  # never a half-written picture


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "images" / "layers.png"))
    opts = ap.parse_args()
    arrows, lines = measure()
    draw(arrows, lines, Path(opts.out))
    level = floors(arrows)
    print(json.dumps({
        "picture": str(Path(opts.out)),
        "boxes": {b: {"floor": level[b], "lines": lines.get(b, 0),
                      "layer": list(LAYERS)[layer_of(b)]} for b in sorted(level)},
        "arrows": sum(len(bs) for bs in arrows.values()),
        "arrows_drawn": len(reduced(arrows)),
        "against_layers": against_layers(arrows),
        "circles": circles(arrows),
    }))


if __name__ == "__main__":
    main()
