"""Seeing a run: the replay page (``planexec view``, ``run --html``), the live view
(``run --serve``), the MCAP log (``run --mcap``, ``planexec export``) and the
corner-finder's picture of one window (``planexec view TRACE --window N``).

Everything is drawn from the trace; :mod:`planexec.view.observe` is the harness part
that adds what the robot's own records do not hold (the world model's start, the
simulator's truth, camera frames). Nothing heavy is imported with this package.
"""
