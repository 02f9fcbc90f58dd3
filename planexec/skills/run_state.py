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


class HeightShift(BaseModel):
    """The run's c.t.c. shift per metre of height above the table (t.c.s. x, y): what
    separates a vertical edge's top and bottom ends measured in one view (the camera
    model's error, which grows with height), so measurements at different heights
    compare (planexec.skills.locate.to_table_frame)."""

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


__all__ = ["HeightShift", "RunState"]
