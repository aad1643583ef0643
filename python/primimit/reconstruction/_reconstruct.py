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
  are averaged. ``blend=`` (an extension, off by default) fades each laid path in and out
  over a few frames, with the input filling what the paths leave uncovered, so that the
  result has no steps where segments start and end (what ``primimit imitate`` uses).

:func:`reconstruct_segments` returns the same trajectory together with every segment's own
reconstruction (the paper's Fig. 10). ``docs/reconstruction.md`` gives the measured errors.

References
----------
O. C. Jenkins, M. J. Matarić, S. Weber. "Primitive-Based Movement Classification for
Humanoid Imitation." Proc. IEEE-RAS Humanoids 2000, Section 5.5 and Eq. 7.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from .._common import limits as _limits
from .._common.arrays import ArrayLike, FloatArray, IntArray, bridge_nan_rows
from .._common.validate import as_trajectory, check_choice, check_positive
from ..classification import Classification, Segment
from ..errors import ParameterError, ShapeError
from ..primitives import PrimitiveSet
from . import _aligned as aligned
from ._kernels import (
    BoolArray,
    _basic,
    _covered,
    _hold,
    _median_step,
    _Plan,
    _plan,
    _scaled,
    _time_warped,
)

__all__ = [
    "ANCHORS",
    "FILLS",
    "IMITATE_BLEND",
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
        ``offset + scale * unravel(P)``: the description (for a decoder segment, its path
        at the state each frame took) drawn from the input's position at its first frame.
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
        Every laid description's own reconstruction, ordered as the classification's
        segments: one per valid segment.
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
    blend : int
        The junction blending window in frames (0: Eq. 7's plain average).
    """

    trajectory: FloatArray
    segments: tuple[SegmentReconstruction, ...]
    covered: BoolArray
    mode: str
    fill: str
    step_length: float
    fps: float | None
    blend: int = 0

    @property
    def n_frames(self) -> int:
        """Frames in the reconstruction (the input's)."""
        return int(self.trajectory.shape[0])


IMITATE_BLEND = 10
"""``primimit imitate``'s junction blending window, frames (docs/reconstruction.md)."""


def _check_step_length(step_length: float | str, trajectory: FloatArray) -> float:
    if isinstance(step_length, str):
        check_choice(step_length, "step_length", ("median",))
        return _median_step(trajectory)
    # bounded, so that the running sum of steps cannot overflow (1e308 did)
    return check_positive(step_length, "step_length", maximum=_limits.STEP_LENGTH)


def _check_blend(blend: int, mode: str) -> int:
    if isinstance(blend, bool) or not isinstance(blend, int | np.integer) or blend < 0:
        raise ParameterError(f"blend: expected an integer >= 0 (frames), got {blend!r}")
    if blend and mode != "scaled":
        raise ParameterError(
            f'blend: junction blending needs mode="scaled" (basic mode has no position '
            f"jumps to blend), got blend={blend} with mode={mode!r}"
        )
    return int(blend)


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
    blend: int = 0,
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
        to reconstruct from directly. A ``mode="decoder"`` classification lays each
        segment's description along the decoder's alignment (the description's path at
        the state each frame took: a slow circle drawn three times round is laid as three
        turns at the frames they were drawn); bare segments are laid once from their
        start, the stored description resampled to their length
        (``docs/reconstruction.md``).
    primitives : PrimitiveSet
        The set the segments index into (the classification's own).
    mode : {"basic", "scaled"}, default "basic"
        The paper's basic overlay, or the positioned and scaled Eq. 7.
    fill : {"hold", "nan"}, default "hold"
        Frames no valid segment covers: ``"hold"`` keeps the previous frame's value (the
        first frames, before any segment, hold the input's first position, where the basic
        running sum starts); ``"nan"`` makes them NaN, e.g. to score covered frames only.
    step_length : float or "median", default 1.0
        Basic mode only: the length of each reconstructed step, in data units, at most
        `primimit._common.limits.STEP_LENGTH` (1e9). The paper's reading is unit steps (1.0);
        ``"median"`` takes the median length of the input's non-zero steps, which restores
        the typical speed (1.0 if the input never moves).
    anchor : {"start", "best"}, default "start"
        Where each description is laid. ``"start"`` is DESIGN.md's reading: at the
        segment's ``start``, with the scaled mode's bounding box over all the frames the
        segment explains (``first_frame ..= last_frame``). ``"best"`` (an extension; needs
        a Classification) lays it at the segment's window of largest ``L(t)`` (the first
        such) and takes the box over the laid frames only: the description's phase then
        matches the input's. A decoder classification is laid along its alignment,
        whatever the anchor.
    fps : float, optional
        The input's frame rate, carried into the result.
    blend : int, default 0
        Scaled mode only, an extension (``docs/reconstruction.md``, "Junctions"): 0 is
        Eq. 7 as above. ``blend = W > 0`` weighs point :math:`k` of segment :math:`j`'s
        laid path by :math:`w = \min(1, \min(k + 1, l_j - k + 1) / (W + 1))` in the
        average, and gives the input (dropped frames bridged) the weight
        :math:`\max(0, 1 - \sum w)` that the paths leave, so a path fades in and out
        over ``W`` frames instead of starting and ending with a step, and frames no
        segment covers follow the input instead of holding. ``primimit imitate`` uses 10.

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
        Infinite values or no finite frame, unknown options, a ``step_length`` outside
        (0, 1e9], a non-positive ``fps``, a ``blend`` that is not an integer >= 0 or is
        set in basic mode, another primitive set than the classification's, or a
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
    window = _check_blend(blend, mode)
    rate = None if fps is None else check_positive(fps, "fps")
    step = _check_step_length(step_length, checked) if mode == "basic" else float("nan")
    if isinstance(classification, Classification) and classification.decoding is not None:
        return _along_alignment(checked, classification, mode, fill, step, rate, window)
    plan = _plan(classification, primitives, checked.shape[0], anchor)
    bridged = bridge_nan_rows(checked)
    primitives, plan = _time_warped(primitives, plan)
    if mode == "basic":
        out, offsets, scales = _basic(bridged, plan, primitives, step)
    else:
        out, offsets, scales = _scaled(checked, bridged, plan, primitives, window)
    covered = _covered(plan, checked.shape[0])
    out = _hold(out, covered, bridged[0]) if mode == "scaled" and not window else out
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
        blend=window,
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
    blend: int = 0,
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
        Its classification (the ``valid`` segments are used) or the segments themselves;
        a decoder classification is laid along its alignment (see
        :func:`reconstruct_segments`).
    primitives : PrimitiveSet
        The set the segments index into.
    mode : {"basic", "scaled"}, default "basic"
        DESIGN.md 3.8 or 3.9 (Eq. 7).
    fill : {"hold", "nan"}, default "hold"
        What frames no valid segment covers get.
    step_length : float or "median", default 1.0
        Basic mode's step length in data units (the paper's: 1).
    anchor : {"start", "best"}, default "start"
        Lay each description at its segment's start (DESIGN.md) or best window (paper-mode
        segments; decoder segments are laid along their alignment).
    blend : int, default 0
        Scaled mode: fade laid paths in and out over this many frames, the input filling
        the rest (an extension; 0 is Eq. 7).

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
        blend=blend,
    ).trajectory


def _along_alignment(
    checked: FloatArray,
    classification: Classification,
    mode: str,
    fill: str,
    step: float,
    rate: float | None,
    window: int,
) -> Reconstruction:
    """A decoder classification: every valid segment laid along its alignment."""
    if classification.n_frames != checked.shape[0]:
        raise ShapeError(
            f"trajectory: expected {classification.n_frames} frames like the "
            f"classification, got shape {checked.shape}"
        )
    bridged = bridge_nan_rows(checked)
    laid = aligned.laid_segments(classification, bridged, step if mode == "basic" else None)
    if mode == "basic":
        out, covered = aligned.basic(laid, bridged)
    else:
        out, covered = aligned.overlay(laid, bridged, window, _hold)
    if fill == "nan":
        out[~covered] = np.nan
    return Reconstruction(
        trajectory=np.ascontiguousarray(out),
        segments=tuple(SegmentReconstruction(*piece) for piece in laid),
        covered=covered,
        mode=mode,
        fill=fill,
        step_length=step,
        fps=rate,
        blend=window,
    )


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
