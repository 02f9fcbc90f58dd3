"""Restating what the robot knows when its camera model changes (thesis 4.4, 5.1.5).

Calibration updating replaces the camera model mid-run (or a run starts from a model
an earlier run calibrated), but the robot's stored image corrections (WM2, found -
predicted by the OLD model) and c.t.c. (WM6, located through the old model) were
made with the old one. Each is restated through the image: where the old model put
the point at the pot readings it was seen at, the new model says it is.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

from pydantic import BaseModel, ConfigDict

from planexec.geometry import camera as cm
from planexec.geometry.camera import CameraParams
from planexec.geometry.table import SQUARES_PER_SIDE, square_centre
from planexec.perception.calibration import PanTiltUpdate
from planexec.units import INCH
from planexec.world import WorldModel, square_key

MARK_HEIGHT = 2.0 * INCH
"""Typical hand-mark height over a square, for restating its stored correction."""


class _Result(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


Pots = tuple[float, float, float]
"""Pan, tilt and focus pot readings."""


def centring_pots(model: CameraParams, point: Sequence[float]) -> Pots:
    """The pot readings at which ``model`` centres and focuses on ``point`` (CAM_CENTER)."""
    pan, tilt, rng = cm.centre_angles(model, point)
    pan_pot, tilt_pot = cm.angles_to_pots(model, pan, tilt)
    focus_pot = cm.foc_to_focus_pot(model, cm.foc_for_range(model.focal_length, rng))
    return pan_pot, tilt_pot, focus_pot


def _image(model: CameraParams, point: Sequence[float], pots: Pots) -> tuple[float, float]:
    pan, tilt = cm.pots_to_angles(model, pots[0], pots[1])
    return cm.project(model, point, pan, tilt, cm.focus_pot_to_foc(model, pots[2]))


def rebase_correction(old: CameraParams, new: CameraParams, point: Sequence[float],
                      correction: tuple[float, float]) -> tuple[float, float]:
    """A stored image correction (found - predicted by ``old``, 5.1.5 b) restated for
    ``new``: at the pots that centre ``point`` with the old model the true image is
    the old prediction plus the correction, and the new model predicts it elsewhere
    by the difference of the two models there."""
    pots = centring_pots(old, point)
    x0, y0 = _image(old, point, pots)
    xn, yn = _image(new, point, pots)
    return correction[0] + x0 - xn, correction[1] + y0 - yn


def restate_point(old: CameraParams, new: CameraParams, point: Sequence[float],
                  pots: Pots | None = None) -> tuple[float, float]:
    """Table x, y of a point the ``old`` model located on the plane z = point[2] (the
    support hypothesis, 4.1.2), located again with the ``new`` model: its image
    through the old model at ``pots`` (default: the pots that centre it), back onto the
    same plane through the new one."""
    pots = pots or centring_pots(old, point)
    xi, yi = _image(old, point, pots)
    pan, tilt = cm.pots_to_angles(new, pots[0], pots[1])
    p = cm.image_to_table(new, xi, yi, pan, tilt, cm.focus_pot_to_foc(new, pots[2]),
                          height=float(point[2]))
    return float(p[0]), float(p[1])


class SquareUpdate(_Result):
    """One WM2/WM3 update a calibration run makes."""

    square: tuple[int, int]
    dx: float
    """Raster units."""
    dy: float
    source: Literal["measured", "rebased"]
    """Measured by this run, or a stored correction restated for the new model."""


def square_updates(update: PanTiltUpdate, world: WorldModel | None) -> list[SquareUpdate]:
    """The corrections the run measured (5.1.5 b), and every other known square's
    stored correction restated for the new model (else the next FIND_HAND there
    would be misled by the whole model change)."""
    measured = update.corrections()
    out = [SquareUpdate(square=sq, dx=dx, dy=dy, source="measured")
           for sq, (dx, dy) in sorted(measured.items())]
    if world is None or update.params is update.old:
        return out
    for i in range(SQUARES_PER_SIDE):
        for j in range(SQUARES_PER_SIDE):
            sq = world.state.squares[square_key(i, j)]
            if not sq.known or (i, j) in measured:
                continue
            x, y = square_centre(i, j)
            try:
                dx, dy = rebase_correction(update.old, update.params, (x, y, MARK_HEIGHT),
                                           (sq.dx, sq.dy))
            except ValueError:  # a square the head cannot centre on
                continue
            out.append(SquareUpdate(square=(i, j), dx=dx, dy=dy, source="rebased"))
    return out


class ObjectUpdate(_Result):
    """One object's c.t.c. (WM6) restated for a new camera model."""

    object: str
    x: float
    y: float
    """Table coordinates, m."""
    stale: bool
    """WM7 was stale (and stays so)."""


def object_updates(old: CameraParams, new: CameraParams, world: WorldModel | None
                   ) -> list[ObjectUpdate]:
    """Every known c.t.c. located again with the new model: WM6 came from the old one
    (the scene analysis, LOCATE_CUBE), and is wrong by the whole model change."""
    out: list[ObjectUpdate] = []
    if world is None or new is old:
        return out
    for obj in world.state.objects.values():
        c = obj.ctc
        if c is None or obj.ctc_status == "unknown":
            continue
        try:
            x, y = restate_point(old, new, (c.x, c.y, c.z - obj.size / 2))
        except ValueError:
            continue
        out.append(ObjectUpdate(object=obj.name, x=x, y=y, stale=obj.ctc_status == "stale"))
    return out
