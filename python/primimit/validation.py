"""Local validation of segments (issue #7, item 4; the paper's Section 7).

Eq. 6 keeps a segment when its weight exceeds a fraction of the single heaviest segment of
the whole recording, so over a long recording with several activities one heavy segment can
suppress everything else. :func:`local_valid` compares each segment with its neighbourhood
only: the heaviest segment starting within ``window`` frames of it.

Split and merge (Section 7) happen before validation in the calibrated mode: the segmental
decoding splits a run wherever two windows explain it better than one (each decoded window
is one occurrence), windows of one description at most a few frames apart merge
(``primimit.classification.MERGE_GAP``), and a window that turns a full loop takes over the
neighbouring windows (as close) that go on turning its way, so a circle runs on past one
revolution instead of ending in arcs (:func:`primimit.turns.continue_loops`).
"""

from __future__ import annotations

import numpy as np

from ._typing import ArrayLike
from ._validate import as_float_array, check_fraction
from .errors import ParameterError, ShapeError

__all__ = ["local_valid"]


def local_valid(
    starts: ArrayLike, weights: ArrayLike, threshold: float, window: int
) -> np.ndarray:
    """Which segments outweigh ``threshold`` times the heaviest within ``window`` frames.

    Parameters
    ----------
    starts : array_like of int, shape (n,)
        Segment starts, sorted.
    weights : array_like of float, shape (n,)
        Segment weights (>= 0).
    threshold : float
        Fraction in (0, 1].
    window : int
        Half-width of the neighbourhood, frames (>= 0).

    Returns
    -------
    ndarray of bool, shape (n,)

    Examples
    --------
    >>> local_valid([0, 10, 500], [100.0, 1.0, 2.0], 0.1, 120)
    array([ True, False,  True])
    """
    a = check_fraction(threshold, "threshold")
    if isinstance(window, bool) or not isinstance(window, int | np.integer) or window < 0:
        raise ParameterError(f"window: expected an integer >= 0, got {window!r}")
    s = as_float_array(starts, "starts")
    w = as_float_array(weights, "weights")
    if s.ndim != 1 or s.shape != w.shape:
        raise ShapeError(f"weights: expected the shape of starts {s.shape}, got {w.shape}")
    lo = np.searchsorted(s, s - window, side="left")
    hi = np.searchsorted(s, s + window, side="right")
    neighbourhood = np.array([w[a_:b_].max() for a_, b_ in zip(lo, hi, strict=True)])
    if neighbourhood.size == 0:
        return np.zeros(0, dtype=bool)
    return np.asarray(w > a * neighbourhood, dtype=bool)
