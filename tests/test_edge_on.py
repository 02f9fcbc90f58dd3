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
