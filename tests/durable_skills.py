"""Test-double skills for the kill and concurrency tests (loaded with ``--skills``):
learn a square correction / an h.t.c. / a camera model as a real run would, meet
another process at a barrier, stretch a run in real time, be interrupted.

With ``DURABLE_SLOW_WRITES=1`` in the environment, planexec.fileio writes in small
chunks with pauses, so a SIGKILL at a random moment often lands in the middle of
writing the world state, the camera model or the report.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

from pydantic import BaseModel, ConfigDict

from planexec import fileio
from planexec.geometry.camera import CameraParams
from planexec.skills.base import Skill, SkillContext
from planexec.world import WorldModel


class _Args(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


def camera(kx: str = "600 / in") -> CameraParams:
    """A plausible camera model (its kx tells which run made it)."""
    return CameraParams(
        p=("0.5 in", "-30 in", "25 in"), dp=("0.3 in", "-1.5 in", "3 in"),
        pan_pot_offset=-2.0, pan_pot_scale="0.5 mrad", tilt_pot_offset=0.1,
        tilt_pot_scale="0.4 mrad", focus_offset="1.9 in", focus_scale="0.001 in",
        kx=kx, ky="590 / in", focal_length="2 in")


class LearnArgs(_Args):
    square: tuple[int, int] = (0, 0)
    dx: float = 1.0
    dy: float = -1.0
    object: str | None = None
    """Also learn this object's h.t.c. at (x, y) (a grasp and release)."""
    x: float = 0.0
    y: float = 0.0
    camera_kx: str | None = None
    """Also leave a calibrated camera model with this kx (calibration updating)."""


class LEARN_TEST(Skill):
    """Learns what FIND_HAND, UNGRASP and calibration updating would (5.1.5)."""

    name = "LEARN_TEST"
    testing = True
    Args = LearnArgs

    def command(self, args: LearnArgs, ctx: SkillContext) -> None:
        if args.camera_kx is not None:
            ctx.run.learn_camera(camera(args.camera_kx), ctx.record)

    def after_success(self, args: LearnArgs, result: BaseModel | None, world: WorldModel,
                      ctx: SkillContext) -> None:
        world.set_square_correction(*args.square, args.dx, args.dy)
        if args.object is not None:
            world.set_htc(args.object, {"x": args.x, "y": args.y, "z": 0.02})


class BarrierArgs(_Args):
    ready: str
    """Created when this run gets here."""
    go: str
    """Waited for (real time) before going on."""
    timeout: float = 30.0


class BARRIER_TEST(Skill):
    """Meets the other process: says it is here, waits for the test to say go."""

    name = "BARRIER_TEST"
    testing = True
    Args = BarrierArgs

    def command(self, args: BarrierArgs, ctx: SkillContext) -> None:
        Path(args.ready).touch()
        deadline = time.monotonic() + args.timeout
        while not Path(args.go).exists():
            if time.monotonic() > deadline:
                raise TimeoutError(f"nobody created {args.go}")
            time.sleep(0.005)


class SleepArgs(_Args):
    seconds: float = 0.02


class SLEEP_TEST(Skill):
    """Lets real time pass (stretches a run so a kill can land anywhere in it)."""

    name = "SLEEP_TEST"
    testing = True
    Args = SleepArgs

    def command(self, args: SleepArgs, ctx: SkillContext) -> None:
        time.sleep(args.seconds)


class INTERRUPT_TEST(Skill):
    """Raises KeyboardInterrupt, as Ctrl-C in the middle of a run would."""

    name = "INTERRUPT_TEST"
    testing = True

    def command(self, args: BaseModel, ctx: SkillContext) -> None:
        raise KeyboardInterrupt


def _slow_write_all(fd: int, data: bytes) -> None:
    for i in range(0, len(data), 256):
        os.write(fd, data[i:i + 256])
        time.sleep(0.003)


if os.environ.get("DURABLE_SLOW_WRITES"):
    fileio._write_all = _slow_write_all  # type: ignore[assignment]
