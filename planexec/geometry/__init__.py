"""planexec.geometry: the ground floor every other package stands on.

The frames as types and the hand's pose (:mod:`~planexec.geometry.frames`), the table
and its cubes (:mod:`~planexec.geometry.table`), the hand (:mod:`~planexec.geometry.hand`)
and the camera model of appendix A (:mod:`~planexec.geometry.camera`): design data and
pure functions, shared by the simulator (with the true values) and the robot side (with
what it believes). Nothing here imports the rest of planexec but ``units`` and
``errors``; modules are imported by their full path, and importing this package does
no work.
"""
