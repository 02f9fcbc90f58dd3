"""Which path the corner-finder's per-window kernels take: numba-compiled
(:mod:`.kernels`, ``pip install 'planexec[fast]'``) or numpy, the reference.

The numpy path is the default: with the compiled kernels cached on disk (numba's
cache=True, in __pycache__), numba's import and the first window's load of them add
0.7-1.2 s to a fresh process, and the first run after an install or a change of
kernels.py compiles them, 20-30 s (measured on a loaded 2-core machine); a window
then costs about 0.6 ms less (improved finder, bench/corner_finder.py), so the compiled
path pays for itself after some 1,200 windows in one process, far more than a plan
run's few dozen.
``PLANEXEC_KERNELS=numba`` asks for it (campaigns' long-lived workers, benchmarks) and
says in one line when numba is missing; :func:`use` switches in process (tests,
benchmarks). numba is imported on the first window analysed then, never at
planexec's import.
"""

from __future__ import annotations

import importlib.util
import logging
import os
from types import ModuleType

from planexec.errors import InputError

log = logging.getLogger(__name__)

ENV = "PLANEXEC_KERNELS"
PATHS = ("numba", "numpy")
MISSING = ("numba is not installed: the corner-finder runs its numpy path "
           "(pip install 'planexec[fast]' for the compiled one)")

_chosen: dict[str, ModuleType | None] = {}


def numba_available() -> bool:
    """Whether numba can be imported (without importing it)."""
    return importlib.util.find_spec("numba") is not None


def use(path: str) -> None:
    """Run the corner-finder's kernels on ``path`` ("numba" or "numpy") from now on."""
    if path not in PATHS:
        raise InputError(f"corner-finder kernels: {path!r} is not one of {PATHS}")
    if path == "numba" and not numba_available():
        raise InputError(MISSING)
    _chosen["kernels"] = _load() if path == "numba" else None


def kernels() -> ModuleType | None:
    """The compiled kernels module, or None for the numpy path."""
    try:
        return _chosen["kernels"]
    except KeyError:
        pass
    asked = os.environ.get(ENV, "").strip().lower()
    mod = None
    if asked == "numba":
        if numba_available():
            mod = _load()
        else:
            log.warning("%s=numba but %s", ENV, MISSING)
    elif asked not in ("", "numpy"):
        log.warning("%s=%s is not one of %s: the numpy path runs", ENV, asked, PATHS)
    _chosen["kernels"] = mod
    return mod


def reset() -> None:
    """Forget the path chosen: the next window reads ``PLANEXEC_KERNELS`` again."""
    _chosen.clear()


def path() -> str:
    """The path the kernels take now: "numba" or "numpy"."""
    return "numpy" if kernels() is None else "numba"


def _load() -> ModuleType:
    from planexec.perception.corner import kernels as mod
    return mod
