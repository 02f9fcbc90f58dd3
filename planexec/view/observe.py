"""What the viewers need that the robot's own records do not hold, written into the trace
by the harness (OUTSIDE the wall, like the evaluator).

- ``world_start`` (after ``run_start``): the world model WM1-WM14 as a whole, so a
  viewer can replay each ``world`` record's diff onto it.
- ``truth``: the simulator's true cube poses, hand pose and held cube (and, when the plan
  states a goal, where the goal truly wants the cube), after ``run_start``, after every
  arm or hand command and at ``run_end`` -- only when something moved.
- ``frame`` (asked for with ``frames=True``): the camera frame a window read sampled,
  once per distinct frame (8-bit grey PNG, base64), and ``window``: the 4-bit pixels the
  robot read (one hex digit a pixel), so the corner-finder's picture of any window can be
  drawn again from the trace.

Besides the evaluator, only this observer and the recorder (planexec.recording) read
``sim.truth``, to draw it; the robot never reads these records. Every value
comes from simulated state (no wall clock), so the same seed gives the same records.
"""

from __future__ import annotations

import base64
import logging
from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt

log = logging.getLogger(__name__)

MOTION = frozenset({"arm", "hand"})
"""Parts whose commands move things: a truth sample follows each."""
POSITION_DIGITS = 5
"""Truth positions are rounded to 0.01 mm, angles to 0.1 mrad (rad, 4 digits)."""
TARGET_MOVE = 1e-4
"""The goal's true target is worked out again when a cube moved this far (m)."""

Emit = Callable[..., None]


def grey_frame(volts: Any) -> npt.NDArray[np.uint8]:
    """A frame of video volts as 8-bit grey, scaled to its brightest."""
    v = np.asarray(volts, dtype=float)
    top = max(float(v.max()), 1e-6)
    return np.clip(v / top * 255.0, 0, 255).astype(np.uint8)


def grey_png(volts: Any) -> str:
    """A frame of video volts as an 8-bit grey PNG (scaled to its brightest), base64."""
    import cv2

    ok, png = cv2.imencode(".png", grey_frame(volts))
    if not ok:  # pragma: no cover - OpenCV encodes any 2-D uint8 array
        raise RuntimeError("could not encode the frame as PNG")
    return base64.b64encode(png.tobytes()).decode("ascii")


def hex_pixels(intensities: Any) -> str:
    """4-bit intensities, row by row, one hex digit each."""
    flat = np.asarray(intensities, dtype=np.uint8).ravel()
    return bytes(b"0123456789abcdef"[int(v) & 15] for v in flat).decode("ascii")


def pixels_from_hex(text: str, width: int, height: int) -> np.ndarray:
    """The inverse of :func:`hex_pixels`: a (height, width) uint8 array."""
    values = np.frombuffer(text.encode("ascii"), dtype=np.uint8)
    digits = np.where(values >= ord("a"), values - ord("a") + 10, values - ord("0"))
    return digits.astype(np.uint8).reshape(height, width)


class _CameraTap:
    """Forwards everything to the camera; keeps the last window read's pixels."""

    def __init__(self, camera: Any, observer: RunObserver) -> None:
        self._camera = camera
        self._observer = observer

    def read_window(self, *args: Any, **kwargs: Any) -> Any:
        self._observer._pixels = None
        out = self._camera.read_window(*args, **kwargs)
        self._observer._pixels = out
        return out

    def __getattr__(self, name: str) -> Any:
        return getattr(self._camera, name)


class RunObserver:
    """The harness' notes for the viewers (see the module doc); ``after`` is called by
    :func:`planexec.trial.run_judged` after each trace record, ``emit`` adds records.

    ``sim`` may be None (test doubles): then only ``world_start`` is written.
    """

    def __init__(self, world: Any, sim: Any = None, *, goal: Any = None,
                 frames: bool = False) -> None:
        self.world = world
        self.sim = sim
        self.goal = goal
        self.frames = frames and sim is not None
        self._last_truth: dict[str, Any] | None = None
        self._target: list[float] | None = None
        self._target_cubes: dict[str, list[float]] | None = None
        self._frame: Any = None
        self._frame_id = 0
        self._reads = 0
        self._pixels: Any = None

    def tap(self, hardware: Any) -> Any:
        """``hardware`` with its camera's window reads kept (for the ``window`` records)."""
        if not self.frames or hardware.camera is None:
            return hardware
        from dataclasses import replace

        return replace(hardware, camera=_CameraTap(hardware.camera, self))

    def after(self, kind: str, data: dict[str, Any], emit: Emit) -> None:
        """Called after each record ``kind`` with its fields ``data``."""
        if kind == "run_start":
            emit("world_start", state=self.world.to_json())
            self._truth(emit)
        elif kind == "hardware":
            part = data.get("part")
            if part in MOTION:
                self._truth(emit)
            elif part == "camera" and data.get("command") == "read_window":
                self._reads += 1
                if self.frames:
                    self._window(data, emit)
        elif kind in ("run_end", "fault"):
            self._truth(emit)

    # ------------------------------------------------------------------ truth

    def _truth(self, emit: Emit) -> None:
        if self.sim is None:
            return
        truth = self.sim.truth
        cubes = {name: [*(round(v, POSITION_DIGITS) for v in p.centre), round(p.yaw, 4),
                        round(p.tilt, 4)]
                 for name, p in sorted(truth.cube_poses().items())}
        hp = truth.hand_pose()
        sample: dict[str, Any] = {
            "cubes": cubes,
            "hand": [round(hp.x, POSITION_DIGITS), round(hp.y, POSITION_DIGITS),
                     round(hp.z, POSITION_DIGITS), round(hp.yaw, 4)],
            "held": truth.held_cube()}
        target = self._goal_target(cubes)
        if target is not None:
            sample["target"] = target
        if sample == self._last_truth:
            return
        first = self._last_truth is None
        self._last_truth = sample
        if first:  # what does not change: the true sizes
            sample = {**sample, "sizes": {o.spec.name: float(o.spec.size)
                                          for o in self.sim.scene.objects}}
        emit("truth", **sample)

    def _goal_target(self, cubes: dict[str, list[float]]) -> list[float] | None:
        """Where the goal truly wants the moved cube's centre (table x, y), or None."""
        goal = self.goal
        if goal is None or goal.kind not in ("stacked", "placed", "inserted"):
            return None
        if goal.kind == "placed":
            return [round(goal.at[0], POSITION_DIGITS), round(goal.at[1], POSITION_DIGITS)]
        if self._target_cubes is not None and all(
                name in self._target_cubes
                and max(abs(a - b) for a, b in zip(c[:2], self._target_cubes[name][:2],
                                                   strict=True)) < TARGET_MOVE
                for name, c in cubes.items()):
            return self._target
        self._target_cubes = cubes
        self._target = self._work_out_target()
        return self._target

    def _work_out_target(self) -> list[float] | None:
        from planexec.evaluator import observe, required_centre

        end = observe(self.sim)
        if self.goal.kind == "stacked":
            centre = required_centre(self.goal, end)
        else:
            block = end.cubes.get(self.goal.into or "")
            centre = None if block is None else block.centre[:2]
        if centre is None:
            return None
        return [round(float(centre[0]), POSITION_DIGITS), round(float(centre[1]),
                                                                POSITION_DIGITS)]

    # ---------------------------------------------------------------- frames

    def _in_image(self) -> dict[str, list[float]]:
        """Where each cube's top face centre truly is in the frame (image x, y): for
        labelling the cubes in pictures."""
        from planexec.geometry import camera as cm

        truth = self.sim.truth
        params = truth.camera_params()
        pan, tilt, foc = truth.camera_head()
        sizes = {o.spec.name: float(o.spec.size) for o in self.sim.scene.objects}
        out: dict[str, list[float]] = {}
        for name, p in sorted(truth.cube_poses().items()):
            x, y, z = p.centre
            xi, yi = cm.project(params, (x, y, z + sizes.get(name, 0.0) / 2), pan, tilt, foc)
            if np.isfinite(xi) and np.isfinite(yi):
                out[name] = [round(float(xi), 2), round(float(yi), 2)]
        return out

    def _window(self, data: dict[str, Any], emit: Emit) -> None:
        pixels, self._pixels = self._pixels, None
        frame = self.sim.truth.frame()
        if frame is not self._frame:  # the same array while nothing in view changed
            self._frame = frame
            self._frame_id += 1
            emit("frame", id=self._frame_id, width=int(frame.shape[1]),
                 height=int(frame.shape[0]), png=grey_png(frame), cubes=self._in_image())
        if pixels is None or "error" in data:
            return
        args = data.get("args") or [{}]
        emit("window", read=self._reads, frame=self._frame_id, window=args[0],
             clips=args[1] if len(args) > 1 else None, width=int(pixels.shape[1]),
             height=int(pixels.shape[0]), pixels=hex_pixels(pixels))


__all__ = ["RunObserver", "grey_png", "hex_pixels", "pixels_from_hex"]
