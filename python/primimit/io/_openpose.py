"""OpenPose JSON keypoints: a folder of per-frame files, or one file.

OpenPose (``--write_json``) writes one file per frame, ``<name>_<frame:012d>_keypoints.json``,
holding ``{"version": ..., "people": [{"person_id": [...], "pose_keypoints_2d": [x0, y0, c0,
x1, ...], ...}, ...]}``. Coordinates are pixels (origin top-left, y down); a keypoint the
network did not find is ``0, 0, 0``. The body model follows from the number of keypoints:
25 for BODY_25, 18 for COCO.

One file may also hold a whole recording: a JSON list of such frame objects, or an object
``{"frames": [...], "fps": ..., "width": ..., "height": ...}`` with optional
``"timestamp_s"`` per frame.

**Which person.** With several people in view, the first frame's person with the largest
mean confidence times bounding-box size is chosen. Later frames follow the person whose
confident keypoints lie closest to the chosen person's last known keypoints; if OpenPose's
tracker gave ids (``person_id`` other than -1), the same id is followed instead. A frame
whose nearest person is farther than the chosen person's body size counts as untracked, so
the track never jumps to a bystander.
"""

from __future__ import annotations

import os
import re
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from .._common import limits as _limits
from .._common.arrays import FloatArray
from .._common.validate import check_positive
from ..errors import PrimimitWarning
from ._common import check_timestamps, check_values, fail, finish, frame_clock, load_json
from ._model import Tracking

__all__ = ["BODY_25", "COCO_18", "read_openpose"]

BODY_25 = (
    "Nose", "Neck", "RShoulder", "RElbow", "RWrist", "LShoulder", "LElbow", "LWrist",
    "MidHip", "RHip", "RKnee", "RAnkle", "LHip", "LKnee", "LAnkle", "REye", "LEye", "REar",
    "LEar", "LBigToe", "LSmallToe", "LHeel", "RBigToe", "RSmallToe", "RHeel",
)  # fmt: skip
"""OpenPose BODY_25 keypoint order."""

COCO_18 = (
    "Nose", "Neck", "RShoulder", "RElbow", "RWrist", "LShoulder", "LElbow", "LWrist",
    "RHip", "RKnee", "RAnkle", "LHip", "LKnee", "LAnkle", "REye", "LEye", "REar", "LEar",
)  # fmt: skip
"""OpenPose COCO (18 keypoint) order."""

_MODELS = {25: BODY_25, 18: COCO_18}
_FRAME_NUMBER = re.compile(r"(\d+)(?!.*\d)")


def _person_keypoints(person: object, path: Path, where: str) -> tuple[FloatArray, int | None]:
    if not isinstance(person, dict):
        raise fail("expected each person to be an object", path, where)
    raw = person.get("pose_keypoints_2d")
    if not isinstance(raw, list) or not all(
        isinstance(v, int | float) and not isinstance(v, bool) for v in raw
    ):
        raise fail("expected 'pose_keypoints_2d' to be a list of numbers", path, where)
    if len(raw) % 3 or len(raw) // 3 not in _MODELS:
        raise fail(
            f"expected 75 (BODY_25) or 54 (COCO-18) values in 'pose_keypoints_2d', got {len(raw)}",
            path,
            where,
        )
    keypoints = np.asarray(raw, dtype=np.float64).reshape(-1, 3)
    if not np.isfinite(keypoints).all():
        raise fail("expected finite keypoint values", path, where)
    ids = person.get("person_id")
    person_id = None
    if isinstance(ids, list) and ids and isinstance(ids[0], int) and ids[0] >= 0:
        person_id = int(ids[0])
    elif isinstance(ids, int) and not isinstance(ids, bool) and ids >= 0:
        person_id = ids
    return keypoints, person_id


def _frame_people(frame: object, path: Path, where: str) -> list[tuple[FloatArray, int | None]]:
    if not isinstance(frame, dict) or not isinstance(frame.get("people"), list):
        raise fail("expected an OpenPose frame object with a 'people' list", path, where)
    return [_person_keypoints(p, path, where) for p in frame["people"]]


def _size(keypoints: FloatArray) -> float:
    """Bounding-box diagonal of the seen points of (n, 3) keypoints or (n, 2) NaN-marked xy."""
    if keypoints.shape[1] == 3:
        seen = keypoints[keypoints[:, 2] > 0, :2]
    else:
        seen = keypoints[np.isfinite(keypoints).all(axis=1)]
    if len(seen) < 2:
        return 0.0
    return float(np.linalg.norm(seen.max(axis=0) - seen.min(axis=0)))


def _choose(
    people: list[tuple[FloatArray, int | None]],
    previous: FloatArray | None,
    wanted_id: int | None,
) -> int | None:
    """Index of the person to follow in this frame, or None."""
    if not people:
        return None
    if wanted_id is not None:
        for i, (_, pid) in enumerate(people):
            if pid == wanted_id:
                return i
        return None
    if previous is None:
        scores = [_size(k) * float(k[:, 2].mean()) for k, _ in people]
        return int(np.argmax(scores))
    best, best_distance = None, np.inf
    reach = max(_size(previous), 1.0)
    for i, (keypoints, _) in enumerate(people):
        both = (keypoints[:, 2] > 0) & np.isfinite(previous[:, 0])
        if not both.any():
            continue
        distance = float(
            np.median(np.linalg.norm(keypoints[both, :2] - previous[both, :2], axis=1))
        )
        if distance < best_distance:
            best, best_distance = i, distance
    return best if best_distance <= reach else None


def _load_frames(path: Path) -> tuple[list[tuple[Any, str]], dict[str, Any]]:
    """Load the frame objects, each with a location string, and the top-level metadata."""
    if path.is_dir():
        try:
            files = [p for p in path.iterdir() if p.suffix.lower() == ".json" and p.is_file()]
        except OSError as exc:
            raise fail(f"cannot list the folder ({exc.strerror})", path) from None
        if not files:
            raise fail("expected OpenPose .json files in the folder, got none", path)
        check_values(len(files), path)
        total = sum(p.stat().st_size for p in files)
        if total > _limits.TEXT_BYTES:
            raise fail(
                _limits.too_large("folder too large", total, _limits.TEXT_BYTES, "bytes"), path
            )

        def key(p: Path) -> tuple[int, str]:
            match = _FRAME_NUMBER.search(p.stem)
            return (int(match.group(1)) if match else -1, p.name)

        files.sort(key=key)
        return [(load_json(p), f"frame {i} ({p.name})") for i, p in enumerate(files)], {}
    data = load_json(path)
    if isinstance(data, dict) and "people" in data:
        return [(data, "frame 0")], {}
    if isinstance(data, dict) and isinstance(data.get("frames"), list):
        meta = {k: v for k, v in data.items() if k != "frames"}
        return [(f, f"frame {i}") for i, f in enumerate(data["frames"])], meta
    if isinstance(data, list):
        return [(f, f"frame {i}") for i, f in enumerate(data)], {}
    raise fail("expected OpenPose JSON: an object with 'people', or a list of frames", path)


def _meta_number(meta: dict[str, Any], key: str, path: Path) -> float | None:
    value = meta.get(key)
    if value is None:
        return None
    if (
        isinstance(value, bool)
        or not isinstance(value, int | float)
        or not 0 < value < float("inf")
    ):
        raise fail(f"expected '{key}' to be a finite number > 0, got {value!r}"[:80], path)
    return float(value)


def read_openpose(
    path: str | os.PathLike[str],
    *,
    fps: float | None = None,
    person: int | None = None,
    frame_size: tuple[int, int] | None = None,
    require_hands: bool = True,
) -> Tracking:
    """Read OpenPose 2D body keypoints (BODY_25 or COCO-18).

    Parameters
    ----------
    path : str or path-like
        A folder of per-frame ``*_keypoints.json`` files (sorted by the frame number in their
        names), or one JSON file (one frame, a list of frames, or ``{"frames": [...]}``).
    fps : float, optional
        Frame rate; OpenPose does not store one. Default: the file's ``"fps"`` if given,
        else 30 with a `PrimimitWarning`.
    person : int, optional
        Follow the person with this OpenPose ``person_id``; default: the most prominent
        person of the first frame with anyone in it, followed by proximity.
    frame_size : tuple of (int, int), optional
        ``(width, height)`` of the video in pixels, kept on the result.
    require_hands : bool
        Refuse a recording whose wrists are never detected (default True).

    Returns
    -------
    Tracking
        Pixels, y down; keypoints with zero confidence are NaN; ``confidence`` kept.

    Raises
    ------
    TrackingFormatError
        An empty folder, invalid JSON, or a frame that is not OpenPose output; the message
        names the file and the frame.

    Examples
    --------
    >>> import json, tempfile, pathlib
    >>> frame = {"people": [{"pose_keypoints_2d": [100.0, 50.0, 0.9] * 25}]}
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "clip.json"
    >>> _ = path.write_text(json.dumps([frame, frame]))
    >>> rec = read_openpose(path, fps=25)
    >>> rec.positions.shape, rec.joint_names[4], rec.units
    ((2, 25, 2), 'RWrist', 'px')
    """
    path = Path(path)
    frames, meta = _load_frames(path)
    if not frames:
        raise fail("expected at least one frame, got none", path)
    check_values(len(frames) * 25 * 3, path)
    rate = check_positive(fps, "fps") if fps is not None else _meta_number(meta, "fps", path)
    if rate is None:
        warnings.warn(
            "fps: OpenPose JSON stores no frame rate, assuming 30; pass fps= to set it",
            PrimimitWarning,
            stacklevel=2,
        )
        rate = 30.0
    n_points: int | None = None
    positions = np.full((len(frames), 25, 2), np.nan)
    confidence = np.zeros((len(frames), 25))
    timestamps = frame_clock(len(frames), float(rate), path)
    explicit_times = []
    previous: FloatArray | None = None
    wanted = person
    for i, (frame, where) in enumerate(frames):
        people = _frame_people(frame, path, where)
        for keypoints, _ in people:
            if n_points is None:
                n_points = len(keypoints)
            elif len(keypoints) != n_points:
                raise fail(
                    f"expected {n_points} keypoints per person as in earlier frames, "
                    f"got {len(keypoints)}",
                    path,
                    where,
                )
        if isinstance(frame, dict) and "timestamp_s" in frame:
            value = frame["timestamp_s"]
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise fail("expected 'timestamp_s' to be a number", path, where)
            explicit_times.append(float(value))
        chosen = _choose(people, previous, wanted)
        if chosen is None:
            continue
        keypoints, pid = people[chosen]
        if wanted is None and pid is not None and previous is None:
            wanted = pid
        seen = keypoints[:, 2] > 0
        positions[i, : len(keypoints)][seen] = keypoints[seen, :2]
        confidence[i, : len(keypoints)] = keypoints[:, 2]
        track = np.where(seen[:, None], keypoints[:, :2], np.nan)
        previous = track if previous is None else np.where(seen[:, None], track, previous)
    if n_points is None:
        raise fail("no person detected in any frame", path, f"frames 0-{len(frames) - 1}")
    if explicit_times:
        if len(explicit_times) != len(frames):
            raise fail("expected 'timestamp_s' in every frame or in none", path)
        timestamps = np.asarray(explicit_times)
        check_timestamps(timestamps, path)
    width = _meta_number(meta, "width", path)
    height = _meta_number(meta, "height", path)
    size = frame_size or ((int(width), int(height)) if width and height else None)
    tracking = Tracking(
        positions=positions[:, :n_points],
        timestamps_s=timestamps,
        fps=float(rate),
        joint_names=_MODELS[n_points],
        units="px",
        source=os.fspath(path),
        format="openpose",
        confidence=confidence[:, :n_points],
        frame_size=size,
    )
    return finish(tracking, path, require_hands=require_hands, joints_where="frame 0")
