"""One place that turns a scene into a rig and runs one judged trial.

``planexec run``, campaigns, benchmarks and tests all build the simulated hardware,
the robot's believed models and its starting world model the same way
(:func:`build_rig`, :func:`rig_from_simulator`), and run a plan on it judged by the
evaluator the same way (:func:`run_trial`); so a trial a campaign ran is the trial
``planexec run`` repeats.

This module sits outside the wall: it holds the simulator for the evaluator, and
hands the plan only the hardware protocols and the believed models.
"""

from __future__ import annotations

import importlib
import logging
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from planexec.bundled import (
    BELIEVED,
    DEFAULT_SCENE,
    find_fault_file,
    find_plan_file,
    find_scene_file,
)
from planexec.errors import MissingComponentError

log = logging.getLogger(__name__)

SIM_MODULE = "planexec.hw.sim"

SceneRef = str | Path | Mapping[str, Any]
"""A scene: a file path, a bundled scene's name (``stacked``) or a parsed dict."""


def simulator_class() -> Any:
    """The simulator class, imported (dartpy with it) only when a run needs it; a
    MissingComponentError when DART cannot be imported."""
    try:
        module = importlib.import_module(SIM_MODULE)
    except ImportError as exc:
        raise MissingComponentError(
            f"the DART simulation ({SIM_MODULE}) cannot be imported ({exc}); run with "
            "--hardware none to use test doubles") from None
    return module.Simulator


def rig_from_simulator(sim: Any, world: Any = None, *, believed: Any = None) -> Any:
    """The rig a plan runs on in ``sim``: the hardware protocols (nothing else of the
    simulator), the believed models and the world model built from the robot's own
    scene analysis (thesis 5.1.6) unless ``world`` is given."""
    from planexec.exec.hardware import Rig, world_from_believed
    from planexec.skills.base import Hardware

    believed = sim.believed if believed is None else believed
    hw = Hardware(arm=sim.arm, hand=sim.hand, camera=sim.camera, clock=sim.clock,
                  hold=sim.step)
    if world is None:
        world = world_from_believed(believed.objects)
    return Rig(hw, world, believed, sim)


def believed_estimates(scene: SceneRef | None = None, seed: int = 0) -> list[dict[str, Any]]:
    """The robot's scene analysis of ``scene`` (default: the bundled default scene): each
    object's believed estimate (5.1.6), worked out by the simulator (whose truth stays
    here), in SI units rounded to micrometres and micro-radians."""
    try:
        cls = simulator_class()
    except MissingComponentError as exc:
        raise MissingComponentError(f"{exc.message} (test doubles need it for this scene's "
                                    "believed objects, or give --world FILE)") from None
    ref = find_scene_file(scene) if isinstance(scene, str | Path) else scene
    believed = cls.from_scene(ref if ref is not None else DEFAULT_SCENE, seed=seed).believed
    return [{"name": o.name, "size": round(o.size, 6), "x": round(o.x, 6),
             "y": round(o.y, 6), "z": round(o.z, 6), "yaw": round(o.yaw, 6),
             "support": o.support} for o in believed.objects]


def believed_file_text(scene: str) -> str:
    """The text of ``planexec/data/believed/SCENE.yaml`` for the bundled scene ``scene``
    (what :func:`write_believed_files` writes and a test checks is current)."""
    import yaml

    head = (f"# The robot's scene analysis of the bundled scene {scene}.yaml (seed 0): its\n"
            "# believed objects, SI units. --hardware none starts the test doubles' world\n"
            "# model from these without the simulator. Generated: python -c 'from\n"
            "# planexec.session import write_believed_files; write_believed_files()'\n")
    body = {"scene": f"{scene}.yaml", "seed": 0, "objects": believed_estimates(scene, 0)}
    return head + yaml.safe_dump(body, sort_keys=False, default_flow_style=None)


def write_believed_files() -> list[Path]:
    """Write the believed objects of every bundled scene (planexec/data/believed)."""
    from planexec.fileio import write_atomic

    out = []
    for scene in sorted(DEFAULT_SCENE.parent.glob("*.yaml")):
        path = BELIEVED / scene.name
        write_atomic(path, believed_file_text(scene.stem))
        out.append(path)
    return out


def believed_world(scene: SceneRef | None = None) -> Any:
    """The world model test doubles start with on ``scene``: the robot's believed
    estimates of its objects, from the shipped file of a bundled scene (no simulator
    needed), else worked out by the simulator."""
    from types import SimpleNamespace

    from planexec.exec.hardware import world_from_believed
    from planexec.yamlio import load_yaml

    ref = find_scene_file(scene) if isinstance(scene, str | Path) else scene
    path = Path(ref) if isinstance(ref, str) else DEFAULT_SCENE if ref is None else None
    shipped = BELIEVED / path.name if path is not None else None
    if path is not None and path.resolve().parent == DEFAULT_SCENE.parent and \
            shipped is not None and shipped.is_file():
        data, _ = load_yaml(shipped)
        estimates = data["objects"]
    else:
        estimates = believed_estimates(ref, 0)
    return world_from_believed(SimpleNamespace(**e) for e in estimates)


def build_rig(scene: SceneRef | None = None, *, faults: str | Path | Mapping[str, Any] | None
              = None, seed: int = 0, world_state: str | Path | None = None,
              hardware: str = "sim", world: Any = None) -> Any:
    """A fresh rig on ``scene`` (default: the bundled default scene) with ``faults``.

    ``hardware="none"`` gives the test doubles (no faults) on a world model: ``world``
    (a WorldModel) if given, else the one ``world_state`` saved, else the scene's
    believed estimates (:func:`believed_world`). ``world_state``,
    when it names an existing file, brings what an earlier run learned (5.1.5): the
    square corrections and h.t.c. of objects still in place, and a calibrated camera
    model saved beside it (planexec.memory); the rig's ``memory`` keeps it.
    """
    mem = None
    if world_state is not None:  # memory (and the camera model's numpy) only when asked
        from planexec import memory

        mem = memory.load(str(world_state))
    if hardware == "none":
        if faults is not None:
            raise MissingComponentError("--faults needs the simulator (--hardware sim)")
        from planexec.exec.hardware import Rig
        from planexec.skills.run_state import RunState
        from planexec.skills.testing import fake_hardware

        if world is None:
            world = mem.world if mem is not None else believed_world(scene)
        return Rig(fake_hardware(), world,
                   run_state=mem.run_state() if mem is not None else RunState())
    if isinstance(scene, str | Path):
        scene = find_scene_file(scene)
    if isinstance(faults, str | Path):
        faults = find_fault_file(faults)
    sim = simulator_class().from_scene(scene if scene is not None else DEFAULT_SCENE,
                                       seed=seed, faults=faults)
    believed = sim.believed
    if mem is not None and mem.camera is not None:  # a calibrated model from before
        believed = memory.with_camera(believed, mem.camera, sim.camera.read_pots())
    rig = rig_from_simulator(sim, believed=believed)
    if mem is not None:  # 5.1.5: keep the corrections and h.t.c. an earlier run learned
        with rig.world.transaction("run", "start"):
            taken = memory.adopt(rig.world, mem.world)
        log.info("adopted from %s: square corrections and the h.t.c. of %s", world_state,
                 ", ".join(taken) or "no object")
        rig.run_state = mem.run_state()
    return rig


@dataclass
class TrialRun:
    """One judged trial: the report dict, and what produced it."""

    data: dict[str, Any]
    """The run's report (what ``planexec run --report`` writes)."""
    judged: Any
    """planexec.trial.JudgedRun: the executor's report, the verdict, the run state."""
    rig: Any
    """The rig it ran on (its ``simulator`` holds the truth the evaluator read)."""
    plan: Any
    """The loaded plan (with its parameter values)."""
    params: dict[str, str] = field(default_factory=dict)
    """The ``-p`` values the plan ran with (given ones and those a family drew)."""


@dataclass(frozen=True)
class Attachments:
    """What a caller adds to a trial once its rig exists (``run_trial(attach=...)``)."""

    sinks: Sequence[Any] = ()
    """More trace sinks (a frame recorder, the live view)."""
    watchers: Sequence[Any] = ()
    """Harness observers adding records (planexec.view.observe.RunObserver)."""


def run_trial(plan: str | Path | Any, *, scene: SceneRef | None = None,
              family: str | Path | Any = None, scene_seed: int | None = None,
              faults: str | Path | Mapping[str, Any] | None = None, seed: int = 0,
              params: Mapping[str, Any] | None = None, policy: Any = None,
              world_state: str | Path | None = None, hardware: str = "sim",
              library_dirs: Sequence[str | Path] = (), sinks: Sequence[Any] = (),
              progress: Any = None, attach: Callable[[Any], Attachments] | None = None,
              scene_label: str | None = None, limits: Any = None, world: Any = None
              ) -> TrialRun:
    """Run ``plan`` once on a fresh rig, judged by the evaluator; return the report.

    ``plan`` is a file, a bundled plan's name or a loaded plan (then ``params`` and
    ``library_dirs`` are not used). The scene is ``scene`` (a file, a bundled name or a
    dict) or drawn from ``family`` (a family name, file or
    :class:`~planexec.families.Family`) with ``scene_seed`` (default ``seed``);
    a family also draws the plan parameters it defines for this plan, which ``params``
    override. ``attach(rig)`` returns more trace sinks and harness observers once the rig
    exists (a frame recorder needs the simulator). ``scene_label`` names the scene in the
    report (default: the file); ``limits`` is the run's budget over the plan's own.
    ``world`` is the test doubles' starting world model (``--world FILE``). Everything
    else is as for ``planexec run``.
    """
    from planexec.plan import load_plan
    from planexec.plan.params import param_text
    from planexec.trial import run_judged

    given = {k: param_text(v) for k, v in (params or {}).items()}
    if family is not None:
        from planexec.families import load_family

        fam = load_family(family) if isinstance(family, str | Path) else family
        draw = fam.draw(seed if scene_seed is None else scene_seed)
        scene = draw.scene
        if not isinstance(plan, str | Path):
            raise TypeError("a family draws plan parameters: give the plan as a file or name")
        path = find_plan_file(plan)
        drawn = draw.params_for(load_plan(path, library_dirs, require_params=False))
        given = {**drawn, **given}
    if isinstance(plan, str | Path):
        loaded = load_plan(find_plan_file(plan), library_dirs, overrides=given)
    else:
        loaded = plan
    rig = build_rig(scene, faults=faults, seed=seed, world_state=world_state,
                    hardware=hardware, world=world)
    more = attach(rig) if attach is not None else Attachments()
    if scene_label is None and rig.simulator is not None:
        scene_label = (str(find_scene_file(scene)) if isinstance(scene, str | Path)
                       else "<scene dict>" if scene is not None else str(DEFAULT_SCENE))
    judged = run_judged(loaded, rig, seed=seed, policy=policy, sinks=[*sinks, *more.sinks],
                        progress=progress, scene=scene_label, limits=limits,
                        watchers=more.watchers)
    return TrialRun(judged.data, judged, rig, loaded, given)


__all__ = ["Attachments", "TrialRun", "believed_estimates", "believed_world", "build_rig",
           "rig_from_simulator", "run_trial", "simulator_class", "write_believed_files"]
