"""Per-stream and per-motion result types of the paper's experiment, with their JSON form.

:class:`MotionResult` holds one :class:`StreamResult` per arm (its signals in a
:class:`StreamTrace`, each valid segment's own reconstruction a :class:`SegmentPath`) and
the robot's imitation (:class:`RobotResult`); :func:`pool` sums validities over arms. The
noise sweep's types are in :mod:`primimit._sweep_results`, the whole experiment's in
:mod:`primimit._results`, which re-exports these.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._results_json import _array, _floats, _key, _number, _row_dict, _segment
from ._typing import FloatArray, IntArray
from .classification import Segment
from .evaluate import Validity
from .primitives import SegmentRow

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


def pool(validities: Iterable[Validity]) -> Validity:
    """Sum of validities (zero counts for none)."""
    total = Validity(0, 0, 0, 0)
    for v in validities:
        total = total + v
    return total
