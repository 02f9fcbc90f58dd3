"""Executor overhead per skill call, beside py_trees running the same sequence.

planexec: a plan of N NOOP skill calls (rule II guarded on one step in ten), every
phase (guards, before/after world transactions, command) and the JSONL trace written
to a file as ``planexec run --trace`` does (``--sink null``: no trace file, to see
what writing it costs).

py_trees: a memory Sequence of N behaviours, each writing one blackboard key and
returning SUCCESS, ticked once with py_trees' SnapshotVisitor and a JSON-lines visitor
(one record per behaviour ticked, written the way planexec's sink writes: one
``os.write`` per record on an unbuffered file, fsync when done). Its JSON is the
stdlib's, as a py_trees user would write it; ``py_trees_orjson`` is the same visitor
with orjson, to show what an encoder alone buys.

The two run interleaved (planexec, py_trees, planexec, ... per repetition, at each N)
so machine noise falls on both; each figure is the minimum over ``--repeat``
repetitions (the least disturbed run of a shared machine). Tree and plan are built
outside the timing. Prints one JSON object on its last line: per N, µs per step in
wall and CPU (user + system) time, and ``ratio_to_py_trees`` = planexec µs per step
over py_trees' (below 1: planexec is faster), wall and CPU.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from collections.abc import Callable
from importlib.metadata import version
from pathlib import Path
from typing import Any

import orjson
import py_trees

from planexec.exec import JsonlSink, NullSink, Trace, run_plan
from planexec.plan import load_plan
from planexec.skills.testing import fake_hardware
from planexec.world import WorldModel


def plan_text(steps: int) -> str:
    body = "\n".join("  - skill: NOOP\n    guards: [II]" if i % 10 == 0 else "  - skill: NOOP"
                     for i in range(steps))
    return f"plan: BENCH\ndoc: {steps} no-op skill calls\nsteps:\n{body}\n"


# ------------------------------------------------------------------ py_trees side


class _Noop(py_trees.behaviour.Behaviour):
    """A no-op step: writes its index to the blackboard, succeeds."""

    def __init__(self, index: int) -> None:
        super().__init__(f"noop_{index}")
        self.index = index
        self.bb = self.attach_blackboard_client(name=self.name)
        self.bb.register_key("step", access=py_trees.common.Access.WRITE)

    def update(self) -> py_trees.common.Status:
        self.bb.step = self.index
        return py_trees.common.Status.SUCCESS


class _JsonlVisitor(py_trees.visitors.VisitorBase):
    """One JSON line per behaviour ticked, one write per line (planexec's sink's way)."""

    def __init__(self, fd: int, encode: Callable[[Any], bytes]) -> None:
        super().__init__(full=False)
        self.fd = fd
        self.encode = encode
        self.seq = 0

    def run(self, behaviour: py_trees.behaviour.Behaviour) -> None:
        record = {"seq": self.seq, "kind": "tick", "name": behaviour.name,
                  "status": behaviour.status.value, "feedback": behaviour.feedback_message}
        self.seq += 1
        os.write(self.fd, self.encode(record))


def _stdlib_line(record: Any) -> bytes:
    return (json.dumps(record, separators=(",", ":")) + "\n").encode("utf-8")


def _orjson_line(record: Any) -> bytes:
    return orjson.dumps(record, option=orjson.OPT_APPEND_NEWLINE)


def py_trees_tree(steps: int) -> py_trees.trees.BehaviourTree:
    py_trees.blackboard.Blackboard.clear()
    root = py_trees.composites.Sequence("BENCH", memory=True,
                                        children=[_Noop(i) for i in range(steps)])
    return py_trees.trees.BehaviourTree(root)


def time_py_trees(tree: py_trees.trees.BehaviourTree, path: Path,
                  encode: Callable[[Any], bytes]) -> tuple[float, float, int]:
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o666)
    jsonl = _JsonlVisitor(fd, encode)
    tree.visitors = [py_trees.visitors.SnapshotVisitor(), jsonl]
    t0, c0 = time.perf_counter(), time.process_time()
    tree.tick()
    os.fsync(fd)
    os.close(fd)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    assert tree.root.status == py_trees.common.Status.SUCCESS
    return wall, cpu, jsonl.seq


# ------------------------------------------------------------------ planexec side


def time_planexec(plan: Any, steps: int, trace_path: Path | None) -> tuple[float, float, int]:
    sink = JsonlSink(trace_path) if trace_path is not None else NullSink()
    trace = Trace([sink])
    hardware, world = fake_hardware(), WorldModel.empty()
    t0, c0 = time.perf_counter(), time.process_time()
    report = run_plan(plan, hardware=hardware, world=world, seed=0, trace=trace)
    trace.close()
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    assert report.ok and report.steps == steps, report.summary()
    return wall, cpu, trace.seq


def _us(seconds: float, steps: int) -> float:
    return round(seconds / steps * 1e6, 2)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, nargs="+", default=[1000, 10000])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--sink", choices=("file", "null"), default="file",
                    help="file: the JSONL trace file of `planexec run --trace`; null: none")
    ap.add_argument("--no-py-trees", action="store_true", help="planexec alone")
    opts = ap.parse_args()
    out: dict[str, Any] = {"bench": "executor", "repeat": opts.repeat, "sink": opts.sink,
                           "py_trees_version": version("py_trees")}
    with tempfile.TemporaryDirectory() as tmp:
        tdir = Path(tmp)
        for steps in opts.steps:
            path = tdir / f"bench{steps}.yaml"
            path.write_text(plan_text(steps), encoding="utf-8")
            plan = load_plan(path)
            tree = None if opts.no_py_trees else py_trees_tree(steps)
            runs: dict[str, list[tuple[float, float, int]]] = {}
            for _ in range(opts.repeat):
                trace_path = tdir / "trace.jsonl" if opts.sink == "file" else None
                runs.setdefault("planexec", []).append(time_planexec(plan, steps, trace_path))
                if tree is not None:
                    runs.setdefault("py_trees", []).append(
                        time_py_trees(tree, tdir / "pt.jsonl", _stdlib_line))
                    runs.setdefault("py_trees_orjson", []).append(
                        time_py_trees(tree, tdir / "pt.jsonl", _orjson_line))
            row: dict[str, Any] = {}
            for name, rs in runs.items():
                row[name] = {"us_per_step": _us(min(r[0] for r in rs), steps),
                             "cpu_us_per_step": _us(min(r[1] for r in rs), steps),
                             "us_per_step_median": _us(sorted(r[0] for r in rs)[len(rs) // 2],
                                                       steps),
                             "records": rs[-1][2]}
            if tree is not None:
                px, pt = row["planexec"], row["py_trees"]
                row["ratio_to_py_trees"] = round(px["us_per_step"] / pt["us_per_step"], 3)
                row["cpu_ratio_to_py_trees"] = round(px["cpu_us_per_step"]
                                                     / pt["cpu_us_per_step"], 3)
                row["ratio_to_py_trees_orjson"] = round(
                    px["us_per_step"] / row["py_trees_orjson"]["us_per_step"], 3)
            out[str(steps)] = row
    if not opts.no_py_trees:
        out["ratio_to_py_trees"] = max(out[str(s)]["ratio_to_py_trees"] for s in opts.steps)
        out["cpu_ratio_to_py_trees"] = max(out[str(s)]["cpu_ratio_to_py_trees"]
                                           for s in opts.steps)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
