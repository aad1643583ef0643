"""Helpers shared by the readers: safe file access, error messages and final checks.

Every file is untrusted input. Readers check the file's size before reading it, never
unpickle, and report any problem as `TrackingFormatError` with the file and the line (text
formats) or frame (per-frame formats), following STYLE.md's message pattern with the path
last.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from .._common import limits as _limits
from .._common.arrays import FloatArray
from .._common.fileio import load_npz as load_npz_file
from .._common.text import check_size, check_values, fail, load_json, read_lines, read_text
from ._joints import resolve_joints
from ._model import Tracking

__all__ = [
    "check_size",
    "check_values",
    "estimate_fps",
    "fail",
    "finish",
    "frame_clock",
    "load_json",
    "read_lines",
    "read_text",
]

_COMMON_RATES = (24.0, 25.0, 29.97, 30.0, 48.0, 50.0, 59.94, 60.0, 100.0, 120.0, 240.0)


def frame_clock(n_frames: int, rate: float, path: Path) -> FloatArray:
    """The times ``i / rate`` of ``n_frames`` frames, refusing a rate they overflow at.

    A rate of 5e-324 fps made every time after the first infinite, and the refusal came
    from `Tracking`, naming no file.
    """
    with np.errstate(over="ignore", divide="ignore"):
        times = np.arange(n_frames) / rate
    if not (np.isfinite(1.0 / rate) and np.isfinite(times).all()):
        raise fail(
            f"fps: expected a rate whose {n_frames} frame times are finite, got {rate!r}", path
        )
    return times


def estimate_fps(timestamps_s: FloatArray) -> float:
    """Estimate the nominal frame rate from the median frame step.

    A rate within 2 % of a common camera rate (24, 25, 30, 60, ... fps) snaps to it, since
    consumer trackers jitter around their set rate (MSRC-12 Kinect: median step 33.2 ms).
    """
    steps = np.diff(timestamps_s)
    if steps.size == 0:
        return 30.0
    rate = 1.0 / float(np.median(steps))
    nearest = min(_COMMON_RATES, key=lambda common: abs(rate - common))
    return nearest if abs(rate - nearest) <= 0.02 * nearest else rate


def check_timestamps(
    timestamps_s: FloatArray, path: Path, line_of: Callable[[int], str] | None = None
) -> None:
    """Refuse non-finite or non-increasing timestamps, naming the frame (or line)."""
    bad = ~np.isfinite(timestamps_s)
    if bad.any():
        frame = int(np.flatnonzero(bad)[0])
        where = line_of(frame) if line_of else f"frame {frame}"
        raise fail("expected finite timestamps, got NaN or infinity", path, where)
    steps = np.diff(timestamps_s)
    if steps.size and not (steps > 0).all():
        frame = int(np.flatnonzero(steps <= 0)[0]) + 1
        kind = "going backwards" if steps[frame - 1] < 0 else "repeated"
        where = line_of(frame) if line_of else f"frame {frame}"
        raise fail(
            f"expected increasing timestamps, got {kind} ({float(timestamps_s[frame - 1])!r} "
            f"then {float(timestamps_s[frame])!r})",
            path,
            where,
        )


def finish(
    tracking: Tracking,
    path: Path,
    *,
    require_hands: bool = True,
    joints_where: str = "the joint list",
) -> Tracking:
    """Run the final checks common to every reader.

    A recording must have at least one frame, at least one tracked joint, and (unless
    ``require_hands`` is False) a left and a right wrist or hand joint that is tracked in at
    least one frame: attention needs them, and a file without them is almost always the
    wrong file.
    """
    if tracking.n_frames == 0:
        raise fail("expected at least one frame, got none", path)
    finite = np.asarray(np.isfinite(tracking.positions).all(axis=2))
    if not finite.any():
        raise fail(
            f"every joint is missing in every frame (frames 0-{tracking.n_frames - 1})", path
        )
    if not require_hands:
        return tracking
    roles = resolve_joints(tracking.joint_names, tracking.format)
    for side in ("left", "right"):
        names = [roles[r] for r in (f"{side}_hand", f"{side}_wrist") if r in roles]
        if not names:
            raise fail(
                f"skeleton has no {side} hand or wrist joint among {list(tracking.joint_names)}"
                " (names primimit does not know: read with require_hands=False and map them"
                " with attend(joints=...), or --joints on the command line)",
                path,
                joints_where,
            )
        if not any(finite[:, tracking.index(n)].any() for n in names):
            raise fail(
                f"joint {names[0]} ({side} hand) is missing in every frame "
                f"(frames 0-{tracking.n_frames - 1})",
                path,
            )
    return tracking


def read_csv(
    path: Path, *, entries: list[tuple[int, str, str]] | None = None
) -> tuple[list[str], FloatArray, list[int], dict[str, str]]:
    """Read a comma-separated table of numbers with a header row.

    Lines starting with ``#`` before the header are metadata, ``# key: value`` or
    ``# key = value``. Empty cells are NaN (a sample the tracker did not deliver).
    ``entries``, when given, receives every metadata line as ``(line, key, value)``, in
    order, so that a key may repeat (``meta`` keeps the last value of each).

    Returns
    -------
    header : list of str
        Column names, stripped.
    values : ndarray of shape (n_rows, n_columns)
        The numbers.
    line_numbers : list of int
        The file line of each row, for messages.
    meta : dict of str to str
        The metadata comments, keys lower-cased.
    """
    lines = read_lines(path)
    meta: dict[str, str] = {}
    header: list[str] | None = None
    header_line = 0
    rows: list[list[str]] = []
    numbers: list[int] = []
    for number, line in enumerate(lines, start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            body = stripped.lstrip("#").strip()
            for sep in (":", "="):
                key, found, value = body.partition(sep)
                if found:
                    meta[key.strip().lower()] = value.strip()
                    if entries is not None:
                        entries.append((number, key.strip().lower(), value.strip()))
                    break
            continue
        if header is None:
            # Both sizes are bounded before a cell is split: the header's width, and the
            # table it implies (every line left a row), so neither allocates past a limit.
            n_columns = stripped.count(",") + 1
            if n_columns > _limits.COLUMNS:
                raise fail(
                    _limits.too_large("header too wide", n_columns, _limits.COLUMNS, "columns"),
                    path,
                    f"line {number}",
                )
            check_values((len(lines) - number) * n_columns, path, f"the header (line {number})")
        cells = [c.strip().strip('"') for c in stripped.split(",")]
        if header is None:
            header, header_line = cells, number
            continue
        if len(cells) != len(header):
            raise fail(
                f"expected {len(header)} comma-separated cells as in the header (line "
                f"{header_line}), got {len(cells)}",
                path,
                f"line {number}",
            )
        rows.append(["nan" if c == "" else c for c in cells])
        numbers.append(number)
    if header is None:
        raise fail("expected a header row, got an empty file", path, "line 1")
    check_values(len(rows) * len(header), path)
    try:
        values = np.array(rows, dtype=np.float64).reshape(len(rows), len(header))
    except ValueError:
        for cells, number in zip(rows, numbers, strict=False):
            for name, cell in zip(header, cells, strict=False):
                try:
                    float(cell)
                except ValueError:
                    raise fail(
                        f"expected a number in column {name!r}, got {cell[:20]!r}",
                        path,
                        f"line {number}",
                    ) from None
        raise fail("cannot parse the table", path) from None
    if np.isinf(values).any():
        row = int(np.flatnonzero(np.isinf(values).any(axis=1))[0])
        raise fail("expected finite numbers, got infinity", path, f"line {numbers[row]}")
    return header, values, numbers, meta


def load_npz(path: Path) -> dict[str, np.ndarray]:
    """Load every array of an ``.npz`` archive without pickle, after checking sizes.

    See `primimit._common.fileio.load_npz`: the limits are `primimit._common.limits`'s
    ``FILE_BYTES`` for the file and ``VALUES`` float64 values for its arrays together.
    """
    return load_npz_file(path, max_bytes=_limits.FILE_BYTES, max_values=_limits.VALUES)
