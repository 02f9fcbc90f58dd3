"""planexec.perception: the eye's programs (thesis chapters 3 and 4, appendices A, B).

The public face is the corner-finder::

    from planexec.perception import ArrayImage, Window, FeatureQuery, Feature, find_feature

Other modules of this package (the camera module, feature prediction, auto-focus,
calibration, hand-mark and edge location) are imported by their full path; the camera
model they use is :mod:`planexec.geometry.camera`. Importing this package does no work
and imports no OpenCV.
"""

from planexec.hw.window import Clips, ImageSource, Window
from planexec.perception.corner.search import find_feature
from planexec.perception.corner.types import (
    Feature,
    FeatureQuery,
    FindFailure,
    FindResult,
)
from planexec.perception.image import ArrayImage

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
