"""The DART simulation of the 1972 Stanford hand-eye hardware (thesis chapter 2, appendix A).

``Simulator.from_scene(path_or_dict, seed=..., faults=...)`` builds a fresh world
and hands out the hardware protocol objects (``arm``, ``hand``, ``camera``), the
robot's starting knowledge (``believed``) and, for hw/ and the evaluator only,
the ``truth``. dartpy is imported on first use, never by importing this package.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from planexec.hw.sim.simulator import Simulator

__all__ = ["Simulator", "load_scene"]


def __getattr__(name: str) -> Any:
    # lazy: importing planexec.hw.sim does no work (house rule)
    if name == "Simulator":
        from planexec.hw.sim.simulator import Simulator

        return Simulator
    if name == "load_scene":
        from planexec.hw.sim.scene import load_scene

        return load_scene
    raise AttributeError(f"module 'planexec.hw.sim' has no attribute {name!r}")
