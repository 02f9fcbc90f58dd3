"""Files a run leaves survive kills and concurrent runs: the trace is written record by
record into TRACE.partial and renamed at the end; world state, camera model and report
are replaced whole (0666 minus the umask), temporaries never outlive a run; two runs on
one --world-state merge what each learned. Kills and concurrency use real processes."""

from __future__ import annotations

import contextlib
import io
import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from planexec import fileio, memory
from planexec.cli import main
from planexec.errors import InputError, WorldStateError
from planexec.exec.explain import explain
from planexec.exec.trace import JsonlSink, load_trace, partial_path
from planexec.world import WorldModel, WorldState
from planexec.world.state import Pose, SquareCorrection

TESTS = Path(__file__).resolve().parent


def _plan(folder: Path, name: str, *steps: str) -> str:
    path = folder / f"{name}.yaml"
    path.write_text(f"plan: {name.upper()}\nsteps:\n" + "".join(f"  - {s}\n" for s in steps),
                    encoding="utf-8")
    return str(path)


def _learn(square: tuple[int, int], obj: str | None = None, x: float = 0.0,
           kx: str | None = None) -> str:
    args = {"square": list(square), "object": obj, "x": x, "y": x, "camera_kx": kx}
    return json.dumps({"skill": "LEARN_TEST", "args": args})


def _world(path: Path) -> None:
    WorldModel.from_objects([{"name": "A", "size": 0.03}, {"name": "B", "size": 0.03}]).save(path)


def _run(*args: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["--skills", "durable_skills", "run", *args, "--hardware", "none", "-q"])
    return code, out.getvalue(), err.getvalue()


def _spawn(folder: Path, plan: str, report: str, *extra: str) -> subprocess.Popen[bytes]:
    env = dict(os.environ, DURABLE_SLOW_WRITES="1")
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(TESTS.parent), str(TESTS),
                                                    env.get("PYTHONPATH")) if p)
    return subprocess.Popen(
        [sys.executable, "-m", "planexec.cli", "--skills", "durable_skills", "run", plan,
         "--hardware", "none", "-q", "--world-state", "w.json", "--report", report, *extra],
        cwd=folder, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def _known(path: Path) -> dict[str, SquareCorrection]:
    return {k: sq for k, sq in WorldModel.load(path).state.squares.items() if sq.known}


def _leftovers(folder: Path, expected: set[str]) -> set[str]:
    return {p.name for p in folder.iterdir()} - expected


# ------------------------------------------------------------------ kills


def _lines(path: Path) -> int:
    try:
        return path.read_bytes().count(b"\n")
    except FileNotFoundError:
        return 0


def _kill_points(rng: random.Random) -> list[tuple[str, float]]:
    """Seeded moments to SIGKILL a run: after its trace's n-th record, or a seeded delay
    after its world-state, camera or report temporary appeared (the writes are slowed),
    or after it wrote the report (while it exits)."""
    return [("trace", rng.randint(1, 8)), ("trace", rng.randint(9, 22)),
            ("w.json", rng.uniform(0.0, 0.08)), ("w.json.camera.json", 0.0),
            ("r.json", rng.uniform(0.0, 0.005)), ("exit", rng.uniform(0.0, 0.05))]


def _due(folder: Path, what: str, arg: float, old_report: bytes) -> bool:
    if what == "trace":
        return _lines(folder / "t.jsonl.partial") >= arg
    if what == "exit":
        return (folder / "r.json").read_bytes() != old_report
    return any(p.name.startswith(f".{what}.") and p.name.endswith(".tmp")
               and p.name.count(".") == what.count(".") + 3 for p in folder.iterdir())


def _finish(proc: subprocess.Popen[bytes], timeout: float = 30) -> tuple[int, str]:
    _, err = proc.communicate(timeout=timeout)
    return proc.returncode, err.decode(errors="replace")


def _kill_when(runs: list[tuple[Path, subprocess.Popen[bytes], tuple[str, float]]],
               old_report: bytes) -> None:
    """SIGKILL each process at its moment (or let it end if it never comes)."""
    due: dict[int, float] = {}
    deadline = time.monotonic() + 30
    while any(proc.poll() is None for _, proc, _ in runs):
        assert time.monotonic() < deadline
        for i, (folder, proc, (what, arg)) in enumerate(runs):
            if proc.poll() is not None:
                continue
            if i not in due and _due(folder, what, arg, old_report):
                due[i] = time.monotonic() + (0.0 if what == "trace" else arg)
            if i in due and time.monotonic() >= due[i]:
                proc.send_signal(signal.SIGKILL)
        time.sleep(0.001)
    for _, proc, _ in runs:
        _finish(proc)


def _check_after_kill(folder: Path, old: dict[str, bytes]) -> None:
    """Every file is the previous one or a whole new one; the prefix explains."""
    trace, partial = folder / "t.jsonl", folder / "t.jsonl.partial"
    if trace.read_bytes() != old["t.jsonl"]:  # a new trace is whole
        new = load_trace(trace)
        assert not new.cut and new.records[-1]["kind"] == "run_end"
        assert new.records[0]["plan"] == "KILLED"
    if partial.exists() and partial.stat().st_size:  # the killed run's prefix explains
        prefix = load_trace(partial)
        text = explain(prefix.records, cut=prefix.cut)
        assert text.startswith("Run of plan KILLED")
        if prefix.records[-1]["kind"] != "run_end":
            assert "without run_end: the run was killed or is still running" in text
    assert (folder / "w.json").read_bytes() == old["w.json"] or "3,4" in _known(folder / "w.json")
    camera = folder / "w.json.camera.json"
    assert not camera.exists() or memory.load_camera(camera).kx > 0
    report = (folder / "r.json").read_bytes()
    assert report == old["r.json"] or json.loads(report)["plan"] == "KILLED"
    assert all((folder / n).stat().st_size for n in ("t.jsonl", "r.json", "w.json"))


KILL_FILES = {"killed.yaml", "t.jsonl", "t.jsonl.partial", "r.json", "w.json",
              "w.json.camera.json"}


def test_sigkill_anywhere_leaves_old_files_or_whole_new_ones(tmp_path):
    base = tmp_path / "base"
    base.mkdir()
    _world(base / "w.json")
    code, _, _ = _run(_plan(tmp_path, "base", _learn((1, 2))), "--trace",
                      str(base / "t.jsonl"), "--report", str(base / "r.json"),
                      "--world-state", str(base / "w.json"))
    assert code == 0
    old = {n: (base / n).read_bytes() for n in ("t.jsonl", "r.json", "w.json")}
    steps = [_learn((3, 4), "A", 0.1, "610 / in"),
             *["{skill: SLEEP_TEST, args: {seconds: 0.01}}"] * 10]
    points = _kill_points(random.Random(8))
    folders = []
    for k in range(0, len(points), 2):  # two processes at a time
        runs = []
        for j in (k, k + 1):
            folder = tmp_path / f"kill{j}"
            folder.mkdir()
            for name, data in old.items():
                (folder / name).write_bytes(data)
            plan = _plan(folder, "killed", *steps)
            runs.append((folder, _spawn(folder, plan, "r.json", "--trace", "t.jsonl"),
                         points[j]))
        _kill_when(runs, old["r.json"])
        for folder, _, _ in runs:
            _check_after_kill(folder, old)
            folders.append(folder)
    for folder in folders:  # a kill leaves at most a killed write's temporaries
        for name in _leftovers(folder, KILL_FILES):
            assert name.startswith((".w.json.", ".r.json.")), name
            assert name.endswith((".tmp", ".lock")), name
            os.utime(folder / name, (time.time() - 3600,) * 2)
    folder = max(folders, key=lambda f: len(_leftovers(f, KILL_FILES)))
    code, err = _finish(_spawn(folder, str(folder / "killed.yaml"), "r.json", "--trace",
                               "t.jsonl"))
    assert code == 0, err
    assert not _leftovers(folder, KILL_FILES - {"t.jsonl.partial"})  # the next run cleans
    assert "3,4" in _known(folder / "w.json") and load_trace(folder / "t.jsonl").records


# ------------------------------------------------------------ concurrent runs


def test_two_concurrent_runs_on_one_world_state_lose_no_update(tmp_path):
    _world(tmp_path / "w.json")
    procs = []
    for k, obj in ((1, "A"), (2, "B")):
        plan = _plan(tmp_path, f"p{k}", _learn((k, k), obj, k / 10, f"60{k} / in"),
                     f"{{skill: BARRIER_TEST, args: {{ready: ready{k}, go: go}}}}")
        procs.append(_spawn(tmp_path, plan, f"r{k}.json"))
    deadline = time.monotonic() + 20
    while not ((tmp_path / "ready1").exists() and (tmp_path / "ready2").exists()):
        assert time.monotonic() < deadline and all(p.poll() is None for p in procs)
        time.sleep(0.005)
    (tmp_path / "go").touch()  # both loaded the same file; now both save at once
    for p in procs:
        code, err = _finish(p)
        assert code == 0, err
    assert set(_known(tmp_path / "w.json")) == {"1,1", "2,2"}
    objects = WorldModel.load(tmp_path / "w.json").state.objects
    assert objects["A"].htc_known and objects["A"].htc.x == pytest.approx(0.1)
    assert objects["B"].htc_known and objects["B"].htc.x == pytest.approx(0.2)
    kx = memory.load_camera(tmp_path / "w.json.camera.json").kx * 0.0254
    assert round(kx) in (601, 602)  # one calibration whole, the later one
    assert all(json.loads((tmp_path / f"r{k}.json").read_text())["status"] == "succeeded"
               for k in (1, 2))
    assert not {n for n in os.listdir(tmp_path) if n.startswith(".")}  # no temp, no lock


def test_a_run_that_cannot_get_the_lock_says_so_in_one_line(tmp_path, monkeypatch):
    state = tmp_path / "w.json"
    _world(state)
    before = state.read_bytes()
    monkeypatch.setattr(memory, "LOCK_WAIT", 0.1)
    plan = _plan(tmp_path, "p", _learn((1, 1)))
    with fileio.locked(state):
        code, _, err = _run(plan, "--world-state", str(state))
        with pytest.raises(WorldStateError, match="held the lock on this world-state"):
            memory.save(state, WorldModel.empty(), None, wait=0.05)
    assert code == 2
    assert err.strip() == (f"{state}: another run (pid {os.getpid()}) has held the lock on "
                           "this world-state file for 0.1 s; try again when it has finished")
    assert state.read_bytes() == before and not (tmp_path / ".w.json.lock").exists()


def _sq(dx: float, updates: int) -> SquareCorrection:
    return SquareCorrection(dx=dx, dy=0.0, known=True, updates=updates)


def test_the_merge_keeps_what_each_run_learned_and_the_last_correction_found():
    base = WorldModel.from_objects([{"name": "A", "size": 0.03}]).state
    base.squares["0,0"] = _sq(1.0, 1)
    now, mine = base.model_copy(deep=True), base.model_copy(deep=True)
    assert memory.merge(now, mine, base) == (mine, [])  # nobody else saved: this run's
    now.squares["0,0"] = _sq(2.0, 2)
    now.squares["1,1"] = _sq(3.0, 1)
    now.objects["A"].htc, now.objects["A"].htc_known = Pose(x=0.1, y=0.1, z=0.0), True
    mine.squares["0,0"] = _sq(5.0, 3)
    mine.squares["2,2"] = _sq(4.0, 1)
    merged, kept = memory.merge(WorldState.model_validate(now.model_dump()), mine, base)
    assert merged.squares["0,0"] == _sq(5.0, 4)  # the last found; 1 + 1 + 2 updates
    assert merged.squares["1,1"] == _sq(3.0, 1) and merged.squares["2,2"] == _sq(4.0, 1)
    assert merged.objects["A"].htc_known and merged.objects["A"].htc.x == 0.1
    assert kept == ["square 1,1", "object A"]


# -------------------------------------------------------------- the trace


def test_the_trace_is_readable_while_written_and_renamed_only_when_whole(tmp_path):
    path = tmp_path / "t.jsonl"
    path.write_text("the previous trace\n")
    sink = JsonlSink(path)
    sink.write({"seq": 0, "t": 0.0, "kind": "run_start", "plan": "P"})
    assert partial_path(path).read_text().count("\n") == 1  # tail -f sees it now
    with pytest.raises(InputError, match="another run is writing this trace"):
        JsonlSink(path)
    sink.close()  # no run_end: the run did not finish
    assert path.read_text() == "the previous trace\n" and partial_path(path).exists()
    sink = JsonlSink(path)
    sink.write({"seq": 0, "t": 0.0, "kind": "run_start", "plan": "P"})
    sink.write({"seq": 1, "t": 0.0, "kind": "run_end", "status": "succeeded", "steps": 0})
    sink.close()
    assert not partial_path(path).exists()
    assert [r["kind"] for r in load_trace(path).records] == ["run_start", "run_end"]


def test_explain_reads_a_cut_partial_trace_up_to_its_last_whole_record(tmp_path, capsys):
    plan = _plan(tmp_path, "p", _learn((1, 1)), "{skill: FAIL, args: {times: 1}}",
                 "{skill: NOOP}")
    trace = tmp_path / "t.jsonl"
    assert _run(plan, "--trace", str(trace))[0] == 0
    lines = trace.read_text().splitlines(keepends=True)
    cut = next(i for i, ln in enumerate(lines) if '"kind":"decision"' in ln) + 1
    partial_path(trace).write_text("".join(lines[:cut]) + lines[cut][:25])
    trace.unlink()
    assert main(["explain", str(trace)]) == 0
    out = capsys.readouterr().out
    assert f"{trace} does not exist; reading {trace}.partial" in out
    assert (f"The trace ends at record {cut - 1} without run_end: the run was killed or is "
            "still running.") in out
    assert "cut in the middle of a record" in out
    assert "[hardware.arm_stopped] injected" in out and "-> retry" in out
    partial_path(trace).write_text("".join(lines[:2]) + "{oops\n" + lines[2])
    with pytest.raises(InputError, match=r"t.jsonl.partial:3:2: not a JSON trace line"):
        load_trace(partial_path(trace))  # a bad line inside is still bad input
    partial_path(trace).write_text("")  # killed before its first record
    assert main(["explain", str(trace)]) == 2
    assert capsys.readouterr().err.strip() == (
        f"{trace}.partial: the trace has no whole record: the run was killed before it "
        "wrote one, or this is not a planexec trace")


# --------------------------------------------------- modes and temporaries


@pytest.mark.parametrize(("umask", "mode"), [(0o022, 0o644), (0o027, 0o640)])
def test_files_are_created_0666_minus_the_umask(tmp_path, umask, mode):
    plan = _plan(tmp_path, "p", _learn((1, 1), kx="600 / in"))
    old = os.umask(umask)
    try:
        code, _, _ = _run(plan, "--trace", str(tmp_path / "t.jsonl"), "--report",
                          str(tmp_path / "r.json"), "--world-state", str(tmp_path / "w.json"))
    finally:
        os.umask(old)
    assert code == 0
    for name in ("t.jsonl", "r.json", "w.json", "w.json.camera.json"):
        assert (tmp_path / name).stat().st_mode & 0o777 == mode, name


def _fail_replacing(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    real = os.replace

    def replace(src: str, dst: str) -> None:
        if Path(dst).name == name:
            raise OSError(28, "No space left on device")
        real(src, dst)

    monkeypatch.setattr(fileio.os, "replace", replace)


@pytest.mark.parametrize("case", ["success", "failure", "save_error", "interrupt"])
def test_no_temporary_file_outlives_a_run(tmp_path, monkeypatch, case):
    state = tmp_path / "w.json"
    _world(state)
    before = state.read_bytes()
    steps = {"success": [_learn((1, 1), kx="600 / in")],
             "failure": [_learn((1, 1)), "{skill: FAIL, args: {times: null}}"],
             "save_error": [_learn((1, 1))],
             "interrupt": [_learn((1, 1)), "{skill: INTERRUPT_TEST}"]}[case]
    plan = _plan(tmp_path, "p", *steps)
    if case == "save_error":
        _fail_replacing("w.json", monkeypatch)
    code, _, err = _run(plan, "--trace", str(tmp_path / "t.jsonl"), "--report",
                        str(tmp_path / "r.json"), "--world-state", str(state))
    left = {p.name for p in tmp_path.iterdir()}
    assert not {n for n in left if n.startswith(".")}  # no temporary, no lock
    if case == "interrupt":
        assert code == 1 and "trace so far is in" in err and "interrupted" in err
        assert left == {"p.yaml", "w.json", "t.jsonl.partial"} and state.read_bytes() == before
        return
    assert {"t.jsonl", "r.json"} <= left and "t.jsonl.partial" not in left
    if case == "save_error":
        assert code == 1 and "No space left on device" in err
        assert state.read_bytes() == before  # untouched; the report still written
    else:
        assert code == (0 if case == "success" else 1) and "1,1" in _known(state)


def test_a_killed_runs_stale_temporaries_go_with_the_next_write(tmp_path):
    target = tmp_path / "w.json"
    names = [".w.json.4242-0badf00d.tmp", ".w.json.camera.json.tmp", ".w.json.ab12cd_x",
             ".w.json.camera.json.4242-0badf00d.tmp"]
    for name in names:
        (tmp_path / name).write_text("{")
        os.utime(tmp_path / name, (time.time() - 3600,) * 2)
    (tmp_path / ".w.json.77-feedbeef.tmp").write_text("{")  # a live writer's: too young
    stale_folder = tmp_path / ".rec.k1ll3d_x.tmp"  # a --record DIR's, from a killed run
    stale_folder.mkdir()
    os.utime(stale_folder, (time.time() - 3600,) * 2)
    fileio.write_atomic(target, "{}")
    fileio.write_atomic(tmp_path / "w.json.camera.json", "{}")
    fresh = fileio.temp_folder(tmp_path / "rec")
    assert sorted(os.listdir(tmp_path)) == sorted([".w.json.77-feedbeef.tmp", fresh.name,
                                                   "w.json", "w.json.camera.json"])
