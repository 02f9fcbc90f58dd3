"""Scene files: the simulated world's objects, true and believed camera, arm errors.

The format is documented in ``planexec/data/scenes/README.md``. Every problem
(unknown key, bad quantity, overlapping objects, an object off the table, an
impossible parameter) raises :class:`~planexec.errors.SceneError` naming the
file, line and column and what was wrong.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import numpy as np
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from planexec.errors import SceneError
from planexec.geometry.table import TABLE_HALF
from planexec.units import INCH, Angle, Duration, Length, Mass
from planexec.yamlio import Marks, check_finite, load_yaml, validation_error

DEFAULT_FACES = (0.62, 0.50, 0.70, 0.82, 0.95, 0.30)
"""Face volts +x, -x, +y, -y, +z, -z: the visible vertical faces and the top differ
from each other and from the dark table (thesis fig. 37)."""
STEEL = 7800.0
"""kg/m^3: the cubes are heavy (6.4)."""


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class ObjectSpec(_Model):
    """A cube on the table or on another cube."""

    name: str = Field(min_length=1)
    size: Length = Field(gt=0.005, lt=0.2)
    position: tuple[Length, Length]
    """x, y of the cube's centre (t.c.s.)."""
    yaw: Angle = 0.0
    support: str = "table"
    """``table`` or the name of a cube listed before this one (its top is the support)."""
    mass: Mass | None = Field(default=None, gt=0.0)
    """Default: a steel cube of this size."""
    friction: float = Field(default=0.8, gt=0.0, le=3.0)
    faces: tuple[float, float, float, float, float, float] = DEFAULT_FACES
    hole: Length | None = Field(default=None, gt=0.0)
    """A holed block (5.4, inserting): the side of a square pocket centred in its top."""
    hole_depth: Length = Field(default=0.5 * INCH, gt=0.0)
    """How deep the pocket goes."""

    @field_validator("faces")
    @classmethod
    def _volts(cls, v: tuple[float, ...]) -> tuple[float, ...]:
        if not all(0.0 <= f <= 1.0 for f in v):
            raise ValueError("face shades are video volts between 0 and 1")
        return v

    @model_validator(mode="after")
    def _pocket(self) -> ObjectSpec:
        if self.hole is not None:
            if self.hole > self.size - 0.2 * INCH:
                raise ValueError("the hole must leave walls of at least 0.1 in")
            if self.hole_depth > self.size - 0.1 * INCH:
                raise ValueError("the hole must leave a floor of at least 0.1 in")
        return self

    @property
    def kg(self) -> float:
        if self.mass is not None:
            return self.mass
        pocket = self.hole ** 2 * self.hole_depth if self.hole is not None else 0.0
        return STEEL * (self.size ** 3 - pocket)


class FieldSpec(_Model):
    """The systematic coordination error (6.4: up to 0.6 in)."""

    max: Length = Field(default=0.4 * INCH, ge=0.0, le=1.0 * INCH)
    """Largest horizontal error over the table."""
    z_max: Length = Field(default=0.05 * INCH, ge=0.0, le=0.5 * INCH)
    """Largest vertical error over the table."""
    wavelength: Length = Field(default=30 * INCH, gt=0.05)
    seed: int | None = None
    """Default: the scene's seed."""


class ArmSpec(_Model):
    start: tuple[Length, Length, Length] = (0.0, 14 * INCH, 8 * INCH)
    """Where the hand is parked when the world is built (t.c.s.)."""
    start_yaw: Angle = 0.0
    error_field: FieldSpec = FieldSpec()
    repeatability: Length = Field(default=0.04 * INCH, ge=0.0, le=0.2 * INCH)
    """RMS of the 3-D error added at every move (2.1.4: 0.03-0.05 in)."""


_DriftAngle = Annotated[Angle, Field(ge=-0.1, le=0.1)]
"""A drifted pot offset or swing: 0.1 rad (6 deg) is far beyond the drift calibration
updating removes (6.3.1: a few mrad)."""
_DriftScale = Annotated[Angle, Field(ge=-1e-3, le=1e-3)]
"""A drifted pot scale, radians per pot unit (the scales are about 0.5 mrad)."""
_DriftLength = Annotated[Length, Field(ge=-2 * INCH, le=2 * INCH)]


class CameraDrift(_Model):
    """Believed camera = true camera plus these differences (6.3.1: drifted pots)."""

    pan_pot_offset: _DriftAngle = 0.0
    tilt_pot_offset: _DriftAngle = 0.0
    pan_pot_scale: _DriftScale = 0.0
    tilt_pot_scale: _DriftScale = 0.0
    focus_offset: _DriftLength = 0.0
    focus_scale: _DriftLength = 0.0
    p: tuple[_DriftLength, _DriftLength, _DriftLength] = (0.0, 0.0, 0.0)
    dp: tuple[_DriftLength, _DriftLength, _DriftLength] = (0.0, 0.0, 0.0)
    swing: _DriftAngle = 0.0


class CameraSection(_Model):
    true: dict[str, Any]
    """The camera head as it is (CameraHeadConfig fields)."""
    believed: dict[str, Any] | None = None
    """The robot's camera model (CameraParams fields) ..."""
    drift: CameraDrift | None = None
    """... or its difference from the true one."""


class SceneAnalysis(_Model):
    """How the robot's initial object estimates are made (its scene analyser)."""

    image_noise: float = Field(default=0.3, ge=0.0, le=5.0)
    """RMS raster units of error on each image point the analyser reports."""


class PhysicsSection(_Model):
    timestep: Duration = Field(default=0.002, ge=0.0002, le=0.002)
    """DART step: 2 ms keeps every physics test's figure and runs twice as fast as 1 ms;
    at 4 ms a cube set on another comes to rest visibly tilted."""
    table_friction: float = Field(default=1.0, gt=0.0, le=3.0)
    """The black rubber pad covering the table (6.4)."""


class SceneSpec(_Model):
    """A whole scene file."""

    seed: int = 0
    description: str = ""
    objects: list[ObjectSpec] = Field(default_factory=list)
    camera: CameraSection
    arm: ArmSpec = ArmSpec()
    lighting: float = Field(default=1.0, gt=0.0, le=3.0)
    scene_analysis: SceneAnalysis = SceneAnalysis()
    physics: PhysicsSection = PhysicsSection()


@dataclass(frozen=True, slots=True)
class PlacedObject:
    """An object with its resting pose worked out from its support."""

    spec: ObjectSpec
    centre: tuple[float, float, float]
    support: str


@dataclass(frozen=True)
class Scene:
    """A validated scene: the spec, objects placed, the camera sections validated."""

    spec: SceneSpec
    objects: tuple[PlacedObject, ...]
    camera_true: Any
    """planexec.hw.sim.camera.CameraHeadConfig"""
    camera_believed: Any
    """planexec.geometry.camera.CameraParams"""
    source: str


def _footprint(o: ObjectSpec) -> np.ndarray:
    c, s = math.cos(o.yaw), math.sin(o.yaw)
    h = o.size / 2
    local = np.array([[-h, -h], [h, -h], [h, h], [-h, h]])
    return local @ np.array([[c, s], [-s, c]]) + np.asarray(o.position)


def _overlap(a: np.ndarray, b: np.ndarray, tol: float = 1e-5) -> bool:
    """Separating-axis test of two convex polygons, with a small tolerance for touching."""
    for poly in (a, b):
        for i in range(len(poly)):
            edge = poly[(i + 1) % len(poly)] - poly[i]
            n = np.array([-edge[1], edge[0]])
            n /= np.linalg.norm(n)
            pa, pb = a @ n, b @ n
            if pa.max() <= pb.min() + tol or pb.max() <= pa.min() + tol:
                return False
    return True


def _place(spec: SceneSpec, marks: Marks) -> tuple[PlacedObject, ...]:
    placed: dict[str, PlacedObject] = {}
    for i, o in enumerate(spec.objects):
        where = ("objects", i)
        if o.name in placed or o.name == "table":
            raise marks.error(SceneError, f"object name {o.name!r} is used twice",
                              (*where, "name"))
        foot = _footprint(o)
        if np.any(np.abs(foot) > TABLE_HALF + 1e-9):
            raise marks.error(SceneError, f"object {o.name!r} is (partly) off the table "
                              f"(the table spans +-{TABLE_HALF / INCH:.0f} in)",
                              (*where, "position"))
        if o.support == "table":
            z0 = 0.0
        elif o.support in placed:
            below = placed[o.support]
            z0 = below.centre[2] + below.spec.size / 2
            if not _overlap(foot, _footprint(below.spec), tol=0.0):
                raise marks.error(SceneError, f"object {o.name!r} is not over its support "
                                  f"{o.support!r}", (*where, "position"))
        else:
            raise marks.error(SceneError, f"object {o.name!r} stands on {o.support!r}, which is "
                              "not 'table' nor an object listed before it", (*where, "support"))
        centre = (o.position[0], o.position[1], z0 + o.size / 2)
        for other in placed.values():
            lo, hi = other.centre[2] - other.spec.size / 2, other.centre[2] + other.spec.size / 2
            if (z0 < hi - 1e-6 and z0 + o.size > lo + 1e-6
                    and _overlap(foot, _footprint(other.spec))):
                raise marks.error(SceneError, f"objects {o.name!r} and {other.spec.name!r} "
                                  "overlap", (*where, "position"))
        placed[o.name] = PlacedObject(o, centre, o.support)
    return tuple(placed.values())


def _camera(spec: SceneSpec, marks: Marks) -> tuple[Any, Any]:
    from planexec.geometry.camera import CameraParams
    from planexec.hw.sim.camera import CameraHeadConfig

    sec = spec.camera
    try:
        true = CameraHeadConfig.model_validate(sec.true)
    except ValidationError as exc:
        raise validation_error(exc, marks, SceneError, ("camera", "true")) from None
    if (sec.believed is None) == (sec.drift is None):
        raise marks.error(SceneError, "camera needs exactly one of 'believed' (a camera "
                          "model) or 'drift' (its difference from the true one)", ("camera",))
    if sec.believed is not None:
        try:
            believed = CameraParams.model_validate(sec.believed)
        except ValidationError as exc:
            raise validation_error(exc, marks, SceneError, ("camera", "believed")) from None
    else:
        believed = apply_drift(true.model, sec.drift)
    for name, params in (("true", true.model), ("believed", believed)):
        _camera_ranges(params, marks, ("camera", "true", "model") if name == "true"
                       else ("camera", "believed" if sec.believed is not None else "drift"))
        if params.kx <= 0 or params.ky <= 0 or params.focal_length <= 0:
            raise marks.error(SceneError, f"the {name} camera needs positive kx, ky and "
                              "focal_length", ("camera", name))
        if params.pan_pot_scale == 0 or params.tilt_pot_scale == 0 or params.focus_scale == 0:
            raise marks.error(SceneError, f"the {name} camera's pot scales cannot be zero",
                              ("camera", name))
    return true, believed


_CAMERA_RANGES: dict[str, tuple[float, float, str]] = {
    "kx": (10 / INCH, 10_000 / INCH, "raster units per metre (about 600 / in)"),
    "ky": (10 / INCH, 10_000 / INCH, "raster units per metre (about 590 / in)"),
    "pp1": (0.0, 1_000.0, "raster units (the image is 333 x 256)"),
    "pp2": (0.0, 1_000.0, "raster units (the image is 333 x 256)"),
    "f_number": (0.5, 64.0, ""),
}
"""The camera model's plain-number fields (the quantities have their units' limits)."""


def _camera_ranges(params: Any, marks: Marks, at: tuple[str, ...]) -> None:
    """Every number of a camera model finite, and the plain ones within their range."""
    for key, value in params.model_dump().items():
        values = value if isinstance(value, tuple | list) else (value,)
        if not all(math.isfinite(v) for v in values if isinstance(v, float)):
            raise marks.error(SceneError, f"{'.'.join(at)}.{key}: {value!r} is not finite",
                              (*at, key))
        if key in _CAMERA_RANGES:
            lo, hi, what = _CAMERA_RANGES[key]
            if not lo <= value <= hi:
                raise marks.error(SceneError, f"{'.'.join(at)}.{key}: {value:g} is outside "
                                  f"[{lo:g}, {hi:g}] {what}".rstrip(), (*at, key))


def apply_drift(model: Any, drift: CameraDrift | None) -> Any:
    """The true camera model changed by ``drift`` (a CameraParams copy)."""
    if drift is None:
        return model
    upd: dict[str, Any] = {}
    for name in ("pan_pot_offset", "tilt_pot_offset", "pan_pot_scale", "tilt_pot_scale",
                 "focus_offset", "focus_scale", "swing"):
        upd[name] = getattr(model, name) + getattr(drift, name)
    upd["p"] = tuple(a + b for a, b in zip(model.p, drift.p, strict=True))
    upd["dp"] = tuple(a + b for a, b in zip(model.dp, drift.dp, strict=True))
    return model.model_copy(update=upd)


def _true_key(data: dict[str, Any], marks: Marks) -> None:
    """YAML reads the key ``true:`` as the boolean True: name it ``"true"`` again."""
    cam = data.get("camera")
    if not isinstance(cam, dict) or True not in cam:
        return
    if "true" in cam:
        raise marks.error(SceneError, "camera.true is given twice", ("camera",))
    data["camera"] = {("true" if k is True else k): v for k, v in cam.items()}
    for table in (marks.values, marks.keys):
        for path in [p for p in table if p[:2] == ("camera", True)]:
            table[("camera", "true", *path[2:])] = table.pop(path)


def load_scene(source: str | Path | dict[str, Any]) -> Scene:
    """Read and validate a scene from a YAML file path or an already-parsed dict."""
    if isinstance(source, dict):
        data, marks = copy.deepcopy(source), Marks("<scene dict>")
        name = "<scene dict>"
    else:
        data, marks = load_yaml(source, error_cls=SceneError)
        name = str(source)
    if not isinstance(data, dict):
        raise marks.error(SceneError, "a scene file is a mapping (seed, objects, camera, ...)")
    if isinstance(source, dict):
        check_finite(data, marks, SceneError)
    _true_key(data, marks)
    try:
        spec = SceneSpec.model_validate(data)
    except ValidationError as exc:
        raise validation_error(exc, marks, SceneError) from None
    objects = _place(spec, marks)
    true, believed = _camera(spec, marks)
    return Scene(spec, objects, true, believed, name)
