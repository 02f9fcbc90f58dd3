"""A face seen edge-on (docs/envelope.md, "Findings", item 3): a stack's two near
corners taken at the same end of the MVVF."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planexec.perception.edges import CubePlacement, corner_towards


def test_the_corner_towards_another_cubes_near_faces_is_at_their_end():
    # B's near faces: -y and +x (inward normals +y, -x): its near corner is at +x, -y
    inward = np.array([[0.0, 1.0], [-1.0, 0.0]])
    a = CubePlacement(0.0, 0.0, 0.0, 2.0, math.radians(5.0))
    x, y = corner_towards(a, inward)
    assert x > 0.9 and y < -0.9      # A's own vertex at that end, turned with A's yaw
    assert math.hypot(x, y) == pytest.approx(math.sqrt(2.0))


def test_a_stack_with_its_faces_seen_edge_on_is_measured_at_one_corner_and_stands():
    # placement family seed 4: B's face 0.04 deg from edge-on and A held at B's yaw. The
    # held cube's near corner was chosen from each view by which side face was visible;
    # it went from one end of A's MVVF to the other between two measurements (its
    # offset from A's centre -0.38 in, then +0.80 in, along x) while B's corner stayed:
    # the loop's corrections (0.58 in, 1.18 in) carried A off B, (d). Now A's corner is
    # the one at the end B's near faces define, as the evaluator pairs them: (a)
    from planexec.session import run_trial

    trial = run_trial("stack", family="placement", seed=4)
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
    assert max(abs(e) for e in trial.data["truth"]["final_error_in"]) < 0.1


def test_a_stacks_faces_stay_those_stored_when_first_needed():
    # B's SVVF edge-on from the lens centred on it: from views a few inches to either
    # side the lens stands round one way or the other, and the other side face is the
    # SVVF. Once WM14 stores the faces (PLACE_ERROR's first measurement on B), the
    # target is at their end from every view: one task's offsets along the same faces
    from eye_doubles import TRUE_CAMERA

    from planexec.geometry.camera import centre_angles, foc_for_range, lens_centre
    from planexec.perception.predict import View
    from planexec.skills.placement import PLACE_ERROR, judged_faces, stored_normals
    from planexec.units import INCH
    from planexec.world import WorldModel

    def view_on(x: float, y: float, z: float) -> View:
        pan, tilt, w = centre_angles(TRUE_CAMERA, (x, y, z))
        return View(TRUE_CAMERA, pan, tilt, foc_for_range(TRUE_CAMERA.focal_length, w))

    size, x, y = 1.5 * INCH, 0.0, 2.0 * INCH
    centred = view_on(x, y, size / 2)
    lens = lens_centre(TRUE_CAMERA, centred.pan, centred.tilt)
    bearing = math.atan2(lens[1] - y, lens[0] - x)
    yaw = (bearing + math.pi / 4) % (math.pi / 2) - math.pi / 4   # a face square to it
    world = WorldModel.from_objects([{"name": "B", "size": size, "ctc_status": "fresh",
                                      "ctc": {"x": x, "y": y, "z": size / 2, "yaw": yaw}}])
    b = CubePlacement(x, y, 0.0, size, yaw)
    left, right = view_on(x - 6 * INCH, y, size / 2), view_on(x + 6 * INCH, y, size / 2)
    seen = [judged_faces(world, "B", b, v) for v in (left, right)]
    assert not np.allclose(seen[0], seen[1])          # the SVVF changes with the view
    offset = (0.125 * INCH, 0.25 * INCH)
    apart = [PLACE_ERROR.target_of("B", offset, world, v).point for v in (left, right)]
    assert math.dist(*apart) > 0.2 * INCH             # and with it the target
    with world.transaction("test", "after_success"):
        world.set_normals("B", stored_normals(seen[0]))
    kept = [judged_faces(world, "B", b, v) for v in (left, right)]
    assert np.allclose(kept[0], seen[0]) and np.allclose(kept[1], seen[0])
    same = [PLACE_ERROR.target_of("B", offset, world, v).point for v in (left, right)]
    assert math.dist(*same) < 1e-9
    assert math.dist(same[0], apart[0]) < 1e-9
