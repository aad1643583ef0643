"""Per-stream and per-motion result types of the paper's experiment, with their JSON form.

:class:`MotionResult` holds one :class:`StreamResult` per arm (its signals in a
:class:`StreamTrace`, each valid segment's own reconstruction a :class:`SegmentPath`) and
the robot's imitation (:class:`RobotResult`); :func:`pool` sums validities over arms. The
noise sweep's types are in :mod:`primimit.evaluation._sweep_results`, the whole experiment's in
:mod:`primimit.evaluation._results`, which re-exports these.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._common.arrays import FloatArray, IntArray
from .._common.json_fields import Field, Malformed, read
from .._common.reprs import kind_counts, summary
from ..classification import Segment
from ..primitives import SegmentRow
from ._results_json import _key, _row_dict, floats, segment, segment_row
from .metrics import Validity

__all__ = [
    "MotionResult",
    "RobotResult",
    "SegmentPath",
    "StreamResult",
    "StreamTrace",
    "pool",
]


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
    def from_dict(cls, doc: Mapping[str, Any], *, path: str = "segment_path") -> SegmentPath:
        """Rebuild from :meth:`to_dict` output.

        Raises
        ------
        TrackingFormatError
            A value of the wrong type; the message names its key path, from ``path``.
        """
        return read(cls._read, doc, path)

    @classmethod
    def _read(cls, doc: Field) -> SegmentPath:
        name = doc.get("name")
        return cls(
            doc["first_frame"].as_int(),
            doc["path"].as_array(2),
            "" if name is None else name.as_str(),
        )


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

    def __repr__(self) -> str:
        """A summary: the arrays' shapes, the reconstructions and paths kept."""
        return summary(
            "StreamTrace",
            trajectory=self.trajectory,
            responses=self.responses,
            reconstructions=self.reconstructions,
            segment_paths={mode: len(paths) for mode, paths in self.segment_paths.items()},
        )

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
    def from_dict(cls, doc: Mapping[str, Any], *, path: str = "trace") -> StreamTrace:
        """Rebuild from :meth:`to_dict` output.

        Raises
        ------
        TrackingFormatError
            A value of the wrong type; the message names its key path, from ``path``.
        """
        return read(cls._read, doc, path)

    @classmethod
    def _read(cls, doc: Field) -> StreamTrace:
        responses = doc.nullable("responses")
        return cls(
            trajectory=doc["trajectory"].as_array(2),
            best=doc["best"].as_int_array(),
            best_response=doc["best_response"].as_array(1),
            responses=None if responses is None else responses.as_array(2),
            reconstructions=doc["reconstructions"].mapping(lambda f: f.as_array(2)),
            segment_paths=doc["segment_paths"].mapping(lambda f: f.each(SegmentPath._read)),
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

    def __repr__(self) -> str:
        """A summary: arm, frames, segments, valid ones per kind, validity; no arrays."""
        v = self.validity
        return summary(
            "StreamResult",
            arm=self.arm,
            n_frames=self.n_frames,
            n_segments=self.n_segments,
            valid_kinds=kind_counts(s.kind for s in self.valid),
            tp_fp_fn=(v.true_positives, v.false_positives, v.false_negatives),
            reconstruction_rms=self.reconstruction_rms,
            trace="kept" if self.trace is not None else None,
        )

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
    def from_dict(cls, doc: Mapping[str, Any], *, path: str = "stream") -> StreamResult:
        """Rebuild from :meth:`to_dict` output.

        Raises
        ------
        TrackingFormatError
            A value of the wrong type; the message names its key path, from ``path``.
        """
        return read(cls._read, doc, path)

    @classmethod
    def _read(cls, doc: Field) -> StreamResult:
        trace = doc.nullable("trace")
        return cls(
            arm=doc["arm"].as_str(),
            n_frames=doc["n_frames"].as_int(),
            n_filled=doc["n_filled"].as_int(),
            n_segments=doc["n_segments"].as_int(),
            valid=doc["valid"].each(segment),
            validity=Validity._read(doc["validity"]),
            reconstruction_rms=floats(doc["reconstruction_rms"]),
            segment_rms=floats(doc["segment_rms"]),
            distortion_rms={
                _level(key, value): value.as_float()
                for key, value in doc["distortion_rms"].items()
            },
            trace=None if trace is None else StreamTrace._read(trace),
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
    max_saturation_m : dict of str to float
        Per robot arm, how far the farthest of them lay beyond reach (metres; 0 when none).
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
    max_saturation_m: dict[str, float] = field(default_factory=dict)

    def __repr__(self) -> str:
        """A summary: the source, the tracking error, the frames out of reach; no arrays."""
        return summary(
            "RobotResult",
            source=self.source,
            n_frames=next((len(v) for v in self.hand_positions.values()), 0),
            tracking_rms_m=self.tracking_rms,
            unreachable_frames=self.unreachable_frames or None,
        )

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
            "max_saturation_m": dict(self.max_saturation_m),
            "joint_positions": self.joint_positions.tolist()
            if traces and self.joint_positions is not None
            else None,
        }

    @classmethod
    def from_dict(cls, doc: Mapping[str, Any], *, path: str = "robot") -> RobotResult:
        """Rebuild from :meth:`to_dict` output.

        ``unreachable_frames``, ``max_saturation_m`` and ``joint_positions`` may be missing
        (older files).

        Raises
        ------
        TrackingFormatError
            A value of the wrong type; the message names its key path, from ``path``.
        """
        return read(cls._read, doc, path)

    @classmethod
    def _read(cls, doc: Field) -> RobotResult:
        unreachable = doc.get("unreachable_frames")
        saturation = doc.get("max_saturation_m")
        joints = doc.optional("joint_positions")
        return cls(
            source=doc["source"].as_str(),
            tracking_rms=floats(doc["tracking_rms"]),
            hand_positions=doc["hand_positions"].mapping(lambda f: f.as_array(2)),
            targets=doc["targets"].mapping(lambda f: f.as_array(2)),
            unreachable_frames={} if unreachable is None else unreachable.mapping(Field.as_int),
            joint_positions=None if joints is None else joints.as_array(3),
            max_saturation_m={}
            if saturation is None
            else saturation.mapping(lambda f: f.as_float(nan=False, minimum=0.0)),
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

    def __repr__(self) -> str:
        """A summary: name, frames, rate, truth per kind, validity, robot; no arrays."""
        v = self.validity
        return summary(
            "MotionResult",
            name=self.name,
            n_frames=self.n_frames,
            fps=self.fps,
            truth_kinds=kind_counts(t.kind for t in self.truth),
            tp_fp_fn=(v.true_positives, v.false_positives, v.false_negatives),
            robot_rms_m=None if self.robot is None else self.robot.tracking_rms,
        )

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
    def from_dict(cls, doc: Mapping[str, Any], *, path: str = "motion") -> MotionResult:
        """Rebuild from :meth:`to_dict` output.

        ``validity`` is recomputed from the streams (its values are checked for type only);
        ``robot`` may be missing (older files).

        Raises
        ------
        TrackingFormatError
            A value of the wrong type; the message names its key path, from ``path``.
        """
        return read(cls._read, doc, path)

    @classmethod
    def _read(cls, doc: Field) -> MotionResult:
        seed = doc.nullable("seed")
        validity = doc.get("validity")
        if validity is not None:
            Validity._read(validity)
        robot = doc.optional("robot")
        return cls(
            name=doc["name"].as_str(),
            fps=_rate(doc["fps"]),
            seed=None if seed is None else seed.as_int(minimum=None),
            n_frames=doc["n_frames"].as_int(),
            truth=doc["truth"].each(segment_row),
            streams=doc["streams"].mapping(StreamResult._read),
            robot=None if robot is None else RobotResult._read(robot),
        )


def _rate(field: Field) -> float:
    fps = field.as_float(nan=False)
    if fps <= 0:
        raise field.fail("a frame rate > 0")
    return fps


def _level(key: str, value: Field) -> float:
    """A distortion level written as an object key (``"5"``, ``"15"``)."""
    try:
        level = float(key)
    except ValueError:
        level = float("nan")
    if not (math.isfinite(level) and level >= 0):
        raise Malformed(f"{value.path}: expected a distortion level >= 0 as the key, got {key!r}")
    return level


def pool(validities: Iterable[Validity]) -> Validity:
    """Sum of validities (zero counts for none)."""
    total = Validity(0, 0, 0, 0)
    for v in validities:
        total = total + v
    return total
