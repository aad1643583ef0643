"""A slow, obviously correct Viterbi over the decoder's state graph, for tests.

The graph (states, entries, exits, every transition as an edge) comes from the Rust model
(``DecoderModel.graph()``); this file re-implements only the dynamic programme, with full
back-pointers per frame and state instead of the pool-level traceback, so that the two
can be compared on small random cases.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from primimit._common.arrays import FloatArray


@dataclass(frozen=True)
class OracleSegment:
    description: int
    first: int
    last: int
    cost: float
    phases: tuple[int, ...]


def viterbi(
    graph: tuple[Any, ...],
    gradients: FloatArray,
    weights: FloatArray,
    kappa: float,
    rest: tuple[FloatArray, float] | None = None,
) -> tuple[list[OracleSegment], list[bool]]:
    """Segments (description, first, last gradient, cost, phases) and the idle mask.

    ``rest = (positions, radius)``: the idle run is anchored at the position of its last
    still sample (of its first before any); within ``radius`` of the anchor a sample costs
    it as a still one once the path drawn since the anchor is at least ``radius``, and at
    most 0 before.
    """
    grads, energy, chance, entry, exits, owner, phase, edges, extra = graph
    n_states = grads.shape[0]
    n = gradients.shape[0]
    inf = np.inf
    incoming: list[list[tuple[int, float]]] = [[] for _ in range(n_states)]
    across: list[list[tuple[int, float]]] = [[] for _ in range(n_states)]
    for a, b, p in edges:
        incoming[b].append((a, p))
    for a, b, p in extra:
        across[b].append((a, p))
    d = np.full(n_states, inf)
    # back-pointers: ("state", s) or ("pool",); the pool's: ("un",), ("idle",), ("exit", s)
    back: list[list[tuple[Any, ...]]] = []
    pool_back: list[tuple[Any, ...]] = []
    idle_back: list[tuple[Any, ...]] = []
    pool_prev, idle = 0.0, inf
    positions, radius = rest if rest is not None else (np.zeros_like(gradients), 0.0)
    anchor, last, path = positions[0], positions[0], 0.0
    pools = []
    for t in range(n):
        g = gradients[t]
        cost = g @ g + energy - 2.0 * grads @ g - weights[t] * chance
        new = np.full(n_states, inf)
        row: list[tuple[Any, ...]] = [("none",)] * n_states
        for s in range(n_states):
            # the order of the Rust pass: stay, in-chain steps by skip, entry, extra edges
            best: float = inf
            arg: tuple[Any, ...] = ("none",)
            for a, p in incoming[s]:
                v = d[a] + p
                if v < best:
                    best, arg = v, ("state", a)
            v = pool_prev + entry[s]
            if v < best:
                best, arg = v, ("pool",)
            for a, p in across[s]:
                v = d[a] + p
                if v < best:
                    best, arg = v, ("state", a)
            new[s] = best + cost[s]
            row[s] = arg
        ib: tuple[Any, ...]
        at = [float(v) for v in positions[t]]
        if pool_prev < idle:
            idle, ib = pool_prev, ("pool",)
            anchor, path = at, 0.0
        else:
            ib = ("idle",)
            path += math.sqrt(sum((a - b) * (a - b) for a, b in zip(at, last, strict=True)))
        last = at
        moved = sum(float(v) * float(v) for v in g) - kappa
        away = sum((a - b) * (a - b) for a, b in zip(at, anchor, strict=True))
        if away >= radius * radius:
            idle += moved
        else:
            idle += -kappa if path >= radius else min(moved, 0.0)
        if weights[t] == 0.0:  # a still sample: the hand stands here
            anchor, path = at, 0.0
        idle_back.append(ib)
        best = pool_prev
        arg = ("un",)
        if idle < best:
            best, arg = idle, ("idle",)
        for e in exits:
            if new[e] < best:
                best, arg = new[e], ("exit", e)
        back.append(row)
        pool_back.append(arg)
        pools.append(best)
        pool_prev, d = best, new
    segments: list[OracleSegment] = []
    idle_mask = [False] * n
    t = n - 1
    while t >= 0:
        arg = pool_back[t]
        if arg[0] == "un":
            t -= 1
            continue
        if arg[0] == "idle":
            while True:
                idle_mask[t] = True
                came = idle_back[t]
                t -= 1
                if came[0] == "pool":
                    break
            continue
        s, last, phases = arg[1], t, []
        while True:
            phases.append(int(phase[s]))
            came = back[t][s]
            if came[0] == "pool":
                break
            s = came[1]
            t -= 1
        first = t
        before = pools[first - 1] if first > 0 else 0.0
        segments.append(
            OracleSegment(
                int(owner[arg[1]]), first, last, pools[last] - before, tuple(reversed(phases))
            )
        )
        t = first - 1
    return segments[::-1], idle_mask


def alignment_cost(
    graph: tuple[Any, ...],
    gradients: FloatArray,
    weights: FloatArray,
    description: int,
    first: int,
    phases: list[int],
    config: tuple[float, float, float],
) -> float:
    """The cost of a segment laid along ``phases`` (frame costs, stays and skips, entry).

    Ties between alignments are structural (neighbouring states of a resampled polyline can
    share one gradient), so alignments are compared by this cost, not state by state.
    """
    grads, energy, chance, _entry, _exits, owner, phase, *_ = graph
    _kappa, segment_cost, warp = config
    lap = 1 + max(int(p) for o, p in zip(owner, phase, strict=True) if o == description)
    state_of: dict[int, int] = {}
    for s, (o, p) in enumerate(zip(owner, phase, strict=True)):
        if o == description:
            state_of.setdefault(int(p), s)
    total = segment_cost
    for k, p in enumerate(phases):
        g = gradients[first + k]
        s = state_of[p]
        total += g @ g + energy[s] - 2.0 * grads[s] @ g - weights[first + k] * chance[s]
        if k:
            advanced = (p - phases[k - 1]) % lap
            total += warp if advanced == 0 else (advanced - 1) * warp
    return float(total)
