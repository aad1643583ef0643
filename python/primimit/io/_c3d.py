"""C3D marker files, read through the ``c3d`` package (the optional ``c3d`` extra).

C3D is the binary format of optical motion capture (Vicon, Qualisys, Motion Analysis). Each
frame holds every marker's ``x y z``, a residual (negative when the marker was not seen) and
a camera mask. This reader keeps the 3D points, turns unseen markers into NaN, converts the
file's ``POINT:UNITS`` (normally ``mm``) to metres, and names joints by ``POINT:LABELS``.
Markers have the names the lab gave them; attention's pattern mapping understands the
Plug-in Gait names (``LSHO``, ``LELB``, ``LWRA``, ``LFIN``, ...) and names such as
``LeftWrist``; anything else needs an explicit ``joints=`` mapping in `attend`.

The package is the pure-Python ``c3d`` from PyPI (maintained by the EmbodiedCognition
group, MIT licence), which needs nothing but numpy.
"""

from __future__ import annotations

import importlib
import os
import warnings
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from .._common import limits as _limits
from .._common.fileio import open_regular
from ..errors import TrackingFormatError
from ._common import check_values, fail, finish, frame_clock
from ._model import Tracking

__all__ = ["INSTALL_HINT", "read_c3d"]

INSTALL_HINT = "pip install 'primimit[c3d]'"
_TO_METRES = {"mm": 0.001, "cm": 0.01, "m": 1.0, "in": 0.0254}


def _import_c3d() -> ModuleType:
    try:
        module = importlib.import_module("c3d")
    except ImportError:
        raise ImportError(
            f"reading C3D files needs the optional 'c3d' package: {INSTALL_HINT} "
            "(or pip install c3d)"
        ) from None
    return module


def _labels(reader: object, count: int) -> tuple[str, ...]:
    try:
        raw = [str(label).strip() for label in getattr(reader, "point_labels", ())]
    except (AttributeError, TypeError, ValueError):
        raw = []
    names: list[str] = []
    for i in range(count):
        name = raw[i] if i < len(raw) and raw[i] else f"marker_{i}"
        if name in names:
            name = f"{name}_{i}"
        names.append(name)
    return tuple(names)


def read_c3d(path: str | os.PathLike[str], *, require_hands: bool = True) -> Tracking:
    """Read marker trajectories from a C3D file.

    Parameters
    ----------
    path : str or path-like
        The ``.c3d`` file.
    require_hands : bool
        Refuse a file without left and right wrist or hand markers (default True).

    Returns
    -------
    Tracking
        Markers in metres, the lab's axes (normally z up); unseen markers are NaN.

    Raises
    ------
    ImportError
        The ``c3d`` package is not installed; the message gives the install command.
    TrackingFormatError
        The file is not a readable C3D file.
    """
    path = Path(path)
    c3d: Any = _import_c3d()
    try:
        with (
            open_regular(path, max_bytes=_limits.FILE_BYTES) as handle,
            warnings.catch_warnings(),
        ):
            # The package warns about absent analog channels, which this reader never uses.
            warnings.simplefilter("ignore", UserWarning)
            reader = c3d.Reader(handle)
            n_points = int(reader.point_used)
            n_frames = int(reader.last_frame) - int(reader.first_frame) + 1
            rate = float(reader.point_rate)
            check_values(max(n_frames, 0) * max(n_points, 0) * 4, path)
            units_param = reader.get("POINT:UNITS")
            units = units_param.string_value.strip().lower() if units_param is not None else "mm"
            frames = [
                np.array(points[:, :4], dtype=np.float64) for _, points, _ in reader.read_frames()
            ]
    except TrackingFormatError:
        raise
    except (OSError, MemoryError) as exc:
        raise fail(f"cannot read the file ({exc})", path) from None
    except Exception as exc:  # the c3d package raises many kinds on malformed input
        raise fail(
            f"expected a C3D file, got an unreadable one ({type(exc).__name__}: {exc})"[:200], path
        ) from None
    if not frames or n_points <= 0:
        raise fail("expected marker frames, got none", path)
    if not (np.isfinite(rate) and rate > 0):
        raise fail(f"expected a positive POINT:RATE, got {rate!r}", path)
    if units not in _TO_METRES:
        raise fail(f"expected POINT:UNITS mm, cm, m or in, got {units[:10]!r}", path)
    data = np.stack(frames)
    positions = data[:, :, :3] * _TO_METRES[units]
    positions[data[:, :, 3] < 0] = np.nan
    tracking = Tracking(
        positions=positions,
        timestamps_s=frame_clock(len(data), rate, path),
        fps=rate,
        joint_names=_labels(reader, n_points),
        units="m",
        source=os.fspath(path),
        format="c3d",
    )
    return finish(tracking, path, require_hands=require_hands, joints_where="POINT:LABELS")
