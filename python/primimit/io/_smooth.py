"""Smoothing filters for cleaned tracks, each with its lag stated.

Gradients (Eq. 1) amplify tracker noise: a 1 px jitter on a 2 px frame step turns the unit
gradient by up to 30 degrees. Smoothing trades that noise for a little blurring of sharp
corners. Offline data should use a centred filter (zero lag); the causal filter is for
streams, and its lag is reported.

Filters (``window`` in frames, odd):

- ``"savgol"``: Savitzky-Golay, a least-squares polynomial of degree ``order`` fitted over the
  centred window; keeps peaks and corners better than a moving average. Zero lag. The first
  and last ``window // 2`` samples of a run are evaluated from the polynomial fitted to the
  run's first or last window.
- ``"moving_average"``: centred box filter; near a run's ends the window shrinks
  symmetrically. Zero lag.
- ``"ema"``: causal exponential moving average with ``alpha = 2 / (window + 1)``. Its lag
  for a steady motion is ``(1 - alpha) / alpha = (window - 1) / 2`` frames.

References
----------
A. Savitzky, M. J. E. Golay. "Smoothing and differentiation of data by simplified least
squares procedures." Analytical Chemistry 36(8), 1964, pp. 1627-1639.
"""

from __future__ import annotations

import numpy as np

from .._common.arrays import FloatArray

__all__ = ["FILTERS", "filter_lag_frames", "smooth_runs"]

FILTERS = ("savgol", "moving_average", "ema")


def filter_lag_frames(method: str, window: int) -> float:
    """Return the filter's lag in frames for a steady motion (0 for centred filters)."""
    if method == "ema":
        return (window - 1) / 2.0
    return 0.0


def _savgol_matrix(window: int, order: int) -> FloatArray:
    """Rows: weights giving the fitted value at each window position from the window."""
    offsets = np.arange(window, dtype=np.float64) - window // 2
    vander = offsets[:, None] ** np.arange(order + 1)
    fit = np.asarray(np.linalg.pinv(vander), dtype=np.float64)
    return np.asarray(vander @ fit)


def _savgol(series: FloatArray, window: int, order: int) -> FloatArray:
    """Savitzky-Golay over axis 0 of a finite (n, k) block with n >= window."""
    matrix = _savgol_matrix(window, order)
    half = window // 2
    centre = matrix[half]
    out = np.empty_like(series)
    views = np.lib.stride_tricks.sliding_window_view(series, window, axis=0)
    out[half : len(series) - half] = views @ centre
    out[:half] = matrix[:half] @ series[:window]
    out[len(series) - half :] = matrix[half + 1 :] @ series[-window:]
    return out


def _moving_average(series: FloatArray, window: int) -> FloatArray:
    n = len(series)
    half = window // 2
    index = np.arange(n)
    reach = np.minimum(np.minimum(index, n - 1 - index), half)
    cumulative = np.concatenate([np.zeros((1, series.shape[1])), np.cumsum(series, axis=0)])
    total = cumulative[index + reach + 1] - cumulative[index - reach]
    result: FloatArray = total / (2 * reach + 1)[:, None]
    return result


def _ema(series: FloatArray, window: int) -> FloatArray:
    alpha = 2.0 / (window + 1.0)
    out = np.empty_like(series)
    state = series[0].copy()
    for i in range(len(series)):
        state += alpha * (series[i] - state)
        out[i] = state
    return out


def smooth_runs(
    series: FloatArray, method: str, window: int, order: int
) -> tuple[FloatArray, int]:
    """Smooth each run of finite rows of an ``(n, k)`` series independently.

    Gaps (NaN rows) are never smoothed across. Runs shorter than ``window`` are left as
    they are; their sample count is returned.
    """
    out = series.copy()
    finite = np.isfinite(series).all(axis=1)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], finite.astype(np.int8), [0]])))
    skipped = 0
    for start, stop in zip(edges[::2], edges[1::2], strict=False):
        block = series[start:stop]
        if len(block) < window:
            skipped += len(block)
            continue
        if method == "savgol":
            out[start:stop] = _savgol(block, window, order)
        elif method == "moving_average":
            out[start:stop] = _moving_average(block, window)
        else:
            out[start:stop] = _ema(block, window)
    return out, skipped
