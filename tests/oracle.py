"""Slow, obviously correct numpy versions of Eq. 1, 5 and 6, straight from the paper as
DESIGN.md section 3 reads it. The package's Rust kernels are tested against these."""

from __future__ import annotations

import itertools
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


def decode(
    gains: list[list[float]] | np.ndarray, lengths: list[int] | np.ndarray
) -> list[tuple[int, int]]:
    """Segmental decoding (issue #7), the obvious way: ``gains[i][s]`` for a window of
    description ``i`` at gradient ``s`` (-inf where it does not fit); returns ``(start, i)``
    of the best-total non-overlapping windows, ties to skipping then the lowest index."""
    g = np.asarray(gains, dtype=float)
    n = g.shape[1]
    value = [0.0] + [-np.inf] * n
    back = [0] * (n + 1)
    for s in range(n):
        if value[s] > value[s + 1]:
            value[s + 1], back[s + 1] = value[s], 0
        for i, length in enumerate(lengths):
            k = s + int(length)
            if k <= n and np.isfinite(g[i, s]) and value[s] + g[i, s] > value[k]:
                value[k], back[k] = value[s] + g[i, s], i + 1
    out, k = [], n
    while k > 0:
        if back[k] == 0:
            k -= 1
        else:
            i = back[k] - 1
            k -= int(lengths[i])
            out.append((k, i))
    return out[::-1]


def window_gains(
    trajectory: Array,
    descriptions: list[Array],
    kappa: float,
    penalty: float,
    factors: Array | None = None,
) -> Array:
    """The calibrated mode's gain of every window (issue #7), loop by loop: description
    ``i`` at gradient ``s`` gains ``l (1 - dist^2 / (kappa mu)) - penalty max(c_s, c_{s+l})``
    with ``mu = l + sum ||P||^2`` and ``c`` the boundary factors (all 1 if None); -inf where
    it does not fit or does not gain."""
    gradients = encode(trajectory)
    r, _ = responses(gradients, descriptions)
    n = gradients.shape[0]
    c = np.ones(n + 1) if factors is None else np.asarray(factors, dtype=float)
    g = np.full(r.shape, -np.inf)
    for i, p in enumerate(descriptions):
        length = p.shape[0]
        mu = length + float(np.sum(p * p))
        for s in range(n - length + 1):
            if r[i, s] > 0:
                d2 = (length / r[i, s]) ** 2
                value = length * (1 - d2 / (kappa * mu)) - penalty * max(c[s], c[s + length])
                g[i, s] = value if value > 0 else -np.inf
    return g


def decode_case(rng: np.random.Generator) -> tuple[Array, list[Array]]:
    """A random 61-frame stream (drifting to the right half of the time) and four random
    descriptions of 2 to 11 gradients, for the decoding's oracle tests."""
    steps = rng.normal(size=(60, 2)) + np.array([1.0, 0.0]) * float(rng.integers(0, 2))
    trajectory = np.vstack([np.zeros((1, 2)), np.cumsum(steps, axis=0)])
    descriptions = [
        encode(np.cumsum(rng.normal(size=(int(n) + 1, 2)), axis=0)) for n in rng.integers(2, 12, 4)
    ]
    return trajectory, descriptions


RUN_ON_BACK = 0.3  # primimit.turns.RUN_ON_BACK


def run_on(
    path: Array, frame: int, limit: int, sense: float, floor: float, axis: Array | None = None
) -> int:
    """``primimit.turns.run_on`` for one walk, frame by frame: from ``frame`` towards
    ``limit``, on while the steps exceed ``floor`` and the path keeps turning ``sense``'s
    way (about the unit ``axis`` in 3-D), until it has turned back by ``RUN_ON_BACK``."""
    way = 1 if limit > frame else -1
    f, turned, furthest = frame, 0.0, 0.0
    while f != limit and 1 <= f < path.shape[0] - 1:
        step = (path[f + way] - path[f]) * way
        previous = (path[f] - path[f - way]) * way
        if math.sqrt(float(step @ step)) <= floor:
            break
        if axis is None:
            cross = previous[0] * step[1] - previous[1] * step[0]
            bend = sense * math.atan2(cross, float(previous @ step))
        else:
            bend = math.atan2(float(np.cross(previous, step) @ axis), float(previous @ step))
        turned += way * bend
        furthest = max(furthest, turned)
        if turned <= furthest - RUN_ON_BACK:
            break
        f += way
    return f


HAIRPIN = math.radians(135.0)  # primimit.revolutions.HAIRPIN


def path_turn(points: Array, sense: float, axis: Array | None = None) -> float:
    """``primimit.revolutions._path_turns`` for one stretch: the three bends between chords
    of its four quarters of path length (``np.interp`` along the travelled distance), times
    4/3, ``sense``'s way (3-D: the turn vector's length, signed by ``axis``); 0 for a
    stretch of under 5 points, of no length, or with a bend over ``HAIRPIN``."""
    steps = np.diff(points, axis=0)
    travelled = np.concatenate([[0.0], np.cumsum([math.sqrt(float(s @ s)) for s in steps])])
    if points.shape[0] < 5 or travelled[-1] <= 0.0:
        return 0.0
    at = travelled[-1] * np.arange(5) / 4.0
    quarters = np.column_stack(
        [np.interp(at, travelled, points[:, d]) for d in range(points.shape[1])]
    )
    chords = np.diff(quarters, axis=0)
    total, vector = 0.0, np.zeros(3)
    for c0, c1 in itertools.pairwise(chords):
        if axis is None:
            bend = math.atan2(c0[0] * c1[1] - c0[1] * c1[0], float(c0 @ c1))
            sharp = abs(bend)
            total += bend
        else:
            cross = np.cross(c0, c1)
            size = math.sqrt(float(cross @ cross))
            sharp = math.atan2(size, float(c0 @ c1))
            if size > 0:
                vector += sharp * cross / size
        if sharp > HAIRPIN:
            return 0.0
    if axis is None:
        return sense * total * 4.0 / 3.0
    length = math.sqrt(float(vector @ vector)) * 4.0 / 3.0
    return length if float(vector @ axis) > 0 else -length
