"""Running the bundled plans on the DART simulator for tests (truth read here only)."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from planexec.exec import Executor
from planexec.exec.trace import MemorySink, Trace
from planexec.hw.sim import Simulator
from planexec.plan import load_plan
from planexec.session import rig_from_simulator
from planexec.world import WorldModel

PLANS = Path(__file__).resolve().parents[1] / "planexec" / "data" / "plans"


@dataclass
class Run:
    """One finished run: its report, simulator (truth), executor and trace records."""

    report: Any
    sim: Simulator
    executor: Executor
    records: list[dict[str, Any]]
    start_poses: dict[str, tuple[float, float, float]]

    @property
    def world(self) -> WorldModel:
        return self.executor.world

    def kinds(self, kind: str) -> list[dict[str, Any]]:
        return [r for r in self.records if r["kind"] == kind]

    def hardware(self, command: str) -> list[dict[str, Any]]:
        return [r for r in self.kinds("hardware") if r["command"] == command]

    def ops(self, op: str) -> list[tuple[int, dict[str, Any]]]:
        """(seq, journal entry) of every world-model operation called ``op``."""
        return [(r["seq"], e) for r in self.kinds("world") for e in r["ops"] if e["op"] == op]

    def true_grasp_error(self, cube: str) -> float:
        """Horizontal distance (m) of the true hand reference point from the true centre
        of ``cube``: how far off-centre the hand holds it."""
        hand = self.sim.truth.hand_pose()
        c = self.sim.truth.cube_poses()[cube].centre
        return math.hypot(hand.x - c[0], hand.y - c[1])

    def cube_moved(self, cube: str) -> float:
        """Horizontal distance (m) the cube truly moved since the run started."""
        c = self.sim.truth.cube_poses()[cube].centre
        x0, y0, _ = self.start_poses[cube]
        return math.hypot(c[0] - x0, c[1] - y0)

    def loops(self, loop_path: str) -> int:
        """Iterations of the feedback loop whose steps live under ``loop_path``."""
        return len([r for r in self.kinds("step_start")
                    if r["step"] == f"{loop_path}/measure"])


def run_plan_on_sim(plan: str | Path, scene: Any, *, seed: int = 0, faults: Any = None,
                    params: dict[str, Any] | None = None, hand: Any = None,
                    camera: Any = None, world: WorldModel | None = None) -> Run:
    """Run a plan file (a bundled plan's name or a path) on a fresh simulator;
    ``hand(sim_hand)`` and ``camera(sim)`` may wrap the hardware (fault doubles)."""
    path = Path(plan)
    if not path.suffix:
        path = PLANS / f"{plan}.yaml"
    sim = Simulator.from_scene(scene, seed=seed, faults=faults)
    rig = rig_from_simulator(sim, world)
    hw = replace(rig.hardware, hand=hand(sim.hand) if hand else sim.hand,
                 camera=camera(sim) if camera else sim.camera)
    sink = MemorySink()
    start = {n: p.centre for n, p in sim.truth.cube_poses().items()}
    ex = Executor(hardware=hw, world=rig.world, seed=seed, trace=Trace([sink]),
                  believed=rig.believed)
    report = ex.run(load_plan(path, overrides=params or {}))
    return Run(report, sim, ex, sink.records, start)
