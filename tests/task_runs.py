"""Judged runs of the bundled task plans on simulator scenes (PLACE, STACK, INSERT tests).

The plan runs on the robot's side of the wall; the evaluator and these helpers read
the simulator's truth to score it, as a test may.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from planexec.exec.hardware import Rig, world_from_believed
from planexec.hw.sim import Simulator
from planexec.plan import load_plan
from planexec.skills.base import Hardware
from planexec.trial import JudgedRun, run_judged
from planexec.units import INCH

PLANS = Path(__file__).resolve().parents[1] / "planexec" / "data" / "plans"


def rig_for(scene: Any, seed: int = 0, faults: Any = None) -> Rig:
    """A fresh simulator on ``scene`` (path or dict) and the robot's starting knowledge."""
    sim = Simulator.from_scene(scene, seed=seed, faults=faults)
    hw = Hardware(arm=sim.arm, hand=sim.hand, camera=sim.camera, clock=sim.clock,
                  hold=sim.step)
    return Rig(hw, world_from_believed(sim.believed.objects), sim.believed, sim)


def judged(plan: str, scene: Any, seed: int = 0, faults: Any = None,
           **params: str) -> tuple[JudgedRun, Rig]:
    """Run the bundled ``plan`` (e.g. "stack") with ``-p`` style parameters, judged."""
    rig = rig_for(scene, seed, faults)
    loaded = load_plan(PLANS / f"{plan}.yaml", params)
    return run_judged(loaded, rig, seed=seed), rig


def camera_frame_point(sim: Any, x: float, y: float) -> tuple[float, float]:
    """The true table point the robot's camera model calls (x, y): the believed camera
    at the head its pots give images (x, y, 0) where the true camera images this point
    (4.1.2: the c.t.c. are the reference). Truth: for scoring only."""
    from planexec.perception import camera as cm

    believed = sim.believed.camera
    true = sim.truth.camera_params()
    pan, tilt, foc = sim.truth.camera_head()
    pots = sim.camera.read_pots(40)
    bpan, btilt = cm.pots_to_angles(believed, pots.pan, pots.tilt)
    bfoc = cm.focus_pot_to_foc(believed, pots.focus)
    xi, yi = cm.project(believed, (x, y, 0.0), bpan, btilt, bfoc)
    p = cm.image_to_table(true, xi, yi, pan, tilt, foc, height=0.0)
    return float(p[0]), float(p[1])


def centre_in(sim: Any, name: str) -> np.ndarray:
    """A cube's true centre, inches."""
    return np.asarray(sim.truth.cube_poses()[name].centre) / INCH


def inches(v: Any) -> str:
    return ", ".join(f"{c / INCH:+.3f}" for c in v)


def yaw_deg(sim: Any, name: str) -> float:
    return math.degrees(sim.truth.cube_poses()[name].yaw)
