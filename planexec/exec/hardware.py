"""Finding the hardware a run uses: the DART simulator, or test doubles.

The executor never imports the simulator; the CLI asks this module for a
``Hardware`` (the hw protocols) and a starting world model. When a part is not
built yet the error names exactly what is missing (exit code 2).
"""

from __future__ import annotations

import importlib
import inspect
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from planexec.errors import MissingComponentError
from planexec.skills.base import Hardware
from planexec.world import WorldModel

SIM_MODULE = "planexec.hw.sim"
HARDWARE_KINDS = ("sim", "none")


@dataclass
class Rig:
    """What a run needs from outside the plan: hardware, the believed world, extras."""

    hardware: Hardware
    world: WorldModel
    simulator: Any = None
    """The simulator object (for the evaluator only; the robot side never sees it)."""


def _simulator_class() -> Any:
    try:
        module = importlib.import_module(SIM_MODULE)
    except ImportError as exc:
        raise MissingComponentError(
            f"the DART simulation ({SIM_MODULE}) cannot be imported ({exc}); run with "
            "--hardware none to use test doubles") from None
    cls = getattr(module, "Simulator", None)
    if cls is None or not hasattr(cls, "from_scene"):
        raise MissingComponentError(
            f"the DART simulation is not built yet: {SIM_MODULE}.Simulator.from_scene is "
            "missing; run with --hardware none to use test doubles")
    return cls


def make_rig(kind: str, *, scene: str | Path | None = None, faults: str | Path | None = None,
             seed: int = 0, world_state: str | Path | None = None) -> Rig:
    """The hardware and starting world model for ``planexec run``.

    ``world_state``, when it names an existing file, replaces the world model the
    scene would give (what an earlier run learned, 5.1.5).
    """
    if kind not in HARDWARE_KINDS:
        raise MissingComponentError(f"unknown hardware {kind!r}; use one of "
                                    f"{', '.join(HARDWARE_KINDS)}")
    saved = WorldModel.load(world_state) if world_state and Path(world_state).exists() else None
    if kind == "none":
        if scene is not None or faults is not None:
            raise MissingComponentError("--scene and --faults need the simulator "
                                        "(--hardware sim)")
        from planexec.skills.testing import fake_hardware

        return Rig(fake_hardware(), saved or WorldModel.empty())
    cls = _simulator_class()
    kwargs: dict[str, Any] = {"seed": seed}
    if faults is not None:
        if "faults" not in inspect.signature(cls.from_scene).parameters:
            raise MissingComponentError("this simulator does not take a faults file yet")
        kwargs["faults"] = faults
    sim = cls.from_scene(scene, **kwargs)
    hw = Hardware(arm=getattr(sim, "arm", None), hand=getattr(sim, "hand", None),
                  camera=getattr(sim, "camera", None), clock=getattr(sim, "clock", None))
    world = saved
    if world is None:
        believed = getattr(sim, "world_model", None)
        world = believed() if callable(believed) else WorldModel.empty()
    return Rig(hw, world, sim)
