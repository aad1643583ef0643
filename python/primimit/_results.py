"""Result types of the paper's experiment (:mod:`primimit.experiment`) and their JSON form.

Every type is a frozen dataclass with ``to_dict`` (plain JSON data) and ``from_dict``;
:class:`ExperimentResults` adds ``save``/``load``. Loading treats the file as untrusted:
the format name and version are checked, the size is bounded, and any malformed field
raises ``TrackingFormatError`` naming the file.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._fileio import write_atomic
from ._typing import FloatArray, IntArray
from .classification import Segment
from .errors import ParameterError, TrackingFormatError
from .evaluate import Validity
from .primitives import PrimitiveSet, SegmentRow

__all__ = [
    "FORMAT",
    "RECONSTRUCTION_MODES",
    "SWEEP_METRICS",
    "ExperimentResults",
    "MotionResult",
    "NoiseSweep",
    "RobotResult",
    "SegmentPath",
    "StreamResult",
    "StreamTrace",
    "SweepLevel",
    "pool",
]

FORMAT = "primimit-experiment"
"""The ``format`` field of a saved :class:`ExperimentResults`."""
_FORMAT_VERSION = 1
_MAX_FILE_BYTES = 512 * 2**20

RECONSTRUCTION_MODES = ("basic", "scaled")
"""Reconstruction procedures: Sec. 5.5 basic, and positioned and scaled (Eq. 7)."""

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
class SegmentPath:
    """One valid segment's own reconstruction (a curve of the paper's Fig. 10).

    Attributes
    ----------
    first_frame : int
        Position frame of ``path[0]``.
    path : ndarray of shape (n, n_dims)
        The reconstructed positions of frames ``first_frame .. first_frame + n - 1``.
    name : str
        The description's name.
    """

    first_frame: int
    path: FloatArray
    name: str = ""

    @property
    def frames(self) -> IntArray:
        """The frames ``path`` spans."""
        return np.arange(self.first_frame, self.first_frame + len(self.path), dtype=np.int64)

    def to_dict(self) -> dict[str, Any]:
        """Plain data, for JSON."""
        return {"first_frame": self.first_frame, "path": self.path.tolist(), "name": self.name}

    @classmethod
    def from_dict(cls, doc: Mapping[str, Any]) -> SegmentPath:
        """Rebuild from :meth:`to_dict` output."""
        return cls(int(doc["first_frame"]), _array(doc["path"], 2), str(doc.get("name", "")))


@dataclass(frozen=True, slots=True, eq=False)
class StreamTrace:
    """Signals of one stream kept for the figures (all frame-aligned with the input).

    Attributes
    ----------
    trajectory : ndarray of shape (n_frames, n_dims)
        The input as classified (gaps filled).
    best : ndarray of int64, shape (n_frames - 1,)
        ``Q(t)``.
    best_response : ndarray of shape (n_frames - 1,)
        ``L(t)``.
    responses : ndarray of shape (N, n_frames - 1) or None
        ``R_i(t)``, when kept.
    reconstructions : dict of str to ndarray of shape (n_frames, n_dims)
        One per reconstruction mode run.
    segment_paths : dict of str to tuple of SegmentPath
        Per mode, each valid segment's own reconstruction, when the reconstructor
        returns them.
    """

    trajectory: FloatArray
    best: IntArray
    best_response: FloatArray
    responses: FloatArray | None = None
    reconstructions: dict[str, FloatArray] = field(default_factory=dict)
    segment_paths: dict[str, tuple[SegmentPath, ...]] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """Plain lists, for JSON."""
        return {
            "trajectory": self.trajectory.tolist(),
            "best": self.best.tolist(),
            "best_response": self.best_response.tolist(),
            "responses": None if self.responses is None else self.responses.tolist(),
            "reconstructions": {k: v.tolist() for k, v in self.reconstructions.items()},
            "segment_paths": {k: [p.to_dict() for p in v] for k, v in self.segment_paths.items()},
        }

    @classmethod
    def from_dict(cls, doc: Mapping[str, Any]) -> StreamTrace:
        """Rebuild from :meth:`to_dict` output."""
        responses = doc["responses"]
        return cls(
            trajectory=_array(doc["trajectory"], 2),
            best=np.asarray(_array(doc["best"], 1), dtype=np.int64),
            best_response=_array(doc["best_response"], 1),
            responses=None if responses is None else _array(responses, 2),
            reconstructions={str(k): _array(v, 2) for k, v in doc["reconstructions"].items()},
            segment_paths={
                str(k): tuple(SegmentPath.from_dict(p) for p in v)
                for k, v in doc["segment_paths"].items()
            },
        )


@dataclass(frozen=True, slots=True, eq=False)
class StreamResult:
    """Evaluation of one end-point stream of one motion.

    Attributes
    ----------
    arm : str
        The stream.
    n_frames : int
        Positions in the stream.
    n_filled : int
        Dropped frames filled by interpolation before classifying.
    n_segments : int
        Segments ``U`` before validation.
    valid : tuple of Segment
        The valid segments ``W``.
    validity : Validity
        ``valid`` against the stream's ground truth.
    reconstruction_rms : dict of str to float
        Per reconstruction mode, whole-motion RMS against the input (pixels); empty when
        reconstruction is not available.
    segment_rms : dict of str to float
        Per mode, the mean per-segment RMS over ``valid``.
    distortion_rms : dict of float to float
        Per distortion level ``d``, the RMS of the distorted input against the input.
    trace : StreamTrace or None
        The signals, for figures.
    """

    arm: str
    n_frames: int
    n_filled: int
    n_segments: int
    valid: tuple[Segment, ...]
    validity: Validity
    reconstruction_rms: dict[str, float]
    segment_rms: dict[str, float]
    distortion_rms: dict[float, float]
    trace: StreamTrace | None = None

    def to_dict(self, *, traces: bool = True) -> dict[str, Any]:
        """Plain data for JSON (distortion levels become string keys)."""
        return {
            "arm": self.arm,
            "n_frames": self.n_frames,
            "n_filled": self.n_filled,
            "n_segments": self.n_segments,
            "valid": [s.to_dict() for s in self.valid],
            "validity": self.validity.to_dict(),
            "reconstruction_rms": dict(self.reconstruction_rms),
            "segment_rms": dict(self.segment_rms),
            "distortion_rms": {_key(d): v for d, v in self.distortion_rms.items()},
            "trace": self.trace.to_dict() if traces and self.trace is not None else None,
        }

    @classmethod
    def from_dict(cls, doc: Mapping[str, Any]) -> StreamResult:
        """Rebuild from :meth:`to_dict` output."""
        trace = doc["trace"]
        return cls(
            arm=str(doc["arm"]),
            n_frames=int(doc["n_frames"]),
            n_filled=int(doc["n_filled"]),
            n_segments=int(doc["n_segments"]),
            valid=tuple(_segment(s) for s in doc["valid"]),
            validity=Validity.from_dict(doc["validity"]),
            reconstruction_rms=_floats(doc["reconstruction_rms"]),
            segment_rms=_floats(doc["segment_rms"]),
            distortion_rms={float(k): _number(v) for k, v in doc["distortion_rms"].items()},
            trace=None if trace is None else StreamTrace.from_dict(trace),
        )


@dataclass(frozen=True, slots=True, eq=False)
class RobotResult:
    """The simulated torso's imitation of one motion (``primimit.actuate``).

    Attributes
    ----------
    source : str
        Which reconstruction drove it (``"scaled"`` or ``"basic"``).
    tracking_rms : dict of str to float
        Per robot arm, hand RMS against the via-points (metres).
    hand_positions : dict of str to ndarray of shape (n, 3)
        Per robot arm, the hand path (metres, robot frame), at most one sample per frame.
    targets : dict of str to ndarray of shape (n, 3)
        Per robot arm, the via-points, sampled as ``hand_positions``.
    unreachable_frames : dict of str to int
        Per robot arm, via-point frames beyond reach (saturated at the workspace boundary).
    joint_positions : ndarray of shape (n, n_points, 3) or None
        The torso's joint centres over time (``primimit.export.joint_positions``), sampled
        as ``hand_positions``: what the stick-figure animation draws.
    """

    source: str
    tracking_rms: dict[str, float]
    hand_positions: dict[str, FloatArray]
    targets: dict[str, FloatArray]
    unreachable_frames: dict[str, int] = field(default_factory=dict)
    joint_positions: FloatArray | None = None

    def to_dict(self, *, traces: bool = True) -> dict[str, Any]:
        """Plain data for JSON (the paths only with ``traces``)."""
        return {
            "source": self.source,
            "tracking_rms": dict(self.tracking_rms),
            "hand_positions": {k: v.tolist() for k, v in self.hand_positions.items()}
            if traces
            else {},
            "targets": {k: v.tolist() for k, v in self.targets.items()} if traces else {},
            "unreachable_frames": dict(self.unreachable_frames),
            "joint_positions": self.joint_positions.tolist()
            if traces and self.joint_positions is not None
            else None,
        }

    @classmethod
    def from_dict(cls, doc: Mapping[str, Any]) -> RobotResult:
        """Rebuild from :meth:`to_dict` output."""
        return cls(
            source=str(doc["source"]),
            tracking_rms=_floats(doc["tracking_rms"]),
            hand_positions={str(k): _array(v, 2) for k, v in doc["hand_positions"].items()},
            targets={str(k): _array(v, 2) for k, v in doc["targets"].items()},
            unreachable_frames={
                str(k): int(v) for k, v in doc.get("unreachable_frames", {}).items()
            },
            joint_positions=None
            if doc.get("joint_positions") is None
            else _array(doc["joint_positions"], 3),
        )


@dataclass(frozen=True, slots=True, eq=False)
class MotionResult:
    """Evaluation of one motion: one :class:`StreamResult` per arm.

    Attributes
    ----------
    name : str
        The motion (``"training"``, a name of ``primimit.synth.TEST_MOTIONS``, or the
        user's).
    fps : float
        Frame rate.
    seed : int or None
        Seed the motion was generated with, if synthetic.
    n_frames : int
        Frames.
    truth : tuple of SegmentRow
        Ground truth, every kind.
    streams : dict of str to StreamResult
        Per arm.
    robot : RobotResult or None
        The torso's imitation, when it ran.
    """

    name: str
    fps: float
    seed: int | None
    n_frames: int
    truth: tuple[SegmentRow, ...]
    streams: dict[str, StreamResult]
    robot: RobotResult | None = None

    @property
    def validity(self) -> Validity:
        """Validity pooled over the arms."""
        return pool(s.validity for s in self.streams.values())

    def mean(self, metric: str, key: str | float) -> float:
        """Mean over arms of ``reconstruction_rms``, ``segment_rms`` or ``distortion_rms``.

        NaN when the metric is absent (reconstruction not available).
        """
        values = [getattr(s, metric).get(key, np.nan) for s in self.streams.values()]
        finite = [v for v in values if np.isfinite(v)]
        return float(np.mean(finite)) if finite else float("nan")

    def to_dict(self, *, traces: bool = True) -> dict[str, Any]:
        """Plain data for JSON."""
        return {
            "name": self.name,
            "fps": self.fps,
            "seed": self.seed,
            "n_frames": self.n_frames,
            "truth": [_row_dict(r) for r in self.truth],
            "validity": self.validity.to_dict(),
            "streams": {k: v.to_dict(traces=traces) for k, v in self.streams.items()},
            "robot": None if self.robot is None else self.robot.to_dict(traces=traces),
        }

    @classmethod
    def from_dict(cls, doc: Mapping[str, Any]) -> MotionResult:
        """Rebuild from :meth:`to_dict` output."""
        seed = doc["seed"]
        return cls(
            name=str(doc["name"]),
            fps=float(doc["fps"]),
            seed=None if seed is None else int(seed),
            n_frames=int(doc["n_frames"]),
            truth=tuple(SegmentRow(**r) for r in doc["truth"]),
            streams={str(k): StreamResult.from_dict(v) for k, v in doc["streams"].items()},
            robot=None if doc.get("robot") is None else RobotResult.from_dict(doc["robot"]),
        )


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
    def from_dict(cls, doc: Mapping[str, Any]) -> SweepLevel:
        """Rebuild from :meth:`to_dict` output."""
        return cls(
            level=float(doc["level"]),
            seeds=tuple(int(s) for s in doc["seeds"]),
            metrics={str(k): tuple(_number(x) for x in v) for k, v in doc["metrics"].items()},
            valid={str(k): tuple(_segment(s) for s in v) for k, v in doc["valid"].items()},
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
    def from_dict(cls, doc: Mapping[str, Any]) -> NoiseSweep:
        """Rebuild from :meth:`to_dict` output."""
        return cls(
            motion=str(doc["motion"]),
            kind=str(doc["kind"]),
            n_frames=int(doc["n_frames"]),
            truth=tuple(SegmentRow(**r) for r in doc["truth"]),
            levels=tuple(SweepLevel.from_dict(lv) for lv in doc["levels"]),
        )


@dataclass(frozen=True, slots=True, eq=False)
class ExperimentResults:
    """Everything :func:`paper_experiment` measured, with its parameters.

    Attributes
    ----------
    version : str
        ``primimit.__version__`` that ran it.
    parameters : dict
        Seed, threshold, arms, levels, seeds and the other options, as passed.
    primitives : PrimitiveSet
        The set classified against.
    training : MotionResult
        The training motion.
    tests : tuple of MotionResult
        The test motions, in the order run.
    sweep : NoiseSweep
        The noise sweep on the training motion.
    notes : dict of str to str
        Per component (``"reconstruction"``, ``"robot"``), what ran or why it did not.
    elapsed_s : float
        Wall time of the experiment.
    """

    version: str
    parameters: dict[str, Any]
    primitives: PrimitiveSet
    training: MotionResult
    tests: tuple[MotionResult, ...]
    sweep: NoiseSweep
    notes: dict[str, str]
    elapsed_s: float

    @property
    def motions(self) -> tuple[MotionResult, ...]:
        """The training motion, then the test motions."""
        return (self.training, *self.tests)

    @property
    def modes(self) -> tuple[str, ...]:
        """Reconstruction modes that produced numbers (empty when not available)."""
        arms = self.training.streams.values()
        return tuple(
            m for m in RECONSTRUCTION_MODES if any(m in s.reconstruction_rms for s in arms)
        )

    def to_dict(self, *, traces: bool = True) -> dict[str, Any]:
        """Plain data for JSON; ``traces=False`` drops the per-frame signals."""
        return {
            "format": FORMAT,
            "format_version": _FORMAT_VERSION,
            "version": self.version,
            "parameters": self.parameters,
            "notes": dict(self.notes),
            "elapsed_s": self.elapsed_s,
            "primitives": self.primitives.to_dict(),
            "training": self.training.to_dict(traces=traces),
            "tests": [m.to_dict(traces=traces) for m in self.tests],
            "sweep": self.sweep.to_dict(),
        }

    @classmethod
    def from_dict(cls, doc: Any, *, source: str = "<dict>") -> ExperimentResults:
        """Rebuild from :meth:`to_dict` output, checking the format.

        Raises
        ------
        TrackingFormatError
            Not experiment results, another format version, or a malformed field.
        """
        if not isinstance(doc, Mapping) or doc.get("format") != FORMAT:
            raise TrackingFormatError(f"results: expected format {FORMAT!r}: {source}")
        if doc.get("format_version") != _FORMAT_VERSION:
            raise TrackingFormatError(
                f"format_version: expected {_FORMAT_VERSION}, got {doc.get('format_version')!r}:"
                f" {source}"
            )
        try:
            return cls(
                version=str(doc["version"]),
                parameters=dict(doc["parameters"]),
                primitives=PrimitiveSet.from_dict(doc["primitives"], source=source),
                training=MotionResult.from_dict(doc["training"]),
                tests=tuple(MotionResult.from_dict(m) for m in doc["tests"]),
                sweep=NoiseSweep.from_dict(doc["sweep"]),
                notes={str(k): str(v) for k, v in doc["notes"].items()},
                elapsed_s=float(doc["elapsed_s"]),
            )
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise TrackingFormatError(
                f"results: malformed field ({type(exc).__name__}: {exc}): {source}"
            ) from None

    def save(self, path: str | os.PathLike[str], *, traces: bool = True) -> Path:
        """Write strict JSON (to a temporary name, then renamed); return the path.

        NaN values (metrics that could not be measured) are written as ``null``.
        """
        # Strict JSON (browsers and other languages read it): NaN, "not measured", is null.
        text = json.dumps(_finite(self.to_dict(traces=traces)), allow_nan=False)
        return write_atomic(path, text)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> ExperimentResults:
        """Read results written by :meth:`save`.

        Raises
        ------
        TrackingFormatError
            Missing, oversized or malformed file.
        """
        source = Path(path)
        try:
            size = source.stat().st_size
            if size > _MAX_FILE_BYTES:
                raise TrackingFormatError(
                    f"results: expected at most {_MAX_FILE_BYTES} bytes, got {size}: {source}"
                )
            doc = json.loads(source.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise TrackingFormatError(f"results: cannot read ({exc}): {source}") from None
        return cls.from_dict(doc, source=os.fspath(source))


# -- helpers --------------------------------------------------------------------------------


def pool(validities: Iterable[Validity]) -> Validity:
    """Sum of validities (zero counts for none)."""
    total = Validity(0, 0, 0, 0)
    for v in validities:
        total = total + v
    return total


def _key(level: float) -> str:
    return f"{level:g}"


def _floats(doc: Mapping[str, Any]) -> dict[str, float]:
    return {str(k): _number(v) for k, v in doc.items()}


def _number(value: Any) -> float:
    return float("nan") if value is None else float(value)


def _finite(doc: Any) -> Any:
    if isinstance(doc, float):
        return doc if np.isfinite(doc) else None
    if isinstance(doc, dict):
        return {k: _finite(v) for k, v in doc.items()}
    if isinstance(doc, list | tuple):
        return [_finite(v) for v in doc]
    return doc


def _row_dict(row: SegmentRow) -> dict[str, Any]:
    return {
        "arm": row.arm,
        "start_frame": row.start_frame,
        "end_frame": row.end_frame,
        "name": row.name,
        "kind": row.kind,
    }


def _segment(doc: Mapping[str, Any]) -> Segment:
    return Segment(
        start=int(doc["start"]),
        end=int(doc["end"]),
        index=int(doc["index"]),
        name=str(doc["name"]),
        kind=str(doc["kind"]),
        arm=str(doc["arm"]),
        length=int(doc["length"]),
        weight=float(doc["weight"]),
        valid=bool(doc["valid"]),
    )


def _array(value: Any, ndim: int) -> FloatArray:
    array = np.asarray(value, dtype=np.float64)
    if array.ndim != ndim and array.size:
        raise ValueError(f"expected a {ndim}-d array, got shape {array.shape}")
    return array
