"""Hand-eye coordination memory across runs (thesis 5.1.5), for ``--world-state FILE``.

What a run learned and the next one uses, assuming "no major change of the arm and
camera hardware" in between (5.1.5):

- WM2/WM3, the image corrections of each 4-inch table square, found by FIND_HAND or
  calibration updating: the next FIND_HAND there starts from a corrected prediction;
- WM8, the h.t.c. of each object grasped and released: the next grasp (or stack on
  it) positions the arm by them rather than by the c.t.c., if the object is still
  where it was;
- the camera model calibration updating left (chapter 4), in ``FILE.camera.json``
  beside the world model, and the robot's initial c.t.c. restated with it.

The CLI uses it at the start and end of ``planexec run`` (the robot side never
reads files); tests/test_memory.py and bench/memory.py show the second run needing
fewer feedback loops than the first.
"""

from __future__ import annotations

import dataclasses
import logging
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from planexec.errors import WorldStateError
from planexec.hw.protocols import PotReading
from planexec.perception.camera import CameraParams
from planexec.skills.restate import restate_point
from planexec.units import INCH
from planexec.world import WorldModel, WorldState

log = logging.getLogger(__name__)

SAME_PLACE = 0.5 * INCH
"""An object whose c.t.c. now and then agree within this is where it was (the same
camera sees it, so the coordination error cancels)."""
COORDINATION = 0.6 * INCH
"""The largest coordination error (6.4): how far a saved h.t.c. may lie from the
c.t.c. of the same place, when no fresh c.t.c. was saved to compare with."""


@dataclass(frozen=True)
class Memory:
    """What an earlier run saved."""

    world: WorldModel
    camera: CameraParams | None = None
    """The calibrated camera model, when calibration updating ran."""


def camera_path(world_state: str | Path) -> Path:
    """Where ``--world-state FILE`` keeps the camera model: FILE.camera.json."""
    p = Path(world_state)
    return p.with_name(p.name + ".camera.json")


def save_camera(path: str | Path, params: CameraParams) -> None:
    """Write a camera model as JSON (a temp file, then rename: never half written)."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_name(f".{target.name}.tmp")
    tmp.write_text(params.model_dump_json(indent=1) + "\n", encoding="utf-8")
    tmp.replace(target)


def load_camera(path: str | Path) -> CameraParams | None:
    """The camera model saved at ``path``; None if there is none; a bad file is a
    :class:`WorldStateError` naming it."""
    p = Path(path)
    if not p.exists():
        return None
    try:
        return CameraParams.model_validate_json(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValidationError) as exc:
        raise WorldStateError(f"not a camera model: {str(exc).splitlines()[0]}",
                              file=str(p)) from None


def load(world_state: str | Path | None) -> Memory | None:
    """What the run that wrote ``world_state`` learned; None when there is no such file."""
    if world_state is None or not Path(world_state).exists():
        return None
    return Memory(WorldModel.load(world_state), load_camera(camera_path(world_state)))


def save(world_state: str | Path, world: WorldModel, camera: CameraParams | None) -> None:
    """Save the world model, and the camera model beside it when there is one."""
    world.save(world_state)
    if camera is not None:
        save_camera(camera_path(world_state), camera)


def _still_there(saved: Any, now: Any, same_place: float, coordination: float) -> bool:
    """Whether an object's saved h.t.c. still applies to it now (5.1.5 a)."""
    if now is None or saved.htc is None or not saved.htc_known:
        return False
    if saved.ctc is not None and saved.ctc_status == "fresh" and now.ctc is not None:
        return math.hypot(now.ctc.x - saved.ctc.x, now.ctc.y - saved.ctc.y) <= same_place
    here = now.best_pose() or now.htc
    return here is not None and math.hypot(here.x - saved.htc.x,
                                           here.y - saved.htc.y) <= same_place + coordination


def adopt(world: WorldModel, saved: WorldModel, *, same_place: float = SAME_PLACE,
          coordination: float = COORDINATION) -> list[str]:
    """Take the square corrections and the h.t.c. of the objects still in place from
    ``saved`` (call inside a transaction). "Still in place" compares the c.t.c. saved
    with the c.t.c. now, both from the camera, so a coordination error as large as
    6.4's 0.6 in does not hide a known object; without a fresh saved c.t.c. the saved
    h.t.c. must lie within ``same_place + coordination``. Returns the objects taken."""
    keep = {name: obj for name, obj in saved.state.objects.items()
            if _still_there(obj, world.state.objects.get(name), same_place, coordination)}
    chosen = WorldModel(WorldState(held=None, squares=saved.state.squares, objects=keep))
    return world.adopt_learned(chosen, tolerance=math.inf)


def restate_estimates(estimates: Any, old: CameraParams, new: CameraParams,
                      pots: PotReading) -> tuple[Any, ...]:
    """The scene analysis' object estimates (``name, size, x, y, z, support`` dataclasses)
    redone with the ``new`` camera model: each estimate's bottom centre imaged through
    ``old`` at the head's pot readings, then back onto the same support plane through
    ``new`` (the support hypothesis, 4.1.2)."""
    reading = (pots.pan, pots.tilt, pots.focus)
    out = []
    for e in estimates:
        x, y = restate_point(old, new, (e.x, e.y, e.z - e.size / 2), reading)
        out.append(dataclasses.replace(e, x=x, y=y))
    return tuple(out)


def with_camera(believed: Any, camera: CameraParams, pots: PotReading) -> Any:
    """``believed`` (a dataclass with ``camera`` and ``objects``) with the saved camera
    model (for the lens in use) and the object estimates restated for it."""
    new = camera.with_lens(believed.camera.focal_length)
    objects = restate_estimates(believed.objects, believed.camera, new, pots)
    return dataclasses.replace(believed, camera=new, objects=objects)


__all__ = ["COORDINATION", "SAME_PLACE", "Memory", "adopt", "camera_path", "load",
           "load_camera", "restate_estimates", "save", "save_camera", "with_camera"]
