"""The command line pauses the cyclic garbage collector while it starts up and freezes
what start-up made: a caller that runs a command in its own process (a notebook, a
test) gets its collector back as it was, whatever the command's outcome."""

from __future__ import annotations

import contextlib
import gc
import io
from pathlib import Path

import pytest

from planexec.cli import main

PLAN = Path(__file__).resolve().parent / "plans" / "good" / "grasp_like.yaml"


@pytest.mark.parametrize(("argv", "code"), [
    (["run", "--hardware", "none", "-q", str(PLAN)], 0),
    (["run", "--hardware", "none", "-q", "no_such_plan.yaml"], 2),
    (["validate", str(PLAN)], 0),
])
def test_an_in_process_command_leaves_the_collector_on_and_nothing_frozen(argv, code):
    assert gc.isenabled()
    frozen = gc.get_freeze_count()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        assert main(argv) == code
    assert gc.isenabled()
    assert gc.get_freeze_count() == frozen
