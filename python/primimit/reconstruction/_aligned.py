"""Reconstruction of a decoder classification: each description laid along its alignment.

The decoder reports, per segment, its description's path at the state each frame took
(``Classification.decoding.positions``), so a slow circle is laid as the circle it matched,
round after round, at the frames it was drawn, instead of at the description's own pace.
Scaled mode is Eq. 7 on that laid path (offset at the segment's first frame, per-axis
scale from bounding box to bounding box); basic mode runs the laid path's unit steps from
the input's first position.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .._common.arrays import FloatArray, IntArray
from ..classification import Classification, Segment

_FLAT = 1e-12
"""An axis of a laid path with less extent than this keeps scale 1 (DESIGN.md 3.9)."""

Laid = tuple[Segment, IntArray, FloatArray, FloatArray, FloatArray]
"""One valid segment: the segment, its frames, its reconstructed path, offset and scale."""


def blend_weights(n_points: int, blend: int) -> FloatArray:
    """Blend weights that fade a path in and out over ``blend`` frames (1 without)."""
    if not blend:
        return np.ones(n_points)
    k = np.arange(n_points)
    ramp = np.minimum(k + 1, n_points - k) / (blend + 1.0)
    return np.asarray(np.minimum(1.0, ramp), dtype=np.float64)


def eq7_scale(path: FloatArray, seen_extent: FloatArray) -> FloatArray:
    """Eq. 7's per-axis scale of a laid ``path``: the input's extent over the path's.

    An axis along which the path is flat keeps scale 1 (DESIGN.md 3.9).
    """
    extent = np.ptp(path, axis=0)
    flat = extent <= _FLAT
    return np.asarray(np.where(flat, 1.0, seen_extent / np.where(flat, 1.0, extent)))


def laid_segments(
    classification: Classification, bridged: FloatArray, step_length: float | None
) -> list[Laid]:
    """Each valid segment's laid path, scaled (Eq. 7) or, with ``step_length``, unscaled."""
    decoding = classification.decoding
    assert decoding is not None  # checked by the caller
    out = []
    for k, segment in enumerate(classification.segments):
        if not segment.valid:
            continue
        frames = np.arange(segment.first_frame, segment.last_frame + 1, dtype=np.int64)
        path = decoding.positions[k] - decoding.positions[k][0]
        offset = bridged[segment.first_frame].copy()
        if step_length is None:
            scale = eq7_scale(path, np.ptp(bridged[frames], axis=0))
        else:
            scale = np.full(bridged.shape[1], step_length)
        out.append((segment, frames, offset + scale * path, offset, scale))
    return out


def overlay(
    laid: list[Laid],
    bridged: FloatArray,
    blend: int,
    hold: Callable[[FloatArray, np.ndarray, FloatArray], FloatArray],
) -> tuple[FloatArray, np.ndarray]:
    """The laid paths averaged frame by frame.

    Uncovered frames are held, or with ``blend`` the input makes up what the fading paths
    leave.
    """
    n_frames, n_dims = bridged.shape
    summed = np.zeros((n_frames, n_dims))
    total = np.zeros(n_frames)
    for _segment, frames, path, _offset, _scale in laid:
        w = blend_weights(frames.size, blend)
        np.add.at(summed, frames, w[:, None] * path)
        np.add.at(total, frames, w)
    covered = total > 0
    if blend:
        fallback = np.maximum(0.0, 1.0 - total)
        out = (summed + fallback[:, None] * bridged) / (total + fallback)[:, None]
        return np.asarray(out, dtype=np.float64), covered
    out = summed / np.maximum(total, 1e-300)[:, None]
    return hold(out, covered, bridged[0]), covered


def basic(laid: list[Laid], bridged: FloatArray) -> tuple[FloatArray, np.ndarray]:
    """Basic mode: the laid paths' steps overlaid, normalised to the step length, summed."""
    n_frames, n_dims = bridged.shape
    steps = np.zeros((n_frames - 1, n_dims))
    covered = np.zeros(n_frames, dtype=bool)
    length = 1.0
    for _segment, frames, path, _offset, scale in laid:
        steps[frames[:-1]] += np.diff(path, axis=0)
        covered[frames] = True
        length = float(scale[0])
    norm = np.linalg.norm(steps, axis=1, keepdims=True)
    unit = np.divide(steps, norm, out=np.zeros_like(steps), where=norm > 0)
    out = bridged[0] + np.vstack([np.zeros((1, n_dims)), np.cumsum(length * unit, axis=0)])
    return np.asarray(out, dtype=np.float64), covered
