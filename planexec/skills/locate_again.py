"""LOCATE_CUBE (thesis 6.4): a cube found again on its support (after a bump or a slip)
by its nearest bottom vertex, which stays in view when another cube sits on it; a cube
that fell out of the hand, wherever it can have fallen (planexec.skills.fallen).

Its own module because it stands on both the locating helpers (planexec.skills.locate)
and the search for a fallen cube, which stands on them too.
"""

from __future__ import annotations

import math

import numpy as np
from pydantic import Field

from planexec.errors import CameraFault, FeatureNotFound, SkillError
from planexec.perception.edges import CubePlacement, predict_cube_edges
from planexec.skills.base import Skill, SkillArgs, SkillContext
from planexec.skills.fallen import find_dropped
from planexec.skills.locate import (
    RELOCATE_OFF_PX,
    RELOCATE_SEARCH,
    CubeFound,
    believed_cube,
    centre_from_corner,
    clear_supporting,
    record_feature,
    seek_vertex,
    store_found,
    support_height,
    to_table_frame,
    vertex_prediction,
)
from planexec.skills.services import services
from planexec.world import TABLE, WorldModel


class LocateCubeArgs(SkillArgs):
    object: str = Field(description="The cube to locate.")
    dropped: bool = Field(False, description=(
        "The cube slipped out of the hand during a move (hardware.grip_slipped): look for it on "
        "a known cube under the hand, then on the table along the way from where it was to "
        "under the hand."))


class LOCATE_CUBE(Skill[LocateCubeArgs, CubeFound]):
    """LOCATE_CUBE(object, dropped=false) -> x, y, z, corner_x, corner_y, moved (6.4:
    "locate the bottom cube again each time after the top cube was placed on it").

    Finds the cube's near bottom vertex (the corner its MVVF and SVVF bottom edges
    make against its support) near the prediction from its last known position
    (WM6, even if stale, else WM8), searching wider than PLACE_ERROR, and puts it on
    the support plane (support hypothesis). With ``dropped`` (the cube slipped out of
    the hand) it looks where the cube can have fallen (:func:`find_dropped`: where it
    was lifted, on a cube under the hand, on the table along the way carried), checks
    that what it found stands (a second vertex where a standing cube has it), takes
    the yaw from the two vertices (or the corner's sides), and after success records
    that the hand no longer holds it (WM12, WM4 and WM1 cleared, WM8 forgotten, WM10 :=
    the table or the cube it lies on, WM11 := stable on the table). After success WM6
    := the position found (WM7 fresh). A cube not found fails with
    ``perception.not_found``: the plan then knows it lost the cube. Idempotent (it
    only looks).
    """

    name = "LOCATE_CUBE"
    idempotent = True
    failure_codes = (FeatureNotFound, CameraFault)

    def command(self, args: LocateCubeArgs, ctx: SkillContext) -> CubeFound:
        world = ctx.need_world()
        obj = world.object(args.object)
        if world.held == args.object and obj.firmly_held and not args.dropped:
            raise SkillError(f"{args.object} is in the hand; LOCATE_CUBE finds cubes at rest")
        last = believed_cube(obj)
        if args.dropped:
            return find_dropped(ctx, world, args.object, last)
        bottom = support_height(world, obj.support) if obj.support else last.bottom
        cube = CubePlacement(last.x, last.y, bottom, last.size, last.yaw)
        camera = services(ctx).camera
        corner3 = np.asarray(predict_cube_edges(camera.state, cube, "bottom").corner)
        view = camera.center(corner3)
        predicted = vertex_prediction(view, cube, "bottom")
        feature, reads = seek_vertex(ctx.camera, predicted, search=RELOCATE_SEARCH,
                                     max_off=RELOCATE_OFF_PX, record=ctx.record)
        record_feature(ctx, f"bottom corner of {args.object}", view, predicted.vertex,
                        None if feature is None else feature.vertex, reads)
        if feature is None:
            raise FeatureNotFound(f"the bottom corner of {args.object} was not found where "
                                  "it was believed to be", reason="corner_not_found",
                                  object=args.object, windows_read=reads,
                                  looked_at=[[cube.x, cube.y]])
        at = to_table_frame(ctx, view, view.back_project(*feature.vertex).intersect_z(bottom),
                            bottom)
        x, y = centre_from_corner(cube, np.asarray(predicted.point), at)
        return CubeFound(x=x, y=y, z=bottom + cube.size / 2, corner_x=float(at[0]),
                         corner_y=float(at[1]), moved=math.hypot(x - last.x, y - last.y),
                         yaw=last.yaw)

    def after_success(self, args: LocateCubeArgs, result: CubeFound, world: WorldModel,
                      ctx: SkillContext) -> None:
        name = args.object
        if args.dropped:
            on = result.on or TABLE
            if world.object(name).firmly_held:
                world.set_firmly_held(name, False)
            world.set_in_hand(name, None)
            if world.held == name:
                world.clear_held()
            clear_supporting(world, name)
            world.set_support(name, on)
            if on != TABLE:  # it fell back on a cube: WM9 of that cube points at it
                world.set_supported(on, name)
            world.set_stable(name, on == TABLE)  # on a cube, rule II wants a visual check
            if world.object(name).htc_known:  # an old h.t.c. would send the arm astray
                world.forget_htc(name)  # WM6 (this find, or its top edges) stands for it
        store_found(name, result, world)
