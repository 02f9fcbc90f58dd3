"""The simulated vidicon's Gaussian blur (planexec.hw.sim.render.gaussian_blur) is
OpenCV's GaussianBlur to float rounding, for the frame's in-focus blur (edge pixels
repeated) and the layers' defocus blurs (edges mirrored), and rendering a frame no
longer imports OpenCV."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from planexec.geometry import camera as cm
from planexec.harness.camera_alone import cube, make_params
from planexec.hw.sim import render
from planexec.hw.sim.render import gaussian_blur, gaussian_kernel, render_frame
from planexec.units import INCH

ROOT = Path(__file__).resolve().parent.parent
CV2_BORDER = {"edge": cv2.BORDER_REPLICATE, "symmetric": cv2.BORDER_REFLECT}
SIGMAS = (0.15, 0.22, 0.35, 0.52, 0.77, 1.06, 1.48, 2.3, 6.0, 25.0)
"""The frame's sigma (0.35) and defocus sigmas a STACK run blurs layers with (0.15 is
the smallest applied, 25 the largest)."""


def _cv2_blur(image: np.ndarray, sigma: float, border: str) -> np.ndarray:
    k = 2 * math.ceil(3.0 * sigma) + 1
    return cv2.GaussianBlur(image, (k, k), sigma, borderType=CV2_BORDER[border])


def test_the_kernel_is_opencvs() -> None:
    for sigma in SIGMAS:
        radius = math.ceil(3.0 * sigma)
        ours = gaussian_kernel(sigma, radius)
        theirs = cv2.getGaussianKernel(2 * radius + 1, sigma, ktype=cv2.CV_64F).ravel()
        assert np.max(np.abs(ours - theirs)) < 1e-15, sigma


@pytest.mark.parametrize("border", ["edge", "symmetric"])
@pytest.mark.parametrize("sigma", SIGMAS)
def test_random_images_blur_as_opencv_blurs_them(sigma: float, border: str) -> None:
    rng = np.random.default_rng(int(sigma * 100))
    radius = math.ceil(3.0 * sigma)
    # a frame, layer-sized pieces, and pieces narrower than the kernel (a layer at the
    # frame's edge under a large defocus blur)
    for shape in ((256, 333), (109, 90), (8, 62), (37, 28), (3, 5), (1, 7), (6, 1)):
        image = rng.random(shape)
        expected = _cv2_blur(image, sigma, border)
        got = gaussian_blur(image.copy(), sigma, radius, border)
        assert got.shape == expected.shape
        assert np.max(np.abs(got - expected)) < 1e-12, (shape, sigma, border)


def test_a_stack_of_images_blurs_each_alone() -> None:
    rng = np.random.default_rng(5)
    stack = rng.random((2, 40, 31))
    got = gaussian_blur(stack.copy(), 1.3, 4, "symmetric")
    for k in range(2):
        assert np.max(np.abs(got[k] - _cv2_blur(stack[k], 1.3, "symmetric"))) < 1e-12


def _cv2_layer_blur(colour, alpha, origin, bounds, sigma, shape, work):  # by OpenCV, whole
    pad = math.ceil(3.0 * sigma)
    x0, y0 = origin
    nx0, ny0 = max(0, x0 - pad), max(0, y0 - pad)
    nx1 = min(shape[1], x0 + colour.shape[1] + pad)
    ny1 = min(shape[0], y0 + colour.shape[0] + pad)
    big = np.zeros((2, ny1 - ny0, nx1 - nx0))
    big[0, y0 - ny0:y0 - ny0 + colour.shape[0], x0 - nx0:x0 - nx0 + colour.shape[1]] = colour
    big[1, y0 - ny0:y0 - ny0 + alpha.shape[0], x0 - nx0:x0 - nx0 + alpha.shape[1]] = alpha
    return (_cv2_blur(big[0], sigma, "symmetric"), _cv2_blur(big[1], sigma, "symmetric"),
            (nx0, ny0))


def _cv2_finish(frame, blur_sigma_px):
    if blur_sigma_px >= 0.15:
        frame = _cv2_blur(frame, blur_sigma_px, "edge")
    return np.clip(frame, 0.0, 1.0, out=frame)


def test_rendered_frames_are_those_opencv_blurred(monkeypatch: pytest.MonkeyPatch) -> None:
    """Cubes in and out of focus, one cut by the frame's edge: the same frame to float
    rounding as with OpenCV's blur."""
    params = make_params()
    pan, tilt, rng = cm.centre_angles(params, (0.0, 0.0, 0.02))
    boxes = [cube("near", 0.0, 0.0), cube("far", -2.5 * INCH, 3 * INCH, size=2 * INCH, yaw=-0.4),
             cube("cut", 4.6 * INCH, -1.0 * INCH)]
    frames = []
    for focus_error in (0.0, 3 * INCH, 12 * INCH):
        foc = cm.foc_for_range(params.focal_length, rng + focus_error)
        ours = render_frame(boxes, params, pan, tilt, foc, background_volts=0.1)
        with monkeypatch.context() as m:
            m.setattr(render, "_blur", _cv2_layer_blur)
            m.setattr(render, "_finish", _cv2_finish)
            theirs = render_frame(boxes, params, pan, tilt, foc, background_volts=0.1)
        assert np.max(np.abs(ours - theirs)) < 1e-12, focus_error
        frames.append(ours)
    assert np.max(np.abs(frames[0] - frames[2])) > 0.05  # the cubes were in view, blurred
    assert frames[0][:, -1].max() > 0.3  # a cube reaches the frame's right edge


def test_rendering_a_frame_imports_no_opencv() -> None:
    code = ("import sys\n"
            "from planexec.geometry import camera as cm\n"
            "from planexec.harness.camera_alone import cube, make_params\n"
            "from planexec.hw.sim.render import render_frame\n"
            "params = make_params()\n"
            "pan, tilt, rng = cm.centre_angles(params, (0.0, 0.0, 0.02))\n"
            "foc = cm.foc_for_range(params.focal_length, rng + 0.05)\n"
            "f = render_frame([cube('a', 0.0, 0.0)], params, pan, tilt, foc,"
            " background_volts=0.1)\n"
            "assert f.max() > 0.5\n"
            "print('cv2' in sys.modules)\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"
