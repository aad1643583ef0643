r"""Reconstruction of an end-point trajectory from its valid segments (Sec. 5.5, Eq. 7).

The paper's Action layer "overlays primitive descriptions to reconstruct the end-point
trajectory". :func:`reconstruct` does it in one of two modes, as DESIGN.md sections 3.8 and
3.9 read the paper:

- ``mode="basic"``: each valid segment lays its description's unit gradients into the time
  line from the segment's ``start``; the sum at each instant is normalized to unit length;
  the running sum from the input's first position gives the via-points. Frames no segment
  covers hold still. Scale and translation are lost, as the paper says; the step length is
  one data unit per frame (the paper's reading) unless ``step_length`` says otherwise.
- ``mode="scaled"`` (Eq. 7): each valid segment's description is unravelled, scaled per axis
  so that its bounding box has the size of the input's over the segment's frames, and
  placed at the input's position at the segment's first frame; overlapping contributions
  are averaged.

:func:`reconstruct_segments` returns the same trajectory together with every segment's own
reconstruction (the paper's Fig. 10). ``docs/reconstruction.md`` gives the measured errors.

References
----------
O. C. Jenkins, M. J. Matarić, S. Weber. "Primitive-Based Movement Classification for
Humanoid Imitation." Proc. IEEE-RAS Humanoids 2000, Section 5.5 and Eq. 7.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from ._typing import ArrayLike, FloatArray, IntArray
from ._validate import as_trajectory, check_choice, check_positive
from .classification import Classification, Segment
from .errors import ParameterError, ShapeError
from .primitives import Primitive, PrimitiveSet

__all__ = [
    "ANCHORS",
    "FILLS",
    "MODES",
    "Reconstruction",
    "SegmentReconstruction",
    "reconstruct",
    "reconstruct_segments",
]

MODES = ("basic", "scaled")
"""Reconstruction modes: the paper's basic overlay (DESIGN.md 3.8) and Eq. 7 (3.9)."""

FILLS = ("hold", "nan")
"""What frames no valid segment covers get: the previous frame's value, or NaN."""

ANCHORS = ("start", "best")
"""Where a segment's description is laid: at the segment's start (DESIGN.md 3.8, the
default), or at its best-matching window (largest ``L(t)`` within the segment)."""

_TINY = 1e-12
"""A summed gradient shorter than this is "no motion" (cancelling overlaps, zero gradients)."""

_FLAT = 1e-9
"""A description path extent (data-free unit steps) at or below this counts as zero."""

BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True, slots=True, eq=False)
class SegmentReconstruction:
    """One valid segment's own reconstruction (a curve of the paper's Fig. 10).

    Attributes
    ----------
    segment : Segment
        The valid segment.
    frames : ndarray of int64, shape (length + 1,)
        Position frames the laid description spans: ``a ..= a + length`` from its anchor
        frame ``a`` (``segment.start`` by default).
    path : ndarray of float64, shape (length + 1, n_dims)
        ``offset + scale * unravel(P)``: the description drawn from the input's position at
        the segment's first frame.
    offset : ndarray of float64, shape (n_dims,)
        The input's position at the anchor frame ``frames[0]`` (bridged if that frame was
        dropped).
    scale : ndarray of float64, shape (n_dims,)
        Per-axis scale: Eq. 7's ``B`` in scaled mode; the step length on every axis in
        basic mode.
    """

    segment: Segment
    frames: IntArray
    path: FloatArray
    offset: FloatArray
    scale: FloatArray


@dataclass(frozen=True, slots=True, eq=False)
class Reconstruction:
    """The result of :func:`reconstruct_segments`.

    Attributes
    ----------
    trajectory : ndarray of float64, shape (n_frames, n_dims)
        The reconstructed end-point trajectory, the input's length and units.
    segments : tuple of SegmentReconstruction
        Every valid segment's own reconstruction, ordered as the classification's.
    covered : ndarray of bool, shape (n_frames,)
        Frames some valid segment's laid description spans (``frames`` of a segment).
    mode : str
        ``"basic"`` or ``"scaled"``.
    fill : str
        What uncovered frames got: ``"hold"`` or ``"nan"``.
    step_length : float
        The basic mode's step length in data units per frame (NaN in scaled mode).
    fps : float or None
        The input's frame rate, carried through.
    """

    trajectory: FloatArray
    segments: tuple[SegmentReconstruction, ...]
    covered: BoolArray
    mode: str
    fill: str
    step_length: float
    fps: float | None

    @property
    def n_frames(self) -> int:
        """Frames in the reconstruction (the input's)."""
        return int(self.trajectory.shape[0])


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
    """Descriptions a time-warping classifier matched at another duration are laid resampled.

    The paper's classifier always matches description ``i`` at its own length ``l_i``; the
    calibrated mode matches copies resampled in time, and its segments carry that length.
    Such a segment lays its description resampled (evenly in time, as ``match`` does) to
    the segment's length; the set is extended by those copies and ``source`` points at them.
    """
    from .encoding import encode
    from .matching import resample_path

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


def _bridge(trajectory: FloatArray) -> FloatArray:
    """Fill NaN rows by linear interpolation between the nearest finite rows.

    Held at the ends, so that offsets at dropped frames are defined. A row with any NaN
    coordinate counts as dropped.
    """
    bad = np.isnan(trajectory).any(axis=1)
    if not bad.any():
        return trajectory
    good = np.flatnonzero(~bad)
    if not good.size:
        raise ParameterError("trajectory: expected at least one finite frame, got only NaN")
    frames = np.arange(trajectory.shape[0], dtype=np.float64)
    filled: FloatArray = trajectory.copy()
    for axis in range(trajectory.shape[1]):
        filled[bad, axis] = np.interp(frames[bad], frames[good], trajectory[good, axis])
    return filled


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


def _check_step_length(step_length: float | str, trajectory: FloatArray) -> float:
    if isinstance(step_length, str):
        check_choice(step_length, "step_length", ("median",))
        return _median_step(trajectory)
    return check_positive(step_length, "step_length")


def reconstruct_segments(
    trajectory: ArrayLike,
    classification: Classification | Iterable[Segment],
    primitives: PrimitiveSet,
    *,
    mode: str = "basic",
    fill: str = "hold",
    step_length: float | str = 1.0,
    anchor: str = "start",
    fps: float | None = None,
) -> Reconstruction:
    r"""Reconstruct an end-point stream from its valid segments, segment by segment.

    Let segment :math:`j` have description :math:`P_j` of :math:`l_j` unit gradients, laid
    from frame :math:`s_j`, and let :math:`p_j(k) = \sum_{m<k} P_j(m)` be its unravelled
    path (:math:`p_j(0) = 0`). The **basic** mode (DESIGN.md 3.8) sums the laid gradients,
    normalizes the sum per instant and integrates from the input's first position:

    .. math::

        g(t) = \sum_{j:\, s_j \le t < s_j + l_j} P_j(t - s_j), \qquad
        x(t + 1) = x(t) + h \, \frac{g(t)}{\lVert g(t) \rVert}

    (zero where :math:`g(t) = 0`), with step length :math:`h`. The **scaled** mode reads
    Eq. 7 of the paper as an average of positioned and scaled paths (DESIGN.md 3.9):

    .. math::

        T(i) = \frac{1}{|W_i|} \sum_{j \in W_i} \bigl( I(s_j) + B_j \circ p_j(i - s_j) \bigr),
        \qquad
        B_{j,a} = \frac{\max_{f_j \le t \le e_j} I_a(t) - \min_{f_j \le t \le e_j} I_a(t)}
                       {\max_k p_{j,a}(k) - \min_k p_{j,a}(k)}

    where :math:`W_i` are the segments whose laid path spans frame :math:`i`
    (:math:`s_j \le i \le s_j + l_j`), :math:`f_j..e_j` the frames segment :math:`j`
    explains (``first_frame ..= last_frame``), and :math:`B_{j,a} = 1` on an axis :math:`a`
    where the description does not move (its path extent is zero). An axis on which the
    input does not move gets :math:`B_{j,a} = 0`, which maps box onto box exactly.

    Parameters
    ----------
    trajectory : array_like of shape (n_frames, n_dims)
        The classified end-point stream (pixels or metres), ``n_dims`` 2 or 3. NaN rows
        (dropped frames) are allowed: offsets at a dropped frame are interpolated linearly
        from the nearest finite frames, and bounding boxes ignore dropped frames.
    classification : Classification or iterable of Segment
        The stream's classification (its ``valid`` segments are used), or the segments
        to reconstruct from directly.
    primitives : PrimitiveSet
        The set the segments index into (the classification's own).
    mode : {"basic", "scaled"}, default "basic"
        The paper's basic overlay, or the positioned and scaled Eq. 7.
    fill : {"hold", "nan"}, default "hold"
        Frames no valid segment covers: ``"hold"`` keeps the previous frame's value (the
        first frames, before any segment, hold the input's first position, where the basic
        running sum starts); ``"nan"`` makes them NaN, e.g. to score covered frames only.
    step_length : float or "median", default 1.0
        Basic mode only: the length of each reconstructed step, in data units. The paper's
        reading is unit steps (1.0); ``"median"`` takes the median length of the input's
        non-zero steps, which restores the typical speed (1.0 if the input never moves).
    anchor : {"start", "best"}, default "start"
        Where each description is laid. ``"start"`` is DESIGN.md's reading: at the
        segment's ``start``, with the scaled mode's bounding box over all the frames the
        segment explains (``first_frame ..= last_frame``). ``"best"`` (an extension; needs
        a Classification) lays it at the segment's window of largest ``L(t)`` (the first
        such) and takes the box over the laid frames only: the description's phase then
        matches the input's.
    fps : float, optional
        The input's frame rate, carried into the result.

    Returns
    -------
    Reconstruction
        ``.trajectory`` of shape ``(n_frames, n_dims)``, ``.segments`` (each segment's own
        reconstruction), ``.covered``, ``.fps``. With ``fill="hold"`` the trajectory has no
        NaN.

    Raises
    ------
    ShapeError
        A trajectory that is not ``(n_frames, n_dims)`` with ``n_dims`` the set's, or whose
        length differs from the classification's.
    ParameterError
        Infinite values or no finite frame, unknown options, a non-positive
        ``step_length`` or ``fps``, another primitive set than the classification's, or a
        segment that does not fit the stream or the set.

    Examples
    --------
    >>> import numpy as np
    >>> from primimit import PrimitiveSet, classify
    >>> ps = PrimitiveSet.from_arrays([np.tile([1.0, 0.0], (10, 1))], names=["right"],
    ...                               kinds=["line"])
    >>> path = np.column_stack([np.arange(0.0, 33.0, 3.0), np.full(11, 5.0)])
    >>> c = classify(path, ps)
    >>> r = reconstruct_segments(path, c, ps, mode="scaled", fps=30.0)
    >>> r.trajectory[[0, 5, 10]].tolist(), r.fps
    ([[0.0, 5.0], [15.0, 5.0], [30.0, 5.0]], 30.0)
    >>> s = r.segments[0]
    >>> s.segment.name, s.scale.tolist()
    ('right', [3.0, 1.0])
    """
    if not isinstance(primitives, PrimitiveSet):
        raise ParameterError(f"primitives: expected a PrimitiveSet, got {type(primitives)}")
    checked = as_trajectory(trajectory, allow_nan=True)
    if checked.shape[1] != primitives.n_dims:
        raise ShapeError(
            f"trajectory: expected n_dims {primitives.n_dims} to match the primitive set,"
            f" got shape {checked.shape}"
        )
    check_choice(mode, "mode", MODES)
    check_choice(fill, "fill", FILLS)
    check_choice(anchor, "anchor", ANCHORS)
    rate = None if fps is None else check_positive(fps, "fps")
    step = _check_step_length(step_length, checked) if mode == "basic" else float("nan")
    plan = _plan(classification, primitives, checked.shape[0], anchor)
    primitives, plan = _time_warped(primitives, plan)
    bridged = _bridge(checked)
    if mode == "basic":
        out, offsets, scales = _basic(bridged, plan, primitives, step)
    else:
        out, offsets, scales = _scaled(checked, bridged, plan, primitives)
    covered = _covered(plan, checked.shape[0])
    out = _hold(out, covered, bridged[0]) if mode == "scaled" else out
    if fill == "nan":
        out[~covered] = np.nan
    return Reconstruction(
        trajectory=np.ascontiguousarray(out),
        segments=_per_segment(plan, primitives, offsets, scales),
        covered=covered,
        mode=mode,
        fill=fill,
        step_length=step,
        fps=rate,
    )


def reconstruct(
    trajectory: ArrayLike,
    classification: Classification | Iterable[Segment],
    primitives: PrimitiveSet,
    *,
    mode: str = "basic",
    fill: str = "hold",
    step_length: float | str = 1.0,
    anchor: str = "start",
) -> FloatArray:
    r"""Reconstruct an end-point trajectory from a stream's valid segments.

    The trajectory of :func:`reconstruct_segments` (which documents the equations, Eq. 7
    among them, and the options):

    .. math::

        T(i) = \frac{1}{|W_i|} \sum_{j \in W_i} \bigl( I(s_j) + B_j \circ p_j(i - s_j) \bigr)

    in scaled mode; a normalized running sum of the overlaid gradients in basic mode.

    Parameters
    ----------
    trajectory : array_like of shape (n_frames, n_dims)
        The classified end-point stream; NaN rows (dropped frames) allowed.
    classification : Classification or iterable of Segment
        Its classification (the ``valid`` segments are used) or the segments themselves.
    primitives : PrimitiveSet
        The set the segments index into.
    mode : {"basic", "scaled"}, default "basic"
        DESIGN.md 3.8 or 3.9 (Eq. 7).
    fill : {"hold", "nan"}, default "hold"
        What frames no valid segment covers get.
    step_length : float or "median", default 1.0
        Basic mode's step length in data units (the paper's: 1).
    anchor : {"start", "best"}, default "start"
        Lay each description at its segment's start (DESIGN.md) or best window.

    Returns
    -------
    ndarray of float64, shape (n_frames, n_dims)
        The reconstruction; no NaN with ``fill="hold"``.

    Raises
    ------
    ShapeError, ParameterError
        As :func:`reconstruct_segments`.

    Examples
    --------
    >>> import numpy as np
    >>> from primimit import PrimitiveSet, classify
    >>> ps = PrimitiveSet.from_arrays([np.tile([0.0, -1.0], (4, 1))], names=["up"],
    ...                               kinds=["line"])
    >>> path = np.column_stack([np.full(5, 2.0), np.arange(0.0, -10.0, -2.0)])
    >>> reconstruct(path, classify(path, ps), ps)[:, 1].tolist()   # unit steps
    [0.0, -1.0, -2.0, -3.0, -4.0]
    >>> reconstruct(path, classify(path, ps), ps, mode="scaled")[:, 1].tolist()
    [0.0, -2.0, -4.0, -6.0, -8.0]
    """
    return reconstruct_segments(
        trajectory,
        classification,
        primitives,
        mode=mode,
        fill=fill,
        step_length=step_length,
        anchor=anchor,
    ).trajectory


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
    trajectory: FloatArray, bridged: FloatArray, plan: _Plan, primitives: PrimitiveSet
) -> tuple[FloatArray, FloatArray, FloatArray]:
    n_frames, n_dims = trajectory.shape
    if not plan.segments:
        return np.zeros((n_frames, n_dims)), np.zeros((0, n_dims)), np.zeros((0, n_dims))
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
    summed = _accumulate(frames, points, n_frames)
    count = np.bincount(frames, minlength=n_frames)[:, None]
    return summed / np.maximum(count, 1), offsets, scales


def _per_segment(
    plan: _Plan, primitives: PrimitiveSet, offsets: FloatArray, scales: FloatArray
) -> tuple[SegmentReconstruction, ...]:
    out = []
    for j, s in enumerate(plan.segments):
        first = int(plan.start[j])
        frames = np.arange(first, first + s.length + 1, dtype=np.int64)
        path = offsets[j] + scales[j] * primitives[int(plan.source[j])].path()
        out.append(SegmentReconstruction(s, frames, path, offsets[j].copy(), scales[j].copy()))
    return tuple(out)
