"""Slow, obviously correct numpy versions of Eq. 1, 5 and 6, straight from the paper as
DESIGN.md section 3 reads it. The package's Rust kernels are tested against these."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

EPS = 1e-9
TIE = 1e-11

Array = npt.NDArray[np.float64]


def encode(trajectory: Array, min_step: float = 0.0) -> Array:
    """Eq. 1: unit steps; zero where the step is zero or shorter than ``min_step``."""
    out = np.zeros((trajectory.shape[0] - 1, trajectory.shape[1]))
    for t in range(trajectory.shape[0] - 1):
        # half the step, so that it is finite for any finite positions; math.hypot neither
        # over- nor underflows
        half = trajectory[t + 1] / 2 - trajectory[t] / 2
        norm = math.hypot(*half.tolist())
        if norm > 0 and 2 * norm >= min_step:
            out[t] = half / norm
    return out


def responses(gradients: Array, descriptions: list[Array]) -> tuple[Array, Array]:
    """Eq. 5: ``R`` (N, n) and the distances (inf where a description does not fit)."""
    n = gradients.shape[0]
    r = np.zeros((len(descriptions), n))
    dist = np.full((len(descriptions), n), np.inf)
    for i, p in enumerate(descriptions):
        length = p.shape[0]
        for t in range(n - length + 1):
            d = float(np.sqrt(np.sum((gradients[t : t + length] - p) ** 2)))
            dist[i, t] = d
            r[i, t] = length / max(d, EPS)
    return r, dist


def best(r: Array) -> tuple[npt.NDArray[np.int64], Array]:
    """Q and L: the maximum, then the lowest index within a relative TIE of it."""
    q = np.full(r.shape[1], -1, dtype=np.int64)
    l_ = np.zeros(r.shape[1])
    for t in range(r.shape[1]):
        top = float(r[:, t].max()) if r.shape[0] else 0.0
        if top > 0:
            l_[t] = top
            q[t] = int(np.flatnonzero(r[:, t] >= top * (1 - TIE))[0])
    return q, l_


@dataclass(frozen=True)
class OracleSegment:
    start: int
    end: int
    index: int
    weight: float
    valid: bool


def segments(q: npt.NDArray[np.int64], l_: Array, threshold: float) -> list[OracleSegment]:
    """Eq. 6: runs of equal Q (not -1), weights, validation against a * max weight."""
    runs = []
    t = 0
    while t < len(q):
        start = t
        while t < len(q) and q[t] == q[start]:
            t += 1
        if q[start] >= 0:
            weight = (t - start) * float(np.sum(l_[start:t]))
            runs.append((start, t - 1, int(q[start]), weight))
    top = max((w for *_, w in runs), default=0.0)
    return [OracleSegment(s, e, i, w, w > threshold * top) for s, e, i, w in runs]
