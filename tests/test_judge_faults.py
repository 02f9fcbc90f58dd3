"""Every fault kind does what scenes/README.md says on every command it accepts, or the
fault file is refused naming the command; every fault that takes effect is recorded
with its start and end, transient or lasting (docs/faults.md).

The matrix drives the hardware objects directly on a small fresh scene: the hand
starts open around cube B, cube A stands in view for the eye.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from sim_scenes import cube, scene

from planexec.errors import (
    ArmStopped,
    FaultFileError,
    GripSlipped,
    PlanexecError,
    PotNoise,
    WindowReadError,
)
from planexec.geometry import camera as cm
from planexec.geometry.frames import HandPose
from planexec.hw.sim import Simulator
from planexec.hw.sim.faults import COMMANDS, KINDS, LASTING, TRANSIENT, load_faults
from planexec.hw.window import Clips, Window
from planexec.units import INCH

A_WINDOW = Window(48, 124, 24, 24)
"""Where cube A is imaged (for the lighting checks)."""


def _sim(faults: list[dict[str, Any]], *, around_b: bool = True) -> Simulator:
    objects = [cube("B", "1.5 in", "1.5 in", "0 in"), cube("A", "1.25 in", "-2.5 in", "0.5 in")]
    data = scene(exact_arm=True, objects=objects)
    if around_b:  # the hand open around B, its touch sensors at B's faces
        data["arm"]["start"] = ["1.5 in", "0 in", "1.125 in"]
    return Simulator.from_scene(data, seed=0, faults={"faults": faults})


def _up(sim: Simulator, dz: float) -> HandPose:
    p = sim.arm.hand_pose()
    return HandPose(p.x, p.y, p.z + dz, p.yaw)


POKES: dict[str, Callable[[Simulator], Any]] = {
    "arm.move_to": lambda sim: sim.arm.move_to(_up(sim, 0.2 * INCH)),
    "arm.move_incremental": lambda sim: sim.arm.move_incremental(0.0, 0.0, 0.2 * INCH),
    "arm.move_down_until_force": lambda sim: sim.arm.move_down_until_force(5.0, 0.2 * INCH),
    "arm.lift": lambda sim: sim.arm.lift(0.2 * INCH),
    "hand.open_to": lambda sim: sim.hand.open_to(2.0 * INCH),
    "hand.close_until_touch": lambda sim: sim.hand.close_until_touch(0.1),
    "hand.grip": lambda sim: sim.hand.grip(5.0),
    "camera.read_window": lambda sim: sim.camera.read_window(A_WINDOW, Clips.open()),
    "camera.read_pots": lambda sim: sim.camera.read_pots(),
    "camera.servo_to": lambda sim: sim.camera.servo_to(*_pots_now(sim)),
    "camera.change_lens": lambda sim: sim.camera.change_lens(sim.camera.lens),
}
"""One harmless call of each command (the hand stays around B)."""


def _pots_now(sim: Simulator) -> tuple[float, float, float]:
    """The head's pots as the true model reads them (no pot read: no command)."""
    tp = sim.truth.camera_params()
    pan, tilt, foc = sim.truth.camera_head()
    return (*cm.angles_to_pots(tp, pan, tilt), cm.foc_to_focus_pot(tp, foc))


def _poke(sim: Simulator, command: str, expect: type[Exception] | None = None) -> bool:
    """Call ``command`` once; True if it raised ``expect`` (the fault acting at once)."""
    try:
        POKES[command](sim)
    except PlanexecError as exc:
        if expect is None or not isinstance(exc, expect):
            raise
        return True
    return False


def _window_max(sim: Simulator) -> int:
    return int(sim.camera.read_window(A_WINDOW, Clips.open()).max())


# --------------------------------------------------------- the global kinds


def _window_fail(command: str) -> None:
    sim = _sim([{"kind": "window_fail", "command": command}])
    if not _poke(sim, command, WindowReadError):
        with pytest.raises(WindowReadError):
            sim.camera.read_window(A_WINDOW, Clips.open())
    sim.camera.read_window(A_WINDOW, Clips.open())  # its one read is used: it is over
    (entry,) = sim.faults_injected
    assert entry["persistence"] == TRANSIENT and entry["reads_failed"] == 1
    assert entry["end"] is not None and entry["end"] >= entry["start"]


def _pot_noise(command: str) -> None:
    sim = _sim([{"kind": "pot_noise", "command": command, "duration": "2 s"}])
    if not _poke(sim, command, PotNoise):  # every poke takes less than the 2 s
        with pytest.raises(PotNoise):
            sim.camera.read_pots()
    (entry,) = sim.faults_injected
    assert entry["end"] == pytest.approx(entry["start"] + 2.0)
    sim.step(entry["end"] - sim.clock.now + 0.01)
    sim.camera.read_pots()  # the burst is over


def _touch_stuck(command: str) -> None:
    sim = _sim([{"kind": "touch_stuck", "command": command, "finger": 2}])
    _poke(sim, command)
    sim.hand.open_to(sim.hand.max_opening)  # nothing touches either cushion
    assert sim.hand.touch_sensors() == (False, True)


def _touch_dead(command: str) -> None:
    sim = _sim([{"kind": "touch_dead", "command": command, "finger": 1}])
    _poke(sim, command)
    sim.hand.grip(5.0)  # both cushions press B's faces
    assert sim.truth.held_cube() == "B"
    assert sim.hand.touch_sensors() == (False, True)
    assert sim.faults_injected[0]["persistence"] == LASTING
    assert sim.faults_injected[0]["end"] is None


def _lighting(command: str) -> None:
    # the "before" read is a read_window call too: then the 2nd call fires it
    first = 2 if command == "camera.read_window" else 1
    sim = _sim([{"kind": "lighting", "command": command, "factor": 0.5, "occurrence": first}])
    before = _window_max(sim)
    _poke(sim, command)
    assert _window_max(sim) <= 0.6 * before


def _pot_drift(command: str) -> None:
    first = 2 if command == "camera.read_pots" else 1
    sim = _sim([{"kind": "pot_drift", "command": command, "pan": "5 mrad", "occurrence": first}])
    original = sim.truth.camera_params()
    sim.camera.read_pots()
    _poke(sim, command)
    pan, tilt, _foc = sim.truth.camera_head()
    # the same head reads differently (a servo_to poke moves the head to the old reading)
    expected = cm.angles_to_pots(original, pan, tilt)[0]
    assert sim.camera.read_pots().pan - expected == pytest.approx(
        -5e-3 / original.pan_pot_scale, abs=2.0)


# ------------------------------------------------------------- the arm's kinds


def _arm_stop(command: str) -> None:
    sim = _sim([{"kind": "arm_stop", "command": command, "at_fraction": 0.5}], around_b=False)
    start = sim.arm.hand_pose()
    goal = {"arm.move_to": lambda: sim.arm.move_to(HandPose(-6 * INCH, 8 * INCH, 4 * INCH, 0.0)),
            "arm.move_incremental": lambda: sim.arm.move_incremental(0.0, 0.0, -2 * INCH),
            "arm.move_down_until_force": lambda: sim.arm.move_down_until_force(5.0, 2 * INCH),
            "arm.lift": lambda: sim.arm.lift(2 * INCH)}[command]
    with pytest.raises(ArmStopped):
        goal()
    moved = start.z - sim.arm.hand_pose().z if command != "arm.lift" else \
        sim.arm.hand_pose().z - start.z
    if command == "arm.move_to":
        assert 0.5 * INCH < start.x - sim.arm.hand_pose().x < 5.5 * INCH  # stopped on the way
    else:
        assert 0.3 * INCH < abs(moved) < 1.7 * INCH  # about half of the 2 in
    (entry,) = sim.faults_injected
    assert entry["persistence"] == TRANSIENT and entry["end"] == entry["start"]


def _grip_slip(command: str) -> None:
    sim = _sim([{"kind": "grip_slip", "command": command}])
    assert sim.hand.grip(5.0).force_reached
    if command == "arm.move_down_until_force":
        sim.arm.lift(1 * INCH)  # set down from higher up: the slip comes before the table
    call = {"arm.move_to": lambda: sim.arm.move_to(_up(sim, 1 * INCH)),
            "arm.move_incremental": lambda: sim.arm.move_incremental(0.0, 0.0, 1 * INCH),
            "arm.move_down_until_force": lambda: sim.arm.move_down_until_force(5.0, 1 * INCH),
            "arm.lift": lambda: sim.arm.lift(1 * INCH)}[command]
    with pytest.raises(GripSlipped):
        call()
    assert sim.truth.held_cube() is None
    (entry,) = sim.faults_injected
    assert entry["cube"] == "B" and entry["persistence"] == LASTING


def _cube_bump(command: str) -> None:
    from test_sim_faults import _stack_a_on_b

    sim, b0 = _stack_a_on_b({"faults": [{"kind": "cube_bump", "command": command}]})
    (entry,) = sim.faults_injected
    assert entry["cube"] == "B" and entry["moved"] > 0.5e-3
    assert entry["persistence"] == LASTING


EFFECTS: dict[str, Callable[[str], None]] = {
    "window_fail": _window_fail, "pot_noise": _pot_noise, "touch_stuck": _touch_stuck,
    "touch_dead": _touch_dead, "lighting": _lighting, "pot_drift": _pot_drift,
    "arm_stop": _arm_stop, "grip_slip": _grip_slip, "cube_bump": _cube_bump,
}
"""Each kind's documented effect, observed after it fires on a given command."""

ACCEPTED = [(k, c) for k, model in KINDS.items() for c in model.fires_on]
REFUSED = [(k, c) for k, model in KINDS.items() for c in COMMANDS if c not in model.fires_on]


@pytest.mark.parametrize(("kind", "command"), ACCEPTED, ids=[f"{k}-{c}" for k, c in ACCEPTED])
def test_every_fault_fires_with_its_effect_on_every_command_it_accepts(kind, command):
    EFFECTS[kind](command)


@pytest.mark.parametrize(("kind", "command"), REFUSED, ids=[f"{k}-{c}" for k, c in REFUSED])
def test_a_fault_file_naming_a_command_the_kind_cannot_fire_on_is_refused(kind, command):
    with pytest.raises(FaultFileError) as info:
        load_faults({"faults": [{"kind": kind, "command": command, "factor": 0.5}
                                if kind == "lighting" else {"kind": kind, "command": command}]})
    assert f"{kind} cannot fire on {command}" in info.value.message


def test_the_refusal_is_located_at_the_command(tmp_path: Path):
    path = tmp_path / "faults.yaml"
    path.write_text("faults:\n  - kind: grip_slip\n    command: [lift, read_window]\n",
                    encoding="utf-8")
    with pytest.raises(FaultFileError) as info:
        load_faults(path)
    assert info.value.line == 3
    assert "grip_slip cannot fire on camera.read_window: a held cube slips while the arm " \
           "moves it" in info.value.message


# ------------------------------------------------- a fault that cannot act waits


def test_an_arm_stop_a_force_ends_the_descent_before_waits_for_the_next_descent():
    sim = _sim([{"kind": "arm_stop", "command": "move_down_until_force", "at_fraction": 0.9}])
    sim.arm.lift(1 * INCH)
    res = sim.arm.move_down_until_force(5.0, 2 * INCH)  # the fingers meet the table first
    assert res.stopped_by_force and sim.faults_injected == []
    sim.arm.lift(4 * INCH)
    with pytest.raises(ArmStopped):  # in the air: it stops at 90 % of the travel
        sim.arm.move_down_until_force(5.0, 1 * INCH)
    assert [f["command"] for f in sim.faults_injected] == ["arm.move_down_until_force"]


def test_a_bump_set_down_on_the_table_is_not_used_up():
    sim = _sim([{"kind": "cube_bump"}])
    assert sim.hand.grip(5.0).force_reached
    sim.arm.lift(0.5 * INCH)
    sim.arm.move_down_until_force(5.0, 1 * INCH)  # B back on the table: nothing to push
    assert sim.faults_injected == []
    sim.hand.open_to(2.4 * INCH)
    sim.arm.lift(0.5 * INCH)
    sim.arm.move_down_until_force(5.0, 1 * INCH)  # nothing held: it waits still
    assert sim.faults_injected == []


# ------------------------------------------------------------- start and end


def _events(sim: Simulator) -> list[tuple[str, str]]:
    events: list[tuple[str, str]] = []
    sim.on_fault(lambda event, entry: events.append((event, entry["kind"])))
    return events


def test_a_transient_ends_on_time_and_says_so():
    sim = _sim([{"kind": "lighting", "factor": 0.5, "duration": "1 s",
                 "command": "read_window", "occurrence": 2},
                {"kind": "touch_stuck", "finger": 2}])
    events = _events(sim)
    bright = _window_max(sim)
    assert _window_max(sim) <= 0.6 * bright
    light = next(f for f in sim.faults_injected if f["kind"] == "lighting")
    assert (light["persistence"], light["end"]) == (TRANSIENT, pytest.approx(light["start"] + 1))
    sim.step(1.0)
    assert events == [("start", "touch_stuck"), ("start", "lighting"), ("end", "lighting")]
    assert _window_max(sim) == bright  # the light is back as it was
    stuck = next(f for f in sim.faults_injected if f["kind"] == "touch_stuck")
    assert stuck["persistence"] == LASTING and stuck["end"] is None


def test_a_window_fail_ends_with_its_last_failing_read():
    sim = _sim([{"kind": "window_fail", "reads": 2}])
    events = _events(sim)
    for _ in range(2):
        with pytest.raises(WindowReadError):
            sim.camera.read_window(A_WINDOW, Clips.open())
        assert events[-1][0] == ("start" if _ == 0 else "end")
    (entry,) = sim.faults_injected
    assert entry["reads_failed"] == 2 and entry["end"] == pytest.approx(sim.clock.now, abs=1e-6)


def test_the_lighting_fault_multiplies_the_scenes_light():
    objects = [cube("A", "1.25 in", "-2.5 in", "0.5 in")]
    dim = Simulator.from_scene(scene(exact_arm=True, objects=objects, lighting=0.6), seed=0,
                               faults={"faults": [{"kind": "lighting", "factor": 1.5}]})
    dim.camera.read_pots()
    assert dim.faults_injected[0]["level"] == pytest.approx(0.9)


# ---------------------------------------------------------- records in the trace


MOVES = """\
plan: MOVES
steps:
  - {id: there, skill: MOVETO, args: {x: "-1 in", y: "13 in", z: "7 in"}}
  - {id: back, skill: MOVETO, args: {x: "0 in", y: "14 in", z: "7 in"}}
"""


def _traced_run(tmp_path: Path) -> list[str]:
    from planexec.cli import make_rig
    from planexec.exec.trace import MemorySink
    from planexec.plan import load_plan
    from planexec.trial import run_judged

    path = tmp_path / "moves.yaml"
    path.write_text(MOVES, encoding="utf-8")
    faults = {"faults": [{"kind": "touch_stuck", "finger": 2, "duration": "0.3 s"},
                         {"kind": "arm_stop", "command": "move_to", "at_fraction": 0.4}]}
    rig = make_rig("sim", scene=scene(exact_arm=True), faults=faults, seed=0)  # type: ignore[arg-type]
    sink = MemorySink()
    run = run_judged(load_plan(path), rig, seed=0, sinks=[sink])
    assert str(run.report.status) == "succeeded"  # the arm stop was retried
    return sink.lines


def test_the_harness_traces_each_fault_taking_effect_and_each_transient_ending(tmp_path):
    import json

    lines = _traced_run(tmp_path)
    faults = [json.loads(line) for line in lines if '"kind":"fault"' in line]
    assert [(r["event"], r["fault"]) for r in faults] == [
        ("start", "touch_stuck"), ("start", "arm_stop"), ("end", "touch_stuck"),
        ("end", "arm_stop")]
    stuck, stop = faults[0], faults[1]
    assert stuck["command"] == "arm.move_to" and stuck["call"] == 1
    assert stuck["end"] == pytest.approx(stuck["start"] + 0.3)
    assert stuck["persistence"] == TRANSIENT and stuck["disables"] == ["touch"]
    assert stuck["details"] == {"finger": 2, "duration": 0.3}
    assert stop["start"] == stop["end"] and stop["t"] == pytest.approx(stop["start"], abs=1e-6)
    assert faults[2]["t"] >= stuck["end"]  # announced once its time has come
    assert lines == _traced_run(tmp_path)  # simulated time only: the same trace again
