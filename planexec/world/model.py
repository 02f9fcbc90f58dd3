"""The world model: named, journaled, all-or-none updates (thesis 5.1.6-5.1.7).

Every change is a named operation (``set_held``, ``set_ctc``...) made inside a
transaction that says which step and which phase made it. A transaction keeps
an undo log of old values; if the block raises, every change it made is undone
and its journal entries are dropped, so a failure halfway through a phase never
leaves the model half-changed. Transactions nest: an inner block that raises
undoes only its own changes; an inner block that succeeds becomes part of the
outer one (undone too if the outer block later raises).
"""

from __future__ import annotations

import json
import logging
import math
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from planexec.errors import WorldStateError
from planexec.fileio import write_atomic
from planexec.geometry.table import SQUARES_PER_SIDE, table_square
from planexec.units import INCH
from planexec.world.facts import Facts
from planexec.world.journal import _MISSING, Change, JournalEntry, UndoLog
from planexec.world.state import (
    TABLE,
    InHand,
    ObjectState,
    Pose,
    SquareCorrection,
    WorldState,
    square_key,
)
from planexec.yamlio import read_text

log = logging.getLogger(__name__)


class Transaction:
    """One open phase of updates; use through :meth:`WorldModel.transaction`."""

    __slots__ = ("_wm", "step", "phase", "_mark", "_jmark", "_outer", "entries")

    def __init__(self, wm: WorldModel, step: str, phase: str) -> None:
        self._wm = wm
        self.step = step
        self.phase = phase
        self.entries: list[JournalEntry] = []
        """The journal entries this transaction made (valid after it committed)."""

    def __enter__(self) -> Transaction:
        wm = self._wm
        self._outer = wm._tx
        self._mark = wm._undo.size()
        self._jmark = len(wm.journal)
        wm._tx = self
        return self

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        self._close(exc_type is not None)

    def _close(self, failed: bool) -> None:
        wm = self._wm
        outer = wm._tx = self._outer
        journal = wm.journal
        if failed:
            wm._undo.undo_to(self._mark)
            del journal[self._jmark:]
            return
        if len(journal) > self._jmark:  # most phases change nothing: no slice, no call
            self.entries = journal[self._jmark:]
        if outer is None and wm._undo.size() > self._mark:
            wm._undo.forget_to(self._mark)


class WorldModel:
    """The robot's beliefs about the world (WM1-WM14) with journaled updates."""

    def __init__(self, state: WorldState | None = None) -> None:
        self._state = state if state is not None else WorldState()
        self._undo = UndoLog()
        self._tx: Transaction | None = None
        self.journal: list[JournalEntry] = []
        """Every committed operation, oldest first."""
        self.base: WorldState | None = None
        """The saved state this model started from (set by :meth:`load`), which a save
        to a shared --world-state file merges against (planexec.memory.merge)."""

    # ------------------------------------------------------------ construction

    @classmethod
    def empty(cls) -> WorldModel:
        """No objects, no image corrections known."""
        return cls()

    @classmethod
    def from_objects(cls, objects: Iterable[ObjectState | Mapping[str, Any]]) -> WorldModel:
        """A world model holding ``objects`` (ObjectState or its fields as a mapping)."""
        state = WorldState()
        for obj in objects:
            o = obj if isinstance(obj, ObjectState) else ObjectState.model_validate(obj)
            if o.name in state.objects:
                raise ValueError(f"object {o.name!r} given twice")
            state.objects[o.name] = o.model_copy(deep=True)
        _check_links(state)
        return cls(state)

    @classmethod
    def load(cls, path: str | Path) -> WorldModel:
        """Read a world model saved by :meth:`save`; errors name the file."""
        name = str(path)
        text = read_text(path, WorldStateError, "world-state file")
        try:
            state = WorldState.model_validate_json(text)
        except ValidationError as exc:
            err = exc.errors()[0]
            where = ".".join(str(p) for p in err.get("loc", ()))
            msg = err.get("msg", "invalid value")
            if err.get("type") == "json_invalid":
                raise WorldStateError(f"not valid JSON: {err.get('ctx', {}).get('error', msg)}",
                                      file=name) from None
            raise WorldStateError(f"{where}: {msg}" if where else str(msg), file=name) from None
        try:
            _check_links(state)
        except ValueError as exc:
            raise WorldStateError(str(exc), file=name) from None
        model = cls(state)
        model.base = state.model_copy(deep=True)
        return model

    def save(self, path: str | Path) -> None:
        """Write the model as JSON atomically (planexec.fileio.write_atomic: a unique
        temporary beside it, fsync, rename; mode 0666 minus the umask)."""
        write_atomic(path, self._state.model_dump_json(indent=1))

    def to_json(self) -> dict[str, Any]:
        return json.loads(self._state.model_dump_json())

    # ------------------------------------------------------------------ reading

    @property
    def state(self) -> WorldState:
        """The underlying records. Read them; change them only through the operations."""
        return self._state

    @property
    def held(self) -> str | None:
        """WM1."""
        return self._state.held

    def object(self, name: str) -> ObjectState:
        """The object called ``name`` (KeyError naming the known objects otherwise)."""
        try:
            return self._state.objects[name]
        except KeyError:
            known = ", ".join(sorted(self._state.objects)) or "none"
            raise KeyError(f"no object {name!r} in the world model (known: {known})") from None

    def has_object(self, name: str) -> bool:
        return name in self._state.objects

    def square(self, x: float, y: float) -> SquareCorrection:
        """WM2/WM3 of the 4-inch square under table point (x, y)."""
        return self._state.squares[square_key(*table_square(x, y))]

    def facts(self) -> Facts:
        """A read-only view for plan expressions (``world.held``, ``world.objects["A"]``)."""
        return Facts(self._state)

    @property
    def in_transaction(self) -> bool:
        return self._tx is not None

    # ------------------------------------------------------------- transactions

    def transaction(self, step: str = "", phase: str = "") -> Transaction:
        """All-or-none block of updates, journaled with ``step`` and ``phase``."""
        return Transaction(self, step, phase)

    def run_phase(self, step: str, phase: str, fn: Callable[..., Any],
                  *args: Any) -> list[JournalEntry]:
        """``fn(*args)`` as one transaction (see :meth:`transaction`); the journal
        entries it committed. The executor's way: two calls fewer than ``with``."""
        tx = Transaction(self, step, phase)
        tx.__enter__()
        try:
            fn(*args)
        except BaseException:
            tx._close(True)
            raise
        tx._close(False)
        return tx.entries

    def _record(self, op: str, args: dict[str, Any], changes: list[Change]) -> None:
        tx = self._tx
        assert tx is not None
        self.journal.append(JournalEntry(tx.step, tx.phase, op, args, tuple(changes)))

    def _open(self, op: str) -> None:
        if self._tx is None:
            raise RuntimeError(f"world-model operation {op}() outside a transaction")

    def _set(self, changes: list[Change], obj: Any, attr: str, value: Any, path: str) -> None:
        old = obj.__dict__[attr]
        if old == value:
            return
        self._undo.set_attr(obj, attr, value)
        changes.append(Change(path, old, value))

    def _obj_set(self, op: str, name: str, args: dict[str, Any],
                 **fields: Any) -> None:
        self._open(op)
        obj = self.object(name)
        changes: list[Change] = []
        for attr, value in fields.items():
            self._set(changes, obj, attr, value, f"objects.{name}.{attr}")
        self._record(op, args, changes)

    # --------------------------------------------------------------- operations

    def set_held(self, name: str) -> None:
        """WM1 := ``name`` (before the close-hand command: it may move the cube, 5.1.6);
        WM14 := none (the faces stored for its place)."""
        self._open("set_held")
        obj = self.object(name)
        changes: list[Change] = []
        self._set(changes, self._state, "held", name, "held")
        # WM14: the faces a task judged it by are left behind with its place
        self._set(changes, obj, "normals", (), f"objects.{name}.normals")
        self._record("set_held", {"object": name}, changes)

    def clear_held(self) -> None:
        """WM1 := none (after a release succeeded)."""
        self._open("clear_held")
        changes: list[Change] = []
        self._set(changes, self._state, "held", None, "held")
        self._record("clear_held", {}, changes)

    def set_firmly_held(self, name: str, value: bool = True) -> None:
        """WM12 (set only after a grip succeeds; cleared before a release)."""
        self._obj_set("set_firmly_held", name, {"object": name, "value": value},
                      firmly_held=bool(value))

    def set_ctc(self, name: str, pose: Pose | Mapping[str, float]) -> None:
        """WM6 := ``pose``, WM7 := fresh; WM8 gets a copy as a first guess if not known."""
        self._open("set_ctc")
        pose = _pose(pose)
        obj = self.object(name)
        p = f"objects.{name}."
        changes: list[Change] = []
        self._set(changes, obj, "ctc", pose, p + "ctc")
        self._set(changes, obj, "ctc_status", "fresh", p + "ctc_status")
        if not obj.htc_known:
            self._set(changes, obj, "htc", pose, p + "htc")
        self._record("set_ctc", {"object": name, "pose": pose}, changes)

    def mark_ctc_stale(self, name: str) -> None:
        """WM7 := stale (the cube moved a little, LIFT 5.1.7)."""
        self._obj_set("mark_ctc_stale", name, {"object": name}, ctc_status="stale")

    def mark_ctc_unknown(self, name: str) -> None:
        """WM7 := unknown (the cube was carried away, MOVETO 5.1.7)."""
        self._obj_set("mark_ctc_unknown", name, {"object": name}, ctc_status="unknown")

    def set_htc(self, name: str, pose: Pose | Mapping[str, float]) -> None:
        """WM8 := the hand's reference point when the cube was released (5.1.5a)."""
        pose = _pose(pose)
        self._obj_set("set_htc", name, {"object": name, "pose": pose}, htc=pose, htc_known=True)

    def forget_htc(self, name: str) -> None:
        """WM8 not known any more (a cube that fell out of the hand: where the hand put
        it says nothing now); the next WM6 is copied in as a first guess."""
        self._obj_set("forget_htc", name, {"object": name}, htc_known=False)

    def set_support(self, name: str, support: str | None) -> None:
        """WM10 := an object's name, ``"table"`` or None (unsupported)."""
        if support not in (None, TABLE):
            self.object(support)
        if support == name:
            raise ValueError(f"object {name!r} cannot support itself")
        self._obj_set("set_support", name, {"object": name, "support": support}, support=support)

    def set_supported(self, name: str, supported: str | None) -> None:
        """WM9 := the object directly supported by ``name`` (None clears it)."""
        if supported is not None:
            self.object(supported)
            if supported == name:
                raise ValueError(f"object {name!r} cannot support itself")
        self._obj_set("set_supported", name, {"object": name, "supported": supported},
                      supports=supported)

    def set_stable(self, name: str, value: bool = True) -> None:
        """WM11."""
        self._obj_set("set_stable", name, {"object": name, "value": value}, stable=bool(value))

    def set_in_hand(self, name: str, in_hand: InHand | Mapping[str, float] | None) -> None:
        """WM4 := the grasp's remaining errors (None when released)."""
        if in_hand is not None and not isinstance(in_hand, InHand):
            in_hand = InHand.model_validate(in_hand)
        self._obj_set("set_in_hand", name, {"object": name, "in_hand": in_hand},
                      in_hand=in_hand)

    def set_visibility(self, name: str, sine: float | None) -> None:
        """WM13 (cubes: the sine of the angle to the most visible face)."""
        self._obj_set("set_visibility", name, {"object": name, "sine": sine}, visibility=sine)

    def set_normals(self, name: str, normals: Iterable[Iterable[float]]) -> None:
        """WM14: normals of the visible vertical faces."""
        value = tuple(tuple(float(c) for c in n) for n in normals)
        if any(len(n) != 3 for n in value):
            raise ValueError("a face normal has three components")
        self._obj_set("set_normals", name, {"object": name, "normals": value}, normals=value)

    def set_square_correction(self, i: int, j: int, dx: float, dy: float) -> None:
        """WM2 := (dx, dy) for square (i, j), WM3 := known (5.1.5b: the last errors found)."""
        self._open("set_square_correction")
        if not (0 <= i < SQUARES_PER_SIDE and 0 <= j < SQUARES_PER_SIDE):
            raise ValueError(f"no table square ({i}, {j})")
        if not (math.isfinite(dx) and math.isfinite(dy)):
            raise ValueError("image corrections must be finite")
        sq = self._state.squares[square_key(i, j)]
        p = f"squares.{square_key(i, j)}."
        changes: list[Change] = []
        self._set(changes, sq, "dx", float(dx), p + "dx")
        self._set(changes, sq, "dy", float(dy), p + "dy")
        self._set(changes, sq, "known", True, p + "known")
        self._set(changes, sq, "updates", sq.updates + 1, p + "updates")
        self._record("set_square_correction", {"square": [i, j], "dx": dx, "dy": dy}, changes)

    def adopt_learned(self, saved: WorldModel, *, tolerance: float = 0.5 * INCH) -> list[str]:
        """Take what an earlier run learned (5.1.5): every square's image corrections it
        found, and the h.t.c. of each object still where it was (its current position
        within ``tolerance`` of the saved h.t.c.). Returns the objects whose h.t.c. were
        taken. The arm and camera are assumed unchanged since (5.1.5)."""
        self._open("adopt_learned")
        changes: list[Change] = []
        for key, sq in saved.state.squares.items():
            mine = self._state.squares.get(key)
            if not sq.known or mine is None:
                continue
            for attr in ("dx", "dy", "known", "updates"):
                self._set(changes, mine, attr, getattr(sq, attr), f"squares.{key}.{attr}")
        taken: list[str] = []
        for name, old in saved.state.objects.items():
            obj = self._state.objects.get(name)
            if obj is None or old.htc is None or not old.htc_known:
                continue
            here = obj.best_pose() or obj.htc
            if here is None or math.hypot(here.x - old.htc.x, here.y - old.htc.y) > tolerance:
                continue
            p = f"objects.{name}."
            self._set(changes, obj, "htc", old.htc, p + "htc")
            self._set(changes, obj, "htc_known", True, p + "htc_known")
            taken.append(name)
        self._record("adopt_learned", {"objects": taken, "tolerance": tolerance}, changes)
        return taken

    def add_object(self, obj: ObjectState | Mapping[str, Any]) -> None:
        """A new object (e.g. found by the eye)."""
        self._open("add_object")
        o = obj if isinstance(obj, ObjectState) else ObjectState.model_validate(obj)
        if o.name in self._state.objects:
            raise ValueError(f"object {o.name!r} already exists")
        o = o.model_copy(deep=True)
        self._undo.set_item(self._state.objects, o.name, o)
        self._record("add_object", {"object": o.name},
                     [Change(f"objects.{o.name}", None, o)])

    def remove_object(self, name: str) -> None:
        """Forget an object (nothing may still point at it)."""
        self._open("remove_object")
        obj = self.object(name)
        refs = [o.name for o in self._state.objects.values()
                if o.name != name and name in (o.support, o.supports)]
        if refs or self._state.held == name:
            raise ValueError(f"object {name!r} is still referenced by {refs or ['WM1']}")
        self._undo.set_item(self._state.objects, name, _MISSING)
        self._record("remove_object", {"object": name}, [Change(f"objects.{name}", obj, None)])


def _pose(p: Pose | Mapping[str, float]) -> Pose:
    """A Pose from a Pose or its fields; finite values only (a NaN pose misleads rule V)."""
    pose = p if isinstance(p, Pose) else Pose.model_validate(p)
    if not all(math.isfinite(v) for v in (pose.x, pose.y, pose.z, pose.yaw)):
        raise ValueError(f"a pose must be finite, got {pose}")
    return pose


def _check_links(state: WorldState) -> None:
    """Every pointer (WM1, WM9, WM10) names a known object."""
    names = state.objects
    for key, o in state.objects.items():
        if key != o.name:
            raise ValueError(f"objects.{key}: name is {o.name!r}")
        if o.supports is not None and o.supports not in names:
            raise ValueError(f"objects.{key}.supports: no object {o.supports!r}")
        if o.support not in (None, TABLE) and o.support not in names:
            raise ValueError(f"objects.{key}.support: no object {o.support!r}")
    if state.held is not None and state.held not in names:
        raise ValueError(f"held: no object {state.held!r}")
