"""Edge location for placing and stacking (5.3 e-f, 5.4 b, e) on rendered cubes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from eye_doubles import TRUE_CAMERA

from planexec.errors import FeatureNotFound
from planexec.geometry.camera import centre_angles, foc_for_range
from planexec.geometry.frames import HandPose
from planexec.hw.sim.render import RenderBox, render_frame
from planexec.perception import ArrayImage
from planexec.perception.edges import (
    CubePlacement,
    ImageLine,
    held_cube,
    locate_cube_corner,
    predict_cube_edges,
    visible_faces,
)
from planexec.perception.predict import View, image_of
from planexec.units import INCH

FACES_A = (0.62, 0.50, 0.70, 0.82, 0.95, 0.30)
FACES_B = (0.58, 0.46, 0.66, 0.76, 0.90, 0.28)
B = CubePlacement(0.02, 0.05, 0.0, 1.5 * INCH, math.radians(-12))


def box(c: CubePlacement, faces: tuple[float, ...] = FACES_A) -> RenderBox:
    ca, sa = math.cos(c.yaw), math.sin(c.yaw)
    rot = np.array([[ca, -sa, 0.0], [sa, ca, 0.0], [0.0, 0.0, 1.0]])
    return RenderBox("cube", np.array([c.x, c.y, c.bottom + c.size / 2]), rot,
                     np.full(3, c.size / 2), faces)  # type: ignore[arg-type]


def view_on(x: float, y: float, z: float) -> View:
    pan, tilt, w = centre_angles(TRUE_CAMERA, (x, y, z))
    return View(TRUE_CAMERA, pan, tilt, foc_for_range(TRUE_CAMERA.focal_length, w))


def picture(view: View, cubes: list[RenderBox], seed: int) -> ArrayImage:
    volts = render_frame(cubes, TRUE_CAMERA, view.pan, view.tilt, view.foc,
                         background_volts=0.1)
    return ArrayImage(volts, noise=1 / 60, seed=seed)


def moved(c: CubePlacement, dx: float, dy: float) -> CubePlacement:
    return CubePlacement(c.x + dx, c.y + dy, c.bottom, c.size, c.yaw)


# ------------------------------------------------------------------ geometry


def test_the_most_visible_face_is_the_one_turned_to_the_camera() -> None:
    faces = visible_faces(B, TRUE_CAMERA.p)
    assert len(faces) == 2
    normals = [B.face_normal(k) for k in faces]
    assert normals[0][1] < -0.9          # the camera is off the -y edge
    edges = predict_cube_edges(view_on(B.x, B.y, 0.0), B, "bottom")
    assert edges.corner is not None and edges.corner[2] == 0.0
    # both predicted edges end at the shared corner's image
    corner = image_of(view_on(B.x, B.y, 0.0), edges.corner)
    assert all(min(math.dist(corner, e) for e in ln.ends) < 1e-9 for ln in edges.lines)


def test_image_lines_intersect_and_compare() -> None:
    a = ImageLine((0.0, 1.0), (1.0, 0.0))
    b = ImageLine((3.0, -5.0), (0.0, 1.0))
    assert a.intersect(b) == pytest.approx((3.0, 1.0))
    assert a.same_as(ImageLine((10.0, 2.0), (0.999, 0.04)))
    assert not a.same_as(ImageLine((10.0, 3.0), (1.0, 0.0)))
    with pytest.raises(ValueError, match="parallel"):
        a.intersect(ImageLine((0.0, 5.0), (-1.0, 0.0)))


def test_held_cube_follows_the_hand() -> None:
    cube = held_cube(HandPose(0.1, 0.2, 0.05, yaw=math.pi / 2), 1.25 * INCH, 0.0,
                     offset_along_mark=0.01)
    assert (cube.x, cube.y, cube.yaw) == pytest.approx((0.09, 0.2, math.pi / 2))


# ------------------------------------------------------------------ location


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("level", ["bottom", "top"])
def test_a_displaced_cube_corner_is_located_in_the_table_frame(level: str, seed: int) -> None:
    believed = B
    true = moved(B, 0.25 * INCH, -0.2 * INCH)
    view = view_on(B.x, B.y, B.size / 2)
    found = locate_cube_corner(picture(view, [box(true)], seed), view, believed,
                               level)  # type: ignore[arg-type]
    truth = predict_cube_edges(view, true, level).corner  # type: ignore[arg-type]
    assert truth is not None
    assert math.dist(found.image_corner, image_of(view, truth)) < 1.2
    assert np.linalg.norm(found.corner - np.asarray(truth)) < 0.05 * INCH
    assert found.corner[2] == pytest.approx(true.height(level))  # type: ignore[arg-type]


def test_the_hand_mark_correction_moves_the_search() -> None:
    """5.3 e: the prediction corrected by the hand-mark's image error."""
    true = moved(B, 0.6 * INCH, 0.0)                 # about 18 raster units off
    view = view_on(B.x, B.y, 0.0)
    shift = np.subtract(image_of(view, predict_cube_edges(view, true, "bottom").corner),
                        image_of(view, predict_cube_edges(view, B, "bottom").corner))
    found = locate_cube_corner(picture(view, [box(true)], 3), view, B, "bottom",
                               correction=(float(shift[0]), float(shift[1])))
    truth = predict_cube_edges(view, true, "bottom").corner
    assert np.linalg.norm(found.corner - np.asarray(truth)) < 0.05 * INCH


def test_no_edge_in_view_fails_with_the_reason() -> None:
    view = view_on(B.x, B.y, 0.0)
    empty = ArrayImage(np.full((256, 333), 0.1), noise=1 / 60, seed=4)
    with pytest.raises(FeatureNotFound) as info:
        locate_cube_corner(empty, view, B, "bottom")
    assert info.value.details["reason"] == "edge_not_found"


# ------------------------------------------------------------ stacking (5.4 e)


def stack(back: float) -> tuple[CubePlacement, CubePlacement]:
    """Cube A (1.25 in) on B, set back by ``back`` from B's most visible face."""
    n = B.face_normal(visible_faces(B, TRUE_CAMERA.p)[0])
    a = CubePlacement(B.x - n[0] * back, B.y - n[1] * back, B.size, 1.25 * INCH, B.yaw)
    return a, moved(a, 0.08 * INCH, -0.06 * INCH)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_top_cubes_edges_are_chosen_over_the_bottom_cubes(seed: int) -> None:
    view = view_on(B.x, B.y, B.size)
    tfbc = locate_cube_corner(picture(view, [box(B, FACES_B)], seed), view, B, "top")
    a, believed_a = stack(0.3 * INCH)
    both = picture(view, [box(B, FACES_B), box(a)], seed + 10)
    found = locate_cube_corner(both, view, believed_a, "bottom", exclude=tfbc.lines)
    truth = predict_cube_edges(view, a, "bottom").corner
    assert truth is not None
    assert math.dist(found.image_corner, image_of(view, truth)) < 1.0
    assert all(not ln.same_as(e) for ln in found.lines for e in tfbc.lines)


def test_the_bottom_cubes_top_edges_are_not_read_into_the_top_cubes() -> None:
    """Even without step (b)'s lines: the top cube's bottom edges lie 3 raster units from
    the bottom cube's top edges at 0.08 V, and a subpixel position read off its span
    (another edge's, between levels not its own) is dropped, so the edges found are the
    top cube's (keeping them took their fits 3-5 raster units off)."""
    view = view_on(B.x, B.y, B.size)
    a, believed_a = stack(0.3 * INCH)
    truth = image_of(view, predict_cube_edges(view, a, "bottom").corner)  # type: ignore[arg-type]
    errors = [math.dist(locate_cube_corner(picture(view, [box(B, FACES_B), box(a)], s), view,
                                           believed_a, "bottom").image_corner, truth)
              for s in range(5)]
    assert max(errors) < 1.0


# ------------------------------------------------------------- on the simulator


@pytest.mark.parametrize("seed", [0, 1])
def test_cube_corners_on_the_simulator_match_the_true_image(seed: int) -> None:
    """5.4 b on the DART scene: the believed model predicts, truth only scores."""
    from planexec.bundled import DEFAULT_SCENE
    from planexec.harness.views import sim_cube_views
    from planexec.hw.sim import Simulator

    sim = Simulator.from_scene(DEFAULT_SCENE, seed=seed)
    for name in ("A", "B"):
        cube, state, true, true_view = sim_cube_views(sim, name)
        for level in ("top", "bottom"):
            found = locate_cube_corner(sim.camera, state, cube, level)  # type: ignore[arg-type]
            truth = predict_cube_edges(true_view, true, level).corner  # type: ignore[arg-type]
            assert truth is not None
            assert math.dist(found.image_corner, image_of(true_view, truth)) < 1.0
