"""Slow, obviously correct numpy versions of whole-segment matching's DTW modes: the Python
double loop that ``primimit.matching`` ran before its DTW moved to Rust, kept to test it."""

from __future__ import annotations

import numpy as np

from oracle import Array, encode


def resample_path(path: Array, n_positions: int) -> Array:
    """``path`` resampled to ``n_positions`` positions evenly spaced in time (np.interp)."""
    old = np.linspace(0.0, 1.0, path.shape[0])
    new = np.linspace(0.0, 1.0, n_positions)
    return np.column_stack([np.interp(new, old, path[:, k]) for k in range(path.shape[1])])


def dtw_distance(a: Array, b: Array, *, band: int | None = None) -> float:
    """Squared-Euclidean DTW cost of two gradient sequences (band: max index offset)."""
    n, m = a.shape[0], b.shape[0]
    cost = ((a[:, None, :] - b[None, :, :]) ** 2).sum(axis=2)
    if band is not None:
        rows, cols = np.indices((n, m))
        cost[np.abs(rows * (m / n) - cols) > band] = np.inf
    acc = np.full((n + 1, m + 1), np.inf)
    acc[0, 0] = 0.0
    for i in range(1, n + 1):
        row = acc[i]
        prev = acc[i - 1]
        diag = np.minimum(prev[:-1], prev[1:])
        for j in range(1, m + 1):
            row[j] = cost[i - 1, j - 1] + min(diag[j - 1], row[j - 1])
    return float(acc[n, m])


def match_distances(segment: Array, descriptions: list[Array], length: int, mode: str) -> Array:
    """The DTW mode's distance of ``segment`` to each description (given by gradients)."""
    calibrated = mode == "calibrated"
    band = max(1, int(length / 16)) if calibrated else None
    target = encode(resample_path(segment, length + 1))
    out = []
    for gradients in descriptions:
        path = np.vstack([np.zeros((1, gradients.shape[1])), np.cumsum(gradients, 0)])
        cost = dtw_distance(target, encode(resample_path(path, length + 1)), band=band)
        out.append(cost / (2.0 * length) if calibrated else cost)
    return np.array(out)
