"""Video input: MediaPipe Pose run over the frames, the paper's own Perception step.

This needs the optional ``video`` extra (``pip install 'primimit[video]'``), which pins
``mediapipe==0.10.14``: that wheel carries the pose models for ``model_complexity=1`` and
runs offline; later releases download models at run time.
"""

from __future__ import annotations

import importlib
import os
from types import ModuleType

from ._model import Tracking

__all__ = ["INSTALL_HINT", "VIDEO_SUFFIXES", "read_video"]

INSTALL_HINT = "pip install 'primimit[video]'"
VIDEO_SUFFIXES = (".mp4", ".mkv", ".avi", ".mov", ".webm", ".m4v", ".mpg", ".mpeg")
"""File names ending in these are treated as video by `read_tracking`."""


def _import_mediapipe() -> ModuleType:
    try:
        module = importlib.import_module("mediapipe")
    except ImportError:
        raise ImportError(
            f"reading video needs the optional 'video' extra (MediaPipe Pose): {INSTALL_HINT}"
        ) from None
    return module


def read_video(path: str | os.PathLike[str], **options: object) -> Tracking:
    """Track the upper body in a video with MediaPipe Pose.

    Not implemented yet: with MediaPipe installed it raises NotImplementedError.

    Raises
    ------
    ImportError
        MediaPipe is not installed; the message gives the install command.
    NotImplementedError
        Always, for now.
    """
    _import_mediapipe()
    # TODO(#6): decode frames (OpenCV, BGR -> RGB), run mediapipe.solutions.pose.Pose(
    # static_image_mode=False, model_complexity=1) and return read_mediapipe's Tracking.
    raise NotImplementedError(f"read_video: video tracking is not implemented yet: {path}")
