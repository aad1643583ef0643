"""The :class:`Motion` container: a tracked stick figure with its ground truth."""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .._common.arrays import FloatArray, IntArray
from .._common.fileio import write_atomic
from .._common.reprs import kind_counts, summary
from .._common.validate import check_count
from ..errors import ParameterError, ShapeError
from . import _file
from ._figure import ARMS
from ._truth import (
    KINDS,
    SegmentRow,
    TruthSegment,
    frame_labels,
    segment_rows,
    segment_table_csv,
)

__all__ = ["Motion"]


@dataclass(frozen=True, slots=True, eq=False)
class Motion:
    """A motion of the stick figure in image coordinates, with ground truth.

    Parameters
    ----------
    figure : array of shape (n_frames, n_joints, 2)
        Joint positions in pixels, origin top-left, y down; NaN rows are dropped frames.
        Stored read-only.
    joint_names : tuple of str
        Name of each joint; must include ``"left_wrist"`` and ``"right_wrist"``.
    fps : float
        Frame rate.
    truth : tuple of TruthSegment
        Ground-truth segments; per arm they partition the frames (may be empty for a motion
        without ground truth).
    name : str
        What the motion is, e.g. ``"training"`` or ``"throwing"``.
    image_size : tuple of int
        Camera width and height in pixels.
    meta : mapping
        JSON-serialisable provenance (generator, seed, parameters).

    Examples
    --------
    >>> from primimit.synth import training_motion
    >>> motion = training_motion(seed=0)
    >>> motion.endpoints["left"].shape == (motion.n_frames, 2)
    True
    >>> sorted({seg.kind for seg in motion.truth if seg.is_primitive})
    ['arc', 'circle', 'line']
    """

    figure: FloatArray
    joint_names: tuple[str, ...]
    fps: float
    truth: tuple[TruthSegment, ...] = ()
    name: str = "motion"
    image_size: tuple[int, int] = (320, 240)
    meta: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        fig = np.array(self.figure, dtype=np.float64, order="C", copy=True)
        if fig.ndim != 3 or fig.shape[2] != 2 or fig.shape[0] < 1:
            raise ShapeError(
                f"figure: expected shape (n_frames, n_joints, 2), got shape {fig.shape}"
            )
        if np.isinf(fig).any():
            raise ParameterError("figure: expected finite values or NaN, got infinity")
        names = tuple(self.joint_names)
        if len(names) != fig.shape[1] or len(set(names)) != len(names):
            raise ShapeError(
                f"joint_names: expected {fig.shape[1]} distinct names, got {len(names)} "
                f"({len(set(names))} distinct)"
            )
        for arm in ARMS:
            if f"{arm}_wrist" not in names:
                raise ParameterError(f"joint_names: expected '{arm}_wrist', got {names!r}")
        fps = float(self.fps)
        if not (np.isfinite(fps) and fps > 0.0):
            raise ParameterError(f"fps: expected a finite number > 0, got {self.fps!r}")
        truth = tuple(self.truth)
        for seg in truth:
            if not isinstance(seg, TruthSegment):
                raise ParameterError(f"truth: expected TruthSegment items, got {seg!r}")
            if seg.end_frame >= fig.shape[0]:
                raise ParameterError(
                    f"truth: expected segments within {fig.shape[0]} frames, got {seg}"
                )
        fig.setflags(write=False)
        object.__setattr__(self, "figure", fig)
        object.__setattr__(self, "joint_names", names)
        object.__setattr__(self, "fps", fps)
        object.__setattr__(self, "truth", truth)
        size = tuple(self.image_size)
        if len(size) != 2:
            raise ParameterError(f"image_size: expected (width_px, height_px), got {size!r}")
        # (int(inf) raised OverflowError, int(nan) ValueError)
        width, height = (check_count(v, "image_size", minimum=1) for v in size)
        object.__setattr__(self, "image_size", (width, height))
        object.__setattr__(self, "meta", dict(self.meta))

    def __repr__(self) -> str:
        """A summary: name, frames, rate, joints, truth segments per kind; no arrays."""
        return summary(
            "Motion",
            name=self.name,
            n_frames=self.n_frames,
            fps=self.fps,
            n_joints=len(self.joint_names),
            image_size=self.image_size,
            truth_kinds=kind_counts(t.kind for t in self.truth),
        )

    @property
    def n_frames(self) -> int:
        """Number of frames."""
        return int(self.figure.shape[0])

    @property
    def duration_s(self) -> float:
        """Duration from the first to the last frame."""
        return (self.n_frames - 1) / self.fps

    @property
    def endpoints(self) -> dict[str, FloatArray]:
        """The wrists' paths, ``{"left": (n_frames, 2), "right": (n_frames, 2)}``, pixels.

        Fresh writable copies on every access.
        """
        return {arm: self.joint(f"{arm}_wrist") for arm in ARMS}

    def joint(self, name: str) -> FloatArray:
        """Return a copy of one joint's path, shape ``(n_frames, 2)``."""
        if name not in self.joint_names:
            raise ParameterError(f"name: expected one of {self.joint_names!r}, got {name!r}")
        return np.array(self.figure[:, self.joint_names.index(name)], copy=True)

    def frame_labels(self, arm: str) -> IntArray:
        """Index into :attr:`truth` of the segment covering each frame of ``arm``, else -1.

        Examples
        --------
        >>> from primimit.synth import training_motion
        >>> motion = training_motion(seed=0)
        >>> labels = motion.frame_labels("left")
        >>> motion.truth[labels[0]].kind
        'rest'
        """
        _check_arm(arm)
        return frame_labels(self.truth, arm, self.n_frames)

    def frame_kinds(self, arm: str) -> npt.NDArray[np.str_]:
        """Return the ground-truth kind of each frame of ``arm`` (``""`` where none)."""
        labels = self.frame_labels(arm)
        kinds = np.array(["", *(seg.kind for seg in self.truth)], dtype="<U10")
        return kinds[labels + 1]

    def frame_names(self, arm: str) -> npt.NDArray[np.str_]:
        """Return the ground-truth segment name of each frame of ``arm`` (``""`` if none)."""
        labels = self.frame_labels(arm)
        names = np.array(["", *(seg.name for seg in self.truth)], dtype=np.str_)
        return names[labels + 1]

    def segment_table(self, *, kinds: Iterable[str] | None = None) -> list[SegmentRow]:
        """Ground truth as segment-table rows ``(arm, start_frame, end_frame, name, kind)``.

        Parameters
        ----------
        kinds : iterable of str, optional
            Keep only these kinds (e.g. ``("line", "circle", "arc")``); all if None.
        """
        wanted = None if kinds is None else tuple(kinds)
        if wanted is not None:
            for kind in wanted:
                if kind not in KINDS:
                    raise ParameterError(f"kinds: expected kinds from {KINDS!r}, got {kind!r}")
        return segment_rows(self.truth, kinds=wanted)

    def write_segment_table(
        self, path: str | os.PathLike[str], *, kinds: Iterable[str] | None = None
    ) -> Path:
        """Write :meth:`segment_table` as CSV (header ``arm,start_frame,end_frame,name,kind``)."""
        text = segment_table_csv(self.segment_table(kinds=kinds))
        return write_atomic(path, text.encode("utf-8"))

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Save to ``.json`` (one documented JSON file) or ``.npz`` (arrays + JSON metadata).

        See :mod:`primimit.synth._file` and docs/synth.md for the format.
        """
        return _file.save_motion(self, path)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Motion:
        """Load a motion saved by :meth:`save`, validating it as untrusted input.

        Raises
        ------
        primimit.errors.TrackingFormatError
            The file is missing, too large or malformed.
        """
        return _file.load_motion(path, cls)


def _check_arm(arm: str) -> None:
    if arm not in ARMS:
        raise ParameterError(f"arm: expected 'left' or 'right', got {arm!r}")
