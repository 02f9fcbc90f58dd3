"""What a run gets from outside the plan: hardware, believed models, a world model.

The robot side never imports the simulator (the wall); the CLI builds the
hardware and hands it over as a :class:`Rig`. ``world_from_believed`` turns the
robot's starting knowledge (its scene analysis: c.t.c. of each cube and what
supports it) into the world model WM5-WM11 (thesis 5.1.6).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

from planexec.skills.base import Hardware
from planexec.skills.run_state import RunState
from planexec.world import TABLE, ObjectState, Pose, WorldModel


@dataclass
class Rig:
    """Hardware, the believed models and the starting world model of one run."""

    hardware: Hardware
    world: WorldModel
    believed: Any = None
    """Robot-side models (believed camera parameters, hand geometry); never truth."""
    simulator: Any = None
    """The simulator, kept for the evaluator only; the executor never sees it."""
    run_state: RunState = field(default_factory=RunState)
    """The run's typed state, starting with what ``--world-state`` brought (the height
    shift); the run's skills add to it (planexec.skills.run_state)."""


def world_from_believed(estimates: Iterable[Any]) -> WorldModel:
    """A world model from estimates with ``name, size, x, y, z, yaw, support``.

    Each cube's c.t.c. (WM6) is fresh (WM7), WM8 starts as its copy (not known
    from a grasp), WM9/WM10 follow the supports, and every cube rests stably.
    """
    objs: dict[str, ObjectState] = {}
    ests = list(estimates)
    for e in ests:
        pose = Pose(x=e.x, y=e.y, z=e.z, yaw=e.yaw)
        objs[e.name] = ObjectState(name=e.name, size=e.size, ctc=pose, ctc_status="fresh",
                                   htc=pose, htc_known=False, support=e.support or TABLE,
                                   stable=True)
    for e in ests:
        if e.support not in (None, TABLE) and e.support in objs:
            objs[e.support] = objs[e.support].model_copy(update={"supports": e.name})
    return WorldModel.from_objects(objs.values())
