"""Start-up cost of the command line, in fresh processes (bytecode cached: every command
runs once before it is timed).

``--against DIR`` measures another checkout in the same runs, interleaved (before and
after figures that the machine's load disturbs alike).

- ``run_none_s``: ``planexec run --hardware none -q PLAN`` (a small plan of test skills,
  tests/plans/good/grasp_like.yaml) wall time; ``import_s``: ``python -c "import
  planexec"``; ``startup_over_import_s`` the first minus the second (the target: within
  0.3 s). Each the least of ``--repeat`` runs, the two interleaved.
- ``stack_import_s``: the import cost of a STACK run on the simulator (``planexec run
  plans/stack.yaml``): the sum of every module's own import time from ``python -X
  importtime`` over the whole run (imports made lazily during the run included), the
  least of ``--stack-repeat`` runs; ``stack_top_imports`` the heaviest modules by their
  own time, ``stack_by_package`` the own times summed by top-level package (ms).
- ``stack_run_cpu_s``: the CPU (user + system) of the whole STACK run without
  ``-X importtime``, the least of ``--stack-repeat`` runs: an import cut that only moved
  work into the run would not lower it.

Wall figures on a loaded machine carry its noise; the ``cpu`` ones (user + system time
of the process, ``stack_import_cpu_s``: a fresh process importing the modules the
STACK run imported, in its order) much less.

Prints one JSON object on its last line.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
SMALL_PLAN = Path("tests") / "plans" / "good" / "grasp_like.yaml"
STACK_PLAN = Path("plans") / "stack.yaml"
CLI = "from planexec.cli import main; raise SystemExit(main())"


def _env(root: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(root), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def timed(cmd: list[str], root: Path, cwd: str) -> tuple[float, float]:
    """Wall seconds and the child's CPU seconds (user + system) of one process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, cwd=cwd, env=_env(root), check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    took = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return took, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


_LINE = re.compile(r"import time:\s+(\d+) \|\s+(\d+) \|(\s*)(\S+)")


def import_times(cmd: list[str], root: Path,
                 cwd: str) -> tuple[float, list[tuple[str, float]]]:
    """Total own import time (s) of a process and its modules by own time."""
    proc = subprocess.run([sys.executable, "-X", "importtime", *cmd], cwd=cwd, env=_env(root),
                          check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                          text=True)
    own: list[tuple[str, float]] = []
    for line in proc.stderr.splitlines():
        m = _LINE.match(line)
        if m:
            own.append((m.group(4), int(m.group(1)) / 1e6))
    return sum(t for _, t in own), own


REPLAY = """
import importlib, sys, time
names = sys.stdin.read().split()
t0 = time.process_time()
for name in names:
    try:
        importlib.import_module(name)
    except Exception:
        pass
print(time.process_time() - t0)
"""


def replay_cpu(modules: list[str], root: Path, cwd: str, repeat: int = 3) -> float:
    """CPU seconds a fresh process takes to import ``modules`` (in the order a run
    imported them): the import cost less the machine's noise, which wall-clock
    ``-X importtime`` figures carry."""
    best = float("inf")
    for _ in range(repeat):
        proc = subprocess.run([sys.executable, "-c", REPLAY], cwd=cwd, env=_env(root), check=True,
                              input="\n".join(modules), capture_output=True, text=True)
        best = min(best, float(proc.stdout.split()[-1]))
    return best


def measure(roots: list[Path], opts: argparse.Namespace, tmp: str) -> list[dict[str, Any]]:
    """The figures for each checkout in ``roots``, their runs interleaved."""
    py = sys.executable
    cmds = [([py, "-c", CLI, "run", "--hardware", "none", "-q", str(root / SMALL_PLAN)],
             [py, "-c", "import planexec"]) for root in roots]
    for root, (run_none, just_import) in zip(roots, cmds, strict=True):
        timed(run_none, root, tmp)  # bytecode written, caches warm
        timed(just_import, root, tmp)
    runs: list[list[tuple[float, float]]] = [[] for _ in roots]
    imports: list[list[tuple[float, float]]] = [[] for _ in roots]
    for _ in range(opts.repeat):
        for k, (root, (run_none, just_import)) in enumerate(zip(roots, cmds, strict=True)):
            runs[k].append(timed(run_none, root, tmp))
            imports[k].append(timed(just_import, root, tmp))
    outs: list[dict[str, Any]] = []
    for k, root in enumerate(roots):
        out: dict[str, Any] = {"checkout": str(root), "plan": str(SMALL_PLAN)}
        for i, what in ((0, ""), (1, "cpu_")):
            r, m = min(x[i] for x in runs[k]), min(x[i] for x in imports[k])
            out[f"run_none_{what}s"] = round(r, 3)
            out[f"import_{what}s"] = round(m, 3)
            out[f"startup_over_import_{what}s"] = round(r - m, 3)
        outs.append(out)
    if opts.no_stack:
        return outs
    best: list[tuple[float, list[tuple[str, float]]] | None] = [None for _ in roots]
    run_cpu = [float("inf") for _ in roots]
    for rep in range(opts.stack_repeat + 1):  # the first fills the bytecode caches
        for k, root in enumerate(roots):
            stack = ["-c", CLI, "run", "-q", str(root / STACK_PLAN)]
            total, own = import_times(stack, root, tmp)
            old = best[k]
            if rep and (old is None or total < old[0]):
                best[k] = (total, own)
            if rep:
                run_cpu[k] = min(run_cpu[k], timed([py, *stack], root, tmp)[1])
    for k, root in enumerate(roots):
        found = best[k]
        assert found is not None
        outs[k]["stack_import_s"] = round(found[0], 3)
        outs[k]["stack_import_cpu_s"] = round(replay_cpu([n for n, _ in found[1]], root, tmp), 3)
        outs[k]["stack_run_cpu_s"] = round(run_cpu[k], 3)
        top = sorted(found[1], key=lambda x: -x[1])[:12]
        outs[k]["stack_top_imports"] = {name: round(t * 1e3, 1) for name, t in top}
        packages: dict[str, float] = {}
        for name, t in found[1]:
            packages[name.split(".")[0]] = packages.get(name.split(".")[0], 0.0) + t
        outs[k]["stack_by_package"] = {name: round(t * 1e3, 1) for name, t in
                                       sorted(packages.items(), key=lambda x: -x[1])[:10]}
    return outs


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--stack-repeat", type=int, default=3)
    ap.add_argument("--no-stack", action="store_true", help="skip the STACK run")
    ap.add_argument("--against", type=Path, metavar="DIR",
                    help="another checkout (e.g. main's) measured in the same runs, "
                         "interleaved: its figures go under 'against'")
    opts = ap.parse_args()
    roots = [ROOT] + ([opts.against.resolve()] if opts.against else [])
    with tempfile.TemporaryDirectory() as tmp:
        outs = measure(roots, opts, tmp)
    out = {"bench": "startup", **outs[0]}
    if opts.against:
        out["against"] = outs[1]
    print(json.dumps(out))


if __name__ == "__main__":
    main()
