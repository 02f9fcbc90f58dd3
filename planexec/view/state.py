"""A run's state replayed from its trace records, one record at a time: the world model
(``world_start`` plus every ``world`` diff), the simulator's truth (``truth`` records),
where the arm says the hand is and how far the hand is open. The MCAP log and the
recorded top-down pictures read it; the replay page does the same in its script."""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from typing import Any


def image_points(value: Any) -> list[tuple[float, float]]:
    """Image points in a record value: [x, y], [[x, y], ...]; NaNs and junk dropped."""
    if not isinstance(value, list | tuple) or not value:
        return []
    if all(isinstance(v, int | float) for v in value) and len(value) == 2:
        pts = [(float(value[0]), float(value[1]))]
    else:
        pts = [p for v in value for p in image_points(v)]
    return [(x, y) for x, y in pts if math.isfinite(x) and math.isfinite(y)]


def apply_change(state: dict[str, Any], path: str, value: Any) -> None:
    """Set the world-model field a diff names (``objects.A.ctc``) to ``value``; an
    object whose new value is None is removed."""
    keys = path.split(".")
    at = state
    for k in keys[:-1]:
        nxt = at.get(k)
        if not isinstance(nxt, dict):
            nxt = at[k] = {}
        at = nxt
    if value is None and keys[0] == "objects" and len(keys) == 2:
        at.pop(keys[-1], None)
    else:
        at[keys[-1]] = copy.deepcopy(value)


def believed_pose(obj: dict[str, Any]) -> dict[str, Any] | None:
    """Where the robot believes a cube is: a current c.t.c., else the h.t.c. (WM6-WM8)."""
    ctc = obj.get("ctc") if obj.get("ctc_status") != "unknown" else None
    return ctc or obj.get("htc") or obj.get("ctc")


@dataclass
class RunState:
    """The state after the records fed so far (see the module doc)."""

    world: dict[str, Any] | None = None
    truth: dict[str, Any] | None = None
    sizes: dict[str, float] = field(default_factory=dict)
    hand: dict[str, Any] | None = None
    """The hand's pose as the arm last reported it (t.c.s., metres, yaw)."""
    opening: float | None = None
    params: dict[str, Any] = field(default_factory=dict)
    t: float = 0.0

    def feed(self, r: dict[str, Any]) -> str | None:
        """Take one record; returns what it changed: "world", "truth", "hand" or None."""
        kind = r.get("kind")
        self.t = float(r.get("t", self.t))
        if kind == "run_start":
            self.params = dict(r.get("params") or {})
        elif kind == "world_start":
            self.world = copy.deepcopy(r["state"])
            return "world"
        elif kind == "world" and self.world is not None:
            for op in r.get("ops", []):
                for d in op.get("diff", []):
                    apply_change(self.world, d["field"], d["new"])
            return "world"
        elif kind == "truth":
            self.truth = r
            self.sizes.update(r.get("sizes") or {})
            return "truth"
        elif kind == "hardware":
            return self._hardware(r)
        return None

    def _hardware(self, r: dict[str, Any]) -> str | None:
        result = r.get("result")
        if r.get("part") == "arm" and isinstance(result, dict):
            pose = result.get("pose") or (result if r.get("command") == "hand_pose" else None)
            if isinstance(pose, dict) and "x" in pose:
                self.hand = pose
                return "hand"
        elif r.get("part") == "hand":
            opening = result if isinstance(result, int | float) else (
                result.get("opening") if isinstance(result, dict) else None)
            if isinstance(opening, int | float) and not isinstance(opening, bool):
                self.opening = float(opening)
        return None

    def believed_cubes(self) -> dict[str, tuple[dict[str, Any], float]]:
        """Cube name -> (believed pose, size) from the world model."""
        out: dict[str, tuple[dict[str, Any], float]] = {}
        for name, o in sorted(((self.world or {}).get("objects") or {}).items()):
            p = believed_pose(o)
            if p is not None:
                out[name] = (p, float(o["size"]))
        return out


__all__ = ["RunState", "apply_change", "believed_pose"]
