"""Image synthesis for the simulated vidicon (thesis 2.1.2, appendix A, appendix B).

The frame is 256 lines x 333 samples of video volts, made from the true scene:
boxes (cubes, fingers, hand-marks, palm) whose visible faces are projected
through the TRUE camera model (geometry.camera, A.2) and composited in
depth order over the dark table.

Antialiasing is analytic: for each pixel and each edge of a projected face the
covered fraction of the unit pixel square by the edge's half-plane is exact
(the CDF of the trapezoid that projects the square onto the edge normal); a
face's coverage is the product over its edges (exact away from vertices). So
an edge's position recovered from the intensities is unbiased to ~0.01 px,
which the corner-finder's sub-pixel targets need. Faces of one box are summed
into a layer (they never overlap, and shared edges add to exactly 1, so no
background bleeds between them); layers are blurred by the defocus circle of
their own depth (thin lens, appendix B) and composited "over" back to front.
A rectangle of the frame (a window read's) can be rendered alone, to the same bits:
coverage, blurs and compositing are per pixel, each over neighbours within its radius.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import numpy.typing as npt

from planexec.geometry.camera import (
    CameraParams,
    blur_diameter,
    lens_centre,
    project_points,
)
from planexec.hw.window import FRAME_HEIGHT, FRAME_WIDTH

log = logging.getLogger(__name__)

_NEAR = 1e-3
"""Faces with a vertex closer than this (m, c.c.s. depth) to the lens are not drawn."""
_CONTACT_SLACK = 1e-3
"""Boxes may interpenetrate this much (m; contacts in the physics) and still be ordered
by the separating-plane test."""
_MIN_SIGMA = 0.15
"""Gaussian blur below this many pixels is not applied."""
_SUBSAMPLES = 16
_SAMPLE_OFFSETS = np.stack(np.meshgrid((np.arange(_SUBSAMPLES) + 0.5) / _SUBSAMPLES - 0.5,
                                       (np.arange(_SUBSAMPLES) + 0.5) / _SUBSAMPLES - 0.5),
                           axis=-1).reshape(-1, 2)
"""Sample points (x, y offsets) used in pixels that two or more edges cross."""
_MIN_SLANT = 1e-4
"""Edges closer than this (|n| component) to the pixel axes are treated as this slanted:
the coverage changes by under 1e-4 px and the trapezoid formula stays well conditioned."""

# Unit-cube corner signs and the faces +x,-x,+y,-y,+z,-z as corner indices, counter-
# clockwise seen from outside (order matters only for a consistent polygon).
_SIGNS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)],
                  dtype=np.float64)
_FACES = (
    (4, 6, 7, 5),  # +x
    (0, 1, 3, 2),  # -x
    (2, 3, 7, 6),  # +y
    (0, 4, 5, 1),  # -y
    (1, 5, 7, 3),  # +z
    (0, 2, 6, 4),  # -z
)
_NORMAL_AXIS = ((0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0), (2, 1.0), (2, -1.0))

FaceVolts = tuple[float, float, float, float, float, float]
"""Video volts (0..1) of a box's faces +x, -x, +y, -y, +z, -z under unit lighting."""


@dataclass(frozen=True)
class RenderBox:
    """One box of the true scene as the eye sees it."""

    name: str
    centre: np.ndarray
    """(3,) t.c.s. metres."""
    rotation: np.ndarray
    """(3, 3) box axes as columns, in t.c.s."""
    half_extents: np.ndarray
    """(3,) metres."""
    face_volts: FaceVolts
    """Video volts (0..1) of faces +x, -x, +y, -y, +z, -z under unit lighting."""

    def corners(self) -> npt.NDArray[np.float64]:
        """The 8 corners (8, 3) in t.c.s."""
        local = _SIGNS * np.asarray(self.half_extents, dtype=np.float64)
        return local @ np.asarray(self.rotation, dtype=np.float64).T + np.asarray(self.centre)

    def face_normal(self, k: int) -> npt.NDArray[np.float64]:
        axis, sign = _NORMAL_AXIS[k]
        return sign * np.asarray(self.rotation, dtype=np.float64)[:, axis]


# ------------------------------------------------------------------ coverage


def _edge_coverage(t: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Fraction of a unit pixel inside the half-plane whose edge is ``t`` px from its centre.

    ``t`` > 0 inside. (a, b) = (|nx|, |ny|) of the unit edge normal (broadcast
    against ``t``); the pixel square projects onto the normal as the sum of two
    uniforms of widths a and b, so the coverage is the CDF of their trapezoid:
    [Q(t+hi) - Q(t+lo) - Q(t-lo) + Q(t-hi)] / (2ab), Q(s) = max(s, 0)^2.
    """
    a, b = np.maximum(a, b), np.maximum(np.minimum(a, b), _MIN_SLANT)
    lo, hi = (a - b) / 2.0, (a + b) / 2.0
    t = np.clip(t, -hi, hi)  # F is 0 / 1 beyond; clipping also avoids cancellation

    def q(s: np.ndarray) -> np.ndarray:
        m = np.maximum(s, 0.0)
        return m * m

    out = (q(t + hi) - q(t + lo) - q(t - lo) + q(t - hi)) * (0.5 / (a * b))
    return np.clip(out, 0.0, 1.0, out=out)


def polygon_coverage(poly: np.ndarray, x0: int, y0: int, width: int,
                     height: int) -> np.ndarray:
    """Coverage (height, width) of a convex image polygon over the pixels from (x0, y0).

    Pixel (row i, col j) is centred at image point (x = j, y = i).
    """
    poly = np.asarray(poly, dtype=np.float64)
    nxt = np.roll(poly, -1, axis=0)
    e = nxt - poly
    length = np.hypot(e[:, 0], e[:, 1])
    keep = length > 1e-12
    if not np.any(keep):
        return np.zeros((height, width))
    area2 = float(np.sum(poly[:, 0] * nxt[:, 1] - nxt[:, 0] * poly[:, 1]))
    orient = 1.0 if area2 > 0 else -1.0
    p, e, length = poly[keep], e[keep], length[keep]
    # inward unit normals for a polygon of orientation ``orient`` (x right, y down)
    nx = (-orient * e[:, 1] / length)[:, None, None]
    ny = (orient * e[:, 0] / length)[:, None, None]
    xs = np.arange(x0, x0 + width, dtype=np.float64)[None, None, :]
    ys = np.arange(y0, y0 + height, dtype=np.float64)[None, :, None]
    c = (p[:, 0:1] * nx[:, :, 0] + p[:, 1:2] * ny[:, :, 0])[:, :, None]
    t = xs * nx + ys * ny - c
    per_edge = _edge_coverage(t, np.abs(nx), np.abs(ny))
    cov = np.prod(per_edge, axis=0)
    # Where two or more edges cross a pixel (near a vertex, or a sliver) the product is
    # not the area: sample those few pixels on a fine grid instead.
    partial = ((per_edge > 1e-9) & (per_edge < 1.0 - 1e-9)).sum(axis=0) >= 2
    partial &= cov > 1e-9
    if np.any(partial):
        iy, ix = np.nonzero(partial)
        tc = t[:, iy, ix]  # (E, P) signed distances of those pixel centres
        offs = _SAMPLE_OFFSETS  # (S, 2)
        ts = (tc[:, :, None] + nx[:, 0, 0, None, None] * offs[None, None, :, 0]
              + ny[:, 0, 0, None, None] * offs[None, None, :, 1])
        cov[iy, ix] = np.all(ts >= 0.0, axis=0).mean(axis=1)
    return cov


# ------------------------------------------------------------------ ordering


def _separating_order(a: RenderBox, ca: np.ndarray, b: RenderBox, cb: np.ndarray,
                      eye: np.ndarray) -> int:
    """-1 if ``a`` must be drawn before ``b`` (b nearer), +1 if after, 0 if undecided.

    A face plane of one convex box with the whole other box on its outer side
    separates them; the box on the camera's side of it is the nearer one.
    """
    eps = _CONTACT_SLACK
    for box, other in ((a, cb), (b, ca)):
        centre = np.asarray(box.centre, dtype=np.float64)
        half = np.asarray(box.half_extents, dtype=np.float64)
        for k in range(6):
            n = box.face_normal(k)
            d = float(n @ centre) + half[_NORMAL_AXIS[k][0]]
            if np.all(other @ n >= d - eps):
                eye_outside = float(n @ eye) > d
                other_nearer = eye_outside
                if box is a:
                    return -1 if other_nearer else 1
                return 1 if other_nearer else -1
    return 0


def _draw_order(boxes: Sequence[RenderBox], corners: list[np.ndarray],
                bounds: list[tuple[float, float, float, float]], eye: np.ndarray) -> list[int]:
    """Back-to-front order: separating planes where image bounds overlap, else distance."""
    n = len(boxes)
    dist = [float(np.linalg.norm(np.asarray(b.centre) - eye)) for b in boxes]
    after: list[set[int]] = [set() for _ in range(n)]  # after[i]: drawn after i
    indeg = [0] * n
    for i in range(n):
        for j in range(i + 1, n):
            bi, bj = bounds[i], bounds[j]
            if bi[0] > bj[2] or bj[0] > bi[2] or bi[1] > bj[3] or bj[1] > bi[3]:
                continue
            rel = _separating_order(boxes[i], corners[i], boxes[j], corners[j], eye)
            if rel == 0:
                rel = -1 if dist[i] >= dist[j] else 1
            first, second = (i, j) if rel < 0 else (j, i)
            if second not in after[first]:
                after[first].add(second)
                indeg[second] += 1
    order: list[int] = []
    ready = sorted((i for i in range(n) if indeg[i] == 0), key=lambda i: -dist[i])
    while len(order) < n:
        if not ready:  # a cycle (interpenetrating boxes): break it by distance
            rest = [i for i in range(n) if i not in order]
            ready = [max(rest, key=lambda i: dist[i])]
            indeg[ready[0]] = 0
        i = ready.pop(0)
        if i in order:
            continue
        order.append(i)
        for j in after[i]:
            indeg[j] -= 1
            if indeg[j] == 0:
                ready.append(j)
        ready.sort(key=lambda k: -dist[k])
    return order


# ------------------------------------------------------------------- frame


Region = tuple[int, int, int, int]
"""A rectangle of the frame, (x0, y0, x1, y1): samples x0..x1 - 1 of lines y0..y1 - 1."""


def grown(rect: Region, by: int, shape: tuple[int, int]) -> Region:
    """``rect`` grown by ``by`` pixels on every side, clipped to a frame of ``shape``."""
    x0, y0, x1, y1 = rect
    return max(0, x0 - by), max(0, y0 - by), min(shape[1], x1 + by), min(shape[0], y1 + by)


def _box_layer(box: RenderBox, corners: np.ndarray, xy: np.ndarray, w: np.ndarray,
               eye: np.ndarray, lighting: float, shape: tuple[int, int], need: Region
               ) -> tuple[np.ndarray, np.ndarray, tuple[int, int], Region] | None:
    """Premultiplied volts and alpha of one box over its image bounding box, computed
    only where that box meets ``need``; with the origin of what is computed and the
    whole bounding box (x0, y0, x1, y1), which the blur's extent depends on. Coverage
    is per pixel, so a pixel's value does not depend on how much else is computed."""
    lines, samples = shape
    faces = []
    for k, idx in enumerate(_FACES):
        n = box.face_normal(k)
        face_centre = corners[list(idx)].mean(axis=0)
        if float(n @ (eye - face_centre)) <= 1e-12:
            continue  # back face
        if np.any(w[list(idx)] <= _NEAR):
            log.debug("face %d of %s crosses the lens plane; not drawn", k, box.name)
            continue
        faces.append((xy[list(idx)], min(1.0, max(0.0, box.face_volts[k] * lighting))))
    if not faces:
        return None
    pts = np.concatenate([f[0] for f in faces])
    bx0 = max(0, math.floor(pts[:, 0].min()) - 1)
    by0 = max(0, math.floor(pts[:, 1].min()) - 1)
    bx1 = min(samples - 1, math.ceil(pts[:, 0].max()) + 1)
    by1 = min(lines - 1, math.ceil(pts[:, 1].max()) + 1)
    if bx1 < bx0 or by1 < by0:
        return None
    x0, y0 = max(bx0, need[0]), max(by0, need[1])
    x1, y1 = min(bx1, need[2] - 1), min(by1, need[3] - 1)
    if x1 < x0 or y1 < y0:
        return None
    width, height = x1 - x0 + 1, y1 - y0 + 1
    colour = np.zeros((height, width))
    alpha = np.zeros((height, width))
    for poly, volts in faces:
        fx0 = max(x0, math.floor(poly[:, 0].min()) - 1)
        fy0 = max(y0, math.floor(poly[:, 1].min()) - 1)
        fx1 = min(x1, math.ceil(poly[:, 0].max()) + 1)
        fy1 = min(y1, math.ceil(poly[:, 1].max()) + 1)
        if fx1 < fx0 or fy1 < fy0:
            continue
        cov = polygon_coverage(poly, fx0, fy0, fx1 - fx0 + 1, fy1 - fy0 + 1)
        sub = (slice(fy0 - y0, fy1 - y0 + 1), slice(fx0 - x0, fx1 - x0 + 1))
        colour[sub] += volts * cov
        alpha[sub] += cov
    np.clip(alpha, 0.0, 1.0, out=alpha)
    return colour, alpha, (x0, y0), (bx0, by0, bx1 + 1, by1 + 1)


def _blur(colour: np.ndarray, alpha: np.ndarray, origin: tuple[int, int], bounds: Region,
          sigma: float, shape: tuple[int, int], work: Region
          ) -> tuple[np.ndarray, np.ndarray, tuple[int, int]] | None:
    """Gaussian-blur a premultiplied layer (colour and alpha as one stack), padding its
    bounding box ``bounds`` so the blur is not clipped, and return it where it meets
    ``work`` (None if nowhere).

    The padded box is mirrored only at the frame's edges (elsewhere its mirror is of its
    own empty margin: zeros); so it is cut to ``work`` grown by the blur radius, whose
    cut edges no blurred pixel of ``work`` reaches, and only its pixels in ``work`` are
    blurred: they are the full frame's, to the bit."""
    pad = math.ceil(3.0 * sigma)
    x0, y0, x1, y1 = grown(bounds, pad, shape)
    kx0, ky0, kx1, ky1 = grown(work, pad, shape)
    nx0, ny0, nx1, ny1 = max(x0, kx0), max(y0, ky0), min(x1, kx1), min(y1, ky1)
    big = np.zeros((2, ny1 - ny0, nx1 - nx0))
    sy, sx = origin[1] - ny0, origin[0] - nx0
    big[0, sy:sy + colour.shape[0], sx:sx + colour.shape[1]] = colour
    big[1, sy:sy + alpha.shape[0], sx:sx + alpha.shape[1]] = alpha
    px0, py0 = max(nx0, work[0]), max(ny0, work[1])
    px1, py1 = min(nx1, work[2]), min(ny1, work[3])
    if (px0, py0, px1, py1) == (nx0, ny0, nx1, ny1):
        gaussian_blur(big, sigma, pad, "symmetric")
        return big[0], big[1], (nx0, ny0)
    if px1 <= px0 or py1 <= py0:
        return None
    part = blurred_part(big, sigma, pad, "symmetric", (px0 - nx0, py0 - ny0, px1 - nx0, py1 - ny0))
    return part[0], part[1], (px0, py0)


def render_frame(boxes: Sequence[RenderBox], params: CameraParams, pan: float, tilt: float,
                 foc: float, *, background_volts: float, lighting: float = 1.0,
                 blur_sigma_px: float = 0.35, defocus: bool = True,
                 shape: tuple[int, int] = (FRAME_HEIGHT, FRAME_WIDTH),
                 region: Region | None = None) -> np.ndarray:
    """The noiseless frame (lines, samples) of video volts the camera sees.

    ``params`` is the TRUE camera model of the lens in use, (pan, tilt, foc) the
    true head state. ``blur_sigma_px`` is the in-focus spread of lens and
    vidicon (Gaussian sigma, pixels); with ``defocus`` each box is further
    blurred by its thin-lens blur circle (appendix B; sigma = diameter / 4,
    the per-axis spread of a uniform disc). With ``region`` only that rectangle
    is rendered (for a window read): bit-identical to the full frame's crop, at a
    cost that grows with the rectangle and the blur radii, not the frame.
    """
    lines, samples = shape
    want = (0, 0, samples, lines) if region is None else region
    if not (0 <= want[0] < want[2] <= samples and 0 <= want[1] < want[3] <= lines):
        raise ValueError(f"region {want} is not a rectangle of the {samples} x {lines} frame")
    # the in-focus blur reaches this far; beyond the frame its "edge" border holds
    finish_radius = math.ceil(3.0 * blur_sigma_px) if blur_sigma_px >= _MIN_SIGMA else 0
    work = grown(want, finish_radius, shape)
    wx0, wy0 = work[0], work[1]
    frame = np.full((work[3] - wy0, work[2] - wx0), float(background_volts))
    if boxes:
        _draw_boxes(frame, work, boxes, params, pan, tilt, foc, lighting=lighting,
                    defocus=defocus, shape=shape)
    frame = _finish(frame, blur_sigma_px)
    if work == want:
        return frame
    return frame[want[1] - wy0:want[3] - wy0, want[0] - wx0:want[2] - wx0]


def _draw_boxes(frame: np.ndarray, work: Region, boxes: Sequence[RenderBox],
                params: CameraParams, pan: float, tilt: float, foc: float, *,
                lighting: float, defocus: bool, shape: tuple[int, int]) -> None:
    """Composite the boxes back to front into ``frame``, the ``work`` part of the frame."""
    eye = lens_centre(params, pan, tilt)
    corners = [b.corners() for b in boxes]
    projected = [project_points(params, c, pan, tilt, foc) for c in corners]
    bounds = []
    for xy, w in projected:
        ok = w > _NEAR
        if not np.any(ok):
            bounds.append((math.inf, math.inf, -math.inf, -math.inf))
            continue
        v = xy[ok]
        bounds.append((v[:, 0].min(), v[:, 1].min(), v[:, 0].max(), v[:, 1].max()))
    wx0, wy0, wx1, wy1 = work
    for i in _draw_order(boxes, corners, bounds, eye):
        b = bounds[i]
        if b[0] > shape[1] or b[1] > shape[0] or b[2] < -1 or b[3] < -1:
            continue  # off the frame
        xy, w = projected[i]
        sigma = 0.0
        if defocus:
            depth = float(np.mean(w))
            d = blur_diameter(params, foc, depth)
            sigma = min(d / 4.0, 25.0) if math.isfinite(d) else 25.0
        blurred = sigma >= _MIN_SIGMA
        need = grown(work, math.ceil(3.0 * sigma), shape) if blurred else work
        if (math.ceil(b[2]) + 1 < need[0] or math.floor(b[0]) - 1 >= need[2]
                or math.ceil(b[3]) + 1 < need[1] or math.floor(b[1]) - 1 >= need[3]):
            continue  # its layer's box (within a pixel of b) does not reach ``need``
        layer = _box_layer(boxes[i], corners[i], xy, w, eye, lighting, shape, need)
        if layer is None:
            continue
        colour, alpha, origin, box_bounds = layer
        if blurred:
            spread = _blur(colour, alpha, origin, box_bounds, sigma, shape, work)
            if spread is None:
                continue
            colour, alpha, origin = spread
        x0, y0 = max(origin[0], wx0), max(origin[1], wy0)
        x1 = min(origin[0] + alpha.shape[1], wx1)
        y1 = min(origin[1] + alpha.shape[0], wy1)
        if x1 <= x0 or y1 <= y0:
            continue
        part = (slice(y0 - origin[1], y1 - origin[1]), slice(x0 - origin[0], x1 - origin[0]))
        dst = frame[y0 - wy0:y1 - wy0, x0 - wx0:x1 - wx0]
        dst *= 1.0 - alpha[part]
        dst += colour[part]


def _finish(frame: np.ndarray, blur_sigma_px: float) -> np.ndarray:
    """The in-focus blur (border "edge": right at the frame's edges; a region's own
    cut edges lie beyond the reach of the pixels it is rendered for) and the clip."""
    if blur_sigma_px >= _MIN_SIGMA:
        gaussian_blur(frame, blur_sigma_px, math.ceil(3.0 * blur_sigma_px), "edge")
    return np.clip(frame, 0.0, 1.0, out=frame)


# -------------------------------------------------------------------- blur

Border = Literal["edge", "symmetric"]
"""How the image is extended past its edges: ``edge`` repeats the edge pixel (OpenCV's
BORDER_REPLICATE, ``aaa|abcd|ddd``), ``symmetric`` mirrors it (BORDER_REFLECT,
``cba|abcd|dcb``)."""
_BLOCK = 1 << 15
"""Elements of the scratch rows the line pass writes at a time: small, so the scratch
is reused memory (a fresh frame-sized array costs page faults on every call)."""


def gaussian_kernel(sigma: float, radius: int) -> npt.NDArray[np.float64]:
    """The 2 radius + 1 taps exp(-x^2 / (2 sigma^2)), x = -radius..radius, scaled to sum
    to 1: OpenCV's getGaussianKernel for float64 and an explicit sigma."""
    x = np.arange(-radius, radius + 1, dtype=np.float64)
    g = np.exp((-0.5 / (sigma * sigma)) * (x * x))
    return g * (1.0 / g.sum())


def gaussian_blur(image: np.ndarray, sigma: float, radius: int, border: Border) -> np.ndarray:
    """Blur ``image`` (..., lines, samples; float64) in place by the separable Gaussian of
    :func:`gaussian_kernel` and return it: cv2.GaussianBlur with a (2 radius + 1)-square
    kernel to float rounding, without importing OpenCV: its import costs a STACK run
    more than numpy's blurs do (bench/blur.py). Leading axes are separate images."""
    if radius > 0:
        _blur_into(image, _padded(image, radius, border), gaussian_kernel(sigma, radius), 0, 0)
    return image


def blurred_part(image: np.ndarray, sigma: float, radius: int, border: Border,
                 part: Region) -> np.ndarray:
    """The pixels ``part`` of ``image`` blurred as :func:`gaussian_blur` blurs the whole
    (each pixel the same arithmetic on the same neighbours, so the same values), at the
    cost of those pixels only; ``image`` is left as it is."""
    x0, y0, x1, y1 = part
    if radius <= 0:
        return image[..., y0:y1, x0:x1].copy()
    out = np.empty((*image.shape[:-2], y1 - y0, x1 - x0))
    _blur_into(out, _padded(image, radius, border), gaussian_kernel(sigma, radius), x0, y0)
    return out


def _blur_into(out: np.ndarray, padded: np.ndarray, g: np.ndarray, x0: int, y0: int) -> None:
    """``out`` = the blur by the taps ``g`` of the pixels from (``x0``, ``y0``) of the image
    ``padded`` is extended from. Rows are done a block at a time; every output value is
    the same sequence of operations on its own column, then row, whatever the block."""
    radius = len(g) // 2
    lines, samples = out.shape[-2:]
    src = padded[..., y0:y0 + lines + 2 * radius, x0:x0 + samples + 2 * radius]
    rows = max(1, _BLOCK // (src.size // src.shape[-2]))
    scratch = np.empty((*out.shape[:-2], min(rows, lines), src.shape[-1]))
    for y in range(0, lines, rows):
        n = min(rows, lines - y)
        part = scratch[..., :n, :]
        _symmetric_pass(src[..., y:y + n + 2 * radius, :], g, part, axis=-2)
        _symmetric_pass(part, g, out[..., y:y + n, :], axis=-1, scale=g[radius] ** 2)


def _symmetric_pass(src: np.ndarray, g: np.ndarray, out: np.ndarray, axis: int,
                    scale: float = 1.0) -> None:
    """``out`` = sum over j of g[j] * ``src`` shifted by j along ``axis`` (``src`` longer
    by 2 radius there), over g[radius] (the caller scales). Horner over the symmetric
    pairs of taps: no temporary array."""
    radius = len(g) // 2
    n = out.shape[axis]

    def shifted(j: int) -> np.ndarray:
        return src[..., j:j + n, :] if axis == -2 else src[..., j:j + n]

    np.add(shifted(0), shifted(2 * radius), out=out)
    for j in range(1, radius):
        out *= g[j - 1] / g[j]
        out += shifted(j)
        out += shifted(2 * radius - j)
    out *= g[radius - 1] / g[radius]
    out += shifted(radius)
    if scale != 1.0:
        out *= scale


def _padded(image: np.ndarray, r: int, border: Border) -> np.ndarray:
    """``image`` extended by ``r`` past each edge of its last two axes."""
    lines, samples = image.shape[-2:]
    if border == "symmetric" and (r > lines or r > samples):
        return np.pad(image, [(0, 0)] * (image.ndim - 2) + [(r, r), (r, r)], mode=border)
    out = np.empty((*image.shape[:-2], lines + 2 * r, samples + 2 * r))
    mid = out[..., r:r + lines, :]
    mid[..., r:r + samples] = image
    if border == "edge":
        mid[..., :r] = image[..., :1]
        mid[..., r + samples:] = image[..., -1:]
        out[..., :r, :] = out[..., r:r + 1, :]
        out[..., r + lines:, :] = out[..., r + lines - 1:r + lines, :]
    else:
        mid[..., :r] = image[..., :r][..., ::-1]
        mid[..., r + samples:] = image[..., ::-1][..., :r]
        out[..., :r, :] = out[..., r:2 * r, :][..., ::-1, :]
        out[..., r + lines:, :] = out[..., lines:r + lines, :][..., ::-1, :]
    return out


# -------------------------------------------------------------------- PNG


Overlay = tuple[float, float] | np.ndarray
"""An image point (x, y), drawn as a cross, or an (N, 2) polyline of image points."""


def save_frame_png(volts: np.ndarray, path: str | Path,
                   overlays: Sequence[Overlay] | None = None, *, scale: int = 2) -> Path:
    """Write a frame of volts as an 8-bit PNG for people to look at (snapshots).

    ``overlays`` (crosses or polylines in image coordinates) are drawn in red;
    ``scale`` enlarges the picture (nearest neighbour) so pixels stay visible.
    """
    import cv2  # here, not at import: building a world needs no OpenCV
    img = np.clip(np.asarray(volts, dtype=np.float64) * 255.0 + 0.5, 0, 255).astype(np.uint8)
    if scale > 1:
        img = np.asarray(cv2.resize(img, (img.shape[1] * scale, img.shape[0] * scale),
                                    interpolation=cv2.INTER_NEAREST), dtype=np.uint8)
    bgr = cv2.cvtColor(img, cv2.COLOR_GRAY2BGR)
    red = (0, 0, 255)

    def px(p: npt.ArrayLike) -> tuple[int, int]:
        q = (np.asarray(p, dtype=np.float64) + 0.5) * scale - 0.5
        return int(round(q[0])), int(round(q[1]))

    for ov in overlays or ():
        arr = np.asarray(ov, dtype=np.float64)
        if arr.shape == (2,):
            cv2.drawMarker(bgr, px(arr), red, cv2.MARKER_CROSS, 4 * scale, 1)
        elif arr.ndim == 2 and arr.shape[1] == 2:
            pts = np.array([px(p) for p in arr], dtype=np.int32)
            cv2.polylines(bgr, [pts], False, red, 1)
        else:
            raise ValueError(
                f"overlay must be a point (x, y) or an (N, 2) polyline, got {arr.shape}")
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(out), bgr):
        raise OSError(f"could not write {out}")
    return out
