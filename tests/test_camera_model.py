"""The appendix A camera model: round trips, centring, pots, focus and depth of field."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

from planexec.geometry import camera as cm
from planexec.units import INCH


def make_params(swing: str = "1.5 deg") -> cm.CameraParams:
    """A head like the thesis': off the -y edge, 25 in up, 2 in lens, ~30 in range."""
    return cm.CameraParams(
        p=("0.5 in", "-30 in", "25 in"), swing=swing, dp=("0.3 in", "-1.5 in", "3 in"),
        pan_pot_offset=-2.0, pan_pot_scale="0.5 mrad", tilt_pot_offset=0.1,
        tilt_pot_scale="0.4 mrad", focus_offset="1.9 in", focus_scale="0.001 in",
        kx="600 / in", ky="590 / in", focal_length="2 in")


TABLE_POINTS = [(0.0, 0.0, 0.0), (0.1, 0.05, 0.0), (-0.2, 0.3, 0.0), (0.15, -0.25, 0.0)]
OFF_TABLE = [(0.0, 0.0, 0.04), (0.1, 0.05, 0.0381), (-0.2, 0.3, 0.12)]


def test_quantities_are_parsed_to_si() -> None:
    p = make_params()
    assert p.p[1] == pytest.approx(-30 * INCH)
    assert p.swing == pytest.approx(math.radians(1.5))
    assert p.kx == pytest.approx(600 / INCH)
    assert p.focal_length == pytest.approx(0.0508)


def test_unknown_key_is_rejected() -> None:
    with pytest.raises(ValidationError):
        cm.CameraParams(**make_params().model_dump(), lense=2)


def test_bad_resolution_string_is_rejected() -> None:
    with pytest.raises(ValidationError, match="600 / in"):
        cm.CameraParams(**{**make_params().model_dump(), "kx": "600 furlongs"})


def test_rotation_is_orthonormal_right_handed() -> None:
    r = cm.rotation(-1.6, 0.6, 0.03)
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-15)
    assert np.linalg.det(r) == pytest.approx(1.0)


@pytest.mark.parametrize("point", TABLE_POINTS)
def test_col_matrix_agrees_with_direct_projection_on_table(point: tuple) -> None:
    p = make_params()
    pan, tilt, foc = -1.58, 0.62, 0.054
    assert cm.project_table_point(p, point[0], point[1], pan, tilt, foc) == pytest.approx(
        cm.project(p, point, pan, tilt, foc), abs=1e-9)


@pytest.mark.parametrize("point", OFF_TABLE)
def test_off_table_point_projects_through_lens_centre(point: tuple) -> None:
    """A.2: cut the line through the point and the lens centre with the table, then COL."""
    p = make_params()
    pan, tilt, foc = -1.58, 0.62, 0.054
    c = cm.lens_centre(p, pan, tilt)
    b = np.asarray(point)
    t = c[2] / (c[2] - b[2])
    on_table = c + t * (b - c)
    assert cm.project(p, point, pan, tilt, foc) == pytest.approx(
        cm.project_table_point(p, on_table[0], on_table[1], pan, tilt, foc), abs=1e-9)


@pytest.mark.parametrize("point", TABLE_POINTS + OFF_TABLE)
def test_project_then_back_project_onto_plane_round_trips(point: tuple) -> None:
    p = make_params()
    pan, tilt, foc = -1.58, 0.62, 0.054
    xi, yi = cm.project(p, point, pan, tilt, foc)
    back = cm.image_to_table(p, xi, yi, pan, tilt, foc, height=point[2])
    np.testing.assert_allclose(back, point, atol=1e-9)


def test_back_projection_onto_a_tilted_plane() -> None:
    p = make_params()
    pan, tilt, foc = -1.58, 0.62, 0.054
    point = np.array([0.02, 0.07, 0.03])
    normal = np.array([0.3, -0.2, 0.9])
    ray = cm.back_project(p, *cm.project(p, point, pan, tilt, foc), pan, tilt, foc)
    np.testing.assert_allclose(ray.intersect_plane(normal, float(normal @ point)), point,
                               atol=1e-9)


def test_plane_behind_camera_is_refused() -> None:
    p = make_params()
    ray = cm.back_project(p, 166.0, 10.0, -1.58, 0.62, 0.054)
    with pytest.raises(ValueError, match="behind"):
        ray.intersect_z(2.0)


def test_point_behind_camera_is_refused() -> None:
    p = make_params()
    with pytest.raises(ValueError, match="behind"):
        cm.project(p, (0.0, -1.5, 0.6), -1.58, 0.62, 0.054)


def test_scan_line_skew_follows_int21() -> None:
    """Moving a point right in the image by 333 samples moves it up one line (4.2.3 d)."""
    p = make_params(swing="0 deg")
    foc = 0.054
    d = cm.image_to_camera_direction(p, p.pp1 + 100.0, p.pp2, foc)
    assert d[1] == pytest.approx(100.0 / 333 / (foc * p.ky))


@pytest.mark.parametrize("swing", ["0 deg", "1.5 deg", "-2 deg"])
@pytest.mark.parametrize("point", TABLE_POINTS + OFF_TABLE)
def test_centring_puts_point_at_principal_point(swing: str, point: tuple) -> None:
    p = make_params(swing)
    pan, tilt, wc = cm.centre_angles(p, point)
    foc = cm.foc_for_range(p.focal_length, wc)
    assert cm.project(p, point, pan, tilt, foc) == pytest.approx((p.pp1, p.pp2), abs=1e-9)
    assert wc == pytest.approx(cm.to_camera(p, point, pan, tilt)[2], abs=1e-12)


def test_thesis_closed_form_is_exact_without_swing_and_close_with_it() -> None:
    point = (0.1, 0.05, 0.0)
    p0 = make_params("0 deg")
    pan, tilt, _ = cm.centre_angles(p0, point, exact=False)
    foc = 0.054
    assert cm.project(p0, point, pan, tilt, foc) == pytest.approx((p0.pp1, p0.pp2), abs=1e-9)
    p2 = make_params("1.5 deg")
    pan, tilt, _ = cm.centre_angles(p2, point, exact=False)
    xi, yi = cm.project(p2, point, pan, tilt, foc)
    assert 0.05 < math.hypot(xi - p2.pp1, yi - p2.pp2) < 5.0


@pytest.mark.parametrize(("pan", "tilt"), [(-1.6, 0.6), (-1.2, 0.3), (0.0, 0.0)])
def test_pots_and_angles_are_inverse(pan: float, tilt: float) -> None:
    p = make_params()
    assert cm.pots_to_angles(p, *cm.angles_to_pots(p, pan, tilt)) == pytest.approx((pan, tilt))


def test_focus_pot_round_trip_through_range() -> None:
    p = make_params()
    pot = cm.focus_pot_for_range(p, 30 * INCH)
    assert cm.range_for_focus_pot(p, pot) == pytest.approx(30 * INCH)


def test_depth_of_field_of_2in_lens_at_30in_matches_thesis() -> None:
    """Appendix B: 'at 30 inches the depth of field of the 2 inch lens is .6 inch'."""
    dof = cm.depth_of_field(30 * INCH, 2 * INCH)
    assert dof / INCH == pytest.approx(0.525)
    assert 0.5 < dof / INCH < 0.65


def test_refocus_20_to_50in_with_2in_lens_takes_11_5_s() -> None:
    """A.1 CHNG_FOCUS: the vidicon moves at .012 in/s; 20 -> 50 in takes 11.5 s."""
    travel = cm.foc_for_range(2 * INCH, 20 * INCH) - cm.foc_for_range(2 * INCH, 50 * INCH)
    assert travel / (0.012 * INCH) == pytest.approx(11.5, abs=0.1)


def test_cannot_focus_inside_focal_length() -> None:
    with pytest.raises(ValueError, match="cannot focus"):
        cm.foc_for_range(0.05, 0.04)


def test_blur_is_zero_in_focus_and_grows_with_focus_error() -> None:
    p = make_params()
    foc = cm.foc_for_range(p.focal_length, 30 * INCH)
    assert cm.blur_diameter(p, foc, 30 * INCH) == pytest.approx(0.0, abs=1e-12)
    near = cm.blur_diameter(p, foc, 29 * INCH)
    far = cm.blur_diameter(p, foc, 27 * INCH)
    assert 0.0 < near < far
    # one DOFREQ of range error gives a circle of about half a raster unit (appendix B)
    dof = cm.depth_of_field(30 * INCH, p.focal_length, cell=1 / p.kx)
    assert cm.blur_diameter(p, foc, 30 * INCH + dof) == pytest.approx(1.0, rel=0.1)


def test_with_lens_changes_only_focal_length() -> None:
    p = make_params()
    q = p.with_lens(1 * INCH)
    assert q.focal_length == pytest.approx(INCH)
    assert q.model_dump(exclude={"focal_length"}) == p.model_dump(exclude={"focal_length"})
