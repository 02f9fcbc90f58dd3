"""Image synthesis: geometry against the camera model, occlusion, antialiasing, blur."""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
import pytest

from planexec.geometry import camera as cm
from planexec.harness.camera_alone import CUBE_VOLTS, cube, make_params
from planexec.hw.sim.render import (
    RenderBox,
    blurred_part,
    gaussian_blur,
    polygon_coverage,
    render_frame,
    save_frame_png,
)
from planexec.units import INCH

BG = 0.1


def aimed(point: tuple = (0.0, 0.0, 0.02), focus_error: float = 0.0):
    params = make_params()
    pan, tilt, rng = cm.centre_angles(params, point)
    return params, pan, tilt, cm.foc_for_range(params.focal_length, rng + focus_error)


def sharp(boxes: list[RenderBox], **kw: object) -> np.ndarray:
    params, pan, tilt, foc = aimed()
    return render_frame(boxes, params, pan, tilt, foc, background_volts=BG,
                        blur_sigma_px=0.0, defocus=False, **kw)


@pytest.mark.parametrize(("x0", "angle"), [(100.3, 0.0), (57.77, 0.2), (200.01, -0.6),
                                           (150.5, 0.9)])
def test_half_plane_coverage_puts_the_edge_where_it_is(x0: float, angle: float) -> None:
    """Summing a row's coverage recovers the edge's x to 0.01 px at any slope."""
    t = math.tan(angle)
    poly = np.array([[-50, -50], [x0 + t * (-50 - 40), -50], [x0 + t * (130 - 40), 130],
                     [-50, 130]], dtype=float)
    cov = polygon_coverage(poly, 0, 0, 333, 80)
    rows = np.arange(20, 60)
    est = cov[rows].sum(axis=1) - 0.5  # pixel j spans [j - 0.5, j + 0.5]
    np.testing.assert_allclose(est, x0 + t * (rows - 40), atol=0.01)


def test_square_area_is_exact() -> None:
    c, s = math.cos(0.4), math.sin(0.4)
    sq = np.array([[-20, -20], [20, -20], [20, 20], [-20, 20]]) @ np.array([[c, s], [-s, c]])
    cov = polygon_coverage(sq + [60.3, 50.7], 0, 0, 120, 100)
    assert cov.sum() == pytest.approx(1600.0, rel=2e-3)


def test_cube_corner_lands_where_the_true_camera_projects_it() -> None:
    """The top face's near vertical edge crosses 50 % where the model says (A.2)."""
    params, pan, tilt, foc = aimed()
    box = cube("B", 0.0, 0.0, yaw=0.0, volts=(0.6,) * 6)
    frame = sharp([box])
    corners = box.corners()
    # the -x,-y vertical edge at mid height: scan a row across it
    mid = np.array([corners[0], corners[1]]).mean(axis=0)  # (-x, -y) bottom/top average
    xi, yi = cm.project(params, mid, pan, tilt, foc)
    row = frame[round(yi)]
    # the edge's x on that row, from the model: interpolate between the two corners
    lo, hi = cm.project(params, corners[0], pan, tilt, foc), cm.project(
        params, corners[1], pan, tilt, foc)
    frac = (round(yi) - lo[1]) / (hi[1] - lo[1])
    edge_x = lo[0] + frac * (hi[0] - lo[0])
    j = int(math.floor(edge_x))
    # coverage of pixel j + 1 over the light side: the step sits at edge_x
    cov = (row[j - 2:j + 4] - BG) / (0.6 - BG)
    est = j - 2 + (1.0 - cov).sum() - 0.5
    assert est == pytest.approx(edge_x, abs=0.05)
    assert row[j - 3] == pytest.approx(BG)
    assert row[j + 4] == pytest.approx(0.6)


def test_visible_faces_only_top_seen_from_above() -> None:
    params, pan, tilt, foc = aimed()
    box = cube("B", 0.0, 0.0, yaw=0.0)
    frame = sharp([box])
    top = box.centre + [0, 0, 0.75 * INCH]
    front = box.centre - [0, 0.75 * INCH, 0]
    for point, volts in ((top, CUBE_VOLTS[4]), (front, CUBE_VOLTS[3])):
        x, y = cm.project(params, point, pan, tilt, foc)
        assert frame[round(y), round(x)] == pytest.approx(volts)


def test_nearer_cube_hides_the_farther_one() -> None:
    params, pan, tilt, foc = aimed()
    far = cube("far", 0.0, 0.06, volts=(0.3,) * 6)
    near = cube("near", 0.0, -0.01, volts=(0.8,) * 6)
    for order in ([far, near], [near, far]):
        frame = sharp(order)
        x, y = cm.project(params, near.centre, pan, tilt, foc)
        assert frame[round(y), round(x)] == pytest.approx(0.8)


def test_stacked_cube_is_drawn_over_the_one_below() -> None:
    params, pan, tilt, foc = aimed()
    bottom = cube("B", 0.0, 0.0, yaw=0.0, volts=(0.3,) * 6)
    top = cube("A", 0.0, 0.0, size=1.25 * INCH, z0=1.5 * INCH, yaw=0.0, volts=(0.8,) * 6)
    frame = sharp([top, bottom])
    # the top cube's front face bottom edge midpoint, just above it
    p = top.centre + [0, -0.625 * INCH, -0.5 * INCH]
    x, y = cm.project(params, p, pan, tilt, foc)
    assert frame[round(y), round(x)] == pytest.approx(0.8)


def test_no_dark_seam_between_faces_of_one_cube() -> None:
    """Shared edges add to full coverage: the table does not bleed through."""
    params, pan, tilt, foc = aimed()
    box = cube("B", 0.0, 0.0, yaw=0.4)
    frame = sharp([box])
    corners = box.corners()
    # the vertical edge between the visible -y and -x faces (corners 0 bottom / 1 top)
    for t in np.linspace(0.2, 0.8, 7):
        point = corners[0] + t * (corners[1] - corners[0])
        x, y = cm.project(params, point, pan, tilt, foc)
        v = frame[round(y), int(math.floor(x)):int(math.floor(x)) + 2]
        assert np.all(v >= min(CUBE_VOLTS[1], CUBE_VOLTS[3]) - 1e-9)


def test_lighting_scales_face_volts_and_saturates() -> None:
    params, pan, tilt, foc = aimed()
    box = cube("B", 0.0, 0.0, yaw=0.0)
    x, y = cm.project(params, box.centre + [0, 0, 0.75 * INCH], pan, tilt, foc)
    dim = sharp([box], lighting=0.5)
    bright = sharp([box], lighting=2.0)
    assert dim[round(y), round(x)] == pytest.approx(0.45)
    assert bright[round(y), round(x)] == pytest.approx(1.0)


def _sharpness(frame: np.ndarray) -> float:
    """Gradient energy: blur can only lower it (whatever the edges' sub-pixel phase)."""
    return float((np.diff(frame, axis=0) ** 2).sum() + (np.diff(frame, axis=1) ** 2).sum())


def test_defocus_blur_grows_with_focus_error() -> None:
    box = cube("B", 0.0, 0.0)
    grads = []
    for err in (0.0, 2 * INCH, 5 * INCH):
        params, pan, tilt, foc = aimed(focus_error=err)
        grads.append(_sharpness(render_frame([box], params, pan, tilt, foc,
                                                background_volts=BG)))
    assert grads[0] > 1.2 * grads[1] > 1.5 * grads[2]


def test_blurred_frame_keeps_the_mean_volts() -> None:
    """Blur spreads light, it does not make or lose it (far from the frame border)."""
    box = cube("B", 0.0, 0.0)
    params, pan, tilt, foc = aimed()
    sharp_f = render_frame([box], params, pan, tilt, foc, background_volts=BG)
    params, pan, tilt, foc = aimed(focus_error=2 * INCH)
    blurred = render_frame([box], params, pan, tilt, foc, background_volts=BG)
    assert blurred.mean() == pytest.approx(sharp_f.mean(), rel=0.02)


def test_empty_scene_is_the_table() -> None:
    params, pan, tilt, foc = aimed()
    frame = render_frame([], params, pan, tilt, foc, background_volts=0.12)
    assert frame.shape == (256, 333)
    np.testing.assert_allclose(frame, 0.12)


def test_box_behind_the_camera_is_not_drawn() -> None:
    params, pan, tilt, foc = aimed()
    behind = cube("behind", 0.0, -1.6, z0=0.6)
    np.testing.assert_allclose(sharp([behind]), BG)


def test_save_frame_png_writes_a_picture_with_overlays(tmp_path: Path) -> None:
    params, pan, tilt, foc = aimed()
    frame = sharp([cube("B", 0.0, 0.0)])
    out = save_frame_png(frame, tmp_path / "snap" / "f.png",
                         overlays=[(166.0, 128.0), np.array([[10, 10], [50, 40]])])
    img = cv2.imread(str(out))
    assert img.shape == (512, 666, 3)
    red = (img[:, :, 2] > 200) & (img[:, :, 1] < 50)
    assert red[2 * 128, 2 * 166 - 3:2 * 166 + 4].any()
    gray = cv2.imread(str(save_frame_png(frame, tmp_path / "g.png", scale=1)),
                      cv2.IMREAD_GRAYSCALE)
    assert gray[0, 0] == round(BG * 255)


def test_bad_overlay_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="overlay"):
        save_frame_png(np.zeros((256, 333)), tmp_path / "x.png", overlays=[np.zeros(3)])


def test_slightly_interpenetrating_boxes_are_still_ordered() -> None:
    """Physics contacts overlap by a fraction of a millimetre. A cube standing on the far
    part of a wide plate is nearer the camera than the plate there, though the plate's
    centre is nearer: only the separating plane (with contact slack) orders them right."""
    params, pan, tilt, foc = aimed()
    plate = RenderBox("plate", np.array([0.0, 0.0, 0.1 * INCH]), np.eye(3),
                      np.array([3.0, 3.0, 0.1]) * INCH, (0.3,) * 6)
    on_plate = cube("A", 0.0, 2.2 * INCH, size=1.25 * INCH, z0=0.2 * INCH - 4e-4, yaw=0.0,
                    volts=(0.8,) * 6)
    eye = cm.lens_centre(params, pan, tilt)
    assert np.linalg.norm(plate.centre - eye) < np.linalg.norm(on_plate.centre - eye)
    # a point on the cube's front face just above the plate
    p = on_plate.centre + [0, -0.625 * INCH, -0.55 * INCH]
    x, y = cm.project(params, p, pan, tilt, foc)
    for order in ([plate, on_plate], [on_plate, plate]):
        assert sharp(order)[round(y), round(x)] == pytest.approx(0.8)


def _region_scene() -> list[RenderBox]:
    """Cubes overlapping each other (one stacked), one cut by the frame's right edge, one
    near its top-left corner, one behind the camera (culled)."""
    return [cube("B", 0.0, 0.0, yaw=0.2), cube("A", 0.005, 0.0, size=1.25 * INCH,
                                                z0=1.5 * INCH, yaw=-0.3, volts=(0.85,) * 6),
            cube("near", 0.02, -0.03, size=1.0 * INCH, yaw=0.9, volts=(0.6,) * 6),
            cube("cut", 4.6 * INCH, -1.0 * INCH), cube("corner", -4.4 * INCH, 3.6 * INCH),
            cube("behind", 0.0, -1.6, z0=0.6)]


def _rects_around(points: np.ndarray, shape: tuple[int, int]) -> list[tuple[int, int, int, int]]:
    """18 x 18 rectangles centred on image points (clipped into the frame)."""
    lines, samples = shape
    out = []
    for x, y in points:
        x0 = min(max(0, round(x) - 9), samples - 18)
        y0 = min(max(0, round(y) - 9), lines - 18)
        out.append((x0, y0, x0 + 18, y0 + 18))
    return out


@pytest.mark.parametrize("focus_error", [0.0, 1.5 * INCH, 4 * INCH, 14 * INCH, -20 * INCH,
                                         -28 * INCH])  # sigma 0 to 25 px (the cap)
def test_a_region_is_the_full_frames_pixels_to_the_bit(focus_error: float) -> None:
    """Rendering only a rectangle (a window read's) gives exactly the full frame's volts
    there: windows on defocused cube corners (the blur crossing their edges), at the
    frame's corners and edges, thin strips, the whole frame."""
    params, pan, tilt, foc = aimed(focus_error=focus_error)
    boxes = _region_scene()
    full = render_frame(boxes, params, pan, tilt, foc, background_volts=BG)
    lines, samples = full.shape
    corners = np.concatenate([cm.project_points(params, b.corners(), pan, tilt, foc)[0]
                              for b in boxes[:5]])
    rects = _rects_around(corners, full.shape) + [
        (0, 0, 18, 18), (samples - 18, 0, samples, 18), (0, lines - 18, 18, lines),
        (samples - 18, lines - 18, samples, lines), (samples - 1, 0, samples, lines),
        (0, 100, samples, 101), (150, 0, 151, 1), (0, 0, samples, lines)]
    crossed = 0
    for x0, y0, x1, y1 in rects:
        part = render_frame(boxes, params, pan, tilt, foc, background_volts=BG,
                            region=(x0, y0, x1, y1))
        want = full[y0:y1, x0:x1]
        assert part.shape == want.shape
        assert np.array_equal(part, want), ((x0, y0, x1, y1), np.abs(part - want).max())
        crossed += np.ptp(want) > 0.1
    assert crossed >= 20  # most windows see edges, not bare table


def test_regions_of_unblurred_and_empty_frames_are_exact_too() -> None:
    params, pan, tilt, foc = aimed(focus_error=3 * INCH)
    for boxes, kw in (([], {}), (_region_scene(), {"defocus": False}),
                      (_region_scene(), {"blur_sigma_px": 0.0})):
        full = render_frame(boxes, params, pan, tilt, foc, background_volts=BG, **kw)
        for rect in ((0, 0, 18, 18), (157, 119, 175, 137), (320, 240, 333, 256)):
            part = render_frame(boxes, params, pan, tilt, foc, background_volts=BG,
                                region=rect, **kw)
            assert np.array_equal(part, full[rect[1]:rect[3], rect[0]:rect[2]])


def test_a_region_off_the_frame_is_refused() -> None:
    params, pan, tilt, foc = aimed()
    for rect in ((-1, 0, 18, 18), (320, 240, 334, 256), (10, 10, 10, 20)):
        with pytest.raises(ValueError, match="region"):
            render_frame([], params, pan, tilt, foc, background_volts=BG, region=rect)


@pytest.mark.parametrize(("sigma", "border"), [(0.35, "edge"), (3.0, "symmetric"),
                                               (25.0, "symmetric"), (9.0, "edge")])
def test_blurring_part_of_an_image_gives_the_whole_blurs_pixels_to_the_bit(
        sigma: float, border: str) -> None:
    """Radius 2 to 75 (beyond the image: repeated mirroring), on colour-and-alpha stacks
    of odd sizes, parts at the corners, inside and the whole."""
    rng = np.random.default_rng(11)
    radius = math.ceil(3 * sigma)
    for shape in ((2, 40, 31), (2, 130, 171), (57, 64)):
        image = rng.random(shape)
        whole = gaussian_blur(image.copy(), sigma, radius, border)
        lines, samples = shape[-2:]
        for part in ((0, 0, 5, 7), (samples - 18, lines - 18, samples, lines), (3, 9, 21, 27),
                     (0, lines - 1, samples, lines), (0, 0, samples, lines)):
            x0, y0, x1, y1 = part
            got = blurred_part(image, sigma, radius, border, part)
            assert np.array_equal(got, whole[..., y0:y1, x0:x1]), (shape, part)
