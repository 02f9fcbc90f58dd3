"""Per-run robot-side services the skills share (one object per run, ``ctx.run.services``).

The 1972 program kept one camera model (CAMERA_MODEL, A.1) that every routine
read and calibration updating refined (chapter 4); here that is one
:class:`~planexec.perception.camera_module.CameraModule` per run, built lazily
over ``ctx.camera`` and the *believed* camera model ``ctx.believed.camera``
(never truth: the wall). The hand's design data and the image corrections of
the 4-inch table squares (WM2/WM3, 5.1.5) are read through here too, so every
skill predicts the same way.

Use::

    svc = services(ctx)
    svc.camera            # the run's CameraModule (created on first use)
    svc.hand              # HandGeometry (believed design data)
    svc.correction(world, x, y)   # WM2 of the square under (x, y) if WM3, else None
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from planexec.errors import SkillError
from planexec.geometry.hand import HAND, HandGeometry
from planexec.geometry.table import table_square

if TYPE_CHECKING:
    from planexec.geometry.camera import CameraParams
    from planexec.hw.protocols import TouchResult
    from planexec.perception.camera_module import CameraModule
    from planexec.skills.base import SkillContext
    from planexec.world import WorldModel

log = logging.getLogger(__name__)

@dataclass
class Services:
    """Run-scoped robot-side services: the camera module, hand geometry, WM2/WM3 lookup."""

    ctx: SkillContext
    _camera: CameraModule | None = field(default=None, repr=False)
    last_touch: TouchResult | None = None
    """The last CLOSE_TOUCH outcome (5.2 b), for GRASP_ERROR's hand-mark plane (5.2 c)."""
    last_hand: Any = None
    """The last FIND_HAND finding (planexec.skills.hand_eye.HandSighting), None once
    the hand moved."""
    last_grasp_error: dict[str, Any] = field(default_factory=dict)
    """The last GRASP_ERROR per object (GRIP stores its remaining errors in WM4)."""
    seated: dict[str, tuple[str, float]] = field(default_factory=dict)
    """Per held cube, since its GRIP: the support of its last PUTDOWN and the hand's
    height (h.t.c. z) where that stopped: a later PUTDOWN on the same support that
    stops much lower cannot have been stopped by the cube (it slipped out)."""

    # --------------------------------------------------------------- camera
    @property
    def has_camera(self) -> bool:
        return self.ctx.hardware.camera is not None

    @property
    def camera(self) -> CameraModule:
        """The run's one camera module over ``ctx.camera`` and the believed model.

        Built (and CAM_UPDATE run once) on first use; calibration updating replaces
        its model with :meth:`CameraModule.set_params`, and every later skill sees it.
        Kept only once its first CAM_UPDATE succeeded (construct, then publish): a
        failed first pot reading (noise, A.1) leaves nothing cached, so the retry
        builds it again instead of finding a module with no state.
        """
        if self._camera is None:
            from planexec.geometry.camera import TURRET_FOCAL_LENGTHS
            from planexec.perception.camera_module import CameraModule

            params = self.believed_camera()
            lenses = tuple(getattr(self.ctx.believed, "lenses", None) or TURRET_FOCAL_LENGTHS)
            module = CameraModule(self.ctx.camera, params, lenses)
            module.update()
            self._camera = module
            log.debug("camera module built over the believed model (lens %d)", module.lens)
        return self._camera

    def camera_position(self) -> Any:
        """The lens centre's t.c.s. position as believed (P of A.2), without reading the
        pots: the camera module's model if built (calibration may have refined it)."""
        params = self._camera.params if self._camera is not None else self.believed_camera()
        return params.p

    def believed_camera(self) -> CameraParams:
        """The believed camera model the run started with (``ctx.believed.camera``)."""
        params = getattr(self.ctx.believed, "camera", None)
        if params is None:
            raise SkillError(f"this run has no believed camera model; the skill at "
                             f"{self.ctx.step!r} needs one")
        return params

    # ----------------------------------------------------------------- hand
    @property
    def hand(self) -> HandGeometry:
        """The hand's design data (believed; the hand as built when not given)."""
        geometry = getattr(self.ctx.believed, "hand", None)
        return geometry if isinstance(geometry, HandGeometry) else HAND

    # ------------------------------------------------------------ WM2 / WM3
    @staticmethod
    def correction(world: WorldModel, x: float, y: float) -> tuple[float, float] | None:
        """WM2 of the 4-inch square under table point (x, y) if WM3 says known (5.1.5b)."""
        sq = world.square(x, y)
        return (sq.dx, sq.dy) if sq.known else None

    @staticmethod
    def square_of(x: float, y: float) -> tuple[int, int]:
        """Index of the 4-inch square under table point (x, y)."""
        return table_square(x, y)


def services(ctx: SkillContext) -> Services:
    """The run's :class:`Services`, created on first use and kept in ``ctx.run``."""
    svc = ctx.run.services
    if svc is None or svc.ctx is not ctx:
        svc = Services(ctx)
        ctx.run.services = svc
    return svc


def camera_module(ctx: SkillContext) -> CameraModule:
    """Shorthand: the run's camera module (``services(ctx).camera``)."""
    return services(ctx).camera
