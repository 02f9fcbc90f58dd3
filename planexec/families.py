"""Scene families: a seeded generator of scenes (and of the task values that go with
each scene), read from a family file.

A family names a base scene and what to draw anew for each seed: the cubes' positions
and yaws, the arm's coordination error and repeatability, the camera's pot drift, the
lighting, clutter cubes; and, per plan, parameters such as which cube to grasp or a
free place to put it. ``Family.draw(seed)`` gives the same scene for the same seed on
any machine. The format is in ``scenes/README.md`` ("Scene families"); the bundled
families are in ``scenes/families/``.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from planexec.bundled import DATA, find_scene_file
from planexec.errors import InputError, SceneError
from planexec.geometry.table import footprint, segment_distance
from planexec.units import _QUANTITY, DIMENSIONS, INCH, Length, parse_quantity
from planexec.yamlio import Marks, load_yaml, validation_error

BUNDLED = DATA / "scenes" / "families"
"""The bundled families (``scenes/families/``)."""
RASTER_ANGLE = 1.0 / (600.0 * 2.0)
"""About one raster unit of image motion as a pan or tilt angle (rad): 1 / (KX F) for
the 2 in lens and a raster cell of about 1/600 in (thesis appendix B)."""
TRIES = 10000
"""Draws of a position before a family gives up finding a free one."""
TASK_STREAM = 7
"""The task values of seed S come from the generator seeded [S, 7], apart from the
scene's, so adding a task draw never changes the scenes."""


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


def _split(value: Any, dimension: str | None) -> tuple[float, float]:
    """(number as written, its unit in SI) of one end of a span."""
    if isinstance(value, bool):
        raise ValueError("expected a number, got a boolean")
    if isinstance(value, int | float):
        return float(value), 1.0
    if dimension is None or not isinstance(value, str):
        raise ValueError(f"expected a number, got {value!r}")
    m = _QUANTITY.match(value)
    if not m:
        parse_quantity(value, dimension)  # raises naming the accepted units
    number, unit = float(m.group(1)), m.group(2)  # type: ignore[union-attr]
    if unit and unit not in DIMENSIONS[dimension]:
        parse_quantity(value, dimension)
    return number, DIMENSIONS[dimension][unit] if unit else 1.0


class _Span(_Model):
    """A value drawn uniformly between two ends, written ``[low, high]``."""

    lo: float
    hi: float
    unit: float = 1.0
    """Both ends are numbers in this unit (SI per unit): the draw is made in the numbers
    as written, so a family reproduces the scenes of code that drew in inches."""

    dimension: ClassVar[str | None] = None

    @model_validator(mode="before")
    @classmethod
    def _from_pair(cls, data: Any) -> Any:
        if isinstance(data, Mapping):
            return data
        if not isinstance(data, list | tuple) or len(data) != 2:
            raise ValueError("a range is written [low, high]")
        (lo, ulo), (hi, uhi) = (_split(v, cls.dimension) for v in data)
        if ulo != uhi:  # one unit for both ends: a bare 0 takes the other's
            if lo == 0.0:
                ulo = uhi
            elif hi == 0.0:
                uhi = ulo
            else:
                lo, hi, ulo, uhi = lo * ulo, hi * uhi, 1.0, 1.0
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise ValueError("a range's ends must be finite")
        if lo > hi:
            raise ValueError(f"the range's low end {data[0]!r} is above its high end "
                             f"{data[1]!r}")
        return {"lo": lo, "hi": hi, "unit": ulo}

    def draw(self, rng: np.random.Generator) -> float:
        """One value (SI). A range from 0 draws a fraction of its high end."""
        if self.lo == 0.0:
            return float(rng.uniform(0.0, 1.0)) * (self.hi * self.unit)
        return float(rng.uniform(self.lo, self.hi)) * self.unit

    @property
    def si(self) -> tuple[float, float]:
        return self.lo * self.unit, self.hi * self.unit


class LengthRange(_Span):
    dimension: ClassVar[str | None] = "length"


class AngleRange(_Span):
    dimension: ClassVar[str | None] = "angle"


class NumberRange(_Span):
    dimension: ClassVar[str | None] = None


class CubeDraws(_Model):
    """Where the base scene's cubes (those on the table) are put: x, y and yaw each
    drawn per cube, all the cubes redrawn together until every two are ``apart``."""

    x: LengthRange
    y: LengthRange
    yaw: AngleRange = AngleRange(lo=0.0, hi=0.0)
    apart: Length = Field(default=3.2 * INCH, ge=0.0)
    """Centres at least this far apart (the fingers fit between, rule V's clearance)."""
    names: list[str] | None = None
    """The cubes to move (default: every cube standing on the table); a cube on one of
    them moves with it."""
    camera_range: LengthRange | None = None
    """Only where the cube's centre is this far from the camera's lens (3-D)."""
    seen_whole: bool = False
    """Only where no cube hides part of another as the camera's lens sees them (their
    angular extents, seen from the lens, do not overlap; a cube on another excepted)."""
    reachable: bool = False
    """Only where the arm reaches the cube (on the table, and above it to carry)."""
    edge_on: float = Field(default=0.0, ge=0.0, le=1.0)
    """The chance that a cube's yaw is instead the one that shows the camera one of its
    vertical faces exactly edge-on (its normal square to the line of sight)."""


class ArmDraws(_Model):
    error_field: LengthRange | None = None
    """The coordination error field's largest value (its seed is drawn too)."""
    repeatability: LengthRange | None = None
    wavelength: LengthRange | None = None
    """The error field's wavelength (how fast it varies over the table)."""
    z_max: LengthRange | None = None
    """The error field's largest vertical error."""


class CameraDraws(_Model):
    drift: NumberRange | None = None
    """Raster units of pot drift at the head's starting angles, in a direction drawn at
    random: all of it in the pan and tilt pot offsets unless ``scale_share`` is given."""
    scale_share: NumberRange | None = None
    """The share (0-1) of ``drift`` put into the pan and tilt pot scales instead (in a
    second direction drawn at random): an error that grows with the pot reading, so it
    differs from one head direction to another."""
    focus: LengthRange | None = None
    """The focus pot offset's drift (FOCLEN0, A.2): the lens-to-vidicon distance the
    robot believes is off by this much (a length, either sign)."""

    @model_validator(mode="after")
    def _share_needs_drift(self) -> CameraDraws:
        if self.scale_share is not None and self.drift is None:
            raise ValueError("scale_share is a share of drift: give drift too")
        if self.scale_share is not None and not 0.0 <= self.scale_share.lo <= \
                self.scale_share.hi <= 1.0:
            raise ValueError("scale_share is a range within [0, 1]")
        return self


class Clutter(_Model):
    """Extra cubes on the table, placed where the cubes may go and apart from all."""

    count: tuple[int, int] = Field(default=(0, 0))
    """How many, drawn between the two (inclusive)."""
    size: LengthRange = LengthRange(lo=1.0, hi=1.5, unit=INCH)
    sizes: list[Length] | None = Field(default=None, min_length=1)
    """Instead of ``size``: one of these edges, with equal chances."""
    near: LengthRange | None = None
    """Put each clutter cube this far (the gap between the two squares on the table) from
    one of the ``near_to`` cubes, drawn at random, and no nearer than the range's low end
    to any cube: clutter inside the camera's windows round the task's cubes."""
    near_to: list[str] | None = None
    """The cubes clutter goes near (default: the base scene's cubes)."""
    names: list[str] = Field(default_factory=lambda: list("CDEFGHIJ"), min_length=1)
    faces: tuple[float, float, float, float, float, float] = (0.6, 0.48, 0.68, 0.8, 0.92, 0.3)

    @model_validator(mode="after")
    def _counts(self) -> Clutter:
        lo, hi = self.count
        if not 0 <= lo <= hi:
            raise ValueError("count is [fewest, most] with 0 <= fewest <= most")
        if hi > len(self.names):
            raise ValueError(f"count allows {hi} cubes but only {len(self.names)} names")
        return self


class Choose(_Model):
    """One of these values, drawn with equal chances."""

    choose: list[str | int | float] = Field(min_length=1)


class FreePlace(_Model):
    """A free table point for a plan that puts a cube down: clear of every cube by more
    than ``clear`` and not on the table just behind a cube as the camera sees it (up to
    ``shadow``), where a cube's top would fall on the table plane in the image and a
    look at the place could not tell it from a cube lying there."""

    x: LengthRange
    y: LengthRange
    clear: Length = Field(default=3.2 * INCH, ge=0.0)
    shadow: Length = Field(default=3.0 * INCH, ge=0.0)
    params: tuple[str, str] = ("x", "y")
    """The plan parameters that get the point's x and y."""


class TaskDraws(_Model):
    """Plan parameters drawn with each scene (set only when the plan has them)."""

    params: dict[str, str | int | float | bool | Choose] = Field(default_factory=dict)
    free_place: FreePlace | None = None


class FamilySpec(_Model):
    """A family file."""

    family: str = Field(min_length=1)
    description: str = ""
    base: str = "default"
    """The scene the draws change: a bundled scene's name or a file (relative to the
    family file)."""
    cubes: CubeDraws | None = None
    arm: ArmDraws = ArmDraws()
    camera: CameraDraws = CameraDraws()
    lighting: NumberRange | None = None
    clutter: Clutter | None = None
    tasks: dict[str, TaskDraws] = Field(default_factory=dict)
    """By plan name (``GRASP``, case does not matter)."""


@dataclass(frozen=True)
class Draw:
    """One seed's scene, and the task values a plan gets with it."""

    seed: int
    scene: dict[str, Any]
    """The scene as a fresh dict (SI numbers where drawn), as a scene file would read."""
    family: Family

    def params_for(self, plan: Any) -> dict[str, str]:
        """The ``-p`` values this draw gives ``plan`` (a loaded plan: its name and
        parameters decide which task draws apply)."""
        return self.family.task_params(self, plan.name, set(plan.params))

    def scene_text(self) -> str:
        """The scene as a YAML file (floats written exactly)."""
        head = f"# drawn by scene family {self.family.name}, seed {self.seed}\n"
        return head + yaml.safe_dump(self.scene, sort_keys=False)


class Family:
    """A validated family with its base scene."""

    def __init__(self, spec: FamilySpec, base_scene: dict[str, Any], source: str) -> None:
        self.spec = spec
        self.base_scene = base_scene
        self.source = source

    @property
    def name(self) -> str:
        return self.spec.family

    def to_json(self) -> dict[str, Any]:
        """Everything a worker needs to draw (no file is read again)."""
        return {"spec": self.spec.model_dump(mode="json"), "base_scene": self.base_scene,
                "source": self.source}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Family:
        return cls(FamilySpec.model_validate(data["spec"]), data["base_scene"],
                   str(data.get("source", "")))

    def digest(self) -> str:
        """A short hash of what the family draws (spec and base scene)."""
        text = json.dumps({"spec": self.spec.model_dump(mode="json"),
                           "base": self.base_scene}, sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:12]

    # ----------------------------------------------------------------- drawing
    def draw(self, seed: int) -> Draw:
        """The scene of ``seed``: the base scene with this seed's draws."""
        rng = np.random.default_rng(seed)
        spec = self.spec
        data = copy.deepcopy(self.base_scene)
        data["seed"] = seed
        if spec.cubes is not None:
            self._place_cubes(data, spec.cubes, rng)
        arm = data.setdefault("arm", {})
        if spec.arm.error_field is not None:
            fieldspec = arm.setdefault("error_field", {})
            fieldspec["max"] = spec.arm.error_field.draw(rng)
            fieldspec["seed"] = int(rng.integers(1 << 30))
        if spec.arm.repeatability is not None:
            arm["repeatability"] = spec.arm.repeatability.draw(rng)
        for key in ("wavelength", "z_max"):
            span = getattr(spec.arm, key)
            if span is not None:
                arm.setdefault("error_field", {})[key] = span.draw(rng)
        if spec.camera.drift is not None:
            units = spec.camera.drift.draw(rng)
            angle = float(rng.uniform(0.0, 2.0 * math.pi))
            share = spec.camera.scale_share.draw(rng) if spec.camera.scale_share else 0.0
            drift = _camera(data).setdefault("drift", {})
            offset = units * (1.0 - share) * RASTER_ANGLE
            drift["pan_pot_offset"] = offset * math.cos(angle)
            drift["tilt_pot_offset"] = offset * math.sin(angle)
            if spec.camera.scale_share is not None:
                drift.update(_scale_drift(data, units * share, float(
                    rng.uniform(0.0, 2.0 * math.pi))))
        if spec.camera.focus is not None:
            sign = 1.0 if rng.uniform() < 0.5 else -1.0
            _camera(data).setdefault("drift", {})["focus_offset"] = \
                sign * spec.camera.focus.draw(rng)
        if spec.lighting is not None:
            data["lighting"] = spec.lighting.draw(rng)
        if spec.clutter is not None:
            self._clutter(data, spec.clutter, rng)
        return Draw(seed, data, self)

    def _fits(self, cubes: CubeDraws, data: Mapping[str, Any],
              placed: list[tuple[str, float, float, float, float]]) -> bool:
        """Whether cubes at ``placed`` (name, x, y, yaw, size) meet the family's
        constraints: distance from the lens, the arm's reach, seen whole."""
        lens = _lens(data)
        if cubes.camera_range is not None:
            lo, hi = cubes.camera_range.si
            if not all(lo <= math.dist(lens, (x, y, size / 2)) <= hi
                       for _, x, y, _, size in placed):
                return False
        if cubes.reachable and not all(_reachable(x, y, size) for _, x, y, _, size in placed):
            return False
        if cubes.seen_whole:
            stacked = _stacked_pairs(data)
            views = [(n, _extent(lens, x, y, yaw, size, _base_height(data, n)),
                      math.dist(lens, (x, y, size / 2))) for n, x, y, yaw, size in placed]
            for i, (na, ea, _) in enumerate(views):
                for nb, eb, _ in views[i + 1:]:
                    if (na, nb) not in stacked and (nb, na) not in stacked \
                            and _overlap(ea, eb):
                        return False
        return True

    def _place_cubes(self, data: dict[str, Any], cubes: CubeDraws,
                     rng: np.random.Generator) -> None:
        objects = data.get("objects") or []
        moved = [o for o in objects if (o["name"] in cubes.names if cubes.names is not None
                                        else o.get("support", "table") == "table")]
        old = {o["name"]: _xy(o) for o in objects}
        constrained = (cubes.camera_range is not None or cubes.seen_whole or cubes.reachable)
        for _ in range(TRIES):
            pts = [(cubes.x.draw(rng), cubes.y.draw(rng), cubes.yaw.draw(rng)) for _ in moved]
            if cubes.edge_on > 0.0:
                lens = _lens(data)
                pts = [(x, y, _edge_on_yaw(lens, x, y) if rng.uniform() < cubes.edge_on
                        else yaw) for x, y, yaw in pts]
            if not all(math.dist(a[:2], b[:2]) > cubes.apart
                       for i, a in enumerate(pts) for b in pts[i + 1:]):
                continue
            if not constrained:
                break
            trial = copy.deepcopy(data)
            _apply(trial, moved, pts, old)
            if self._fits(cubes, trial, _placed(trial)):
                break
        else:
            raise SceneError(f"scene family {self.name}: cannot put {len(moved)} cubes "
                             f"{cubes.apart / INCH:.2f} in apart in its ranges (with its "
                             "constraints)", file=self.source)
        _apply(data, moved, pts, old)

    def _clutter(self, data: dict[str, Any], clutter: Clutter,
                 rng: np.random.Generator) -> None:
        cubes = self.spec.cubes
        if cubes is None:
            raise SceneError(f"scene family {self.name}: clutter needs a cubes section "
                             "(where cubes may go)", file=self.source)
        objects = data.setdefault("objects", [])
        taken = {o["name"] for o in objects}
        names = [n for n in clutter.names if n not in taken]
        anchors = [o for o in objects if clutter.near_to is None or o["name"] in clutter.near_to]
        n = int(rng.integers(clutter.count[0], clutter.count[1] + 1))
        for name in names[:n]:
            size = (float(rng.choice(clutter.sizes)) if clutter.sizes
                    else clutter.size.draw(rng))
            for _ in range(TRIES):
                if clutter.near is None:
                    x, y, yaw = cubes.x.draw(rng), cubes.y.draw(rng), cubes.yaw.draw(rng)
                    if all(math.dist((x, y), _xy(o)) > cubes.apart for o in objects):
                        break
                    continue
                x, y, yaw = self._near(anchors, size, clutter.near, cubes, rng)
                new = {"name": name, "size": size, "position": [x, y], "yaw": yaw}
                lo = clutter.near.si[0]
                if all(_gap(_square_of(new), _square_of(o)) >= lo for o in objects) \
                        and abs(x) < TABLE_LIMIT and abs(y) < TABLE_LIMIT \
                        and self._fits(cubes, {**data, "objects": [*objects, new]},
                                       _placed({"objects": [*objects, new]})):
                    break
            else:
                raise SceneError(f"scene family {self.name}: no room for clutter cube "
                                 f"{name}", file=self.source)
            objects.append({"name": name, "size": size, "position": [x, y], "yaw": yaw,
                            "faces": list(clutter.faces)})

    @staticmethod
    def _near(anchors: list[dict[str, Any]], size: float, near: LengthRange,
              cubes: CubeDraws, rng: np.random.Generator) -> tuple[float, float, float]:
        """A clutter cube's x, y, yaw with its gap to a random anchor cube drawn from
        ``near`` (the centre walked out along a random bearing until the gap is it)."""
        anchor = anchors[int(rng.integers(len(anchors)))]
        gap, bearing, yaw = near.draw(rng), float(rng.uniform(0.0, 2.0 * math.pi)), \
            cubes.yaw.draw(rng)
        ax, ay = _xy(anchor)
        a_sq = _square_of(anchor)
        r = (_size(anchor) + size) / 2 + gap
        for _ in range(8):  # the gap grows with r along the bearing: a few steps find it
            x, y = ax + r * math.cos(bearing), ay + r * math.sin(bearing)
            r += gap - _gap(footprint(x, y, yaw, size), a_sq)
        return ax + r * math.cos(bearing), ay + r * math.sin(bearing), yaw

    def task_params(self, draw: Draw, plan_name: str, plan_params: set[str]
                    ) -> dict[str, str]:
        """The ``-p`` values of the task draws for plan ``plan_name`` (only those the
        plan has), from the generator seeded [seed, 7]."""
        from planexec.plan.params import param_text

        tasks = {k.lower(): v for k, v in self.spec.tasks.items()}
        task = tasks.get(plan_name.lower())
        if task is None:
            return {}
        rng = np.random.default_rng([draw.seed, TASK_STREAM])
        out: dict[str, Any] = {}
        for name, value in task.params.items():
            if isinstance(value, Choose):
                value = rng.choice(value.choose).item()
            if name in plan_params:
                out[name] = value
        if task.free_place is not None:
            x, y = _free_place(draw.scene, task.free_place, rng, self)
            for name, v in zip(task.free_place.params, (x, y), strict=True):
                if name in plan_params:
                    out[name] = v
        return {k: param_text(v) for k, v in out.items()}


def _xy(obj: Mapping[str, Any]) -> tuple[float, float]:
    x, y = obj["position"]
    return float(parse_quantity(x, "length")), float(parse_quantity(y, "length"))


TABLE_LIMIT = 19.0 * INCH
"""Clutter centres stay this far inside the table's edge (it spans +-20 in)."""


def _size(obj: Mapping[str, Any]) -> float:
    return float(parse_quantity(obj["size"], "length"))


def _yaw(obj: Mapping[str, Any]) -> float:
    return float(parse_quantity(obj.get("yaw", 0.0), "angle"))


def _apply(data: dict[str, Any], moved: list[dict[str, Any]],
           pts: list[tuple[float, float, float]], old: Mapping[str, tuple[float, float]]
           ) -> None:
    """Put the ``moved`` cubes of ``data`` at ``pts``; a cube on a moved one goes with it."""
    objects = data.get("objects") or []
    names = [o["name"] for o in moved]
    by_name = {o["name"]: o for o in objects}
    for name, (x, y, yaw) in zip(names, pts, strict=True):
        by_name[name]["position"] = [x, y]
        by_name[name]["yaw"] = yaw
    for obj in objects:
        below = obj.get("support", "table")
        if below != "table" and obj["name"] not in names and below in old:
            (bx, by), (ox, oy) = old[below], old[obj["name"]]
            nx, ny = _xy(by_name[below])
            obj["position"] = [nx + ox - bx, ny + oy - by]


def _placed(data: Mapping[str, Any]) -> list[tuple[str, float, float, float, float]]:
    return [(o["name"], *_xy(o), _yaw(o), _size(o)) for o in data.get("objects") or []]


def _stacked_pairs(data: Mapping[str, Any]) -> set[tuple[str, str]]:
    return {(o["name"], o["support"]) for o in data.get("objects") or []
            if o.get("support", "table") != "table"}


def _base_height(data: Mapping[str, Any], name: str) -> float:
    """Height of a cube's bottom (the tops of the cubes it stands on)."""
    by_name = {o["name"]: o for o in data.get("objects") or []}
    z, below = 0.0, by_name[name].get("support", "table")
    while below != "table" and below in by_name:
        z += _size(by_name[below])
        below = by_name[below].get("support", "table")
    return z


def _lens(data: Mapping[str, Any]) -> tuple[float, float, float]:
    """The camera's lens position (t.c.s.) as the base scene truly has it."""
    cam = data["camera"]
    head = cam.get("true", cam.get(True))
    x, y, z = (float(parse_quantity(v, "length")) for v in head["model"]["p"][:3])
    return x, y, z


def _square_of(obj: Mapping[str, Any]) -> list[tuple[float, float]]:
    x, y = _xy(obj)
    return footprint(x, y, _yaw(obj), _size(obj))


def _separated(p: list[tuple[float, float]], q: list[tuple[float, float]]) -> bool:
    """Whether two convex polygons are apart (a separating axis among their edges')."""
    for poly in (p, q):
        for i, a in enumerate(poly):
            b = poly[(i + 1) % len(poly)]
            n = (a[1] - b[1], b[0] - a[0])
            pp = [n[0] * v[0] + n[1] * v[1] for v in p]
            qq = [n[0] * v[0] + n[1] * v[1] for v in q]
            if max(pp) < min(qq) or max(qq) < min(pp):
                return True
    return False


def _gap(p: list[tuple[float, float]], q: list[tuple[float, float]]) -> float:
    """The shortest distance between two footprints (0 when they overlap)."""
    if not _separated(p, q):
        return 0.0
    return min(min(segment_distance(v, a, poly[(i + 1) % 4]) for i, a in enumerate(poly)
                   for v in other) for poly, other in ((p, q), (q, p)))


def _edge_on_yaw(lens: tuple[float, float, float], x: float, y: float) -> float:
    """The yaw in [-45, 45) deg at which one vertical face of a cube at (x, y) is seen
    exactly edge-on from the lens: a face normal square to the line of sight."""
    bearing = math.atan2(y - lens[1], x - lens[0])
    quarter = math.pi / 2
    return (bearing + quarter / 2) % quarter - quarter / 2


def _extent(lens: tuple[float, float, float], x: float, y: float, yaw: float, size: float,
            base: float) -> tuple[float, float, float, float]:
    """A cube's angular extent seen from the lens: (azimuth low, high, elevation low,
    high), radians, over its eight corners."""
    az, el = [], []
    for cx, cy in footprint(x, y, yaw, size):
        for z in (base, base + size):
            dx, dy, dz = cx - lens[0], cy - lens[1], z - lens[2]
            az.append(math.atan2(dx, dy))
            el.append(math.atan2(dz, math.hypot(dx, dy)))
    return min(az), max(az), min(el), max(el)


def _overlap(a: tuple[float, float, float, float], b: tuple[float, float, float, float]
             ) -> bool:
    return a[0] < b[1] and b[0] < a[1] and a[2] < b[3] and b[2] < a[3]


def _reachable(x: float, y: float, size: float) -> bool:
    """Whether the arm reaches a cube at (x, y): down to grasp it and above to carry it."""
    from planexec.hw.sim.kinematics import ArmGeometry, inverse

    try:
        inverse(ArmGeometry(), np.array([x, x]), np.array([y, y]),
                np.array([size / 2, size + 3.0 * INCH]), np.zeros(2))
    except ValueError:
        return False
    return True


def _scale_drift(data: Mapping[str, Any], units: float, angle: float) -> dict[str, float]:
    """Pan and tilt pot-scale drifts that move the image by ``units`` raster units (in
    direction ``angle``) at the head's starting angles: the drift times the pot reading."""
    head = data["camera"].get("true", data["camera"].get(True))
    model = head["model"]
    out = {}
    for axis, part in (("pan", math.cos(angle)), ("tilt", math.sin(angle))):
        offset = float(parse_quantity(model.get(f"{axis}_pot_offset", 0.0), "angle"))
        scale = float(parse_quantity(model[f"{axis}_pot_scale"], "angle"))
        pot = (float(parse_quantity(head[axis], "angle")) - offset) / scale
        out[f"{axis}_pot_scale"] = units * part * RASTER_ANGLE / pot if pot else 0.0
    return out


def _camera(scene: dict[str, Any]) -> dict[str, Any]:
    return scene.setdefault("camera", {})


def _free_place(scene: Mapping[str, Any], place: FreePlace, rng: np.random.Generator,
                family: Family) -> tuple[float, float]:
    cam = scene["camera"]
    head = cam.get("true", cam.get(True))  # YAML 1.1 reads the key true: as True
    cx, cy = (float(parse_quantity(v, "length")) for v in head["model"]["p"][:2])
    steps = [float(k) for k in range(int(round(place.shadow / INCH)) + 1)]
    behind = []
    for o in scene.get("objects") or []:
        ox, oy = _xy(o)
        d = math.hypot(ox - cx, oy - cy)
        behind += [(ox + k * (ox - cx) / d * INCH, oy + k * (oy - cy) / d * INCH)
                   for k in steps]
    for _ in range(TRIES):
        x, y = place.x.draw(rng), place.y.draw(rng)
        if all(math.dist((x, y), p) > place.clear for p in behind):
            return float(x), float(y)
    raise SceneError(f"scene family {family.name}: no free place in its ranges",
                     file=family.source)


# --------------------------------------------------------------------- loading


def find_family_file(ref: str | Path) -> Path:
    """The family file ``ref`` names: a path, or a bundled family's name."""
    p = Path(ref)
    if p.is_file():
        return p
    for cand in (p.name, f"{p.name}.yaml", f"{p.name}.yml"):
        if (BUNDLED / cand).is_file():
            return BUNDLED / cand
    known = ", ".join(sorted(f.stem for f in BUNDLED.glob("*.yaml")))
    raise SceneError(f"no scene family {str(ref)!r} (a family file, or one of the bundled "
                     f"families: {known})")


def bundled_families() -> list[str]:
    return sorted(f.stem for f in BUNDLED.glob("*.yaml"))


def load_family(ref: str | Path) -> Family:
    """A validated family from its file or bundled name; errors name file:line:col."""
    return _load_family(str(find_family_file(ref).resolve()))


@cache
def _load_family(path: str) -> Family:
    data, marks = load_yaml(path, error_cls=SceneError)
    return family_from_data(data, marks, Path(path).parent)


def family_from_data(data: Any, marks: Marks, folder: Path) -> Family:
    """A family from parsed YAML (``marks`` locate errors; ``folder`` resolves ``base``)."""
    from planexec.hw.sim.scene import load_scene

    if not isinstance(data, dict):
        raise marks.error(SceneError, "a scene family is a mapping (family, base, cubes, ...)")
    try:
        spec = FamilySpec.model_validate(data)
    except ValidationError as exc:
        raise validation_error(exc, marks, SceneError) from None
    if spec.clutter is not None and spec.cubes is None:
        raise marks.error(SceneError, "clutter needs a cubes section (where cubes may go)",
                          ("clutter",))
    base = Path(spec.base)
    base_file = folder / base if not base.is_absolute() and (folder / base).is_file() \
        else Path(find_scene_file(spec.base) or spec.base)
    if not base_file.is_file():
        raise marks.error(SceneError, f"base scene {spec.base!r} not found (a bundled "
                          "scene's name or a file next to the family)", ("base",))
    base_data, _ = load_yaml(base_file, error_cls=SceneError)
    cam = base_data.get("camera") if isinstance(base_data, dict) else None
    if isinstance(cam, dict) and True in cam:  # YAML 1.1 reads the key true: as True
        base_data["camera"] = {("true" if k is True else k): v for k, v in cam.items()}
    load_scene(base_file)  # the base scene's own errors, located in its file
    family = Family(spec, base_data, marks.file)
    try:
        load_scene(family.draw(0).scene)
    except InputError as exc:
        raise marks.error(SceneError, f"the family draws an invalid scene (seed 0): "
                          f"{exc.message}") from None
    return family


__all__ = ["BUNDLED", "Draw", "Family", "FamilySpec", "bundled_families", "find_family_file",
           "load_family"]
