"""``python -m planexec.hw.sim snapshot SCENE OUT.png``: the scene as the camera sees it.

Options put the hand somewhere first (``--hand-over B``, 1.2 in above B, or ``--hand X Y Z`` in
inches) so people can look at the hand-mark; the frame is the noiseless one
(the video noise is added per window read).
"""

from __future__ import annotations

import argparse
import math
import sys

from planexec.errors import InputError
from planexec.units import INCH


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m planexec.hw.sim",
                                description="The simulated hand-eye hardware.")
    sub = p.add_subparsers(dest="command", required=True)
    snap = sub.add_parser("snapshot", help="write a PNG of the scene as the camera sees it")
    snap.add_argument("scene", help="scene file (YAML)")
    snap.add_argument("out", help="PNG file to write")
    snap.add_argument("--seed", type=int, default=None, help="override the scene's seed")
    where = snap.add_mutually_exclusive_group()
    where.add_argument("--hand-over", metavar="CUBE",
                       help="first move the hand 1.2 in above this cube (as the arm believes it)")
    where.add_argument("--hand", nargs=3, type=float, metavar=("X", "Y", "Z"),
                       help="first move the hand to this t.c.s. point (inches)")
    snap.add_argument("--scale", type=int, default=2, help="pixel magnification (default 2)")
    return p


def snapshot(args: argparse.Namespace) -> str:
    from planexec.geometry.frames import HandPose
    from planexec.hw.sim.render import save_frame_png
    from planexec.hw.sim.simulator import Simulator

    sim = Simulator.from_scene(args.scene, seed=args.seed)
    if args.hand_over:
        try:
            est = sim.believed.object(args.hand_over)
        except KeyError:
            raise InputError(f"no cube {args.hand_over!r} in the scene") from None
        # fingers parallel to the face towards the camera, so a hand-mark faces it (5.2 a)
        sim.arm.move_to(HandPose(est.x, est.y, est.z + est.size / 2 + 1.2 * INCH,
                                 est.yaw + math.pi / 2))
    elif args.hand:
        x, y, z = (v * INCH for v in args.hand)
        sim.arm.move_to(HandPose(x, y, z, 0.0))
    path = save_frame_png(sim.truth.frame(), args.out, scale=args.scale)
    return f"wrote {path} ({sim.clock.now:.2f} s simulated)"


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        message = snapshot(args)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(message)
    return 0


if __name__ == "__main__":
    sys.exit(main())
