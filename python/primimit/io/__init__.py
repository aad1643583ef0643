"""Reading tracking files into a `Tracking`, and cleaning them.

`read_tracking` is the one entry point: it guesses the format from the file (its content
first, then its name) and dispatches to a reader; ``format=`` overrides the guess.

=============  ==========================================================  ============
format         files                                                       units
=============  ==========================================================  ============
``kinect``     Kinect v1 skeleton streams (MSRC-12 ``.csv``, ``.tagstream``)  m
``openpose``   OpenPose JSON: a folder of per-frame files, or one file       px
``mediapipe``  MediaPipe Pose landmarks in CSV, JSON or NPZ                  px
``bvh``        BVH motion capture (forward kinematics)                       m
``c3d``        C3D markers (needs the ``c3d`` extra)                         m
``table``      plain CSV / NPZ with documented columns                       px or m
``synth``      the synthetic performer's saved motions                       px
``video``      a video file, tracked with MediaPipe Pose (``video`` extra)   px
=============  ==========================================================  ============

Then `clean` makes gaps explicit, repairs glitches, resamples to a constant rate and
reports every change; docs/io.md has the details and the MSRC-12 measurements.
``attention`` (`primimit.attend`; its documented path is `primimit.attention`) takes the
cleaned arms into a body frame, the end-points every classifier reads; `LiveAttention` does
the same frame by frame for a live stream, which `GlitchFilter` and `Resampler` clean as it
comes (`GapBridge` bridges the gaps of frames already on a regular clock).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, BinaryIO

from .._common import limits as _limits
from .._common.fileio import open_regular, zip_too_large
from .._common.validate import check_choice
from ..errors import TrackingFormatError
from ._bridge import GapBridge, GlitchFilter
from ._bvh import LENGTH_UNITS, read_bvh
from ._c3d import read_c3d
from ._clean import ARM_ROLES, clean, split_gaps
from ._cleaning_report import CleaningReport, Gap
from ._common import fail
from ._joints import DEFAULT_JOINTS, ROLES, resolve_joints
from ._kinect import read_kinect, read_tagstream
from ._live_attention import LIVE_ROLES, LiveAttention
from ._mediapipe import read_mediapipe
from ._model import Annotation, Tracking
from ._openpose import read_openpose
from ._resample import Resampler
from ._synth import motion_to_tracking
from ._table import read_table, write_table
from ._video import VIDEO_SUFFIXES, read_video, video_frames
from .attention import BodyFrame

__all__ = [
    "ARM_ROLES",
    "DEFAULT_JOINTS",
    "FORMATS",
    "LENGTH_UNITS",
    "LIVE_ROLES",
    "ROLES",
    "VIDEO_SUFFIXES",
    "Annotation",
    "BodyFrame",
    "CleaningReport",
    "Gap",
    "GapBridge",
    "GlitchFilter",
    "LiveAttention",
    "Resampler",
    "Tracking",
    "clean",
    "guess_format",
    "motion_to_tracking",
    "read_bvh",
    "read_c3d",
    "read_kinect",
    "read_mediapipe",
    "read_openpose",
    "read_table",
    "read_tagstream",
    "read_tracking",
    "read_video",
    "resolve_joints",
    "split_gaps",
    "video_frames",
    "write_table",
]

FORMATS = ("kinect", "openpose", "mediapipe", "bvh", "c3d", "table", "synth", "video")
"""The formats `read_tracking` knows."""

_SNIFF_BYTES = 4096


def _sniff_json(head: str) -> str | None:
    if '"primimit.motion"' in head:
        return "synth"
    if '"people"' in head or '"pose_keypoints_2d"' in head:
        return "openpose"
    if '"landmarks"' in head or '"visibility"' in head:
        return "mediapipe"
    return None


def _sniff_npz(stream: BinaryIO) -> str | None:
    import zipfile

    if zip_too_large(stream) is not None:
        return None  # its reader refuses it, before parsing its directory
    try:
        with zipfile.ZipFile(stream) as archive:
            names = {n.removesuffix(".npy") for n in archive.namelist()}
    except (OSError, zipfile.BadZipFile):
        return None
    if "landmarks" in names:
        return "mediapipe"
    if "positions" in names:
        return "table"
    if "figure" in names or "meta" in names:
        return "synth"
    return None


def _sniff_text(head: str) -> str | None:
    from ._kinect import looks_like_kinect

    lines = [line for line in head.splitlines() if line.strip() and not line.startswith("#")]
    if not lines:
        return None
    first = lines[0]
    if looks_like_kinect(first):
        return "kinect"
    lowered = first.lower()
    columns = [c.strip() for c in lowered.split(",")]
    if "," in first and (
        columns[0] in ("time_s", "time_ms") or any(c.endswith("_confidence") for c in columns)
    ):
        # A plain table, as `write_table` writes one, even of MediaPipe landmarks (its
        # CSV has `timestamp_s` and `_visibility`, never these columns).
        return "table"
    if "," in first and (
        "left_wrist_x" in lowered or "landmark" in lowered or "nose_x" in lowered
    ):
        return "mediapipe"
    if "," in first and "_x" in lowered:
        return "table"
    return None


def _sniff_head(raw: bytes, suffix: str) -> str | None:
    if len(raw) > 1 and raw[1] == 0x50 and suffix == ".c3d":
        return "c3d"
    head = raw.decode("utf-8", errors="replace").lstrip("\ufeff")
    stripped = head.lstrip()
    if stripped.upper().startswith("HIERARCHY"):
        return "bvh"
    if stripped.startswith(("{", "[")):
        return _sniff_json(head)
    return _sniff_text(head)


def guess_format(path: str | os.PathLike[str]) -> str:
    r"""Guess a tracking file's format from its content, then its name.

    Parameters
    ----------
    path : str or path-like
        A file, or a folder (OpenPose per-frame JSON).

    Returns
    -------
    str
        One of `FORMATS`.

    Raises
    ------
    TrackingFormatError
        The path does not exist or matches no known format.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "walk.bvh"
    >>> _ = path.write_text("HIERARCHY\nROOT Hips\n")
    >>> guess_format(path)
    'bvh'
    """
    path = Path(path)
    if path.is_dir():
        return "openpose"
    if not path.exists():
        raise fail("no such file or folder", path)
    suffix = path.suffix.lower()
    if suffix in VIDEO_SUFFIXES:
        return "video"
    # Opened once, without blocking, and refused unless it is a regular file: a FIFO or
    # a device named like a tracking file must not hang or flood the guess.
    with open_regular(path, max_bytes=_limits.FILE_BYTES) as stream:
        try:
            raw = stream.read(_SNIFF_BYTES)
        except OSError as exc:
            raise fail(f"cannot read the file ({exc.strerror})", path) from None
        found = _sniff_npz(stream) if raw.startswith(b"PK") else _sniff_head(raw, suffix)
    if found is not None:
        return found
    by_suffix = {".bvh": "bvh", ".c3d": "c3d", ".npz": "table", ".csv": "table"}
    if suffix in by_suffix:
        return by_suffix[suffix]
    raise fail(
        "cannot tell the tracking format from the file; pass format= one of " + ", ".join(FORMATS),
        path,
        "line 1",
    )


def read_tracking(
    path: str | os.PathLike[str],
    *,
    format: str | None = None,
    **options: object,
) -> Tracking:
    r"""Read a tracking file of any supported format into a `Tracking`.

    Parameters
    ----------
    path : str or path-like
        The file (or, for OpenPose, a folder of per-frame JSON files).
    format : str, optional
        One of `FORMATS`; by default guessed by `guess_format`.
    **options
        Passed to the format's reader: ``fps=``, ``frame_size=``, ``person=`` (OpenPose),
        ``length_unit=`` (BVH), ``units=`` (tables), ``tags=`` (Kinect),
        ``require_hands=`` (all), ...

    Returns
    -------
    Tracking

    Raises
    ------
    TrackingFormatError
        The file is malformed or not of the format; the message names the file and the
        line or frame.
    ParameterError
        An unknown format.
    ImportError
        The format needs an optional extra that is not installed (``c3d``, ``video``).
    TypeError
        An option the format's reader does not take.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> row = lambda t: " ".join([str(t)] + ["0.1 0.2 2.0 1"] * 20)
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "take.csv"
    >>> _ = path.write_text(row(0) + "\n" + row(33000) + "\n")
    >>> rec = read_tracking(path)
    >>> rec.format, rec.units, rec.n_joints
    ('kinect', 'm', 20)
    """
    if format is None:
        format = guess_format(path)
    check_choice(format, "format", FORMATS)
    if format == "synth":
        from ._synth import read_synth

        reader: Any = read_synth
    else:
        reader = {
            "kinect": read_kinect,
            "openpose": read_openpose,
            "mediapipe": read_mediapipe,
            "bvh": read_bvh,
            "c3d": read_c3d,
            "table": read_table,
            "video": read_video,
        }[format]
    try:
        result: Tracking = reader(path, **options)
    except RecursionError:
        raise TrackingFormatError(f"input nested too deeply: {os.fspath(path)}") from None
    return result
