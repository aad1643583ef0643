"""Array type aliases used in signatures across the package, and one array kernel they share."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from ..errors import ParameterError

FloatArray = npt.NDArray[np.float64]
"""A float64 array; shapes are given in each docstring."""

IntArray = npt.NDArray[np.int64]
"""An int64 array (labels and indices)."""

ArrayLike = npt.ArrayLike
"""Anything ``numpy.asarray`` accepts."""


def bridge_nan_rows(trajectory: FloatArray) -> FloatArray:
    """Fill NaN rows by linear interpolation between the nearest finite rows.

    Held at the ends, so that offsets at dropped frames are defined. A row with any NaN
    coordinate counts as dropped.
    """
    bad = np.isnan(trajectory).any(axis=1)
    if not bad.any():
        return trajectory
    good = np.flatnonzero(~bad)
    if not good.size:
        raise ParameterError("trajectory: expected at least one finite frame, got only NaN")
    frames = np.arange(trajectory.shape[0], dtype=np.float64)
    filled: FloatArray = trajectory.copy()
    for axis in range(trajectory.shape[1]):
        filled[bad, axis] = np.interp(frames[bad], frames[good], trajectory[good, axis])
    return filled
