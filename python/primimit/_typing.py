"""Array type aliases used in signatures across the package."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
"""A float64 array; shapes are given in each docstring."""

IntArray = npt.NDArray[np.int64]
"""An int64 array (labels and indices)."""

ArrayLike = npt.ArrayLike
"""Anything ``numpy.asarray`` accepts."""
