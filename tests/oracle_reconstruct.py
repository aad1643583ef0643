"""Slow, obviously correct loops for reconstruction (DESIGN.md 3.8 and 3.9, Eq. 7).

Every quantity is computed frame by frame and segment by segment, straight from the
definitions, so that the vectorised `primimit.reconstruction` can be held to it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Laid:
    """One segment as the oracle sees it: description ``gradients`` laid from ``anchor``,
    with the input's bounding box taken over ``box_first ..= box_last``."""

    anchor: int
    box_first: int
    box_last: int
    gradients: Array


def bridge(trajectory: Array) -> Array:
    """Each NaN row replaced by the linear interpolation of its nearest finite rows."""
    out: Array = trajectory.copy()
    n = trajectory.shape[0]
    good = [t for t in range(n) if not np.isnan(trajectory[t]).any()]
    for t in range(n):
        if t in good:
            continue
        before = [g for g in good if g < t]
        after = [g for g in good if g > t]
        if not before:
            out[t] = trajectory[after[0]]
        elif not after:
            out[t] = trajectory[before[-1]]
        else:
            a, b = before[-1], after[0]
            w = (t - a) / (b - a)
            out[t] = (1 - w) * trajectory[a] + w * trajectory[b]
    return out


def unravel(gradients: Array) -> Array:
    """Running sum from the origin: ``l + 1`` positions."""
    path = [np.zeros(gradients.shape[1])]
    for g in gradients:
        path.append(path[-1] + g)
    out: Array = np.array(path)
    return out


def basic(trajectory: Array, segments: Sequence[Laid], step: float, *, fill: str) -> Array:
    """DESIGN.md 3.8: sum the laid gradients per instant, normalize, integrate."""
    n, d = trajectory.shape
    x = bridge(trajectory)
    out = np.zeros((n, d))
    out[0] = x[0]
    for t in range(n - 1):
        total = np.zeros(d)
        for s in segments:
            k = t - s.anchor
            if 0 <= k < s.gradients.shape[0]:
                total = total + s.gradients[k]
        norm = float(np.sqrt(np.sum(total**2)))
        unit = total / norm if norm > 1e-12 else np.zeros(d)
        out[t + 1] = out[t] + step * unit
    return _apply_fill(out, segments, fill)


def scaled(trajectory: Array, segments: Sequence[Laid], *, fill: str) -> Array:
    """DESIGN.md 3.9 (Eq. 7): average of offset + per-axis scale * unravelled path."""
    n, d = trajectory.shape
    x = bridge(trajectory)
    out = np.zeros((n, d))
    previous = x[0]
    for t in range(n):
        contributions = []
        for s in segments:
            k = t - s.anchor
            if 0 <= k <= s.gradients.shape[0]:
                path = unravel(s.gradients)
                contributions.append(x[s.anchor] + scale(trajectory, s) * path[k])
        if contributions:
            out[t] = np.mean(contributions, axis=0)
        else:
            out[t] = previous
        previous = out[t]
    return _apply_fill(out, segments, fill)


def scale(trajectory: Array, s: Laid) -> Array:
    """Per-axis bounding-box ratio, finite frames only (bridged if the box has none)."""
    path = unravel(s.gradients)
    rows = [
        trajectory[t]
        for t in range(s.box_first, s.box_last + 1)
        if not np.isnan(trajectory[t]).any()
    ]
    box = np.array(rows) if rows else bridge(trajectory)[s.box_first : s.box_last + 1]
    out = np.ones(trajectory.shape[1])
    for a in range(trajectory.shape[1]):
        extent = path[:, a].max() - path[:, a].min()
        if extent > 1e-9:
            out[a] = (box[:, a].max() - box[:, a].min()) / extent
    return out


def covered(n: int, segments: Sequence[Laid]) -> npt.NDArray[np.bool_]:
    """Frames some laid path spans."""
    mask = np.zeros(n, dtype=bool)
    for s in segments:
        for t in range(s.anchor, s.anchor + s.gradients.shape[0] + 1):
            mask[t] = True
    return mask


def _apply_fill(out: Array, segments: Sequence[Laid], fill: str) -> Array:
    if fill == "nan":
        out[~covered(out.shape[0], segments)] = np.nan
    return out


def blended(trajectory: Array, segments: Sequence[Laid], blend: int, *, fill: str) -> Array:
    """Eq. 7 with junction blending: each laid path's point k of l + 1 weighs
    min(1, min(k + 1, l - k + 1) / (blend + 1)); the bridged input takes the weight the
    paths leave, max(0, 1 - sum of weights), at every frame."""
    n, d = trajectory.shape
    x = bridge(trajectory)
    out = np.zeros((n, d))
    for t in range(n):
        total = np.zeros(d)
        weight = 0.0
        for s in segments:
            k = t - s.anchor
            length = s.gradients.shape[0]
            if 0 <= k <= length:
                w = min(1.0, min(k + 1, length - k + 1) / (blend + 1))
                path = unravel(s.gradients)
                total = total + w * (x[s.anchor] + scale(trajectory, s) * path[k])
                weight += w
        rest = max(0.0, 1.0 - weight)
        out[t] = (total + rest * x[t]) / (weight + rest)
    return _apply_fill(out, segments, fill)
