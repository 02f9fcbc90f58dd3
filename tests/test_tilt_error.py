"""The head's tilt error at heights (planexec.geometry.tilt_error): a drifted tilt pot
turns every view's rays alike, and what that does to a point at a height against the
table under it changes with the view, its sign too. One view's shift per height then
misplaces a cube elsewhere (the (e) of docs/envelope.md item 20); the angle does not."""

from __future__ import annotations

import numpy as np
import pytest
from eye_doubles import TRUE_CAMERA

from planexec.geometry.camera import back_project, centre_angles, foc_for_range, project
from planexec.geometry.tilt_error import (
    as_on_table,
    height_sensitivity,
    tilt_evidence,
    vertical_residual,
)
from planexec.units import INCH

CAMERA = TRUE_CAMERA.model_copy(update={"p": (0.5 * INCH, -25 * INCH, 17 * INCH)})
"""A camera as the scenes' is: 17 in above the table, 25 in off its centre."""
ERROR = 0.008  # rad: the believed tilt this much larger than the true (a drifted pot)
CUBE = 1.5 * INCH


def _believed_view(x: float, y: float) -> tuple[float, float, float]:
    """The believed head centred on (x, y) at a cube's half height (pan, tilt, foc)."""
    pan, tilt, w = centre_angles(CAMERA, (x, y, CUBE / 2))
    return pan, tilt + ERROR, foc_for_range(CAMERA.focal_length, w)


def _measured(head: tuple[float, float, float], point: np.ndarray) -> np.ndarray:
    """Where the believed head puts a true point seen on its own plane."""
    pan, tilt, foc = head
    image = project(CAMERA, point, pan, tilt - ERROR, foc)
    return np.asarray(back_project(CAMERA, *image, pan, tilt, foc)
                      .intersect_z(float(point[2])))


def _edge_ends(x: float, y: float) -> tuple[tuple[float, float, float], np.ndarray, np.ndarray]:
    head = _believed_view(x, y)
    return head, _measured(head, np.array([x, y, CUBE])), _measured(head, np.array([x, y, 0.0]))


@pytest.mark.parametrize("y", [-12 * INCH, 12 * INCH])
def test_one_vertical_edge_gives_the_tilt_error_back(y: float) -> None:
    head, top, bottom = _edge_ends(2 * INCH, y)
    evidence, info = tilt_evidence(CAMERA, *head, top, bottom)
    first = evidence / info
    assert first == pytest.approx(ERROR, rel=0.15)
    evidence, info = tilt_evidence(CAMERA, *head, top, bottom, about=first)
    assert evidence / info == pytest.approx(ERROR, rel=0.01)  # about the first estimate
    assert np.abs(vertical_residual(CAMERA, *head, top, bottom, ERROR)).max() < 1e-6


def test_a_shift_per_height_measured_near_the_camera_turns_sign_far_from_it() -> None:
    # why one cube's shift cannot serve another: a top end seen nearer the camera than
    # its bottom end near the lens is seen farther from it at the far side of the table
    gaps = []
    for y in (-22 * INCH, 14 * INCH):
        _, top, bottom = _edge_ends(0.0, y)
        gaps.append(float(top[1] - bottom[1]))
    assert gaps[0] * gaps[1] < 0.0
    assert min(abs(g) for g in gaps) > 0.002 * INCH


def test_points_at_two_heights_compare_once_the_error_is_taken_out() -> None:
    head = _believed_view(0.0, 14 * INCH)
    top = _measured(head, np.array([0.0, 14 * INCH, 2.75 * INCH]))
    table = _measured(head, np.array([0.0, 14 * INCH, 0.0]))
    assert np.hypot(*(top - table)[:2]) > 0.03 * INCH  # what the check would have shared
    fixed = as_on_table(CAMERA, *head, top, ERROR)
    assert fixed == pytest.approx(table[:2], abs=1e-6)
    assert as_on_table(CAMERA, *head, top, 0.0) == pytest.approx(top[:2], abs=1e-9)
    reach = height_sensitivity(CAMERA, *head, top, 0.0, ERROR)
    assert reach * ERROR == pytest.approx(float(np.hypot(*(top - table)[:2])), rel=0.1)
