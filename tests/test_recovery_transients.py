"""Transient faults outlasted: a burst of pot noise waited out by the default policy's
growing backoff, and the camera module never cached half-built (issue 8)."""

from __future__ import annotations

import json

import pytest
from task_runs import DEFAULT

from planexec.cli import main
from planexec.errors import PlanError, PotNoise
from planexec.hw.sim import Simulator
from planexec.plan import load_plan
from planexec.skills.base import Hardware, SkillContext
from planexec.skills.services import services

LOOK = "plan: LOOK\nsteps:\n  - {id: look, skill: LOCATE_CUBE, args: {object: A}}\n"


def _run_look(tmp_path, fault: str) -> list[dict]:
    plan = tmp_path / "look.yaml"
    plan.write_text(LOOK, encoding="utf-8")
    faults = tmp_path / "faults.yaml"
    faults.write_text(f"faults: [{fault}]\n", encoding="utf-8")
    trace = tmp_path / "t.jsonl"
    code = main(["run", str(plan), "--faults", str(faults), "--trace", str(trace), "-q"])
    records = [json.loads(line) for line in trace.read_text().splitlines()]
    end = next(r for r in records if r["kind"] == "run_end")
    assert code == 0, end
    return records


def test_a_two_second_burst_of_pot_noise_is_waited_out(tmp_path):
    # the second pot reading (the first after servoing) starts the documented 2 s burst
    records = _run_look(tmp_path, "{kind: pot_noise, occurrence: 2, duration: 2 s}")
    waits = [r["seconds"] for r in records if r["kind"] == "wait"]
    assert waits == sorted(waits) and waits[0] < waits[-1]  # the backoff grows
    assert sum(waits) >= 2.0 and max(waits) <= 2.0           # outlasts it, bounded


def test_a_noisy_first_pot_reading_leaves_no_half_built_camera_module(tmp_path):
    records = _run_look(tmp_path, "{kind: pot_noise, occurrence: 1, duration: 0.3 s}")
    failures = [r for r in records if r["kind"] == "failure"]
    # retried as pot noise (the module built again), never a crash of the skill
    assert failures and {f["failure"]["code"] for f in failures} == {"hardware.camera.pot_noise"}


def test_the_camera_module_is_published_only_once_its_first_update_succeeded():
    sim = Simulator.from_scene(DEFAULT, seed=0, faults={"faults": [
        {"kind": "pot_noise", "occurrence": 1, "duration": 0.3}]})
    ctx = SkillContext(hardware=Hardware(camera=sim.camera, clock=sim.clock, hold=sim.step),
                       believed=sim.believed)
    with pytest.raises(PotNoise):
        _ = services(ctx).camera
    sim.step(0.5)
    assert services(ctx).camera.state.pots is not None


def test_a_growing_backoff_must_be_bounded(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text("plan: P\nsteps:\n  - skill: LOCATE_CUBE\n    args: {object: A}\n"
                    "    on_failure:\n      - {match: {failure: perception}, action: retry,\n"
                    "         backoff: 0.5 s, growth: 2}\n", encoding="utf-8")
    with pytest.raises(PlanError, match="backoff_max") as err:
        load_plan(path)
    assert err.value.line == 6
