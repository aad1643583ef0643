"""Local validation of segments (issue #7, item 4; the paper's Section 7).

Eq. 6 keeps a segment when its weight exceeds a fraction of the single heaviest segment of
the whole recording, so over a long recording with several activities one heavy segment can
suppress everything else. :func:`local_valid` compares each segment with its neighbourhood
only: the heaviest segment starting within ``window`` frames of it.

Split and merge (Section 7) happen before validation in the calibrated mode: the segmental
decoding splits a run wherever two windows explain it better than one (each decoded window
is one occurrence), windows of one description at most a few frames apart merge
(:data:`MERGE_GAP`, :func:`merge_windows`), and a window that turns a full loop takes over the
neighbouring windows (as close) that go on turning its way, so a circle runs on past one
revolution instead of ending in arcs (:func:`primimit.turns.continue_loops`).
"""

from __future__ import annotations

import numpy as np

from ._typing import ArrayLike
from ._validate import as_float_array, check_fraction
from .errors import ParameterError, ShapeError

__all__ = ["MERGE_GAP", "VALIDATION_WINDOW", "local_valid", "merge_windows"]

VALIDATION_WINDOW = 120
"""Calibrated mode: a segment is valid when its weight exceeds ``threshold`` times the
largest weight among segments starting within this many frames of it (4 s at 30 fps)."""

MERGE_GAP = 3
"""Calibrated mode: segments of one description at most this many frames apart merge."""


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
    if s.size == 0:
        return np.zeros(0, dtype=bool)
    lo = np.searchsorted(s, s - window, side="left")
    hi = np.searchsorted(s, s + window, side="right")
    # each neighbourhood [lo, hi) holds its own segment, so it is never empty; reduceat
    # over the interleaved bounds gives every neighbourhood's maximum at once (a sentinel
    # -inf stands in for the end of the array, which reduceat does not take as a bound)
    padded = np.append(w, -np.inf)
    bounds = np.column_stack([lo, hi]).ravel()
    neighbourhood = np.maximum.reduceat(padded, bounds)[::2]
    return np.asarray(w > a * neighbourhood, dtype=bool)


def merge_windows(
    starts: ArrayLike, owner: ArrayLike, gains: ArrayLike, lengths: ArrayLike, gap: int
) -> dict[str, np.ndarray]:
    """Segments from decoded windows: windows of one description <= ``gap`` frames apart join.

    The windows are disjoint and in order; window ``k`` covers gradients ``starts[k] ..
    starts[k] + lengths[k] - 1``. A window joins the segment of the window before it when
    both have the same ``owner`` and it starts at most ``gap`` frames after that one ends.

    Returns
    -------
    dict of arrays
        ``start`` (first window's start), ``end`` (last window's start), ``index`` (the
        owner), ``weight`` (summed gains) and ``length`` (the last window's length), one
        entry per segment: the segment explains frames ``start ..= end + length``.

    Examples
    --------
    >>> t = merge_windows([0, 12, 40], [3, 3, 3], [1.0, 2.0, 4.0], [10, 10, 10], 3)
    >>> t["start"].tolist(), t["end"].tolist(), t["weight"].tolist()
    ([0, 40], [12, 40], [3.0, 4.0])
    """
    s = np.asarray(starts, dtype=np.int64)
    o = np.asarray(owner, dtype=np.int64)
    g = np.asarray(gains, dtype=np.float64)
    n = np.asarray(lengths, dtype=np.int64)
    if s.size == 0:
        return {"start": s, "end": s, "index": o, "weight": g, "length": n}
    joins = np.zeros(s.size, dtype=bool)
    joins[1:] = (o[1:] == o[:-1]) & (s[1:] - (s[:-1] + n[:-1]) <= gap)
    first = np.flatnonzero(~joins)
    last = np.append(first[1:], s.size) - 1
    return {
        "start": s[first].copy(),
        "end": s[last].copy(),
        "index": o[first].copy(),
        "weight": np.add.reduceat(g, first),
        "length": n[last].copy(),
    }
