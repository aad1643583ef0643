"""Kinect (v1) SDK skeleton streams, as recorded in the MSRC-12 gesture data set.

A stream is a text file of space-separated rows, one per frame: a timestamp in microseconds,
then 20 joints x ``x y z w`` (metres, Kinect skeleton space: origin at the sensor, +y up,
+z from the sensor towards the person, the person's right at larger x; right-handed). ``w``
is 1 for a tracked joint. A row of zeros means no skeleton was tracked; a single joint at
exactly (0, 0, 0) (the sensor's own position, where no body can be) is a dropped joint. Both
become NaN.

Action points come from the ``.tagstream`` file beside the stream (header ``XQPCTick;Tag``,
then ``<tick>;<label>`` lines). A tick converts to the stream's microsecond clock as
``(tick * 1000 + 49875 // 2) // 49875`` and labels the frame with the nearest timestamp,
as the data set's own MATLAB loaders do.

References
----------
S. Fothergill, H. M. Mentis, P. Kohli, S. Nowozin. "Instructing people for training
gestural interactive systems." ACM CHI 2012, pp. 1737-1746.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from .._common.arrays import FloatArray
from ._common import check_timestamps, check_values, fail, finish, read_lines
from ._model import Annotation, Tracking

__all__ = ["KINECT_JOINTS", "looks_like_kinect", "read_kinect", "read_tagstream"]

KINECT_JOINTS = (
    "HIP_CENTER",
    "SPINE",
    "SHOULDER_CENTER",
    "HEAD",
    "SHOULDER_LEFT",
    "ELBOW_LEFT",
    "WRIST_LEFT",
    "HAND_LEFT",
    "SHOULDER_RIGHT",
    "ELBOW_RIGHT",
    "WRIST_RIGHT",
    "HAND_RIGHT",
    "HIP_LEFT",
    "KNEE_LEFT",
    "ANKLE_LEFT",
    "FOOT_LEFT",
    "HIP_RIGHT",
    "KNEE_RIGHT",
    "ANKLE_RIGHT",
    "FOOT_RIGHT",
)
"""Joint order of the Kinect v1 SDK (``NUI_SKELETON_POSITION_*``), index 0-19."""

N_COLUMNS = 1 + 4 * len(KINECT_JOINTS)
KINECT_FPS = 30.0
"""The Kinect v1 skeleton stream's nominal rate; actual frame steps vary around it."""

_TICKS_PER_MS = 49875


def looks_like_kinect(first_line: str) -> bool:
    """Tell whether a text line is an 81-number Kinect skeleton row."""
    tokens = first_line.split()
    if len(tokens) != N_COLUMNS:
        return False
    try:
        [float(t) for t in tokens]
    except ValueError:
        return False
    return True


def _bad_line(lines: list[str], numbers: list[int], path: Path) -> Exception:
    """Find the first malformed row (slow path, taken only when the fast parse failed)."""
    for text, number in zip(lines, numbers, strict=False):
        tokens = text.split()
        if len(tokens) != N_COLUMNS:
            return fail(
                f"expected {N_COLUMNS} space-separated numbers (a timestamp and 20 joints "
                f"x 4), got {len(tokens)}",
                path,
                f"line {number}",
            )
        for column, token in enumerate(tokens):
            try:
                float(token)
            except ValueError:
                return fail(
                    f"expected a number in column {column}, got {token[:20]!r}",
                    path,
                    f"line {number}",
                )
    return fail("cannot parse the skeleton rows", path)


def _parse(path: Path) -> tuple[FloatArray, list[int]]:
    lines: list[str] = []
    numbers: list[int] = []
    for number, line in enumerate(read_lines(path), start=1):
        stripped = line.strip()
        if stripped and not stripped.startswith("#"):
            # A row of 81 numbers fits in 64 characters each; a longer line would make
            # loadtxt parse whatever it holds before the column count is checked.
            if len(stripped) > 64 * N_COLUMNS:
                raise fail(
                    f"expected {N_COLUMNS} numbers, got a line of {len(stripped)} characters",
                    path,
                    f"line {number}",
                )
            lines.append(stripped)
            numbers.append(number)
    if not lines:
        raise fail("expected Kinect skeleton rows, got an empty file", path, "line 1")
    check_values(len(lines) * N_COLUMNS, path)
    try:
        table = np.loadtxt(lines, dtype=np.float64, ndmin=2, comments=None)
    except ValueError:
        raise _bad_line(lines, numbers, path) from None
    if table.shape[1] != N_COLUMNS:
        raise _bad_line(lines, numbers, path)
    return table, numbers


def read_kinect(
    path: str | os.PathLike[str],
    *,
    tags: str | os.PathLike[str] | bool | None = None,
    require_hands: bool = True,
) -> Tracking:
    r"""Read a Kinect v1 skeleton stream (MSRC-12 ``.csv``).

    Parameters
    ----------
    path : str or path-like
        The stream file.
    tags : str, path-like or bool, optional
        The ``.tagstream`` file with action points. By default the file beside ``path`` with
        the same stem (compared case-insensitively, as one MSRC-12 file is stored in lower
        case) is read when it exists; False reads none.
    require_hands : bool
        Refuse a recording whose hands are never tracked (default True).

    Returns
    -------
    Tracking
        20 joints in metres, timestamps in seconds on the stream's clock, fps 30 (nominal),
        action points as annotations.

    Raises
    ------
    TrackingFormatError
        A row without 81 numbers, a non-number, timestamps going backwards, infinite
        values, or a malformed tag file; the message names the file and line.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> row = lambda t: " ".join([str(t)] + ["0.5 1.0 2.0 1"] * 20)
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "take.csv").write_text(row(0) + "\n" + row(33333) + "\n")
    >>> rec = read_kinect(folder / "take.csv")
    >>> rec.positions.shape, rec.units, rec.fps
    ((2, 20, 3), 'm', 30.0)
    """
    path = Path(path)
    table, numbers = _parse(path)
    if not np.isfinite(table).all():
        row = int(np.flatnonzero(~np.isfinite(table).all(axis=1))[0])
        nan_only = not np.isinf(table[row]).any() and np.isfinite(table[row, 0])
        if not nan_only:
            raise fail(
                "expected finite numbers, got infinity or a NaN timestamp",
                path,
                f"line {numbers[row]}",
            )
    timestamps = table[:, 0] / 1e6
    check_timestamps(timestamps, path, lambda frame: f"line {numbers[frame]}")
    joints = table[:, 1:].reshape(len(table), len(KINECT_JOINTS), 4)
    positions = np.array(joints[:, :, :3])
    # A joint at the sensor's origin is the SDK's "not tracked"; so is w == 0.
    missing = (positions == 0.0).all(axis=2) | (joints[:, :, 3] == 0.0)
    positions[missing] = np.nan
    annotations: tuple[Annotation, ...] = ()
    if tags is not False:
        tag_path = _find_tags(path) if tags is None or tags is True else Path(tags)
        if tag_path is not None:
            annotations = read_tagstream(tag_path, table[:, 0])
        elif tags is True:
            raise fail("no .tagstream file found beside the stream", path)
    tracking = Tracking(
        positions=positions,
        timestamps_s=timestamps,
        fps=KINECT_FPS,
        joint_names=KINECT_JOINTS,
        units="m",
        source=os.fspath(path),
        format="kinect",
        annotations=annotations,
    )
    return finish(tracking, path, require_hands=require_hands)


def _find_tags(path: Path) -> Path | None:
    wanted = (path.stem + ".tagstream").lower()
    exact = path.with_suffix(".tagstream")
    if exact.is_file():
        return exact
    try:
        for candidate in path.parent.iterdir():
            if candidate.name.lower() == wanted and candidate.is_file():
                return candidate
    except OSError:
        return None
    return None


def read_tagstream(
    path: str | os.PathLike[str], timestamps_us: FloatArray
) -> tuple[Annotation, ...]:
    """Read MSRC-12 action points and resolve each to the nearest frame.

    Parameters
    ----------
    path : str or path-like
        The ``.tagstream`` file.
    timestamps_us : ndarray of shape (n_frames,)
        The stream's timestamps in microseconds, increasing.

    Returns
    -------
    tuple of Annotation
        One ``"action_point"`` per tag, ordered by time.

    Raises
    ------
    TrackingFormatError
        A missing header or a line that is not ``<tick>;<label>``.
    """
    path = Path(path)
    lines = read_lines(path)
    if not lines or lines[0].strip().replace(" ", "") != "XQPCTick;Tag":
        raise fail("expected the tagstream header 'XQPCTick;Tag'", path, "line 1")
    annotations = []
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        tick_text, sep, label = line.partition(";")
        tick_text = tick_text.strip()
        if not sep or not tick_text.isdigit() or len(tick_text) > 30:
            raise fail(f"expected '<tick>;<tag>', got {line[:40]!r}", path, f"line {number}")
        micros = (int(tick_text) * 1000 + _TICKS_PER_MS // 2) // _TICKS_PER_MS
        frame = int(np.abs(timestamps_us - float(micros)).argmin()) if timestamps_us.size else 0
        annotations.append(Annotation(frame, micros / 1e6, label.strip(), "action_point"))
    annotations.sort(key=lambda a: a.time_s)
    return tuple(annotations)
