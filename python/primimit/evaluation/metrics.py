"""Evaluation metrics of Sec. 6 of the paper (DESIGN.md section 7).

The metrics here are numpy only and return values; they never print. Three procedures
of the paper's Section 6 are functions of arrays and segment lists:

- :func:`rms`: whole-motion RMS error between two trajectories (DESIGN.md 3.11);
- :func:`segment_rms`: the mean over a stream's valid segments of the RMS error over
  each segment's frames;
- :func:`segment_validity`: true and false positives and false negatives of detected
  segments against ground truth, as a :class:`Validity`.

The fourth, the noise sweep, and the whole experiment run the pipeline (classification
is native code), so they live in :mod:`primimit.experiment`; :func:`noise_sweep` and
:func:`paper_experiment` are importable from here too, loaded on first use so that the
metrics never load the native module.

Examples
--------
>>> import numpy as np
>>> from primimit.evaluate import rms
>>> path = np.column_stack([np.arange(5.0), np.zeros(5)])
>>> rms(path, path + [3.0, 4.0])
5.0
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from .._common.arrays import ArrayLike
from .._common.json_fields import Field, read
from .._common.validate import as_trajectory, check_choice, check_fraction, check_nonnegative
from ..errors import ParameterError, ShapeError

__all__ = [
    "PRIMITIVE_KINDS",
    "Validity",
    "expected_distortion_rms",
    "rms",
    "segment_path_rms",
    "segment_rms",
    "segment_validity",
]

PRIMITIVE_KINDS = ("line", "circle", "arc")
"""Ground-truth kinds that count as segments to find; ``rest`` and ``transition`` do not."""


class _Detected(Protocol):
    @property
    def kind(self) -> str: ...
    @property
    def first_frame(self) -> int: ...
    @property
    def last_frame(self) -> int: ...


class _SegmentPath(Protocol):
    @property
    def frames(self) -> ArrayLike: ...
    @property
    def path(self) -> ArrayLike: ...


class _Truth(Protocol):
    @property
    def kind(self) -> str: ...
    @property
    def start_frame(self) -> int: ...
    @property
    def end_frame(self) -> int: ...


@dataclass(frozen=True, slots=True)
class Validity:
    """Segment validity against ground truth.

    ``true_positives`` counts detections that match a truth segment; ``false_positives``
    detections that match none; ``false_negatives`` truth segments no detection matched.
    Precision is over detections, recall over truth segments. A rate with nothing to count
    is not defined, NaN, not 1: precision with no detection, recall with no truth segment
    (a stream with nothing to find and nothing found scored a perfect 1 on both, which read
    as a classifier that found everything). F1 is 0 where either rate is 0, NaN where the
    other is not defined. Validities add, so the counts of several streams or motions pool.

    Examples
    --------
    >>> v = Validity(true_positives=3, false_positives=1, false_negatives=1, n_truth=4)
    >>> v.precision, v.recall, v.f1
    (0.75, 0.75, 0.75)
    >>> (v + Validity(1, 0, 0, 1)).true_positives
    4
    >>> Validity(0, 0, 0, 0).recall, Validity(0, 0, 1, 1).f1
    (nan, 0.0)
    """

    true_positives: int
    false_positives: int
    false_negatives: int
    n_truth: int

    @property
    def precision(self) -> float:
        """TP / (TP + FP); NaN with no detection."""
        found = self.true_positives + self.false_positives
        return self.true_positives / found if found else math.nan

    @property
    def recall(self) -> float:
        """Matched truth segments / all truth segments; NaN with no truth segment."""
        if not self.n_truth:
            return math.nan
        return (self.n_truth - self.false_negatives) / self.n_truth

    @property
    def f1(self) -> float:
        """Harmonic mean of precision and recall: 0 if either is 0, else NaN if either is."""
        p, r = self.precision, self.recall
        if p == 0.0 or r == 0.0:
            return 0.0
        return 2 * p * r / (p + r)  # NaN when either is

    @property
    def n_detected(self) -> int:
        """Detections judged: TP + FP."""
        return self.true_positives + self.false_positives

    def __add__(self, other: Validity) -> Validity:
        return Validity(
            self.true_positives + other.true_positives,
            self.false_positives + other.false_positives,
            self.false_negatives + other.false_negatives,
            self.n_truth + other.n_truth,
        )

    def to_dict(self) -> dict[str, Any]:
        """Counts and rates, for JSON."""
        return {
            "true_positives": self.true_positives,
            "false_positives": self.false_positives,
            "false_negatives": self.false_negatives,
            "n_truth": self.n_truth,
            "precision": self.precision,
            "recall": self.recall,
            "f1": self.f1,
        }

    @classmethod
    def from_dict(cls, doc: Mapping[str, Any], *, path: str = "validity") -> Validity:
        """Rebuild from :meth:`to_dict` output (the rates are recomputed, not read).

        Raises
        ------
        TrackingFormatError
            A count is missing, negative or not an integer, or a rate is there but not a
            number or null; the message names its key path, from ``path``, as the other
            results types' ``from_dict`` do.
        """
        return read(cls._read, doc, path)

    @classmethod
    def _read(cls, doc: Field) -> Validity:
        """The four counts; the rates, derived, must be numbers or null where present."""
        for derived in ("precision", "recall", "f1"):
            value = doc.get(derived)
            if value is not None:
                value.as_float()
        return cls(
            *(
                doc[key].as_int()
                for key in ("true_positives", "false_positives", "false_negatives", "n_truth")
            )
        )


def _overlap(a0: int, a1: int, b0: int, b1: int) -> int:
    return max(0, min(a1, b1) - max(a0, b0) + 1)


def segment_validity(
    detected: Iterable[_Detected],
    truth: Iterable[_Truth],
    *,
    min_overlap: float = 0.5,
    kinds: Sequence[str] = PRIMITIVE_KINDS,
) -> Validity:
    """Match detected valid segments to ground truth (DESIGN.md section 7).

    A detection is a true positive when its kind equals that of a ground-truth segment it
    overlaps by at least ``min_overlap`` of the shorter of the two (frames inclusive).
    Several detections may match one truth segment (each is a true positive); a truth
    segment matched by none is a false negative.

    Parameters
    ----------
    detected : iterable of Segment
        Valid segments of one stream (``kind``, ``first_frame``, ``last_frame``).
    truth : iterable of TruthSegment
        Ground truth of the same stream (``kind``, ``start_frame``, ``end_frame``); only
        those whose kind is in ``kinds`` are segments to find.
    min_overlap : float, default 0.5
        Fraction in (0, 1].
    kinds : sequence of str
        Truth kinds that count.

    Returns
    -------
    Validity
        The counts; precision, recall and F1 are properties.

    Raises
    ------
    ParameterError
        ``min_overlap`` outside (0, 1].

    Examples
    --------
    >>> from types import SimpleNamespace as S
    >>> truth = [S(kind="line", start_frame=0, end_frame=9),
    ...          S(kind="circle", start_frame=10, end_frame=39)]
    >>> found = [S(kind="line", first_frame=2, last_frame=12),
    ...          S(kind="arc", first_frame=15, last_frame=30)]
    >>> v = segment_validity(found, truth)
    >>> v.true_positives, v.false_positives, v.false_negatives
    (1, 1, 1)
    """
    fraction = check_fraction(min_overlap, "min_overlap")
    targets = [t for t in truth if t.kind in kinds]
    matched = [False] * len(targets)
    tp = fp = 0
    for d in detected:
        hit = False
        for k, t in enumerate(targets):
            if t.kind != d.kind:
                continue
            shorter = min(d.last_frame - d.first_frame, t.end_frame - t.start_frame) + 1
            overlap = _overlap(d.first_frame, d.last_frame, t.start_frame, t.end_frame)
            if overlap >= fraction * shorter:
                matched[k] = hit = True
        tp, fp = (tp + 1, fp) if hit else (tp, fp + 1)
    return Validity(tp, fp, matched.count(False), len(targets))


def rms(reference: ArrayLike, estimate: ArrayLike) -> float:
    r"""Whole-motion RMS error between two trajectories (DESIGN.md 3.11).

    .. math:: \mathrm{RMS} = \sqrt{\frac{1}{T} \sum_t \lVert x(t) - \hat{x}(t) \rVert^2}

    over the ``T`` frames where neither trajectory is NaN, in the data's units. The paper
    (Sec. 6) reads it as an estimate of the standard deviation between the trajectories.

    Parameters
    ----------
    reference : array_like of shape (n_frames, n_dims)
        The input trajectory (``n_dims`` 2 or 3; NaN rows are dropped frames).
    estimate : array_like of shape (n_frames, n_dims)
        What is compared with it (a reconstruction, a distortion).

    Returns
    -------
    float
        The RMS error; NaN when no frame is finite in both.

    Raises
    ------
    ShapeError
        The shapes differ or are not ``(n_frames, 2 or 3)``.
    ParameterError
        Non-numeric values or infinities.

    Examples
    --------
    >>> rms([[0.0, 0.0], [1.0, 1.0]], [[0.0, 1.0], [1.0, 2.0]])
    1.0
    >>> rms([[0.0, 0.0], [1.0, 0.0]], [[1.0, 0.0], [2.0, 0.0]])  # a one-frame shift
    1.0
    """
    a = as_trajectory(reference, "reference", min_frames=1, allow_nan=True)
    b = as_trajectory(estimate, "estimate", min_frames=1, allow_nan=True)
    if a.shape != b.shape:
        raise ShapeError(f"estimate: expected shape {a.shape} like reference, got {b.shape}")
    keep = ~(np.isnan(a).any(axis=1) | np.isnan(b).any(axis=1))
    if not keep.any():
        return float("nan")
    return float(np.sqrt(np.mean(np.sum((a[keep] - b[keep]) ** 2, axis=1))))


def segment_rms(reference: ArrayLike, estimate: ArrayLike, segments: Iterable[_Detected]) -> float:
    """Mean over segments of the RMS error over each segment's frames (DESIGN.md 3.11).

    This is the paper's "error per segment" (Sec. 6): each valid segment's reconstruction
    is compared with the input over the position frames it explains, ``first_frame ..=
    last_frame`` (clipped to the trajectory), and the RMS values are averaged. Segments
    with no finite frame are left out.

    Parameters
    ----------
    reference : array_like of shape (n_frames, n_dims)
        The input trajectory.
    estimate : array_like of shape (n_frames, n_dims)
        The reconstruction.
    segments : iterable of Segment
        The valid segments (``first_frame``, ``last_frame``).

    Returns
    -------
    float
        The mean RMS; NaN when there is no segment.

    Raises
    ------
    ShapeError
        The shapes differ or are not ``(n_frames, 2 or 3)``.

    Examples
    --------
    >>> from types import SimpleNamespace as S
    >>> import numpy as np
    >>> x = np.zeros((10, 2))
    >>> y = x.copy(); y[5:] += [0.0, 2.0]
    >>> segs = [S(first_frame=0, last_frame=4), S(first_frame=5, last_frame=9)]
    >>> segment_rms(x, y, segs)  # (0 + 2) / 2
    1.0
    """
    a = as_trajectory(reference, "reference", min_frames=1, allow_nan=True)
    b = as_trajectory(estimate, "estimate", min_frames=1, allow_nan=True)
    if a.shape != b.shape:
        raise ShapeError(f"estimate: expected shape {a.shape} like reference, got {b.shape}")
    values = [
        rms(a[s.first_frame : s.last_frame + 1], b[s.first_frame : s.last_frame + 1])
        for s in segments
        if s.first_frame < len(a)
    ]
    values = [v for v in values if np.isfinite(v)]
    return float(np.mean(values)) if values else float("nan")


def segment_path_rms(reference: ArrayLike, paths: Iterable[_SegmentPath]) -> float:
    """Mean over segments of each segment's own reconstruction's RMS against the input.

    The paper's "error per segment" when each valid segment is reconstructed on its own
    (its Fig. 10): segment ``k``'s path gives positions for frames ``frames``, compared
    with ``reference[frames]``. Frames outside the reference are left out.

    Parameters
    ----------
    reference : array_like of shape (n_frames, n_dims)
        The input trajectory.
    paths : iterable of objects with ``frames`` (n,) and ``path`` (n, n_dims)
        The segments' own reconstructions (``primimit.reconstruction.SegmentReconstruction``
        or ``primimit.experiment.SegmentPath``).

    Returns
    -------
    float
        The mean RMS; NaN when there is no segment.

    Raises
    ------
    ShapeError
        A path whose length or ``n_dims`` does not match its frames or the reference.

    Examples
    --------
    >>> from types import SimpleNamespace as S
    >>> import numpy as np
    >>> x = np.zeros((10, 2))
    >>> paths = [S(frames=np.arange(0, 4), path=np.zeros((4, 2))),
    ...          S(frames=np.arange(4, 8), path=np.full((4, 2), [3.0, 4.0]))]
    >>> segment_path_rms(x, paths)  # (0 + 5) / 2
    2.5
    """
    a = as_trajectory(reference, "reference", min_frames=1, allow_nan=True)
    values = []
    for k, item in enumerate(paths):
        frames = np.asarray(item.frames)
        path = as_trajectory(item.path, f"paths[{k}].path", min_frames=1, allow_nan=True)
        if (
            frames.shape != (len(path),)
            or path.shape[1] != a.shape[1]
            or frames.dtype.kind not in "iu"
        ):
            raise ShapeError(
                f"paths[{k}]: expected integer frames (n,) and path (n, {a.shape[1]}), got"
                f" frames {frames.shape} {frames.dtype} and path {path.shape}"
            )
        keep = (frames >= 0) & (frames < len(a))
        if keep.any():
            values.append(rms(a[frames[keep]], path[keep]))
    values = [v for v in values if np.isfinite(v)]
    return float(np.mean(values)) if values else float("nan")


def expected_distortion_rms(level: float, n_dims: int = 2, *, kind: str = "uniform") -> float:
    r"""RMS a distortion of level ``d`` adds, in expectation (Sec. 6; DESIGN.md 3.10).

    The paper's distortion adds ``d y`` with ``y ~ U[0, 1)`` to every coordinate, so
    :math:`E\,\lVert d y \rVert^2 = n_{dims} d^2 / 3`; the zero-mean ``"gaussian"`` variant
    has variance ``d^2 / 12`` per coordinate. The mean square counts, not the variance:
    the uniform offsets' mean ``d / 2`` is part of the error. A reconstruction whose RMS
    against the input is below this level's is closer to the input than the distortion.

    Parameters
    ----------
    level : float
        The distortion level ``d`` >= 0, in the data's units.
    n_dims : int, default 2
        Coordinates per frame.
    kind : {"uniform", "gaussian"}
        The distortion's kind (``primimit.synth.distort``).

    Returns
    -------
    float

    Raises
    ------
    ParameterError
        A negative level, ``n_dims`` < 1 or an unknown kind.

    Examples
    --------
    >>> round(expected_distortion_rms(15.0), 3)
    12.247
    """
    d = check_nonnegative(level, "level")
    check_choice(kind, "kind", ("uniform", "gaussian"))
    if isinstance(n_dims, bool) or not isinstance(n_dims, int) or n_dims < 1:
        raise ParameterError(f"n_dims: expected an integer >= 1, got {n_dims!r}")
    per_axis = 1.0 / 3.0 if kind == "uniform" else 1.0 / 12.0
    return d * math.sqrt(n_dims * per_axis)
