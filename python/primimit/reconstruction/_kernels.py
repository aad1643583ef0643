"""The array kernels behind :func:`primimit.reconstruction.reconstruct_segments`.

:mod:`primimit.reconstruction` checks the options and assembles the public results; this
module does the arithmetic, on flat index arrays rather than per-frame loops: the plan of
every (segment, description row) pair (:class:`_Plan`, built by :func:`_plan`, with
time-warped descriptions resampled by :func:`_time_warped`), dropped frames bridged
(:func:`bridge_nan_rows`), the basic overlay (:func:`_basic`), the positioned and scaled Eq. 7
(:func:`_scaled`, with the input's per-segment boxes from :func:`_bounding_boxes`), and
coverage and holding (:func:`_covered`, :func:`_hold`). Separate so that the public module
reads as the API and its documentation, and these as NumPy.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from .._common.arrays import FloatArray, IntArray
from ..classification import Classification, Segment
from ..errors import ParameterError, ShapeError
from ..primitives import Primitive, PrimitiveSet

_TINY = 1e-12
"""A summed gradient shorter than this is "no motion" (cancelling overlaps, zero gradients)."""

_FLAT = 1e-9
"""A description path extent (data-free unit steps) at or below this counts as zero."""

BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True, slots=True)
class _Plan:
    """Flat index arrays over every (segment, description row) pair; built once."""

    segments: tuple[Segment, ...]
    source: IntArray  # (n_seg,) the description laid for each segment (see _time_warped)
    start: IntArray  # (n_seg,) anchor: the frame the description is laid from
    box_first: IntArray  # (n_seg,) first frame of the input's bounding box
    box_last: IntArray  # (n_seg,) its last frame
    lengths: IntArray  # (n_seg,) l of each segment's description
    grad_seg: IntArray  # (sum l,) segment of each laid gradient
    grad_k: IntArray  # (sum l,) row of the description
    point_seg: IntArray  # (sum l + 1,) segment of each laid path point
    point_k: IntArray  # (sum l + 1,) row of the unravelled path


def _flat_rows(lengths: IntArray) -> tuple[IntArray, IntArray]:
    """For rows ``0..lengths[j]-1`` of each j: (owner j, row within j), concatenated."""
    total = int(lengths.sum())
    owner = np.repeat(np.arange(lengths.shape[0], dtype=np.int64), lengths)
    first = np.repeat(np.cumsum(lengths) - lengths, lengths)
    return owner, np.arange(total, dtype=np.int64) - first


def _segments_of(classification: Classification | Iterable[Segment]) -> tuple[Segment, ...]:
    if isinstance(classification, Classification):
        return classification.valid
    if isinstance(classification, str | bytes) or not isinstance(classification, Iterable):
        raise ParameterError(
            "classification: expected a Classification or an iterable of Segment, "
            f"got {type(classification).__name__}"
        )
    items = tuple(classification)
    for item in items:
        if not isinstance(item, Segment):
            raise ParameterError(
                f"classification: expected Segment items, got {type(item).__name__}"
            )
    return items


def _plan(
    classification: Classification | Iterable[Segment],
    primitives: PrimitiveSet,
    n_frames: int,
    anchor: str,
) -> _Plan:
    segments = _segments_of(classification)
    if isinstance(classification, Classification):
        if classification.n_frames != n_frames:
            raise ShapeError(
                f"trajectory: expected {classification.n_frames} frames like the "
                f"classification, got {n_frames}"
            )
        if classification.primitives is not primitives and classification.primitives != primitives:
            raise ParameterError(
                "primitives: expected the set the classification was made with, got another"
            )
    for number, s in enumerate(segments):
        where = f"classification: segment {number} ({s.name!r})"
        if not 0 <= s.index < len(primitives):
            raise ParameterError(
                f"{where}: expected an index in 0..{len(primitives) - 1}, got {s.index}"
            )
        if not 0 <= s.start <= s.end or s.last_frame > n_frames - 1:
            raise ParameterError(
                f"{where}: expected 0 <= start <= end and end + length <= {n_frames - 1}, "
                f"got start {s.start}, end {s.end}, length {s.length}"
            )
    lengths = np.array([s.length for s in segments], dtype=np.int64)
    if anchor == "start":
        # DESIGN.md 3.8/3.9: laid at the start; the box spans every frame the segment explains.
        start = np.array([s.start for s in segments], dtype=np.int64)
        box_first, box_last = start, np.array([s.last_frame for s in segments], dtype=np.int64)
    else:
        if not isinstance(classification, Classification):
            raise ParameterError(
                'anchor: "best" needs a Classification (its L(t)), got bare segments'
            )
        signal = classification.best_response
        # The first window of largest L within the segment; the box spans the laid frames.
        start = np.array(
            [s.start + int(np.argmax(signal[s.start : s.end + 1])) for s in segments],
            dtype=np.int64,
        )
        box_first, box_last = start, start + lengths
    return _laid(segments, start, box_first, box_last)


def _laid(
    segments: tuple[Segment, ...], start: IntArray, box_first: IntArray, box_last: IntArray
) -> _Plan:
    """The plan laying ``segments[j]``'s description from ``start[j]``, boxed as given."""
    lengths = np.array([s.length for s in segments], dtype=np.int64)
    grad_seg, grad_k = _flat_rows(lengths)
    point_seg, point_k = _flat_rows(lengths + 1)
    source = np.array([s.index for s in segments], dtype=np.int64)
    return _Plan(
        segments,
        source,
        start,
        box_first,
        box_last,
        lengths,
        grad_seg,
        grad_k,
        point_seg,
        point_k,
    )


def _time_warped(primitives: PrimitiveSet, plan: _Plan) -> tuple[PrimitiveSet, _Plan]:
    """Segments matched at another duration than their description's are laid resampled.

    The paper's classifier always matches description ``i`` at its own length ``l_i``; a
    segment given with another ``length`` (built by hand, or read from another tool) lays
    its description resampled (evenly in time, as ``match`` does) to the segment's length;
    the set is extended by those copies and ``source`` points at them.
    """
    from ..classification.matching import resample_path
    from ..primitives.encoding import encode

    extra: list[FloatArray] = []
    source = plan.source.copy()
    for j, s in enumerate(plan.segments):
        description = primitives[s.index]
        if s.length != description.length:
            extra.append(encode(resample_path(description.path(), s.length + 1)))
            source[j] = len(primitives) + len(extra) - 1
    if not extra:
        return primitives, plan
    items = list(primitives) + [
        Primitive(f"__warped_{k}", "warped", "any", g) for k, g in enumerate(extra)
    ]
    return PrimitiveSet(tuple(items)), replace(plan, source=source)


def _median_step(trajectory: FloatArray) -> float:
    steps = np.linalg.norm(np.diff(trajectory, axis=0), axis=1)
    moving = steps[np.isfinite(steps) & (steps > 0)]
    return float(np.median(moving)) if moving.size else 1.0


def _bounding_boxes(
    trajectory: FloatArray, bridged: FloatArray, first: IntArray, last: IntArray
) -> tuple[FloatArray, FloatArray]:
    """Per segment, nan-aware per-axis min and max of the input over ``first ..= last``.

    Dropped frames are ignored; a segment whose frames are all dropped uses the bridged
    (interpolated) input instead.
    """
    # reduceat over the interleaved bounds [s0, l0+1, s1, l1+1, ...]: the even results are
    # the segments' reductions, whatever the overlaps (the odd ones are discarded). A pad row
    # keeps ``last + 1`` in range.
    bounds = np.column_stack([first, last + 1]).ravel()

    def reduce(values: FloatArray, ufunc: np.ufunc, pad: float) -> FloatArray:
        padded = np.vstack([values, np.full((1, values.shape[1]), pad)])
        return np.asarray(ufunc.reduceat(padded, bounds, axis=0)[::2], dtype=np.float64)

    dropped = np.isnan(trajectory).any(axis=1, keepdims=True)
    lo = reduce(np.where(dropped, np.inf, trajectory), np.minimum, np.inf)
    hi = reduce(np.where(dropped, -np.inf, trajectory), np.maximum, -np.inf)
    empty = ~np.isfinite(lo).all(axis=1)
    if empty.any():
        lo[empty] = reduce(bridged, np.minimum, np.inf)[empty]
        hi[empty] = reduce(bridged, np.maximum, -np.inf)[empty]
    return lo, hi


def _accumulate(frames: IntArray, values: FloatArray, n: int) -> FloatArray:
    """Sum ``values`` rows into ``n`` bins by ``frames`` (one bincount per axis)."""
    return np.stack(
        [np.bincount(frames, weights=values[:, a], minlength=n) for a in range(values.shape[1])],
        axis=1,
    )


def _hold(values: FloatArray, covered: BoolArray, first: FloatArray) -> FloatArray:
    """Uncovered rows take the last covered row before them, or ``first`` if none."""
    frames = np.arange(values.shape[0])
    source = np.maximum.accumulate(np.where(covered, frames, -1))
    return np.where((source >= 0)[:, None], values[np.maximum(source, 0)], first)


def _covered(plan: _Plan, n_frames: int) -> BoolArray:
    # +1 at each laid path's first frame, -1 after its last: coverage is the running sum.
    marks = np.zeros(n_frames + 1, dtype=np.int64)
    np.add.at(marks, plan.start, 1)
    np.add.at(marks, plan.start + plan.lengths + 1, -1)
    return np.asarray(np.cumsum(marks[:-1]) > 0)


def _stacked(primitives: PrimitiveSet) -> tuple[FloatArray, IntArray]:
    """All descriptions' gradients concatenated, and each one's first row."""
    gradients = primitives.gradients
    first = np.cumsum([0] + [g.shape[0] for g in gradients[:-1]]).astype(np.int64)
    return np.vstack(gradients), first


def _stacked_paths(
    primitives: PrimitiveSet,
) -> tuple[FloatArray, IntArray, FloatArray, FloatArray]:
    """Concatenate all unravelled paths; each one's first row and bounding box.

    The box is the per-description, per-axis minimum and maximum.
    """
    paths = [p.path() for p in primitives]
    first = np.cumsum([0] + [p.shape[0] for p in paths[:-1]]).astype(np.int64)
    lo = np.stack([p.min(axis=0) for p in paths])
    hi = np.stack([p.max(axis=0) for p in paths])
    return np.vstack(paths), first, lo, hi


def _basic(
    bridged: FloatArray, plan: _Plan, primitives: PrimitiveSet, step: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    n_frames, n_dims = bridged.shape
    gradients, grad_first = _stacked(primitives)
    index = plan.source
    rows = gradients[grad_first[index][plan.grad_seg] + plan.grad_k]
    summed = _accumulate(plan.start[plan.grad_seg] + plan.grad_k, rows, n_frames - 1)
    norm = np.linalg.norm(summed, axis=1, keepdims=True)
    unit = np.where(norm > _TINY, summed / np.where(norm > _TINY, norm, 1.0), 0.0)
    first = bridged[0]
    out = np.vstack([first[None, :], first + step * np.cumsum(unit, axis=0)])
    offsets = bridged[plan.start] if plan.start.size else np.zeros((0, n_dims))
    return out, offsets, np.full((plan.start.shape[0], n_dims), step)


def _scaled(
    trajectory: FloatArray,
    bridged: FloatArray,
    plan: _Plan,
    primitives: PrimitiveSet,
    blend: int = 0,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    n_frames, n_dims = trajectory.shape
    if not plan.segments:
        empty = bridged.copy() if blend else np.zeros((n_frames, n_dims))
        return empty, np.zeros((0, n_dims)), np.zeros((0, n_dims))
    paths, path_first, path_lo, path_hi = _stacked_paths(primitives)
    index = plan.source
    lo, hi = _bounding_boxes(trajectory, bridged, plan.box_first, plan.box_last)
    extent = (path_hi - path_lo)[index]
    flat = extent <= _FLAT
    scales = np.where(flat, 1.0, (hi - lo) / np.where(flat, 1.0, extent))
    offsets = bridged[plan.start]
    rows = paths[path_first[index][plan.point_seg] + plan.point_k]
    points = offsets[plan.point_seg] + scales[plan.point_seg] * rows
    frames = plan.start[plan.point_seg] + plan.point_k
    if blend:
        return _blended(bridged, plan, points, frames, blend), offsets, scales
    summed = _accumulate(frames, points, n_frames)
    count = np.bincount(frames, minlength=n_frames)[:, None]
    return summed / np.maximum(count, 1), offsets, scales


def _blended(
    bridged: FloatArray, plan: _Plan, points: FloatArray, frames: IntArray, blend: int
) -> FloatArray:
    """Eq. 7's laid paths averaged with weights that fade in and out over ``blend`` frames.

    Point ``k`` of a path of ``l + 1`` points weighs ``min(1, min(k + 1, l - k + 1) /
    (blend + 1))``, so a path enters and leaves the average gradually instead of in one
    step. Where the weights sum to less than 1 (coverage edges, short segments, frames no
    segment covers) the bridged input makes up the rest: ``max(0, 1 - sum w)``.
    """
    n_frames = bridged.shape[0]
    lengths = plan.lengths[plan.point_seg]
    ramp = np.minimum(plan.point_k + 1, lengths - plan.point_k + 1) / (blend + 1.0)
    weights = np.minimum(1.0, ramp)
    summed = _accumulate(frames, weights[:, None] * points, n_frames)
    total = np.bincount(frames, weights=weights, minlength=n_frames)
    fallback = np.maximum(0.0, 1.0 - total)
    out = (summed + fallback[:, None] * bridged) / (total + fallback)[:, None]
    return np.asarray(out, dtype=np.float64)
