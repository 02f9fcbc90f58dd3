"""What tests and benchmarks set up around the simulator (outside the wall).

Scene variants (:mod:`~planexec.harness.scenes`), a simulated camera on its own
(:mod:`~planexec.harness.camera_alone`), believed and true views of a cube for scoring
(:mod:`~planexec.harness.views`) and pairs of runs that share a ``--world-state``
(:mod:`~planexec.harness.memory_runs`). Rigs themselves are built by planexec.session.
"""
