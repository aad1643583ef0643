"""Plain tracking tables: CSV and NPZ with documented columns, and a writer for both.

**CSV.** Comma-separated, one row per frame, a header row, optional ``#`` metadata lines
before it::

    # units: m
    # fps: 30
    time_s,LeftWrist_x,LeftWrist_y,LeftWrist_z,RightWrist_x,RightWrist_y,RightWrist_z
    0.000,0.31,1.20,2.01,-0.30,1.21,2.00

- Joint columns are ``<joint>_x``, ``<joint>_y`` and, for 3D, ``<joint>_z``, plus an optional
  ``<joint>_confidence`` in [0, 1]. Every joint has the same number of coordinates.
- Time is ``time_s`` (seconds) or ``time_ms``; without one, frames are ``1 / fps`` apart.
- ``units`` (``# units:`` or the ``units=`` argument) is ``px`` (image data, y down) or ``m``;
  ``mm`` and ``cm`` are converted to metres on reading. It is required: a number without
  a unit cannot be placed.
- Empty cells are missing samples (NaN).
- ``# frame_size: <width> <height>`` (pixels) and one ``# annotation: <JSON object>`` line
  per annotation, ``{"frame": 15, "time_s": 0.5, "kind": "action_point", "label": "G5  Wind
  it up"}``, are optional (:mod:`primimit.io._table_fields`).

**NPZ.** ``positions`` (n_frames, n_joints, 2 or 3) float, ``joint_names`` (n_joints,) str,
``units`` str, and either ``timestamps_s`` (n_frames,) or ``fps``; optional ``confidence``
(n_frames, n_joints), ``frame_size`` (2,) ``(width, height)``, and the annotations as four
arrays of equal length: ``annotation_frames`` int, ``annotation_times_s`` float,
``annotation_labels`` str and ``annotation_kinds`` str. Read with ``allow_pickle=False``.

`write_table` writes either form from a `Tracking`, to a temporary name then renamed, and
`read_table` gives back every field: positions (NaN included), timestamps, fps, joint
names, units, confidence, frame size and annotations, bit for bit (``source`` becomes the
table's path and ``format`` ``"table"``).
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from .._common.arrays import FloatArray
from .._common.fileio import atomic_output
from .._common.validate import check_positive
from ..errors import ParameterError, PrimimitWarning
from ._common import (
    check_timestamps,
    estimate_fps,
    fail,
    finish,
    frame_clock,
    load_npz,
    read_csv,
)
from ._model import Tracking
from ._table_fields import (
    check_writable,
    csv_field_lines,
    npz_field_arrays,
    read_csv_fields,
    read_npz_fields,
)

__all__ = ["read_table", "write_table"]

_TO_METRES = {"m": 1.0, "cm": 0.01, "mm": 0.001}
_TIME = {"time_s": 1.0, "timestamp_s": 1.0, "time_ms": 1e-3, "timestamp_ms": 1e-3}


def _units(value: str | None, path: Path, *, npz: bool = False) -> tuple[str, float]:
    if value is None:
        if npz:  # an NPZ has members, not a header
            raise fail("expected a 'units' member ('px', 'm', 'cm' or 'mm'), got none", path)
        raise fail("expected a units entry ('# units: px' or '# units: m')", path, "the header")
    unit = value.strip().lower()
    if unit == "px":
        return "px", 1.0
    if unit in _TO_METRES:
        return "m", _TO_METRES[unit]
    raise fail(f"expected units px, m, cm or mm, got {value[:20]!r}", path, "the header")


def _fps(fps: float | None, meta_value: object, times: FloatArray | None, path: Path) -> float:
    if fps is not None:
        return check_positive(fps, "fps")
    if meta_value is not None:
        try:
            rate = float(str(meta_value))
        except ValueError:
            rate = float("nan")
        if not (np.isfinite(rate) and rate > 0):
            raise fail(
                f"expected a positive fps, got {str(meta_value)[:20]!r}", path, "the header"
            )
        return rate
    if times is not None and len(times) > 1:
        return estimate_fps(times)
    warnings.warn(
        "fps: the table has no time column and no fps entry, assuming 30; pass fps= to set "
        f"it: {os.fspath(path)}",
        PrimimitWarning,
        stacklevel=2,
    )
    return 30.0


def _read_csv(path: Path, units: str | None, fps: float | None) -> Tracking:
    entries: list[tuple[int, str, str]] = []
    header, values, numbers, meta = read_csv(path, entries=entries)
    unit, scale = _units(units or meta.get("units"), path)
    times = None
    joints: dict[str, dict[str, int]] = {}
    for column, name in enumerate(header):
        if name.lower() in _TIME:
            times = values[:, column] * _TIME[name.lower()]
            continue
        if name.lower() == "frame":
            continue
        joint, sep, field = name.rpartition("_")
        if not sep or field.lower() not in ("x", "y", "z", "confidence") or not joint:
            raise fail(
                f"unexpected column {name[:40]!r}, expected <joint>_x/_y/_z/_confidence",
                path,
                "the header",
            )
        slots = joints.setdefault(joint, {})
        if field.lower() in slots:
            raise fail(f"column {name[:40]!r} repeated", path, "the header")
        slots[field.lower()] = column
    if not joints:
        raise fail("expected joint columns such as LeftWrist_x", path, "the header")
    dims = {("z" in s) for s in joints.values()}
    for joint, slots in joints.items():
        if "x" not in slots or "y" not in slots:
            raise fail(f"joint {joint[:40]!r} needs both _x and _y columns", path, "the header")
    if len(dims) != 1:
        raise fail("expected every joint to have _z, or none", path, "the header")
    n_dims = 3 if dims.pop() else 2
    if len(values) == 0:
        raise fail("expected at least one frame, got none", path)
    names = list(joints)
    positions = np.stack(
        [values[:, [joints[n][a] for a in "xyz"[:n_dims]]] for n in names], axis=1
    )
    confidence = None
    if any("confidence" in s for s in joints.values()):
        confidence = np.stack(
            [
                values[:, s["confidence"]] if "confidence" in s else np.ones(len(values))
                for s in joints.values()
            ],
            axis=1,
        )
        confidence = np.clip(np.nan_to_num(confidence), 0.0, 1.0)
    if times is not None:
        check_timestamps(times, path, lambda frame: f"line {numbers[frame]}")
    rate = _fps(fps, meta.get("fps"), times, path)
    if times is None:
        times = frame_clock(len(values), rate, path)
    frame_size, annotations = read_csv_fields(entries, len(values), path)
    return Tracking(
        positions * scale,
        times,
        rate,
        tuple(names),
        unit,
        os.fspath(path),
        "table",
        confidence,
        annotations=annotations,
        frame_size=frame_size,
    )


def _string(arrays: dict[str, np.ndarray], key: str, path: Path) -> str | None:
    value = arrays.get(key)
    if value is None:
        return None
    if value.dtype.kind not in "US" or value.size != 1:
        raise fail(f"expected '{key}' to be one string", path)
    return str(value.reshape(-1)[0])


def _read_npz(path: Path, units: str | None, fps: float | None) -> Tracking:
    arrays = load_npz(path)
    positions = arrays.get("positions")
    if positions is None or positions.ndim != 3 or positions.shape[2] not in (2, 3):
        raise fail("expected a 'positions' array of shape (n_frames, n_joints, 2 or 3)", path)
    if positions.dtype.kind not in "iuf":
        raise fail(f"expected numeric positions, got dtype {positions.dtype}", path)
    positions = positions.astype(np.float64)
    if np.isinf(positions).any():
        frame = int(np.flatnonzero(np.isinf(positions).any(axis=(1, 2)))[0])
        raise fail("expected finite positions or NaN, got infinity", path, f"frame {frame}")
    names_array = arrays.get("joint_names")
    if (
        names_array is None
        or names_array.dtype.kind not in "US"
        or names_array.shape != positions.shape[1:2]
    ):
        raise fail(f"expected 'joint_names' of {positions.shape[1]} strings", path)
    names = tuple(str(n) for n in names_array)
    if len(set(names)) != len(names):
        raise fail("expected unique joint names", path)
    unit, scale = _units(units or _string(arrays, "units", path), path, npz=True)
    times = arrays.get("timestamps_s")
    if times is not None:
        if times.shape != positions.shape[:1] or times.dtype.kind not in "iuf":
            raise fail(f"expected 'timestamps_s' of shape ({len(positions)},)", path)
        times = times.astype(np.float64)
        check_timestamps(times, path)
    meta_fps = (
        arrays["fps"].reshape(-1)[0] if "fps" in arrays and arrays["fps"].size == 1 else None
    )
    rate = _fps(fps, meta_fps, times, path)
    if times is None:
        times = np.arange(len(positions)) / rate
    confidence = arrays.get("confidence")
    if confidence is not None:
        if confidence.shape != positions.shape[:2] or confidence.dtype.kind not in "iuf":
            raise fail(f"expected 'confidence' of shape {positions.shape[:2]}", path)
        confidence = np.clip(np.nan_to_num(confidence.astype(np.float64)), 0.0, 1.0)
    frame_size, annotations = read_npz_fields(arrays, len(positions), path)
    return Tracking(
        positions * scale,
        times,
        rate,
        names,
        unit,
        os.fspath(path),
        "table",
        confidence,
        annotations=annotations,
        frame_size=frame_size,
    )


def read_table(
    path: str | os.PathLike[str],
    *,
    units: str | None = None,
    fps: float | None = None,
    require_hands: bool = True,
) -> Tracking:
    r"""Read a plain CSV or NPZ tracking table (layout in this module's docs).

    Parameters
    ----------
    path : str or path-like
        A ``.csv`` or ``.npz`` file.
    units : {"px", "m", "cm", "mm"}, optional
        Units of the positions when the file does not state them (the file's entry wins
        otherwise).
    fps : float, optional
        Frame rate; default from the file's ``fps`` entry, else from its timestamps.
    require_hands : bool
        Refuse a table without left and right wrist or hand joints (default True).

    Returns
    -------
    Tracking

    Raises
    ------
    TrackingFormatError
        A malformed table, or a malformed ``frame_size`` or annotation entry; the message
        names the file and the line (CSV) or the array (NPZ).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "hands.csv"
    >>> _ = path.write_text("# units: px\ntime_s,l_wrist_x,l_wrist_y,r_wrist_x,r_wrist_y\n"
    ...                     "0.0,10,20,30,40\n0.5,11,21,,\n")
    >>> rec = read_table(path)
    >>> rec.joint_names, rec.fps, rec.positions[1, 1].tolist()
    (('l_wrist', 'r_wrist'), 2.0, [nan, nan])
    """
    path = Path(path)
    if path.suffix.lower() == ".npz":
        tracking = _read_npz(path, units, fps)
    else:
        tracking = _read_csv(path, units, fps)
    return finish(tracking, path, require_hands=require_hands, joints_where="the header")


def write_table(tracking: Tracking, path: str | os.PathLike[str]) -> Path:
    """Write a `Tracking` as a plain ``.csv`` or ``.npz`` table that `read_table` reads back.

    Every field comes back from `read_table`: positions (NaN as empty cells), timestamps,
    fps, joint names, units, confidence, ``frame_size`` and ``annotations`` (the layout is
    in this module's docs), exactly, since numbers are written with ``repr``. The file is
    written to a temporary name in the same folder and renamed, so an interrupted write
    never leaves a half file.

    Parameters
    ----------
    tracking : Tracking
        The recording.
    path : str or path-like
        Destination ending in ``.csv`` or ``.npz``.

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    ParameterError
        The suffix is neither ``.csv`` nor ``.npz``, or a field could not be read back
        unchanged: a text with a NUL character, an annotation frame outside the recording
        or a non-finite annotation time, a frame size that is not two integers > 0, a
        confidence outside [0, 1], or (CSV only) a joint name with a comma, a quote, a
        line break or surrounding spaces.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import numpy as np
    >>> from primimit.io import Annotation, Tracking, read_table
    >>> rec = Tracking(np.zeros((2, 2, 2)), np.array([0.0, 0.5]), 2.0, ("LWrist", "RWrist"),
    ...                "px", "example", "table", frame_size=(640, 480),
    ...                annotations=(Annotation(1, 0.5, "G5: wind, it up"),))
    >>> path = write_table(rec, pathlib.Path(tempfile.mkdtemp()) / "hands.csv")
    >>> print(path.read_text().splitlines()[2])
    # frame_size: 640 480
    >>> again = read_table(path)
    >>> again.frame_size, again.annotations == rec.annotations
    ((640, 480), True)
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".csv", ".npz"):
        raise ParameterError(f"path: expected a .csv or .npz name, got {os.fspath(path)!r}")
    check_writable(tracking, csv=suffix == ".csv")
    with atomic_output(path) as stream:
        if suffix == ".npz":
            extra: dict[str, Any] = npz_field_arrays(tracking)
            if tracking.confidence is not None:
                extra["confidence"] = tracking.confidence
            np.savez_compressed(
                stream,
                positions=tracking.positions,
                timestamps_s=tracking.timestamps_s,
                joint_names=np.asarray(tracking.joint_names, dtype=str),
                units=np.asarray(tracking.units),
                fps=np.asarray(tracking.fps),
                **extra,
            )
        else:
            stream.write(_csv_text(tracking).encode("utf-8"))
    return path


def _csv_text(tracking: Tracking) -> str:
    axes = "xyz"[: tracking.n_dims]
    columns = ["time_s"]
    blocks = [tracking.timestamps_s[:, None]]
    for j, name in enumerate(tracking.joint_names):
        columns += [f"{name}_{a}" for a in axes]
        blocks.append(tracking.positions[:, j, :])
        if tracking.confidence is not None:
            columns.append(f"{name}_confidence")
            blocks.append(tracking.confidence[:, j : j + 1])
    table = np.hstack(blocks)
    lines = [f"# units: {tracking.units}", f"# fps: {tracking.fps!r}"]
    lines += csv_field_lines(tracking)
    lines.append(",".join(columns))
    for row in table:
        lines.append(",".join("" if np.isnan(v) else repr(float(v)) for v in row))
    return "\n".join(lines) + "\n"
