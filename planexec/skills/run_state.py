"""The typed state one run's skills share besides the world model.

The 1972 program kept one camera model (CAMERA_MODEL, A.1) that calibration updating
refined and every routine read (chapter 4); the run here also learns how c.t.c. shift
with height (LOCATE_TOP_EDGES). Both are fields of :class:`RunState`, set only through
:meth:`RunState.learn_camera` and :meth:`RunState.learn_height_shift`, which write a
``run_state`` trace record; ``--world-state`` saves and loads them by type
(planexec.memory). The run's services (planexec.skills.services) are a cache here:
typed, never saved.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

if TYPE_CHECKING:
    from planexec.geometry.camera import CameraParams
    from planexec.skills.services import Services

log = logging.getLogger(__name__)


TILT_PRIOR = 0.010
"""What the head's tilt error may be before anything has measured it (rad, one standard
deviation): a tilt pot constant drifted by up to 20 raster units turns the believed rays
by up to about 16 mrad (docs/envelope.md item 20)."""


class HeightShift(BaseModel):
    """What separates a vertical edge's top and bottom ends measured in one view, so that
    measurements at different heights compare (planexec.skills.locate.to_table_frame):
    the evidence of the head's tilt error pooled over every such measurement of the run
    (a drifted tilt pot turns every view's rays alike; what that does at a height depends
    on the view, so the angle, not one view's shift, serves every view), and the last
    measurement's shift per metre of height there (x, y: kept for the record, and used
    only where no tilt evidence was pooled, as by files written before it was)."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    x: float = Field(description="Shift along the table's x axis per metre of height "
                     "(metres per metre).")
    y: float = Field(description="Shift along the table's y axis per metre of height "
                     "(metres per metre).")
    source: Literal["top_edges", "vertical_edge"] = Field("top_edges", description=(
        "What measured it: ``top_edges``, LOCATE_TOP_EDGES' corner against the bottom "
        "vertex under it (any cube it locates on the table, the hand perhaps in view); "
        "``vertical_edge``, HEIGHT_SHIFT's two ends of one vertical edge through a longer "
        "lens, looks that agree, which later top-edge measurements do not replace."))
    tilt_sum: float = Field(0.0, description=(
        "Sum over the measurements pooled of s . -r / noise^2 (1/rad): r a vertical "
        "edge's top end minus its bottom end in x-y, s how r changes per radian of tilt "
        "error (planexec.geometry.tilt_error.tilt_evidence)."))
    tilt_info: float = Field(0.0, ge=0.0, description=(
        "Sum of s . s / noise^2 (1/rad^2): the evidence's weight; 0 when nothing was "
        "pooled."))

    def tilt(self) -> tuple[float, float] | None:
        """The tilt error (believed minus true, rad) the pooled evidence gives, drawn to
        none by :data:`TILT_PRIOR`, and its standard deviation; None without evidence."""
        if self.tilt_info <= 0.0:
            return None
        info = self.tilt_info + TILT_PRIOR ** -2
        return self.tilt_sum / info, info ** -0.5

    def pooled(self, other: HeightShift) -> HeightShift:
        """This shift's evidence and ``other``'s together (``other``'s shift and source)."""
        return other.model_copy(update={"tilt_sum": self.tilt_sum + other.tilt_sum,
                                        "tilt_info": self.tilt_info + other.tilt_info})


def tilt_estimate(shift: HeightShift | None) -> float:
    """The run's tilt error so far (rad; 0 before any evidence): what new evidence is
    linearised about."""
    tilt = shift.tilt() if shift is not None else None
    return 0.0 if tilt is None else tilt[0]


def _no_record(kind: str, **data: Any) -> None:
    return None


@dataclass
class RunState:
    """What the skills of one run learned and later skills use: the camera model
    calibration updating left (None: not changed in this run), the height shift, and
    the run's services (a cache)."""

    camera: CameraParams | None = None
    """The camera model calibration updating left in this run, else None."""
    height_shift: HeightShift | None = None
    """The c.t.c. shift per height last measured (or brought by ``--world-state``)."""
    services: Services | None = field(default=None, repr=False, compare=False)
    """The run's services (planexec.skills.services), built on first use."""

    def learn_camera(self, params: CameraParams,
                     record: Callable[..., None] = _no_record) -> None:
        """Calibration updating made ``params`` the run's camera model (traced)."""
        self.camera = params
        record("run_state", field="camera", value=params.model_dump())

    def learn_height_shift(self, shift: HeightShift,
                           record: Callable[..., None] = _no_record) -> None:
        """A new height shift was measured (traced)."""
        self.height_shift = shift
        record("run_state", field="height_shift", value=shift.model_dump())

    def pool_height_shift(self, shift: HeightShift,
                          record: Callable[..., None] = _no_record) -> None:
        """``shift`` measured: its tilt evidence added to the run's (a drifted pot turns
        every view alike, so all evidence adds), its shift per height and source kept."""
        kept = self.height_shift
        self.learn_height_shift(shift if kept is None else kept.pooled(shift), record)


__all__ = ["TILT_PRIOR", "HeightShift", "RunState", "tilt_estimate"]
