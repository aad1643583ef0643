"""What `clean` reports: every change it made to a recording, counted (`CleaningReport`).

`Gap` is one joint's gap too long to bridge, left as NaN.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["CleaningReport", "Gap"]


@dataclass(frozen=True, slots=True)
class Gap:
    """A gap in one joint that was too long to bridge and is left as NaN.

    Parameters
    ----------
    joint : str
        The joint's name.
    start_frame, end_frame : int
        First and last missing frame (inclusive) of the cleaned recording.
    duration_s : float
        Time between the valid samples on either side of the gap, in seconds.
    """

    joint: str
    start_frame: int
    end_frame: int
    duration_s: float


@dataclass(frozen=True, slots=True)
class CleaningReport:
    """What `clean` changed, counted.

    Sample counts are joint-frames (one joint in one frame); frame counts are whole frames.

    Attributes
    ----------
    source : str
        The recording's source.
    n_frames_in, n_frames_out : int
        Frames before and after cleaning.
    rate_hz : float
        Frame rate of the cleaned recording.
    resampled : bool
        True if the frames were moved to a constant-rate grid.
    irregular_steps : int
        Input frame steps outside 0.5 to 1.5 times the nominal step.
    max_step_s : float
        The longest input frame step.
    untracked_frames : int
        Input frames in which no joint was tracked.
    missing_samples : int
        Input joint samples missing as read (untracked frames included).
    low_confidence_samples : int
        Samples made gaps because their confidence was below ``min_confidence``.
    glitches : int
        Samples detected as outliers and repaired.
    short_gaps : int
        Gaps (runs of missing input samples of one joint, glitches included) bridged.
    interpolated_samples : int
        Cleaned samples filled in across a bridged gap.
    long_gaps : tuple of Gap
        Gaps longer than ``max_gap_s``, left as NaN.
    trimmed_leading_frames, trimmed_trailing_frames : int
        Cleaned frames dropped at the start and end because a checked joint was missing.
    pieces : tuple of (int, int)
        Runs ``(first, last)`` (inclusive) of cleaned frames in which every checked joint is
        present.
    empty_joints : tuple of str
        Joints with no valid sample at all (left NaN).
    checked_joints : tuple of str
        The joints that decide trimming and pieces.
    smoothing : str
        ``"none"`` or the filter and its parameters.
    smoothing_lag_s : float
        The smoothing filter's lag in seconds (0 for centred filters).
    dropped_annotations : int
        Annotations outside the cleaned time span.
    """

    source: str
    n_frames_in: int
    n_frames_out: int
    rate_hz: float
    resampled: bool
    irregular_steps: int
    max_step_s: float
    untracked_frames: int
    missing_samples: int
    low_confidence_samples: int
    glitches: int
    short_gaps: int
    interpolated_samples: int
    long_gaps: tuple[Gap, ...]
    trimmed_leading_frames: int
    trimmed_trailing_frames: int
    pieces: tuple[tuple[int, int], ...]
    empty_joints: tuple[str, ...]
    checked_joints: tuple[str, ...]
    smoothing: str
    smoothing_lag_s: float
    dropped_annotations: int

    def summary(self) -> str:
        """One line of the main counts, for logs and tables."""
        return (
            f"{self.n_frames_in} -> {self.n_frames_out} frames at {self.rate_hz:g} Hz; "
            f"untracked {self.untracked_frames}, low-confidence {self.low_confidence_samples}, "
            f"glitches {self.glitches}, short gaps {self.short_gaps} "
            f"({self.interpolated_samples} samples), long gaps {len(self.long_gaps)}, "
            f"trimmed {self.trimmed_leading_frames}+{self.trimmed_trailing_frames}, "
            f"pieces {len(self.pieces)}"
        )
