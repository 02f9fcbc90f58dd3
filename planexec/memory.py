"""Hand-eye coordination memory across runs (thesis 5.1.5), for ``--world-state FILE``.

What a run learned and the next one uses, assuming "no major change of the arm and
camera hardware" in between (5.1.5):

- WM2/WM3, the image corrections of each 4-inch table square, found by FIND_HAND or
  calibration updating: the next FIND_HAND there starts from a corrected prediction;
- WM8, the h.t.c. of each object grasped and released: the next grasp (or stack on
  it) positions the arm by them rather than by the c.t.c., if the object is still
  where it was;
- the camera model calibration updating left (chapter 4), in ``FILE.camera.json``
  beside the world model, and the robot's initial c.t.c. restated with it;
- the height shift LOCATE_TOP_EDGES measured (planexec.skills.run_state.HeightShift),
  in ``FILE.height_shift.json``: the next run's measurements at a height start in
  the table's frame before it measures its own.

The CLI uses it at the start and end of ``planexec run`` (the robot side never
reads files); tests/test_memory.py and bench/memory.py show the second run needing
fewer feedback loops than the first.

Runs may share one FILE at the same time: loading and saving hold an advisory lock
on it (planexec.fileio.locked; a second run waits up to :data:`LOCK_WAIT` s), and a
save re-reads FILE under the lock and merges into what is there now what this run
learned since it loaded (:func:`merge`), so no run's update is ever lost.
"""

from __future__ import annotations

import dataclasses
import logging
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from planexec.errors import WorldStateError
from planexec.fileio import locked, write_atomic
from planexec.geometry.camera import CameraParams
from planexec.hw.protocols import PotReading
from planexec.skills.restate import restate_point
from planexec.skills.run_state import HeightShift, RunState
from planexec.units import INCH
from planexec.world import TABLE, WorldModel, WorldState
from planexec.world.state import ObjectState, SquareCorrection

log = logging.getLogger(__name__)

M = TypeVar("M", bound=BaseModel)

SAME_PLACE = 0.5 * INCH
"""An object whose c.t.c. now and then agree within this is where it was (the same
camera sees it, so the coordination error cancels)."""
COORDINATION = 0.6 * INCH
"""The largest coordination error (6.4): how far a saved h.t.c. may lie from the
c.t.c. of the same place, when no fresh c.t.c. was saved to compare with."""
LOCK_WAIT = 30.0
"""Seconds a run waits for another that is loading or saving the same --world-state."""


@dataclass(frozen=True)
class Memory:
    """What an earlier run saved."""

    world: WorldModel
    camera: CameraParams | None = None
    """The calibrated camera model, when calibration updating ran."""
    height_shift: HeightShift | None = None
    """The last height shift measured, when one was."""

    def run_state(self) -> RunState:
        """The run state a run starts from: the saved height shift (the saved camera
        model goes into the believed models instead, :func:`with_camera`)."""
        return RunState(height_shift=self.height_shift)


def camera_path(world_state: str | Path) -> Path:
    """Where ``--world-state FILE`` keeps the camera model: FILE.camera.json."""
    p = Path(world_state)
    return p.with_name(p.name + ".camera.json")


def height_shift_path(world_state: str | Path) -> Path:
    """Where ``--world-state FILE`` keeps the height shift: FILE.height_shift.json."""
    p = Path(world_state)
    return p.with_name(p.name + ".height_shift.json")


def save_camera(path: str | Path, params: CameraParams) -> None:
    """Write a camera model as JSON, atomically (planexec.fileio.write_atomic)."""
    write_atomic(path, params.model_dump_json(indent=1) + "\n")


def _load_model(path: str | Path, model: type[M], what: str) -> M | None:
    p = Path(path)
    if not p.exists():
        return None
    try:
        return model.model_validate_json(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValidationError) as exc:
        raise WorldStateError(f"not {what}: {str(exc).splitlines()[0]}",
                              file=str(p)) from None


def load_camera(path: str | Path) -> CameraParams | None:
    """The camera model saved at ``path``; None if there is none; a bad file is a
    :class:`WorldStateError` naming it."""
    return _load_model(path, CameraParams, "a camera model")


def load_height_shift(path: str | Path) -> HeightShift | None:
    """The height shift saved at ``path``; None if there is none; a bad file is a
    :class:`WorldStateError` naming it."""
    return _load_model(path, HeightShift, "a height shift")


def _lock(world_state: str | Path, wait: float | None, required: bool = True) -> Any:
    return locked(world_state, wait=LOCK_WAIT if wait is None else wait,
                  error=WorldStateError, what="world-state file", required=required)


def load(world_state: str | Path | None, *, wait: float | None = None) -> Memory | None:
    """What the runs that wrote ``world_state`` learned; None when there is no such file.
    The world model and its camera model are read together under the file's lock."""
    if world_state is None or not Path(world_state).exists():
        return None
    with _lock(world_state, wait, required=False):
        return Memory(WorldModel.load(world_state), load_camera(camera_path(world_state)),
                      load_height_shift(height_shift_path(world_state)))


def save(world_state: str | Path, world: WorldModel, camera: CameraParams | None, *,
         height_shift: HeightShift | None = None, wait: float | None = None) -> list[str]:
    """Save what this run knows for the next: under the file's lock, re-read FILE and
    merge this run's world model into it (:func:`merge`, against ``world.base``, what
    the run started from), then write it; the camera model and the height shift beside
    it when this run has them (None leaves the file there as it is). Returns what the
    merge kept of other runs' saves (empty when nobody else saved meanwhile)."""
    with _lock(world_state, wait):
        now = WorldModel.load(world_state).state if Path(world_state).exists() else None
        merged, kept = merge(now, world.state, world.base or WorldState())
        WorldModel(merged).save(world_state)
        if camera is not None:
            save_camera(camera_path(world_state), camera)
        if height_shift is not None:
            write_atomic(height_shift_path(world_state),
                         height_shift.model_dump_json(indent=1) + "\n")
    world.base = merged.model_copy(deep=True)
    if kept:
        log.info("%s changed since this run loaded it (another run saved): kept its %s",
                 world_state, ", ".join(kept))
    return kept


def _learned_htc(obj: ObjectState | None, base: ObjectState | None) -> bool:
    """Whether ``obj`` carries an h.t.c. found since ``base`` (a grasp and release)."""
    if obj is None or not obj.htc_known or obj.htc is None:
        return False
    return base is None or not base.htc_known or base.htc != obj.htc


def _merge_square(now: SquareCorrection | None, mine: SquareCorrection,
                  base: SquareCorrection) -> SquareCorrection:
    if now is None:
        return mine
    if mine == base:  # this run found nothing here: what is there now stands
        return now
    # 5.1.5b: the last corrections found (this run saves last); both runs' finds counted
    updates = max(mine.updates, now.updates + mine.updates - base.updates)
    return mine.model_copy(update={"updates": updates})


def merge(now: WorldState | None, mine: WorldState,
          base: WorldState) -> tuple[WorldState, list[str]]:
    """Three-way merge of a world-state file: ``now`` (the file as it is, None if gone),
    ``mine`` (this run's world model at its end) and ``base`` (what this run started
    from). When nobody saved meanwhile (``now == base``) the result is ``mine``. Else:

    - a square keeps this run's corrections if this run found the hand-mark there
      (the last found wins, 5.1.5b; the update counts of both runs add up), else the
      file's;
    - an object is this run's record if this run learned its h.t.c. (a grasp and
      release); else the file's if another run did meanwhile; else this run's; an
      object only in the file stays if another run changed it meanwhile, else it goes
      as it would without the other run (this run did not see it);
    - WM1 (held) is this run's (its hand is the last one to have moved).

    Returns the merged state and what it kept of the other runs' saves."""
    if now is None or now == base:
        return mine, []
    kept: list[str] = []
    squares: dict[str, SquareCorrection] = {}
    for key in sorted(set(mine.squares) | set(now.squares)):
        m, n = mine.squares.get(key), now.squares.get(key)
        b = base.squares.get(key, SquareCorrection())
        square = _merge_square(n, m, b) if m is not None else n
        if square is None:
            continue
        squares[key] = square
        if square is n and n != b:
            kept.append(f"square {key}")
    objects: dict[str, ObjectState] = {}
    for name in sorted(set(mine.objects) | set(now.objects)):
        mo, no, bo = mine.objects.get(name), now.objects.get(name), base.objects.get(name)
        if mo is not None and (_learned_htc(mo, bo) or not _learned_htc(no, bo)):
            objects[name] = mo
        elif no is not None and (mo is not None or no != bo):
            objects[name] = no
            kept.append(f"object {name}")
    pending = list(objects.values())
    while pending:  # an object record taken from the file keeps the objects it names
        o = pending.pop()
        for ref in (o.support, o.supports):
            if ref not in (None, TABLE) and ref not in objects and ref in now.objects:
                objects[ref] = now.objects[ref]
                pending.append(objects[ref])
    held = mine.held if mine.held in objects else None
    merged = mine.model_copy(update={"held": held, "squares": squares, "objects": objects})
    return WorldState.model_validate(merged.model_dump()), kept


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
    world.base = saved.base  # what a save of this run merges against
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


__all__ = ["COORDINATION", "LOCK_WAIT", "SAME_PLACE", "Memory", "adopt", "camera_path",
           "height_shift_path", "load", "load_camera", "load_height_shift", "merge",
           "restate_estimates", "save", "save_camera", "with_camera"]
