"""Result types of the noise sweep (:func:`primimit.experiment.noise_sweep`), with their JSON form.

:class:`NoiseSweep` holds one :class:`SweepLevel` per distortion level, each with every
metric once per seed. Separate from the per-motion types (``_motion_results``) because a
sweep keeps per-seed numbers, not per-stream results; ``_results`` re-exports these.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._common.arrays import FloatArray
from .._common.json_fields import Field, Malformed, read
from .._common.reprs import summary
from ..classification import Segment
from ..errors import ParameterError
from ..primitives import SegmentRow
from ._results_json import _row_dict, segment, segment_row

__all__ = ["SWEEP_METRICS", "NoiseSweep", "SweepLevel"]


SWEEP_METRICS = (
    "precision",
    "recall",
    "f1",
    "true_positives",
    "false_positives",
    "false_negatives",
    "n_valid",
)
"""Metrics every :class:`SweepLevel` has per seed; reconstruction ones are added as
``"reconstruction_rms:<mode>"`` and ``"segment_rms:<mode>"`` when available."""


@dataclass(frozen=True, slots=True, eq=False)
class SweepLevel:
    """One distortion level of the noise sweep: every metric once per seed.

    Attributes
    ----------
    level : float
        The distortion level ``d`` (pixels).
    seeds : tuple of int
        Distortion seeds.
    metrics : dict of str to tuple of float
        Per metric (:data:`SWEEP_METRICS`, plus ``"reconstruction_rms:<mode>"`` and
        ``"segment_rms:<mode>"`` when reconstruction ran), one value per seed; validity
        counts are pooled over the arms.
    valid : dict of str to tuple of Segment
        The first seed's valid segments per arm (the paper's Fig. 11 panels).
    """

    level: float
    seeds: tuple[int, ...]
    metrics: dict[str, tuple[float, ...]]
    valid: dict[str, tuple[Segment, ...]]

    def __repr__(self) -> str:
        """A summary: the level, the seeds, the metrics and F1's mean; no segments."""
        f1 = self.metrics.get("f1")
        return summary(
            "SweepLevel",
            level=self.level,
            n_seeds=len(self.seeds),
            n_metrics=len(self.metrics),
            mean_f1=float(np.mean(f1)) if f1 else None,
        )

    def values(self, metric: str) -> FloatArray:
        """The metric's values, one per seed."""
        if metric not in self.metrics:
            listed = ", ".join(repr(m) for m in self.metrics)
            raise ParameterError(f"metric: expected one of {listed}, got {metric!r}")
        return np.asarray(self.metrics[metric], dtype=np.float64)

    def mean(self, metric: str) -> float:
        """Mean over seeds (NaN values left out)."""
        values = self.values(metric)
        return float(np.nanmean(values)) if np.isfinite(values).any() else float("nan")

    def std(self, metric: str) -> float:
        """Sample standard deviation over seeds (ddof = 1; 0 for one seed)."""
        values = self.values(metric)
        values = values[np.isfinite(values)]
        return float(np.std(values, ddof=1)) if values.size > 1 else 0.0

    def to_dict(self) -> dict[str, Any]:
        """Plain data for JSON, with each metric's mean and standard deviation."""
        return {
            "level": self.level,
            "seeds": list(self.seeds),
            "metrics": {k: list(v) for k, v in self.metrics.items()},
            "mean": {k: self.mean(k) for k in self.metrics},
            "std": {k: self.std(k) for k in self.metrics},
            "valid": {k: [s.to_dict() for s in v] for k, v in self.valid.items()},
        }

    @classmethod
    def from_dict(cls, doc: Mapping[str, Any], *, path: str = "level") -> SweepLevel:
        """Rebuild from :meth:`to_dict` output.

        ``mean`` and ``std`` are recomputed (their values are checked for type only).

        Raises
        ------
        TrackingFormatError
            A value of the wrong type; the message names its key path, from ``path``.
        """
        return read(cls._read, doc, path)

    @classmethod
    def _read(cls, doc: Field) -> SweepLevel:
        for derived in ("mean", "std"):
            summary = doc.get(derived)
            if summary is not None:
                summary.mapping(Field.as_float)
        seeds = doc["seeds"].each(lambda f: f.as_int(minimum=None))
        metrics = doc["metrics"]
        missing = [m for m in SWEEP_METRICS if m not in metrics.as_object()]
        if missing:
            raise Malformed(
                f"{metrics.path}: expected every metric of SWEEP_METRICS, got none for {missing}"
            )
        values = metrics.mapping(lambda f: f.each(Field.as_float))
        for name, series in values.items():
            if len(series) != len(seeds):
                raise metrics[name].fail(f"one value per seed ({len(seeds)})")
        return cls(
            level=doc["level"].as_float(nan=False, minimum=0.0),
            seeds=seeds,
            metrics=values,
            valid=doc["valid"].mapping(lambda f: f.each(segment)),
        )


@dataclass(frozen=True, slots=True, eq=False)
class NoiseSweep:
    """The noise sweep of one motion (the paper's "varied levels of noise").

    Attributes
    ----------
    motion : str
        The motion distorted.
    kind : str
        Distortion kind (``"uniform"`` is the paper's).
    n_frames : int
        Frames of the motion.
    truth : tuple of SegmentRow
        Its ground truth.
    levels : tuple of SweepLevel
        In increasing order of level.
    """

    motion: str
    kind: str
    n_frames: int
    truth: tuple[SegmentRow, ...]
    levels: tuple[SweepLevel, ...]

    def __repr__(self) -> str:
        """A summary: motion, levels, seeds and metrics; no segments."""
        return summary(
            "NoiseSweep",
            motion=self.motion,
            kind=self.kind,
            n_frames=self.n_frames,
            levels=tuple(level.level for level in self.levels),
            n_seeds=len(self.levels[0].seeds) if self.levels else 0,
            metrics=", ".join(self.metric_names),
        )

    @property
    def metric_names(self) -> tuple[str, ...]:
        """Metrics every level has."""
        return tuple(self.levels[0].metrics) if self.levels else ()

    def means(self, metric: str) -> FloatArray:
        """Per level, the metric's mean over seeds."""
        return np.asarray([lv.mean(metric) for lv in self.levels], dtype=np.float64)

    def stds(self, metric: str) -> FloatArray:
        """Per level, the metric's standard deviation over seeds."""
        return np.asarray([lv.std(metric) for lv in self.levels], dtype=np.float64)

    def to_dict(self) -> dict[str, Any]:
        """Plain data for JSON."""
        return {
            "motion": self.motion,
            "kind": self.kind,
            "n_frames": self.n_frames,
            "truth": [_row_dict(r) for r in self.truth],
            "levels": [lv.to_dict() for lv in self.levels],
        }

    @classmethod
    def from_dict(cls, doc: Mapping[str, Any], *, path: str = "sweep") -> NoiseSweep:
        """Rebuild from :meth:`to_dict` output.

        Raises
        ------
        TrackingFormatError
            A value of the wrong type; the message names its key path, from ``path``.
        """
        return read(cls._read, doc, path)

    @classmethod
    def _read(cls, doc: Field) -> NoiseSweep:
        levels = doc["levels"].each(SweepLevel._read)
        for k, level in enumerate(levels[1:], start=1):
            if set(level.metrics) != set(levels[0].metrics):
                raise Malformed(
                    f"{doc.path}.levels[{k}].metrics: expected the metrics of levels[0], "
                    f"{sorted(levels[0].metrics)}, got {sorted(level.metrics)}"
                )
        return cls(
            motion=doc["motion"].as_str(),
            kind=doc["kind"].as_str(),
            n_frames=doc["n_frames"].as_int(),
            truth=doc["truth"].each(segment_row),
            levels=levels,
        )
