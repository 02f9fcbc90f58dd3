"""planexec.perception: the eye's programs (thesis chapters 3 and 4, appendices A, B).

The public face is the corner-finder::

    from planexec.perception import ArrayImage, Window, FeatureQuery, Feature, find_feature

Other modules of this package (the camera module, feature prediction, auto-focus,
calibration, hand-mark and edge location) are imported by their full path; the camera
model they use is :mod:`planexec.geometry.camera`. Importing this package does no work
and imports no OpenCV; the names above are imported when first used.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from planexec.hw.window import Clips, ImageSource, Window
    from planexec.perception.corner.search import find_feature
    from planexec.perception.corner.types import Feature, FeatureQuery, FindFailure, FindResult
    from planexec.perception.image import ArrayImage

_HOMES = {
    "ArrayImage": "planexec.perception.image",
    "Clips": "planexec.hw.window",
    "Feature": "planexec.perception.corner.types",
    "FeatureQuery": "planexec.perception.corner.types",
    "FindFailure": "planexec.perception.corner.types",
    "FindResult": "planexec.perception.corner.types",
    "ImageSource": "planexec.hw.window",
    "Window": "planexec.hw.window",
    "find_feature": "planexec.perception.corner.search",
}
"""Where each public name lives: imported on first use, so that importing one module of
the package (``planexec.perception.predict``) does not import the corner-finder."""

__all__ = [
    "ArrayImage",
    "Clips",
    "Feature",
    "FeatureQuery",
    "FindFailure",
    "FindResult",
    "ImageSource",
    "Window",
    "find_feature",
]


def __getattr__(name: str) -> Any:
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(home), name)
    globals()[name] = value
    return value
