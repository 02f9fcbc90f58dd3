"""A cube as the robot believes it and as it truly is, for scoring perception
(truth: only benchmarks and tests use it)."""

from __future__ import annotations

from typing import Any


def sim_cube_views(sim: Any, name: str) -> tuple[Any, Any, Any, Any]:
    """For cube ``name`` of a simulator: the believed placement (robot side), the
    camera module's state centred on its top, and -- for scoring only -- the true
    placement and the true view (true camera at the true head state)."""
    from planexec.perception.camera_module import CameraModule
    from planexec.perception.edges import CubePlacement
    from planexec.perception.predict import View

    module = CameraModule(sim.camera, sim.believed.camera)
    est = sim.believed.object(name)
    cube = CubePlacement(est.x, est.y, est.z - est.size / 2, est.size, est.yaw)
    state = module.center((cube.x, cube.y, cube.bottom + cube.size))
    pan, tilt, foc = sim.truth.camera_head()
    true_view = View(sim.truth.camera_params(), pan, tilt, foc)
    p = sim.truth.cube_poses()[name]
    true = CubePlacement(p.centre[0], p.centre[1], p.centre[2] - est.size / 2, est.size, p.yaw)
    return cube, state, true, true_view

