"""The one door to OpenCV: imported lazily, with an error that names the extra to install.

OpenCV (``opencv-python-headless``) is the optional extra ``foldfin[video]``; nothing else of
foldfin needs it, so ``import foldfin.video`` works without it and every function that reads
or writes a video calls :func:`cv2` first. The calls used (``cv2.aruco.ArucoDetector``,
``generateImageMarker``, ``findHomography``, ``undistortPoints``, ``VideoCapture``,
``VideoWriter``, ``warpPerspective``) are the same in OpenCV 4.8+ and 5.x.
"""

from __future__ import annotations

from typing import Any

__all__ = ["VideoUnavailable", "cv2"]


class VideoUnavailable(RuntimeError):
    """OpenCV is not installed: ``pip install 'foldfin[video]'``."""


def cv2() -> Any:
    """The ``cv2`` module (OpenCV >= 4.8 with ``cv2.aruco.ArucoDetector``), or
    :class:`VideoUnavailable` saying how to install it."""
    try:
        import cv2 as module
    except ImportError:
        raise VideoUnavailable("video needs OpenCV: pip install 'foldfin[video]' "
                               "(opencv-python-headless >= 4.8)") from None
    if not hasattr(getattr(module, "aruco", None), "ArucoDetector"):
        raise VideoUnavailable(f"OpenCV {module.__version__} has no cv2.aruco.ArucoDetector; "
                               "pip install 'opencv-python-headless>=4.8'")
    return module
