"""Running campaigns as a user does: the short form, the same per-trial results on one
worker, two, or Ray; a kill -9 of a worker and of the campaign itself, then resume:
nothing lost, nothing repeated; a second writer refused; timeouts and crashes recorded;
the rerun command repeats a trial exactly.

Lean: GRASP trials (under a second each) on the default family, three seeds."""

from __future__ import annotations

import contextlib
import io
import json
import os
import shlex
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from planexec.campaign.runner import resume_campaign, run_campaign
from planexec.campaign.store import Store
from planexec.cli import main

ROOT = Path(__file__).resolve().parents[1]
SHORT = ["campaign", "run", "grasp", "--faults", "transient_arm_stop", "--trials", "3",
         "--seed", "1000"]
"""GRASP on three scenes of the family default, each with an arm stop on the 3rd move."""
SAME = ("key", "idx", "plan", "params", "scene", "family", "scene_seed", "faults",
        "fault_spec", "seed", "status", "outcome", "outcome_reason", "true_error_in",
        "true_error_x_in", "true_error_y_in", "believed_error_in", "loops", "loop_iterations",
        "skill_calls", "sim_s", "faults_injected", "root_code", "root_message", "report_path",
        "trace_path")
"""Every column but the campaign id, wall time, finish time and rerun command (which
names the folder)."""


def _run(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


def _results(folder: Path) -> list[dict[str, object]]:
    with Store.open(folder) as store:
        return [{k: t[k] for k in SAME} for t in store.trials()]


@pytest.fixture(scope="module")
def short(tmp_path_factory):
    """The short form on two workers: the reference every other run is compared with."""
    out = tmp_path_factory.mktemp("short") / "campaign"
    code, stdout, err = _run(*SHORT, "--workers", "2", "--out", str(out), "-q")
    return {"code": code, "out": stdout, "err": err, "folder": out}


def test_the_short_form_runs_n_judged_trials_into_its_folder(short):
    assert short["code"] == 0, short["err"]
    assert "3 trials run, 3 of 3 finished" in short["out"]
    with Store.open(short["folder"]) as store:
        rows, meta = store.trials(), store.meta()
    assert meta is not None and meta.total == 3
    assert [r["seed"] for r in rows] == [1000, 1001, 1002]
    assert {r["family"] for r in rows} == {"default"}
    assert {r["faults"] for r in rows} == {"transient_arm_stop"}
    assert all(r["outcome"] in "abcde" and r["skill_calls"] > 0 for r in rows)
    assert any(f["kind"] == "arm_stop" for r in rows for f in r["faults_injected"])
    assert {r["params"]["cube"] for r in rows} <= {"A", "B"}  # the family's draw
    for r in rows:  # what a user needs to look at a trial and rerun it is there
        assert (short["folder"] / r["report_path"]).is_file()
        assert (short["folder"] / f"scenes/default-{r['seed']}.yaml").is_file()
        assert r["rerun"].startswith("planexec run grasp --seed ")


def test_one_worker_gives_the_same_per_trial_results(short, tmp_path):
    code, _, err = _run(*SHORT, "--workers", "1", "--out", str(tmp_path / "one"), "-q")
    assert code == 0, err
    assert _results(tmp_path / "one") == _results(short["folder"])


def test_ray_gives_the_same_per_trial_results(short, tmp_path):
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        code, _, err = _run(*SHORT, "--engine", "ray", "--out", str(tmp_path / "ray"), "-q")
    finally:
        ray.shutdown()
    assert code == 0, err
    assert _results(tmp_path / "ray") == _results(short["folder"])


def test_the_rerun_command_repeats_the_trial_exactly(short, tmp_path):
    with Store.open(short["folder"]) as store:
        row = next(r for r in store.trials() if r["faults_injected"])
    argv = shlex.split(row["rerun"])
    assert argv[0] == "planexec"
    code, _, _ = _run(*argv[1:], "--report", str(tmp_path / "again.json"), "-q")
    again = json.loads((tmp_path / "again.json").read_text(encoding="utf-8"))
    kept = json.loads((short["folder"] / row["report_path"]).read_text(encoding="utf-8"))
    for report in (again, kept):
        report["times"].pop("wall_s")
    assert again == kept
    assert code == (0 if row["status"] == "succeeded" else 1)


def test_rerun_trial_repeats_a_stored_trial_recording_its_frames(short, tmp_path):
    from planexec.campaign.runner import rerun_trial

    with Store.open(short["folder"]) as store:
        row = store.trials()[-1]
    data = rerun_trial(short["folder"], row["key"][:8], record_dir=tmp_path / "frames")
    kept = json.loads((short["folder"] / row["report_path"]).read_text(encoding="utf-8"))
    for report in (data, kept):
        report["times"].pop("wall_s")
    assert data == kept
    assert (tmp_path / "frames" / "run.gif").is_file()
    assert list((tmp_path / "frames").glob("measurement_*.png"))


def _children(pid: int) -> list[int]:
    """The processes whose parent is ``pid`` (Linux /proc)."""
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


def _wait_rows(folder: Path, n: int, proc: subprocess.Popen, limit: float = 120.0) -> None:
    end = time.monotonic() + limit
    while time.monotonic() < end:
        assert proc.poll() is None, "the campaign ended before it could be killed"
        if (folder / "results.sqlite").is_file():
            with Store.open(folder) as store:
                if store.meta() is not None and store.count() >= n:
                    return
        time.sleep(0.05)
    raise AssertionError(f"fewer than {n} trials after {limit} s")


def test_kill_9_of_a_worker_and_the_campaign_then_resume_loses_and_repeats_nothing(
        short, tmp_path):
    folder = tmp_path / "killed"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get(
        "PYTHONPATH", "")])}
    proc = subprocess.Popen([sys.executable, "-m", "planexec.cli", *SHORT, "--workers", "1",
                             "--out", str(folder), "-q"], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        _wait_rows(folder, 1, proc)
        code, _, err = _run("campaign", "resume", str(folder))  # a second writer, now
        assert code == 2
        assert err.count("\n") == 1 and "another campaign is writing this store" in err
        for pid in _children(proc.pid):  # kill -9 the worker mid-trial: that trial crashed
            os.kill(pid, signal.SIGKILL)
        _wait_rows(folder, 2, proc)
        workers = _children(proc.pid)
        os.kill(proc.pid, signal.SIGKILL)  # and the campaign itself
        proc.wait(10)
    finally:
        if proc.poll() is None:
            proc.kill()
    end = time.monotonic() + 10
    while any(Path(f"/proc/{p}").exists() for p in workers) and time.monotonic() < end:
        time.sleep(0.05)  # its workers die with it: no orphan trials
    assert not [p for p in workers if Path(f"/proc/{p}/status").exists()
                and "State:\tZ" not in Path(f"/proc/{p}/status").read_text()]
    with Store.open(folder) as store:
        before = store.trials()
    assert 2 <= len(before) < 3
    assert sum(r["status"] == "crash" for r in before) == 1
    crashed = next(r for r in before if r["status"] == "crash")
    assert "killed by signal 9" in crashed["outcome_reason"]

    result = resume_campaign(folder, workers=2, retry=True, quiet=True)
    assert result.ran == 3 - len(before) + 1  # what was missing, and (--retry) the crash
    with Store.open(folder) as store:
        after = {r["key"]: r for r in store.trials()}
    assert all(after[r["key"]] == r for r in before if r["status"] != "crash")  # not rerun
    assert _results(folder) == _results(short["folder"])  # as if never interrupted


def test_a_trial_past_its_timeout_is_stopped_and_recorded(tmp_path):
    path = tmp_path / "slow.yaml"
    path.write_text("plans: [stack]\nseeds: 2\ntimeout: 0.2 s\nworkers: 1\n", encoding="utf-8")
    t0 = time.monotonic()
    result = run_campaign(path, out=tmp_path / "out", quiet=True)
    rows = result.trials()
    assert [r["status"] for r in rows] == ["timeout", "timeout"]
    assert all(r["outcome"] is None and "no result after 0.2 s" in r["outcome_reason"]
               for r in rows)
    assert time.monotonic() - t0 < 30  # stopped, not waited for


def test_a_trial_that_raises_is_a_crash_row_with_its_traceback(tmp_path):
    from planexec.campaign.spec import load_campaign
    from planexec.campaign.worker import execute

    path = tmp_path / "c.yaml"
    path.write_text("plans: [stack]\nseeds: 1\nscenes: [stacked]\n", encoding="utf-8")
    from planexec.campaign.spec import expand

    job = expand(load_campaign(path).prepared, "c", tmp_path)[0]
    broken = job.__class__(**{**job.__dict__, "plan_path": str(tmp_path / "gone.yaml")})
    result = execute(broken)
    row = result["row"]
    assert row["status"] == "crash" and row["outcome"] is None
    assert "not found" in row["outcome_reason"]
    assert "Traceback" in result["files"][f"trials/{job.key}/crash.txt"]


def test_progress_is_a_live_bar_on_a_terminal_one_line_per_tenth_elsewhere():
    from planexec.campaign.monitor import Progress

    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    rows = [{"status": "succeeded", "outcome": "a", "plan": "STACK", "seed": i}
            for i in range(99)]
    rows.append({"status": "crash", "outcome": None, "plan": "STACK", "seed": 99,
                 "outcome_reason": "crash: ValueError: boom"})
    shown = {}
    for name, stream, quiet in (("tty", Terminal(), False), ("log", io.StringIO(), False),
                                ("quiet", io.StringIO(), True)):
        progress = Progress(100, stream=stream, quiet=quiet)
        for row in rows:
            progress.update(row)
        progress.close()
        shown[name] = stream.getvalue()
    assert "100/100" in shown["tty"] and "a 99" in shown["tty"] and "crash 1" in shown["tty"]
    assert "(crash) STACK seed 99: crash: ValueError: boom" in shown["tty"]
    lines = shown["log"].splitlines()
    assert len(lines) == 11 and lines[-1].startswith("[100/100] a 99 b 0 c 0 d 0 e 0 crash 1")
    assert "eta" in lines[0] and "trials/min" in lines[0]
    assert shown["quiet"] == ""
