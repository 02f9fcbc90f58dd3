"""The world model's data (thesis 5.1.6, WM1-WM14) as pydantic models.

These are plain records; every change goes through the named operations of
:class:`planexec.world.model.WorldModel`, which journal it and can undo it.
Lengths are metres, angles radians, image corrections raster units.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

from planexec.geometry.table import SQUARES_PER_SIDE
from planexec.units import LIMITS

_FINITE = ConfigDict(extra="forbid", allow_inf_nan=False)
_REACH = LIMITS["length"][0]
"""Metres: no position of the rig is further from the table's centre."""
_TURN = LIMITS["angle"][0]
_RASTER = 1_000.0
"""Raster units: an image correction is a few units; the image is 333 x 256."""

Freshness = Literal["fresh", "stale", "unknown"]
"""WM7: c.t.c. found for the current location ("fresh"), from before a small move
such as LIFT ("stale"), or no longer meaningful after MOVETO ("unknown")."""

Support = str
"""WM10 values: an object's name or ``"table"``; ``None`` means unsupported."""

TABLE = "table"


class Pose(BaseModel):
    """A position on/above the table (t.c.s., metres) and a yaw about z (radians)."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)
    x: float = Field(ge=-_REACH, le=_REACH)
    y: float = Field(ge=-_REACH, le=_REACH)
    z: float = Field(0.0, ge=-_REACH, le=_REACH)
    yaw: float = Field(0.0, ge=-_TURN, le=_TURN)


class InHand(BaseModel):
    """WM4 for cubes: the grasp's remaining errors along the two hand-mark edges."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)
    along_x: float = Field(0.0, ge=-0.1, le=0.1)
    """Remaining error along the h.c.s. x axis (the closing axis), metres."""
    along_y: float = Field(0.0, ge=-0.1, le=0.1)
    """Remaining error along the h.c.s. y axis, metres."""


class SquareCorrection(BaseModel):
    """One 4-inch table square's image-coordinate corrections (5.1.5)."""

    model_config = _FINITE
    dx: float = Field(0.0, ge=-_RASTER, le=_RASTER)
    """WM2: i.c.s. x correction (found minus predicted), raster units."""
    dy: float = Field(0.0, ge=-_RASTER, le=_RASTER)
    """WM2: i.c.s. y correction, raster units."""
    known: bool = False
    """WM3: whether the corrections were obtained for this square."""
    updates: int = Field(0, ge=0)
    """How many times the hand-mark was found over this square."""


_Unit = Annotated[float, Field(ge=-1.0, le=1.0)]
"""A component of a unit vector."""


class ObjectState(BaseModel):
    """What the robot believes about one object (a cube)."""

    model_config = _FINITE
    name: str
    size: float = Field(gt=0, le=0.5)
    """WM5: the prototype; for cubes the edge length (m)."""
    ctc: Pose | None = None
    """WM6: position from the camera (c.t.c.)."""
    ctc_status: Freshness = "unknown"
    """WM7: whether WM6 was updated for the object's current location."""
    htc: Pose | None = None
    """WM8: position from the arm model (h.t.c.), or WM6 copied as a first guess."""
    htc_known: bool = False
    """WM8: True when ``htc`` came from a grasp, False when it is the copied WM6."""
    supports: str | None = None
    """WM9: the object directly supported by this one (one at most)."""
    support: Support | None = TABLE
    """WM10: what supports this object: an object, ``"table"``, or None (unsupported)."""
    stable: bool = True
    """WM11: whether the object is stable and hence can be released."""
    firmly_held: bool = False
    """WM12: whether the hand holds the object firmly (it moves with the hand)."""
    in_hand: InHand | None = None
    """WM4: the object's pose in the hand (remaining grasp errors), while held."""
    visibility: float | None = Field(None, ge=-1.0, le=1.0)
    """WM13: sine of the angle between the line of sight and the most visible face."""
    normals: tuple[tuple[_Unit, _Unit, _Unit], ...] = ()
    """WM14: normals of the visible vertical faces, unit vectors in table axes (the thesis
    writes "in o.t.c.", which its own lists never define: the normals follow from the
    orientation the camera measured, WM6's c.t.c.)."""

    def best_pose(self) -> Pose | None:
        """The position to trust: a current c.t.c., else a known h.t.c., else any."""
        if self.ctc is not None and self.ctc_status != "unknown":
            return self.ctc
        if self.htc is not None and self.htc_known:
            return self.htc
        return None


def square_key(i: int, j: int) -> str:
    """JSON key of table square (i, j)."""
    return f"{i},{j}"


def all_squares() -> dict[str, SquareCorrection]:
    """The 10 x 10 table squares, none known."""
    return {square_key(i, j): SquareCorrection()
            for i in range(SQUARES_PER_SIDE) for j in range(SQUARES_PER_SIDE)}


class WorldState(BaseModel):
    """The whole world model as saved to JSON."""

    model_config = _FINITE
    version: Literal[1] = 1
    held: str | None = None
    """WM1: the object that may be in the hand (not necessarily firmly, see WM12)."""
    squares: dict[str, SquareCorrection] = Field(default_factory=all_squares)
    """WM2/WM3 per 4-inch square, keyed ``"i,j"`` (planexec.geometry.table.table_square)."""
    objects: dict[str, ObjectState] = Field(default_factory=dict)
