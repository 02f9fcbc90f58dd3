"""Hostile input through the real ``planexec`` command: alias bombs, self-referencing
aliases, huge exponents, NaN and infinity, deep sub-plans and endless loops in every
kind of file the command reads. Each ends with exit 2 and a located one-line message
(or, for a run that would never end, a budget failure: exit 1), in bounded memory.

All the cases run in one child process (a hang fails them all at the timeout, which
only catches hangs: no test here times anything); each case's peak of Python memory
is measured with tracemalloc and the process's peak RSS from /proc (VmHWM).
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest
from exec_support import kinds, load, run, world

from planexec.world import WorldModel

MEMORY_MB = 200
"""The most memory any case may take (the alias bombs took GBs)."""


def _bomb(levels: int, width: int) -> str:
    """A "billion laughs" plan: ``width ** levels`` strings from a few hundred bytes."""
    names = "abcdefghijklmnop"
    lines = ["plan: LAUGHS", "steps: [{skill: NOOP}]", "lol:",
             f"  a: &a [{', '.join(['lol'] * width)}]"]
    for prev, name in zip(names, names[1:levels], strict=False):
        lines.append(f"  {name}: &{name} [{', '.join([f'*{prev}'] * width)}]")
    return "\n".join(lines) + "\n"


SELF = "a: &a [*a]\n"
LOOP = """
    plan: FOREVER
    steps:
      - loop:
          until: "False"
          max: 1000000000
          steps:
            - skill: NOOP
"""
SCENE = (Path(__file__).resolve().parent.parent / "planexec" / "data" / "scenes"
         / "default.yaml").read_text(encoding="utf-8")
PARAMS = """
    plan: TUNABLE
    params:
      threshold: {type: length, default: 0.1 in}
      gain: {type: number, default: 1.0}
    steps:
      - skill: NOOP
"""

TYPO = """
    plan: TYPO
    params:
      cube: {type: object, default: A}
    steps:
      - {id: put, skill: PUTDOWN_TEST, args: {onto: tabel}}
"""
WORLD_AB = json.dumps(WorldModel.from_objects([{"name": n, "size": 0.03175}
                                               for n in "AB"]).to_json())


def _chain(n: int) -> dict[str, str]:
    """Plans p0 -> p1 -> ... -> p{n-1}, each calling the next."""
    return {f"p{i}.yaml": f"plan: P{i}\nsteps:\n  - plan: ./p{i + 1}.yaml\n" if i < n - 1
            else f"plan: P{i}\nsteps:\n  - skill: NOOP\n" for i in range(n)}


@dataclass
class Case:
    id: str
    files: dict[str, str]
    argv: list[str]
    code: int
    fragment: str
    """Part of the message (stderr for exit 2, the summary for a budget failure)."""
    where: str | None = None
    """``file:line`` the message must start with."""
    extra: dict[str, Any] = field(default_factory=dict)


RUN = ["run", "-q", "--hardware", "none"]
STACK = ["run", "-q", "stack.yaml"]

CASES = [
    # alias bombs: refused before anything is expanded
    Case("plan-alias-bomb-small", {"bomb.yaml": _bomb(7, 9)}, ["validate", "bomb.yaml"], 2,
         "(an alias bomb?)", "bomb.yaml:9"),
    Case("plan-alias-bomb-large", {"bomb.yaml": _bomb(12, 12)}, ["validate", "bomb.yaml"], 2,
         "(an alias bomb?)", "bomb.yaml:8"),
    Case("scene-alias-bomb", {"bomb.yaml": _bomb(9, 9)},
         [*STACK, "--scene", "bomb.yaml"], 2, "(an alias bomb?)", "bomb.yaml:"),
    Case("plan-of-2-mb", {"p.yaml": "plan: P\nsteps:\n" + "  - {skill: NOOP}\n" * 120_000},
         ["validate", "p.yaml"], 2, "more than the 1048576 allowed", "p.yaml"),
    Case("plan-nested-150-deep", {"p.yaml": "plan: P\nsteps: [{skill: NOOP}]\ndoc: "
                                            + "[" * 150 + "]" * 150 + "\n"},
         ["validate", "p.yaml"], 2, "values nest more than 100 deep", "p.yaml:3"),
    Case("plan-nested-by-aliases", {"p.yaml": "plan: P\nsteps: [{skill: NOOP}]\nx: &x "
                                              + "[" * 60 + "]" * 60 + "\ndoc: " + "[" * 60
                                              + "*x" + "]" * 60 + "\n"},
         ["validate", "p.yaml"], 2, "nest more than 100 deep once aliases are expanded",
         "p.yaml:4"),
    # self-referencing aliases in every kind of file
    Case("plan-self-alias", {"p.yaml": "plan: P\nsteps: &s [{skill: NOOP, doc: *s}]\n"},
         ["validate", "p.yaml"], 2, "a recursive alias", "p.yaml:2"),
    Case("scene-self-alias", {"s.yaml": SELF}, [*STACK, "--scene", "s.yaml"], 2,
         "a recursive alias", "s.yaml:1"),
    Case("fault-self-alias", {"f.yaml": SELF}, [*STACK, "--faults", "f.yaml"], 2,
         "a recursive alias", "f.yaml:1"),
    Case("policy-self-alias", {"pol.yaml": SELF}, [*STACK, "--policy", "pol.yaml"], 2,
         "a recursive alias", "pol.yaml:1"),
    Case("world-state-deep-json", {"loop.yaml": LOOP, "w.json": "[" * 100_000 + "]" * 100_000},
         [*RUN, "loop.yaml", "--world-state", "w.json"], 2, "not valid JSON", "w.json"),
    # huge exponents and repetitions: refused at load when literal, failed when run
    Case("plan-huge-exponent", {"p.yaml": "plan: P\nsteps:\n  - skill: NOOP\n"
                                          "    when: '4000000**4000000 > 1'\n"},
         ["validate", "p.yaml"], 2, "would be too costly to evaluate", "p.yaml:4"),
    Case("plan-tower-of-powers", {"p.yaml": "plan: P\nsteps:\n  - skill: MOVE_INCREMENTAL_TEST"
                                            "\n    args: {dx: '${10**10**10}'}\n"},
         ["validate", "p.yaml"], 2, "10 ** 10000000000 would have", "p.yaml:4"),
    Case("run-huge-exponent", {"p.yaml": "plan: P\nparams:\n  n: {type: int, default: 4000000}\n"
                                         "steps:\n  - skill: NOOP\n    when: 'n ** n > 1'\n"},
         [*RUN, "p.yaml"], 1, "4000000 ** 4000000 would have about"),
    # NaN, infinity and impossible values in every kind of file
    Case("plan-nan-argument", {"p.yaml": "plan: P\nsteps:\n  - skill: MOVE_INCREMENTAL_TEST\n"
                                         "    args: {dx: .nan}\n"},
         ["validate", "p.yaml"], 2, "steps.0.args.dx: '.nan' is not a finite number",
         "p.yaml:4"),
    Case("scene-nan-drift", {"s.yaml": SCENE.replace("pan_pot_offset: 2 mrad",
                                                     "pan_pot_offset: .nan")},
         [*STACK, "--scene", "s.yaml"], 2, "camera.drift.pan_pot_offset: '.nan'", "s.yaml:41"),
    Case("scene-nan-yaw", {"s.yaml": SCENE.replace("yaw: 8 deg", "yaw: .nan")},
         [*STACK, "--scene", "s.yaml"], 2, "objects.0.yaw: '.nan' is not a finite", "s.yaml:12"),
    Case("scene-impossible-yaw", {"s.yaml": SCENE.replace("yaw: 8 deg", "yaw: 1e9 deg")},
         [*STACK, "--scene", "s.yaml"], 2, "yaw: '1e9 deg' is not a plausible angle",
         "s.yaml:12"),
    Case("fault-inf-pot-drift", {"f.yaml": "faults:\n  - kind: pot_drift\n    pan: .inf\n"},
         [*STACK, "--faults", "f.yaml"], 2, "faults.0.pan: '.inf' is not a finite", "f.yaml:3"),
    Case("fault-huge-noise", {"f.yaml": "faults:\n  - kind: pot_noise\n    scale: 1e9\n"},
         [*STACK, "--faults", "f.yaml"], 2, "scale: Input should be less than or equal to",
         "f.yaml:3"),
    Case("world-state-nan", {"loop.yaml": LOOP, "w.json":
                             '{"version": 1, "squares": {"0,0": {"dx": NaN, "dy": 0}}}'},
         [*RUN, "loop.yaml", "--world-state", "w.json"], 2,
         "squares.0,0.dx: Input should be a finite number", "w.json"),
    Case("param-huge-threshold", {"p.yaml": PARAMS}, [*RUN, "p.yaml", "-p", "threshold=1e308"],
         2, "parameter 'threshold': '1e308' is not a plausible length", "p.yaml:3"),
    Case("param-nan-number", {"p.yaml": PARAMS}, [*RUN, "p.yaml", "-p", "gain=nan"], 2,
         "parameter 'gain': 'nan' is not a finite number", "p.yaml:4"),
    # deep sub-plans
    Case("validate-200-sub-plans", _chain(200), ["validate", "p0.yaml"], 2,
         "nests plan calls and loops more than 32 deep", "p32.yaml:3"),
    Case("trace-nested-too-deep", {"t.jsonl": "[" * 100_000 + "]" * 100_000 + "\n"},
         ["explain", "t.jsonl"], 2, "nested too deep", "t.jsonl:1"),
    Case("graph-200-sub-plans", _chain(200), ["graph", "p0.yaml"], 2,
         "more than 32 deep", "p32.yaml:3"),
    # names a new user mistypes (issue 13)
    Case("validate-misspelt-bundled-plan", {}, ["validate", "stak.yaml"], 2,
         "plan file not found, nor a bundled plan of that name (did you mean 'stack'?)",
         "stak.yaml"),
    Case("graph-misspelt-bundled-plan", {}, ["graph", "grsap"], 2, "(did you mean 'grasp'?)",
         "grsap"),
    Case("plans-copy-over-a-file", {"stack.yaml": "mine\n"}, ["plans", "copy", "stack"], 2,
         "stack.yaml exists; not overwritten (use --force to replace it)"),
    Case("plans-show-unknown", {}, ["plans", "show", "stak"], 2,
         "no bundled plan 'stak' (did you mean 'stack'?)"),
    Case("campaign-self-alias", {"c.yaml": "plans: &a [*a]\n"}, ["campaign", "run", "c.yaml"],
         2, "a recursive alias", "c.yaml:1"),
    Case("run-object-typo", {"p.yaml": TYPO, "w.json": WORLD_AB},
         [*RUN, "p.yaml", "--world-state", "w.json"], 2,
         "step 'put' (PUTDOWN_TEST): onto: 'tabel' is not an object in the scene (did you "
         "mean 'table'?)", "p.yaml:5"),
    Case("run-p-unknown-cube", {"p.yaml": TYPO, "w.json": WORLD_AB},
         [*RUN, "p.yaml", "--world-state", "w.json", "-p", "cube=NO_SUCH_CUBE"], 2,
         "parameter 'cube' (given as -p cube=NO_SUCH_CUBE): 'NO_SUCH_CUBE' is not an object",
         "p.yaml:3"),
    Case("route-message-not-text", {"p.yaml": "plan: P\nsteps:\n  - skill: NOOP\n    on_failure:"
                                     "\n      - {action: abort, message: [1]}\n"},
         ["validate", "p.yaml"], 2, "message: Input should be a valid string", "p.yaml:5"),
    Case("world-file-with-the-simulator", {"w.json": WORLD_AB}, [*STACK, "--world", "w.json"],
         2, "--world is for --hardware none"),
    Case("world-file-not-json", {"w.json": "a: &a [*a]\n"},
         [*RUN, "stack", "--world", "w.json"], 2, "not valid JSON", "w.json"),
    Case("graph-policy-self-alias", {"pol.yaml": SELF}, ["graph", "stack", "--policy", "pol.yaml"],
         2, "a recursive alias", "pol.yaml:1"),
    Case("skills-unknown", {}, ["skills", "GRPI"], 2, "unknown skill 'GRPI' (did you mean "
         "'GRIP'?)"),
    # runs that would never end: stopped by the budget
    Case("loop-1e9-default-budget", {"loop.yaml": LOOP}, [*RUN, "loop.yaml"], 1,
         "[budget] the run's budget of 10000 steps"),
    Case("loop-1e9-max-steps", {"loop.yaml": LOOP}, [*RUN, "loop.yaml", "--max-steps", "100"],
         1, "[budget] the run's budget of 100 steps"),
    Case("loop-1e9-max-wall-time", {"loop.yaml": LOOP},
         [*RUN, "loop.yaml", "--max-steps", "100000000", "--max-wall-time", "0.5 s"], 1,
         "[budget] the run passed its budget of 0.5 s of wall time"),
    Case("loop-1e9-plan-sim-time", {"loop.yaml": LOOP.replace("steps:\n      - loop", "limits: {"
                                    "max_sim_time: 1 min}\n    steps:\n      - loop").replace(
                                    "skill: NOOP", "skill: MOVETO_TEST")},
         [*RUN, "loop.yaml"], 1, "[budget] the run passed its budget of 60 s of simulated"),
    Case("backoff-of-a-day", {"p.yaml": "plan: P\nsteps:\n  - skill: FAIL\n    args: {times: 9}\n"
                                        "    on_failure:\n      - {match: {failure: hardware}, "
                                        "action: retry, backoff: 23 h}\n"},
         [*RUN, "p.yaml"], 1, "[budget] waiting 82800 s more would pass its budget"),
]

RUNNER = """
import contextlib, io, json, os, sys, time, tracemalloc
from planexec.cli import main
rows = json.loads(sys.argv[1])
out = {}
tracemalloc.start()
for row in rows:
    os.chdir(row["cwd"])
    err, std = io.StringIO(), io.StringIO()
    tracemalloc.reset_peak()
    start = time.perf_counter()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(std):
        code = main(row["argv"])
    out[row["id"]] = {"code": code, "err": err.getvalue(), "out": std.getvalue(),
                      "peak_mb": tracemalloc.get_traced_memory()[1] / 2**20,
                      "seconds": time.perf_counter() - start}  # shown, never asserted
tracemalloc.stop()
# VmHWM is this program's own peak: ru_maxrss would keep the forking parent's (Linux
# carries it across exec), so a big pytest process would count against the cases
hwm = next(line for line in open("/proc/self/status") if line.startswith("VmHWM:"))
out["maxrss_mb"] = int(hwm.split()[1]) / 1024
print(json.dumps(out))
"""


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """Every case run through ``planexec.cli.main`` in one child process."""
    root = tmp_path_factory.mktemp("hostile")
    rows = []
    for case in CASES:
        folder = root / case.id
        folder.mkdir()
        for name, text in case.files.items():
            (folder / name).write_text(textwrap.dedent(text).lstrip(), encoding="utf-8")
        rows.append({"id": case.id, "argv": case.argv, "cwd": str(folder)})
    proc = subprocess.run([sys.executable, "-c", RUNNER, json.dumps(rows)], capture_output=True,
                          text=True, timeout=300, check=False)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_hostile_input_ends_cleanly_with_a_located_message(case: Case, outcomes) -> None:
    got = outcomes[case.id]
    assert got["code"] == case.code, got
    assert "Traceback" not in got["err"] and "internal error" not in got["err"], got["err"]
    if case.code == 2:
        line = got["err"].strip()
        assert "\n" not in line, line  # one line
        assert case.fragment in line, line
        if case.where is not None:  # file:line (the file as named, or its full path)
            assert Path(line.split(": ", 1)[0]).name.startswith(case.where), line
    else:
        assert case.fragment in got["out"], got["out"]
    assert got["peak_mb"] < MEMORY_MB, got


def test_the_whole_hostile_table_stays_within_the_memory_bound(outcomes) -> None:
    assert outcomes["maxrss_mb"] < MEMORY_MB, outcomes["maxrss_mb"]


def test_a_run_stopped_by_its_budget_keeps_the_grip_on_a_lifted_cube(tmp_path) -> None:
    """The budget ends the run through the abort path: halt, never drop a cube that is not
    known to be stable (rule II, thesis 5.1.6); the trace says which limit."""
    plan = load(tmp_path, """
        plan: HOLD_FOREVER
        limits: {max_steps: 30}
        steps:
          - {skill: GRIP_TEST, args: {object: A}}
          - skill: LIFT_TEST
          - loop: {until: "False", max: 1000000000, steps: [{skill: NOOP}]}
    """)
    wm = world("A")
    report, records, hw = run(plan, wm=wm)
    assert report.status == "aborted" and report.failure["code"] == "budget"
    assert kinds(records, "budget")[0]["limit"] == "max_steps"
    assert "open_to" not in hw.hand.commands and "halt" in hw.arm.commands
    assert wm.held == "A" and wm.object("A").firmly_held
    assert any(h.get("action") == "keep_grip" for h in kinds(records, "halt"))


def test_a_budget_failure_is_never_retried(tmp_path) -> None:
    """A catch-all retry route does not see the budget: the run stops at the limit."""
    plan = load(tmp_path, """
        plan: RETRY_ALL
        limits: {max_steps: 5}
        steps:
          - {skill: FAIL, args: {times: null}}
        on_failure:
          - {action: retry, max: 100}
    """)
    report, records, _ = run(plan)
    assert report.failure["code"] == "budget"
    assert report.steps == 5
    assert not [d for d in kinds(records, "decision") if d.get("failure") == "budget"]
