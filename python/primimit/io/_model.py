"""The `Tracking` container every reader returns.

A recording is a stack of joint positions, ``(n_frames, n_joints, n_dims)`` float64, with one
timestamp per frame. A joint the tracker did not see in a frame is NaN there: readers turn
each format's own marker of "not tracked" (Kinect all-zero rows, OpenPose zero confidence,
MediaPipe frames without a detection) into NaN, so everything downstream has one convention.

Units follow DESIGN.md: image data (2D trackers) in pixels, origin top-left, x right, y down;
3D data in metres in a right-handed frame. Left and right in joint names are the performer's
own.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._common.arrays import FloatArray
from .._common.reprs import summary
from .._common.validate import check_positive
from ..errors import ParameterError, ShapeError

__all__ = ["UNITS", "Annotation", "Tracking"]

UNITS = ("px", "m")
"""The units a `Tracking` may carry: pixels (image data) or metres (3D data)."""


@dataclass(frozen=True, slots=True)
class Annotation:
    """One time tag carried by a recording, such as an MSRC-12 action point.

    Parameters
    ----------
    frame : int
        The frame (index into ``Tracking.positions``) nearest to the tag's time.
    time_s : float
        The tag's time on the recording's clock, in seconds.
    label : str
        The tag's text, e.g. ``"G5  Wind it up"``.
    kind : str
        What the tag marks; MSRC-12 tags are ``"action_point"`` (one instant per repetition).
    """

    frame: int
    time_s: float
    label: str
    kind: str = "action_point"


@dataclass(frozen=True, slots=True)
class Tracking:
    """Joint positions over time, as read from a tracking file.

    Parameters
    ----------
    positions : ndarray of shape (n_frames, n_joints, n_dims)
        float64 joint positions, NaN where a joint was not tracked. ``n_dims`` is 2 for image
        data (pixels, y down) and 3 for 3D data (metres, right-handed).
    timestamps_s : ndarray of shape (n_frames,)
        Time of each frame in seconds on the recording's own clock (it need not start at 0),
        strictly increasing. Trackers often deliver frames at irregular intervals; `clean`
        resamples them to a constant rate.
    fps : float
        The nominal frame rate in frames per second (the rate the device was set to, or the
        rate estimated from the median frame step).
    joint_names : tuple of str
        One name per joint, in the file's own naming (``"HAND_LEFT"``, ``"LWrist"``, ...).
    units : {"px", "m"}
        Units of ``positions``.
    source : str
        Where the data came from, normally the file path.
    format : str
        The reader that produced it: ``"kinect"``, ``"openpose"``, ``"mediapipe"``, ``"bvh"``,
        ``"c3d"``, ``"table"``, ``"synth"`` or ``"video"``. `attend` picks its default
        joint-name mapping from it.
    confidence : ndarray of shape (n_frames, n_joints), optional
        Per-joint tracker confidence in [0, 1] where the format has one (OpenPose, MediaPipe
        visibility), else None.
    annotations : tuple of Annotation
        Time tags carried with the recording (MSRC-12 action points), ordered by time.
    frame_size : tuple of (int, int), optional
        ``(width, height)`` of the camera image in pixels, for image data when known.

    Raises
    ------
    ShapeError
        An array has the wrong shape for the others.
    ParameterError
        Unknown units, non-positive fps, infinite positions, duplicate joint names, or
        timestamps that are not finite and strictly increasing.

    Examples
    --------
    >>> import numpy as np
    >>> positions = np.zeros((3, 2, 2))
    >>> rec = Tracking(positions, np.array([0.0, 0.1, 0.2]), 10.0, ("LWrist", "RWrist"),
    ...                "px", "example", "table")
    >>> rec.n_frames, rec.n_joints, rec.n_dims
    (3, 2, 2)
    >>> rec.joint("RWrist").shape
    (3, 2)
    """

    positions: FloatArray
    timestamps_s: FloatArray
    fps: float
    joint_names: tuple[str, ...]
    units: str
    source: str
    format: str
    confidence: FloatArray | None = None
    annotations: tuple[Annotation, ...] = field(default=())
    frame_size: tuple[int, int] | None = None

    def __post_init__(self) -> None:
        positions = np.asarray(self.positions, dtype=np.float64)
        timestamps = np.asarray(self.timestamps_s, dtype=np.float64)
        object.__setattr__(self, "positions", positions)
        object.__setattr__(self, "timestamps_s", timestamps)
        object.__setattr__(self, "joint_names", tuple(str(n) for n in self.joint_names))
        if positions.ndim != 3 or positions.shape[2] not in (2, 3):
            raise ShapeError(
                "positions: expected shape (n_frames, n_joints, 2 or 3), "
                f"got shape {positions.shape}"
            )
        n_frames, n_joints = positions.shape[:2]
        if timestamps.shape != (n_frames,):
            raise ShapeError(
                f"timestamps_s: expected shape ({n_frames},), got shape {timestamps.shape}"
            )
        if len(self.joint_names) != n_joints:
            raise ShapeError(
                f"joint_names: expected {n_joints} names, got {len(self.joint_names)}"
            )
        if len(set(self.joint_names)) != n_joints:
            raise ParameterError(f"joint_names: expected unique names, got {self.joint_names}")
        if self.units not in UNITS:
            raise ParameterError(f"units: expected 'px' or 'm', got {self.units!r}")
        # (an integer past the double range failed in np.isfinite, as TypeError)
        object.__setattr__(self, "fps", check_positive(self.fps, "fps"))
        if np.isinf(positions).any():
            raise ParameterError("positions: expected finite values or NaN, got infinity")
        if not np.isfinite(timestamps).all():
            raise ParameterError("timestamps_s: expected finite values, got NaN or infinity")
        steps = np.diff(timestamps)
        if steps.size and not (steps > 0).all():
            frame = int(np.flatnonzero(steps <= 0)[0]) + 1
            raise ParameterError(
                "timestamps_s: expected strictly increasing times, got "
                f"{float(timestamps[frame - 1])!r} then {float(timestamps[frame])!r} "
                f"at frame {frame}"
            )
        if self.confidence is not None:
            confidence = np.asarray(self.confidence, dtype=np.float64)
            if confidence.shape != (n_frames, n_joints):
                raise ShapeError(
                    f"confidence: expected shape ({n_frames}, {n_joints}), "
                    f"got shape {confidence.shape}"
                )
            object.__setattr__(self, "confidence", confidence)
        object.__setattr__(self, "annotations", tuple(self.annotations))

    def __repr__(self) -> str:
        """A summary: source, format, frames, joints, rate, untracked frames; no arrays."""
        return summary(
            "Tracking",
            source=self.source,
            format=self.format,
            n_frames=self.n_frames,
            n_joints=self.n_joints,
            n_dims=self.n_dims,
            fps=self.fps,
            units=self.units,
            untracked_frames=int(np.count_nonzero(~self.tracked)),
            n_annotations=len(self.annotations),
        )

    @property
    def n_frames(self) -> int:
        """Number of frames."""
        return int(self.positions.shape[0])

    @property
    def n_joints(self) -> int:
        """Number of joints."""
        return int(self.positions.shape[1])

    @property
    def n_dims(self) -> int:
        """Number of coordinates per joint: 2 (image) or 3 (3D)."""
        return int(self.positions.shape[2])

    @property
    def duration_s(self) -> float:
        """Time from the first to the last frame, in seconds."""
        return float(self.timestamps_s[-1] - self.timestamps_s[0]) if self.n_frames else 0.0

    @property
    def tracked(self) -> np.ndarray:
        """Boolean array of shape (n_frames,): True where at least one joint was tracked."""
        return np.asarray(np.asarray(np.isfinite(self.positions).all(axis=2)).any(axis=1))

    def index(self, name: str) -> int:
        """Return the index of joint ``name``.

        Raises
        ------
        ParameterError
            No joint has that name.
        """
        try:
            return self.joint_names.index(name)
        except ValueError:
            raise ParameterError(
                f"joint: expected one of {list(self.joint_names)}, got {name!r}"
            ) from None

    def joint(self, name: str) -> FloatArray:
        """Return the trajectory of joint ``name``, an array of shape (n_frames, n_dims)."""
        return np.array(self.positions[:, self.index(name), :])
