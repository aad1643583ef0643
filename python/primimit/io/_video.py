"""Video input: MediaPipe Pose run over the frames, the paper's own Perception step.

This needs the optional ``video`` extra (``pip install 'primimit[video]'``), which pins
``mediapipe==0.10.14``: that wheel carries the pose models for ``model_complexity=1`` and
runs offline; later releases download models at run time. Frames are decoded with OpenCV
(``cv2.VideoCapture``, from the ``opencv-contrib-python`` wheel mediapipe depends on),
converted BGR to RGB and passed in order to one ``mediapipe.solutions.pose.Pose`` in video
mode (``static_image_mode=False``), which tracks the person from frame to frame.

The result is what `read_mediapipe` makes of a saved landmark file: pixels (``x * width,
y * height``; origin top-left, y down), ``visibility`` as confidence, MediaPipe's relative
depth ``z`` dropped, NaN in frames without a detection. Frame ``i`` is at ``i / fps`` seconds,
``fps`` being the container's nominal rate: containers round their own presentation times
to the millisecond (the Matroska clip in ``data/video/`` steps 34, 33, 33 ms), and every
decoded frame is kept, so the nominal grid is the better clock.

MediaPipe's native code logs to file descriptor 2 (``INFO: Created TensorFlow Lite XNNPACK
delegate``, ``W0000 ... inference_feedback_manager.cc``), below Python and regardless of
``GLOG_minloglevel`` or ``TF_CPP_MIN_LOG_LEVEL`` in this release; those are set before the
import all the same, and `_native_log_silenced` points descriptor 2 at the null device while
the tracker exists, with ``sys.stderr`` on a copy of the old descriptor so that Python's own
messages and progress bars still reach the user.
"""

from __future__ import annotations

import contextlib
import importlib
import math
import os
import sys
import time
import warnings
from collections.abc import Callable, Iterator
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from .._common.validate import check_choice, check_positive
from ..errors import ParameterError, TrackingFormatError
from ._common import check_size, check_values, fail, finish, frame_clock
from ._mediapipe import LANDMARKS
from ._model import Tracking

__all__ = ["INSTALL_HINT", "UPPER_BODY", "VIDEO_SUFFIXES", "read_video", "video_frames"]

INSTALL_HINT = "pip install 'primimit[video]'"
VIDEO_SUFFIXES = (".mp4", ".mkv", ".avi", ".mov", ".webm", ".m4v", ".mpg", ".mpeg")
"""File names ending in these are treated as video by `read_tracking`."""

UPPER_BODY = LANDMARKS[:25]
"""The upper-body landmarks, ``NOSE`` ... ``RIGHT_HIP`` (indices 0-24).

This is the set MediaPipe's former ``upper_body_only`` mode returned: face, shoulders,
elbows, wrists, hand points and hips (the hips give attention its up direction).
"""

_LANDMARK_SETS = {"upper_body": len(UPPER_BODY), "all": len(LANDMARKS)}


def _import(name: str) -> ModuleType:
    try:
        return importlib.import_module(name)
    except ImportError:
        raise ImportError(
            f"reading video needs the optional 'video' extra (MediaPipe Pose): {INSTALL_HINT}"
        ) from None


def _import_mediapipe() -> ModuleType:
    # the native loggers read these at load time; a user's own setting wins
    os.environ.setdefault("GLOG_minloglevel", "2")
    os.environ.setdefault("TF_CPP_MIN_LOG_LEVEL", "3")
    return _import("mediapipe")


@contextlib.contextmanager
def _native_log_silenced() -> Iterator[None]:
    """Descriptor 2 to the null device, ``sys.stderr`` to a copy of the old descriptor."""
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError, AttributeError):  # no descriptor 2 to redirect
        yield
        return
    python_stderr = sys.stderr
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 2)
        os.close(devnull)
        with os.fdopen(os.dup(saved), "w", buffering=1, encoding="utf-8") as copy:
            sys.stderr = copy
            try:
                yield
            finally:
                copy.flush()
                sys.stderr = python_stderr
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def _open(cv2: Any, path: Path) -> tuple[Any, float | None, tuple[int, int]]:
    capture = cv2.VideoCapture(os.fspath(path))
    if not capture.isOpened():
        capture.release()
        raise fail("cannot decode the file as video (OpenCV could not open it)", path)
    rate = float(capture.get(cv2.CAP_PROP_FPS))
    size = (
        int(capture.get(cv2.CAP_PROP_FRAME_WIDTH)),
        int(capture.get(cv2.CAP_PROP_FRAME_HEIGHT)),
    )
    usable = math.isfinite(rate) and 0.0 < rate <= 10_000.0
    return capture, (rate if usable else None), size


def _landmark_rows(
    cv2: Any, capture: Any, pose: Any, path: Path | str, n_landmarks: int
) -> Iterator[tuple[np.ndarray, tuple[int, int]]]:
    """Decode frames in order and run the pose tracker on each, one frame at a time.

    Yields ``(n_landmarks, 3)`` rows of normalised x, y and visibility (NaN where no person
    was found), and the frame's size.
    """
    size: tuple[int, int] | None = None
    missing = np.full((n_landmarks, 3), np.nan)
    number = 0
    while True:
        ok, frame = capture.read()
        if not ok or frame is None:
            return
        height, width = frame.shape[:2]
        if size is None:
            size = (int(width), int(height))
        elif size != (width, height):
            raise fail(
                f"expected every frame to be {size[0]} x {size[1]} px, got {width} x {height}",
                path,
                f"frame {number}",
            )
        result = pose.process(cv2.cvtColor(frame, cv2.COLOR_BGR2RGB))
        number += 1
        if result.pose_landmarks is None:
            yield missing, size
            continue
        marks = result.pose_landmarks.landmark
        yield np.array([(m.x, m.y, m.visibility) for m in marks[:n_landmarks]]), size


def _track(
    cv2: Any,
    capture: Any,
    pose: Any,
    path: Path,
    n_landmarks: int,
    max_frames: int | None,
    progress: Callable[[str, int, int], None] | None = None,
) -> tuple[list[np.ndarray], tuple[int, int] | None]:
    """Every frame's landmark rows (see `_landmark_rows`), and the frames' size."""
    total = int(capture.get(cv2.CAP_PROP_FRAME_COUNT))  # the container's count, may be 0
    total = min(total, max_frames) if max_frames is not None and total > 0 else total
    rows: list[np.ndarray] = []
    size: tuple[int, int] | None = None
    for row, frame_size in _landmark_rows(cv2, capture, pose, path, n_landmarks):
        size = frame_size
        check_values((len(rows) + 1) * n_landmarks * 3, path, f"frame {len(rows)}")
        rows.append(row)
        if progress is not None:  # between native calls, never inside one
            progress("pose estimation", len(rows), max(total, len(rows)))
        if max_frames is not None and len(rows) >= max_frames:
            break
    return rows, size


@contextlib.contextmanager
def _pose(mediapipe: Any, model_complexity: int, **options: Any) -> Iterator[Any]:
    """MediaPipe's video-mode pose tracker, its native log and its protobuf warning quiet.

    ``options`` are `mediapipe.solutions.pose.Pose`'s (its defaults where not given).
    """
    with warnings.catch_warnings(), _native_log_silenced():
        # protobuf 4 deprecates an API mediapipe 0.10.14 calls on every frame; the
        # warning is about mediapipe's code, not the user's, and would fail -W error runs.
        warnings.filterwarnings("ignore", "SymbolDatabase.GetPrototype", UserWarning)
        with mediapipe.solutions.pose.Pose(
            static_image_mode=False, model_complexity=model_complexity, **options
        ) as pose:
            yield pose


def video_frames(
    source: str | os.PathLike[str] | int, *, model_complexity: int = 1
) -> Iterator[tuple[float, dict[str, tuple[float, float] | None], float]]:
    """MediaPipe Pose run on a video file or a camera, frame by frame, as it decodes.

    Parameters
    ----------
    source : path-like or int
        A video file OpenCV can decode, or a camera's index (``0`` the first camera).
    model_complexity : {0, 1, 2}
        MediaPipe's model (as in `read_video`).

    Yields
    ------
    time_s : float
        The frame's time: the file's frame clock, or the wall clock since the camera opened.
    joints : dict of str to (x, y) or None
        Every landmark of `UPPER_BODY` in pixels (x right, y down), None where MediaPipe
        found no person.
    fps : float
        The file's frame rate (the camera's reported one; 30 if it reports none).

    Raises
    ------
    ImportError
        MediaPipe or OpenCV is missing (the ``video`` extra).
    TrackingFormatError
        A file OpenCV cannot open, or a camera that does not open.
    """
    if isinstance(model_complexity, bool) or model_complexity not in (0, 1, 2):
        raise ParameterError(f"model_complexity: expected 0, 1 or 2, got {model_complexity!r}")
    mediapipe = _import_mediapipe()
    cv2 = _import("cv2")
    if isinstance(source, int) and not isinstance(source, bool):
        capture, name = cv2.VideoCapture(source), f"camera {source}"
        if not capture.isOpened():
            capture.release()
            raise TrackingFormatError(f"cannot open the camera: {name}")
        reported = float(capture.get(cv2.CAP_PROP_FPS))
        rate = reported if math.isfinite(reported) and 0.0 < reported <= 1000.0 else 30.0
        camera = True
    elif isinstance(source, str | os.PathLike):
        path = Path(source)
        check_size(path)
        capture, container_rate, _ = _open(cv2, path)
        rate, name, camera = container_rate or 30.0, os.fspath(path), False
    else:
        raise ParameterError(f"source: expected a video file or a camera index, got {source!r}")
    n = len(UPPER_BODY)
    started = time.perf_counter()
    try:
        with _pose(mediapipe, model_complexity) as pose:
            for k, (row, size) in enumerate(_landmark_rows(cv2, capture, pose, name, n)):
                time_s = time.perf_counter() - started if camera else k / rate
                xy = row[:, :2] * np.array(size, dtype=np.float64)
                joints = {
                    label: None if np.isnan(xy[j, 0]) else (float(xy[j, 0]), float(xy[j, 1]))
                    for j, label in enumerate(UPPER_BODY)
                }
                yield time_s, joints, rate
    finally:
        capture.release()


def read_video(
    path: str | os.PathLike[str],
    *,
    landmarks: str = "upper_body",
    fps: float | None = None,
    model_complexity: int = 1,
    min_detection_confidence: float = 0.5,
    min_tracking_confidence: float = 0.5,
    smooth_landmarks: bool = True,
    max_frames: int | None = None,
    require_hands: bool = True,
    progress: Callable[[str, int, int], None] | None = None,
) -> Tracking:
    r"""Track the upper body in a video with MediaPipe Pose.

    Every frame is decoded with OpenCV, converted to RGB and given, in order, to one
    ``mediapipe.solutions.pose.Pose(static_image_mode=False, ...)``, which detects the
    person once and then tracks them. The defaults are MediaPipe's own, the settings that
    produced the landmark files in ``data/video/``.

    Parameters
    ----------
    path : str or path-like
        A video file OpenCV can decode (MP4, MKV, AVI, ...).
    landmarks : {"upper_body", "all"}
        Keep `UPPER_BODY` (the 25 landmarks ``NOSE`` ... ``RIGHT_HIP``, default) or all 33.
    fps : float, optional
        Frame rate in frames per second; by default the container's. Needed only for a
        container that does not state one.
    model_complexity : {1, 0, 2}
        MediaPipe's pose landmark model. Only 1 (default, "full") ships in the
        ``mediapipe==0.10.14`` wheel; 0 and 2 are downloaded at first use, so they need a
        network connection.
    min_detection_confidence, min_tracking_confidence : float
        MediaPipe's thresholds in [0, 1] for detecting a person and for keeping the track
        from frame to frame (default 0.5 each).
    smooth_landmarks : bool
        MediaPipe's temporal landmark filter (default True).
    max_frames : int, optional
        Stop after this many frames (default: the whole video).
    require_hands : bool
        Refuse a video in which neither wrist is ever detected (default True).
    progress : callable, optional
        ``progress(message, done, total)``, called after each frame (``total`` is the
        container's frame count, or the frames so far where it states none).

    Returns
    -------
    Tracking
        Landmarks in pixels (origin top-left, y down), ``format="video"``, visibility in
        [0, 1] as ``confidence`` (0 where nothing was detected), NaN positions in frames
        without a detection, ``timestamps_s = arange(n_frames) / fps``, ``frame_size`` the
        decoded frame's ``(width, height)``.

    Raises
    ------
    ImportError
        MediaPipe (the ``video`` extra) is not installed; the message gives the install
        command, ``pip install 'primimit[video]'``.
    TrackingFormatError
        The file is missing, cannot be decoded, has no frames, changes frame size, or (with
        ``require_hands``) never shows a wrist; the message names the file.
    ParameterError
        An option out of range, or no frame rate in the container and no ``fps``.

    Notes
    -----
    MediaPipe runs at about 40-50 frames/s on the 2-core development machine (576 x 576
    and 640 x 480 clips), faster than real time for 30 fps video; decoding adds little. On
    the two clips of ``data/video/`` the wrists agree with the shipped landmark files to
    0.0 px (mean and max, both wrists): the run is deterministic.

    Examples
    --------
    >>> rec = read_video("tfjs_pose_1.mp4")  # doctest: +SKIP
    >>> rec.n_frames, rec.n_joints, rec.fps, rec.frame_size  # doctest: +SKIP
    (120, 25, 30.0, (576, 576))
    """
    check_choice(landmarks, "landmarks", tuple(_LANDMARK_SETS))
    if isinstance(model_complexity, bool) or model_complexity not in (0, 1, 2):
        raise ParameterError(f"model_complexity: expected 0, 1 or 2, got {model_complexity!r}")
    for name, value in (
        ("min_detection_confidence", min_detection_confidence),
        ("min_tracking_confidence", min_tracking_confidence),
    ):
        if not (isinstance(value, int | float) and 0.0 <= value <= 1.0):
            raise ParameterError(f"{name}: expected a number in [0, 1], got {value!r}")
    if max_frames is not None and (
        isinstance(max_frames, bool) or not isinstance(max_frames, int) or max_frames < 1
    ):
        raise ParameterError(f"max_frames: expected an integer >= 1 or None, got {max_frames!r}")
    rate = check_positive(fps, "fps") if fps is not None else None
    mediapipe = _import_mediapipe()
    cv2 = _import("cv2")
    path = Path(path)
    check_size(path)
    n_landmarks = _LANDMARK_SETS[landmarks]
    capture, container_rate, size = _open(cv2, path)
    try:
        with _pose(
            mediapipe,
            model_complexity,
            smooth_landmarks=smooth_landmarks,
            min_detection_confidence=float(min_detection_confidence),
            min_tracking_confidence=float(min_tracking_confidence),
        ) as pose:
            rows, decoded_size = _track(
                cv2, capture, pose, path, n_landmarks, max_frames, progress
            )
    finally:
        capture.release()
    if not rows:
        raise fail("expected at least one video frame, decoded none", path)
    rate = rate or container_rate
    if rate is None:
        raise ParameterError(
            "fps: expected the frame rate, got None (the container does not state one): "
            + os.fspath(path)
        )
    size = decoded_size or size
    marks = np.stack(rows)
    xy = marks[:, :, :2] * np.array(size, dtype=np.float64)
    confidence = np.clip(np.nan_to_num(marks[:, :, 2], nan=0.0), 0.0, 1.0)
    tracking = Tracking(
        positions=xy,
        timestamps_s=frame_clock(len(rows), rate, path),
        fps=rate,
        joint_names=LANDMARKS[:n_landmarks],
        units="px",
        source=os.fspath(path),
        format="video",
        confidence=confidence,
        frame_size=size,
    )
    return finish(tracking, path, require_hands=require_hands, joints_where="the landmarks")
