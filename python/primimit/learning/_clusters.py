"""Clustering movement segments under the decoder's alignment cost (k-medoids).

Every segment is resampled evenly along its path length to ``length + 1`` positions (so
its speed profile does not enter the comparison, as the decoder reads a stream along its
path), and each pair is compared by the banded DTW of their unit gradients in Rust
(``_core.match_distances``, every pair in parallel), divided by the chance level ``2
length``: the per-gradient mean of the decoder's frame cost term ``||g - p||^2 / 2``.
k-medoids (Voronoi iteration, Park and Jun 2009, from k-medoids++ seeds) partitions them;
the number of clusters is the fewest whose medoids explain ``explained_share`` of the
segments at a cost below ``match_level``, found by bisection.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from .. import _core
from .._common.arrays import FloatArray, IntArray
from ..primitives.encoding import encode
from ._config import LearnConfig

__all__ = ["along_path", "choose_k", "k_medoids", "pairwise_costs"]

Progress = Callable[[str, int, int], None]

_ROWS_PER_CALL = 256  # segments per native call: progress is reported between calls


def along_path(positions: FloatArray, n_positions: int) -> FloatArray:
    """``positions`` resampled to ``n_positions`` points evenly spaced along its length."""
    steps = np.linalg.norm(np.diff(positions, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(steps)])
    if arc[-1] <= 0.0:
        return np.repeat(positions[:1], n_positions, axis=0)
    targets = np.linspace(0.0, arc[-1], n_positions)
    return np.column_stack(
        [np.interp(targets, arc, positions[:, k]) for k in range(positions.shape[1])]
    )


def pairwise_costs(
    segments: Sequence[FloatArray],
    config: LearnConfig,
    threads: int,
    progress: Progress | None = None,
) -> FloatArray:
    """The ``(S, S)`` symmetric matrix of calibrated banded DTW costs between segments."""
    length = config.length
    paths = [np.ascontiguousarray(along_path(s, length + 1)) for s in segments]
    gradients = [np.ascontiguousarray(encode(p)) for p in paths]
    band = max(1, round(config.band * length))
    n = len(paths)
    costs = np.empty((n, n))
    for start in range(0, n, _ROWS_PER_CALL):
        stop = min(n, start + _ROWS_PER_CALL)
        costs[start:stop] = _core.match_distances(
            paths[start:stop], gradients, length, band, threads
        )
        if progress is not None:
            progress("pairwise alignments", stop, n)
    costs /= 2.0 * length
    # DTW is symmetric; the two orders may differ in the last bit of their sums
    symmetric: FloatArray = np.minimum(costs, costs.T)
    return symmetric


def _plus_plus(costs: FloatArray, k: int, rng: np.random.Generator) -> IntArray:
    """k-medoids++ seeds: each next medoid drawn in proportion to its cost to the nearest."""
    n = costs.shape[0]
    medoids = [int(rng.integers(n))]
    nearest = costs[medoids[0]].copy()
    for _ in range(1, k):
        total = float(nearest.sum())
        if total <= 0.0:
            rest = np.setdiff1d(np.arange(n), medoids)
            medoids.append(int(rest[0]))
        else:
            medoids.append(int(rng.choice(n, p=nearest / total)))
        nearest = np.minimum(nearest, costs[medoids[-1]])
    return np.asarray(medoids, dtype=np.int64)


def _refine(costs: FloatArray, medoids: IntArray, max_iter: int) -> tuple[IntArray, IntArray]:
    """Voronoi iteration: nearest-medoid labels, then each medoid its cluster's cheapest.

    Each medoid moves to the member of least total cost to its cluster, until none moves.
    """
    medoids = medoids.copy()
    labels = np.argmin(costs[:, medoids], axis=1)
    for _ in range(max_iter):
        moved = False
        for c in range(medoids.shape[0]):
            members = np.flatnonzero(labels == c)
            if members.size == 0:
                continue
            inner = costs[np.ix_(members, members)].sum(axis=1)
            best = int(members[int(np.argmin(inner))])
            if best != medoids[c]:
                medoids[c], moved = best, True
        labels = np.argmin(costs[:, medoids], axis=1)
        if not moved:
            break
    return medoids, labels.astype(np.int64)


def k_medoids(
    costs: FloatArray, k: int, *, seed: int, n_init: int, max_iter: int
) -> tuple[IntArray, IntArray]:
    """The best of ``n_init`` k-medoids runs (lowest total cost): medoids and labels."""
    rng = np.random.default_rng(seed)
    best: tuple[float, IntArray, IntArray] | None = None
    for _ in range(n_init):
        medoids, labels = _refine(costs, _plus_plus(costs, k, rng), max_iter)
        total = float(costs[np.arange(costs.shape[0]), medoids[labels]].sum())
        if best is None or total < best[0]:
            best = (total, medoids, labels)
    assert best is not None  # n_init >= 1
    return best[1], best[2]


def explained(costs: FloatArray, medoids: IntArray, labels: IntArray, level: float) -> float:
    """The share of segments whose cost to their medoid is below ``level``."""
    own = costs[np.arange(costs.shape[0]), medoids[labels]]
    return float(np.mean(own < level))


def choose_k(
    costs: FloatArray,
    config: LearnConfig,
    seed: int,
    progress: Progress | None = None,
) -> tuple[IntArray, IntArray, list[tuple[int, float]]]:
    """The fewest clusters whose medoids explain ``explained_share`` of the segments.

    The share explained grows with k (more medoids, each segment nearer one), so k is
    found by bisection over ``1 ..= min(max_primitives, n_segments)``: about log2 of that
    many k-medoids fits rather than one per k. Returns the medoids, labels and, per k tried in
    order, the share explained; the largest k when none reaches the share.
    """
    n = costs.shape[0]
    top = min(config.max_primitives, n)
    tried: list[tuple[int, float]] = []
    fits: dict[int, tuple[IntArray, IntArray]] = {}

    def reaches(k: int) -> bool:
        medoids, labels = k_medoids(
            costs, k, seed=seed, n_init=config.n_init, max_iter=config.max_iter
        )
        fits[k] = (medoids, labels)
        share = explained(costs, medoids, labels, config.match_level)
        tried.append((k, share))
        if progress is not None:
            progress("choosing the number of primitives", len(tried), len(tried) + 1)
        return share >= config.explained_share

    low, high = 1, top  # the answer lies in low ..= high (high if none reaches)
    while low < high:
        middle = (low + high) // 2
        if reaches(middle):
            high = middle
        else:
            low = middle + 1
    if low not in fits:
        reaches(low)
    return fits[low][0], fits[low][1], tried
