"""Evaluation metrics of Sec. 6 of the paper (numpy only; functions return values and never
print). DESIGN.md section 7 defines them."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from ._typing import ArrayLike
from ._validate import as_trajectory, check_fraction
from .errors import ShapeError

__all__ = [
    "PRIMITIVE_KINDS",
    "Validity",
    "rms",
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
    Precision is over detections, recall over truth segments; a stream with nothing to find
    and nothing found has precision = recall = F1 = 1.
    """

    true_positives: int
    false_positives: int
    false_negatives: int
    n_truth: int

    @property
    def precision(self) -> float:
        """TP / (TP + FP)."""
        found = self.true_positives + self.false_positives
        return self.true_positives / found if found else 1.0

    @property
    def recall(self) -> float:
        """Matched truth segments / all truth segments."""
        return (self.n_truth - self.false_negatives) / self.n_truth if self.n_truth else 1.0

    @property
    def f1(self) -> float:
        """Harmonic mean of precision and recall."""
        p, r = self.precision, self.recall
        return 2 * p * r / (p + r) if p + r else 0.0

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
            if _overlap(d.first_frame, d.last_frame, t.start_frame, t.end_frame) >= fraction * shorter:
                matched[k] = hit = True
        tp, fp = (tp + 1, fp) if hit else (tp, fp + 1)
    return Validity(tp, fp, matched.count(False), len(targets))


def rms(reference: ArrayLike, estimate: ArrayLike) -> float:
    r"""Whole-motion RMS error, ``sqrt(mean_t ||x(t) - x_hat(t)||^2)``, in the data's units.

    Frames where either trajectory is NaN are left out.

    Examples
    --------
    >>> rms([[0.0, 0.0], [1.0, 1.0]], [[0.0, 1.0], [1.0, 2.0]])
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


def segment_rms(
    reference: ArrayLike, estimate: ArrayLike, segments: Iterable[_Detected]
) -> float:
    """Mean over segments of the RMS error over each segment's frames (DESIGN.md 3.11)."""
    a = as_trajectory(reference, "reference", min_frames=1, allow_nan=True)
    b = as_trajectory(estimate, "estimate", min_frames=1, allow_nan=True)
    values = [
        rms(a[s.first_frame : s.last_frame + 1], b[s.first_frame : s.last_frame + 1])
        for s in segments
    ]
    values = [v for v in values if np.isfinite(v)]
    return float(np.mean(values)) if values else float("nan")
