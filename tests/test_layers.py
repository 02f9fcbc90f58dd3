"""The layers hold: the robot side never imports the simulator, and geometry stands at
the bottom. CI checks the same with ``lint-imports`` (the contracts in pyproject.toml);
this scan reads the sources itself, so a plain ``pytest`` run catches a robot-side
module that reaches ``planexec.hw.sim`` directly or through any chain of imports, lazy
imports inside functions included."""

from __future__ import annotations

import ast
import shutil
from collections import deque
from functools import cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ROBOT_SIDE = ("planexec.plan", "planexec.exec", "planexec.skills", "planexec.world",
              "planexec.perception")
SIMULATOR = "planexec.hw.sim"
GROUND = ("planexec.geometry", "planexec.units", "planexec.errors")
"""What geometry may import of planexec."""


def _within(module: str, package: str) -> bool:
    return module == package or module.startswith(package + ".")


def module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports_of(path: Path, root: Path, modules: set[str]) -> set[str]:
    """The planexec modules ``path`` imports, wherever the import statement stands."""
    name = module_name(path, root)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # relative: from . import x, from ..hw import sim
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*up, base] if base else up)
            targets = [base] + [f"{base}.{a.name}" for a in node.names]
        else:
            continue
        for target in targets:
            while target and target not in modules:  # `from a.b import name`: a.b
                target = target.rpartition(".")[0]
            if target and target != name:
                found.add(target)
    return found


def import_graph(root: Path) -> dict[str, set[str]]:
    """Every module under ``root/planexec`` and the planexec modules it imports."""
    paths = {module_name(p, root): p for p in sorted((root / "planexec").rglob("*.py"))}
    modules = set(paths)
    return {name: imports_of(p, root, modules) for name, p in paths.items()}


def chain_to(graph: dict[str, set[str]], start: str, target: str) -> list[str] | None:
    """The shortest chain of imports from ``start`` into package ``target``, or None."""
    came: dict[str, str | None] = {start: None}
    todo = deque([start])
    while todo:
        here = todo.popleft()
        if _within(here, target):
            chain = [here]
            while (back := came[chain[-1]]) is not None:
                chain.append(back)
            return chain[::-1]
        for nxt in sorted(graph.get(here, ())):
            if nxt not in came:
                came[nxt] = here
                todo.append(nxt)
    return None


def robot_side_reaching_the_simulator(graph: dict[str, set[str]]) -> dict[str, list[str]]:
    """Robot-side module -> its chain of imports into the simulator, for each that has one."""
    out = {}
    for name in graph:
        if any(_within(name, side) for side in ROBOT_SIDE):
            chain = chain_to(graph, name, SIMULATOR)
            if chain is not None:
                out[name] = chain
    return out


@cache
def project_graph() -> dict[str, set[str]]:
    return import_graph(ROOT)


def test_no_robot_side_module_reaches_the_simulator() -> None:
    graph = project_graph()
    assert any(_within(m, "planexec.skills") for m in graph)  # the scan sees the skills
    assert robot_side_reaching_the_simulator(graph) == {}


def test_a_robot_side_module_importing_the_simulator_is_caught(tmp_path: Path) -> None:
    shutil.copytree(ROOT / "planexec", tmp_path / "planexec",
                    ignore=shutil.ignore_patterns("data", "__pycache__", "*.js", "*.css"))
    skills = tmp_path / "planexec" / "skills"
    (skills / "peeks.py").write_text(
        '"""A skill that reads the truth: what the wall forbids."""\n\n\n'
        "def peek():\n    from ..hw.sim.truth import Truth\n\n    return Truth\n",
        encoding="utf-8")
    (tmp_path / "planexec" / "helper.py").write_text(
        "import planexec.hw.sim.simulator\n", encoding="utf-8")
    (skills / "innocent.py").write_text("from planexec import helper\n", encoding="utf-8")

    caught = robot_side_reaching_the_simulator(import_graph(tmp_path))
    assert caught == {
        "planexec.skills.peeks": ["planexec.skills.peeks", "planexec.hw.sim.truth"],
        "planexec.skills.innocent": ["planexec.skills.innocent", "planexec.helper",
                                     "planexec.hw.sim.simulator"],
    }


def test_geometry_imports_nothing_above_units_and_errors() -> None:
    graph = project_graph()
    above = {(name, imported) for name, imported_all in graph.items()
             if _within(name, "planexec.geometry") for imported in imported_all
             if not any(_within(imported, g) for g in GROUND)}
    assert {n for n in graph if _within(n, "planexec.geometry")} >= {
        "planexec.geometry.camera", "planexec.geometry.frames"}
    assert above == set()


def test_the_plan_package_has_no_import_circle() -> None:
    """plan/ is layered (expressions at the bottom, the library and the views of a plan
    on top): no module of it reaches itself again through the others, lazy imports
    included."""
    graph = {name: {m for m in imported if _within(m, "planexec.plan")}
             for name, imported in project_graph().items()
             if _within(name, "planexec.plan") and name != "planexec.plan"}
    assert len(graph) >= 10  # the scan sees the package
    circles = {name: chain for name in graph
               for nxt in sorted(graph[name])
               if (chain := chain_to(graph, nxt, name)) is not None}
    assert circles == {}


def _architecture_picture():
    """docs/draw_layers.py, which draws docs/images/layers.png (its layers are the doc's)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("draw_layers", ROOT / "docs" / "draw_layers.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_package_stands_in_a_layer_of_docs_architecture_and_none_imports_upward() -> None:
    """docs/architecture.md's layers are the code's: each package is in one (a new one
    must be placed before the picture can be drawn again), and no import runs from a
    lower layer up or from the robot side through the wall."""
    picture = _architecture_picture()
    arrows: dict[str, set[str]] = {}
    for name, imported in project_graph().items():
        a = picture.box_of(name)
        arrows.setdefault(a, set()).update(
            b for b in map(picture.box_of, imported) if b != a)
    for box in arrows:
        picture.layer_of(box)  # KeyError names a package no layer holds
    assert {"exec", "plan", "skills", "world", "perception", "hw", "hw/sim"} <= set(arrows)
    assert picture.against_layers(arrows) == []
    assert picture.against_layers({"skills": {"hw/sim"}, "hw": {"world"}}) == [
        "hw -> world", "skills -> hw/sim"]
