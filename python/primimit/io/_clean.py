"""Cleaning a tracked recording, explicitly and with every change counted.

`clean` does what a careful analyst does before taking gradients, in this order:

1. **Low confidence.** A joint sample whose confidence is below ``min_confidence`` becomes a
   gap (NaN). Untracked frames already are gaps (the readers make them NaN).
2. **Glitches.** A sample that jumps away from its neighbours and back is an outlier: a
   Hampel test against the median of a centred window of ``2 * glitch_window + 1`` samples
   flags a sample whose distance to that median exceeds ``glitch_threshold``. Flagged
   samples become gaps, repaired in step 3 like any other short gap. The median of a
   window equals its middle sample for any monotone motion, so smooth fast movement is not
   flagged; only excursions of at most ``glitch_window`` samples are.
3. **Gaps and timing.** The samples are put on a constant-rate grid (``rate_hz``, by default
   the recording's nominal fps) by linear interpolation between valid samples, when the
   frame steps are irregular; a regular recording keeps its own frames. A gap whose
   bracketing valid samples lie at most ``max_gap_s`` apart is bridged; a longer one stays
   NaN and is reported in `CleaningReport.long_gaps`: gaps are never silently bridged.
4. **Trimming and pieces.** Leading and trailing frames where any of the checked joints
   (by default the arm joints) is missing are dropped; the remaining runs in which every
   checked joint is present are `CleaningReport.pieces`, and `split_gaps` cuts a recording
   into them.
5. **Smoothing** (optional), per run of valid samples, never across a gap; see
   `primimit.io._smooth` for the filters and their lags.

The default glitch threshold is half a shoulder width: between the farthest real arm motion
gets from its window's median and the nearest a tracker glitch does. docs/io.md says how the
defaults were chosen.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .._common import limits as _limits
from .._common.arrays import FloatArray
from .._common.validate import check_choice, check_count, check_nonnegative, check_positive
from ..errors import ParameterError
from ._cleaning_report import CleaningReport, Gap
from ._joints import resolve_joints
from ._model import Annotation, Tracking
from ._smooth import FILTERS, filter_lag_frames, smooth_runs

__all__ = ["ARM_ROLES", "clean", "split_gaps"]

ARM_ROLES = tuple(
    f"{side}_{part}"
    for side in ("left", "right")
    for part in ("shoulder", "elbow", "wrist", "hand")
)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Half-open ``[start, stop)`` runs of True in a 1-d boolean mask."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(np.int8), [0]])))
    return [(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=False)]


def _body_scale(tracking: Tracking) -> float:
    """Estimate the body's size in the data's units: shoulder width, else skeleton size."""
    roles = resolve_joints(tracking.joint_names, tracking.format)
    positions = tracking.positions
    if "left_shoulder" in roles and "right_shoulder" in roles:
        span = (
            positions[:, tracking.index(roles["left_shoulder"])]
            - positions[:, tracking.index(roles["right_shoulder"])]
        )
        width = np.linalg.norm(span, axis=1)
        width = width[np.isfinite(width) & (width > 0)]
        if width.size:
            return float(np.median(width))
    # frames with a tracked joint only: an untracked frame's all-NaN slice made numpy warn
    seen = positions[np.asarray(np.isfinite(positions).all(axis=2)).any(axis=1)]
    extent = np.nanmax(seen, axis=1) - np.nanmin(seen, axis=1)
    diagonal = np.linalg.norm(extent, axis=1)
    diagonal = diagonal[np.isfinite(diagonal) & (diagonal > 0)]
    return float(np.median(diagonal)) / 4.0 if diagonal.size else 1.0


def _glitches(positions: FloatArray, half: int, threshold: float) -> np.ndarray:
    """Hampel outliers: samples farther than ``threshold`` from their window's median.

    The per-coordinate median lies between the window's minimum and maximum, so a sample
    can only be that far from it if it is that far from the window's range; the exact
    median is computed only for those few candidates. Windows holding a NaN are skipped.
    """
    n = len(positions)
    width = 2 * half + 1
    if n < width:
        return np.zeros(positions.shape[:2], dtype=bool)
    padded = np.pad(positions, ((half, half), (0, 0), (0, 0)), mode="edge")
    low = padded[:n].copy()
    high = low.copy()
    for k in range(1, width):
        np.minimum(low, padded[k : k + n], out=low)
        np.maximum(high, padded[k : k + n], out=high)
    with np.errstate(invalid="ignore"):
        reach = np.linalg.norm(np.maximum(positions - low, high - positions), axis=2)
        frames, joints = np.nonzero(reach > threshold)
    flagged = np.zeros(positions.shape[:2], dtype=bool)
    if frames.size:
        windows = padded[frames[:, None] + np.arange(width), joints[:, None]]
        median = np.median(windows, axis=1)
        distance = np.linalg.norm(positions[frames, joints] - median, axis=1)
        hit = distance > threshold
        flagged[frames[hit], joints[hit]] = True
    return flagged


def _fill(
    times: FloatArray, values: FloatArray, grid: FloatArray, max_gap_s: float, regular: bool
) -> tuple[FloatArray, np.ndarray, list[tuple[int, int, float]], int]:
    """Interpolate one joint onto ``grid``; bridge only gaps up to ``max_gap_s``.

    Returns the gridded values, a mask of samples filled across a gap of missing input
    samples, the long gaps as half-open grid runs, and the number of short gaps bridged.
    """
    valid = np.asarray(np.isfinite(values).all(axis=1))
    index = np.flatnonzero(valid)
    out = np.full((len(grid), values.shape[1]), np.nan)
    filled = np.zeros(len(grid), dtype=bool)
    if index.size == 0:
        return out, filled, [], 0
    t_valid = times[index]
    tol = 1e-9 * max(1.0, float(np.abs(times).max()))
    left = np.searchsorted(t_valid, grid + tol, side="right") - 1
    inside = (left >= 0) & (grid <= t_valid[-1] + tol)
    exact = inside & (np.abs(grid - t_valid[np.clip(left, 0, None)]) <= tol)
    right = np.clip(left + 1, 0, index.size - 1)
    left_c = np.clip(left, 0, index.size - 1)
    span = t_valid[right] - t_valid[left_c]
    bridged = inside & ~exact & (span <= max_gap_s + tol)
    usable = exact | bridged
    if regular:
        grid_index = np.arange(len(grid))
        out[valid] = values[valid]
        for d in range(values.shape[1]):
            out[bridged, d] = np.interp(grid_index[bridged], index, values[index, d])
    else:
        for d in range(values.shape[1]):
            column = np.interp(grid, t_valid, values[index, d])
            out[usable, d] = column[usable]
    # A bracketing pair that is not consecutive in the input spans missing samples.
    across = (index[right] - index[left_c]) > 1
    filled = bridged & across
    long_runs = []
    for a, b in _runs(inside & ~usable):
        long_runs.append((a, b, float(span[a])))
    missing_runs = _runs(~valid[index[0] : index[-1] + 1])
    short = 0
    for a, b in missing_runs:
        before, after = index[0] + a - 1, index[0] + b
        if times[after] - times[before] <= max_gap_s + tol:
            short += 1
    return out, filled, long_runs, short


def _checked(tracking: Tracking, joints: Sequence[str] | None, empty: set[str]) -> list[str]:
    if joints is not None:
        names = [str(j) for j in joints]
        for name in names:
            tracking.index(name)
        return names
    roles = resolve_joints(tracking.joint_names, tracking.format)
    arm = [roles[r] for r in ARM_ROLES if r in roles and roles[r] not in empty]
    return list(dict.fromkeys(arm)) or [n for n in tracking.joint_names if n not in empty]


def clean(
    tracking: Tracking,
    *,
    rate_hz: float | None = None,
    min_confidence: float = 0.3,
    max_gap_s: float = 0.2,
    repair_glitches: bool = True,
    glitch_threshold: float | None = None,
    glitch_window: int = 3,
    smooth: str | None = None,
    smooth_window: int = 7,
    smooth_order: int = 2,
    joints: Sequence[str] | None = None,
    trim: bool = True,
) -> tuple[Tracking, CleaningReport]:
    """Clean a recording: gaps, glitches, timing, optional smoothing; count every change.

    Parameters
    ----------
    tracking : Tracking
        The recording as read.
    rate_hz : float, optional
        Frame rate of the cleaned recording; default ``tracking.fps``.
    min_confidence : float
        Samples with lower confidence become gaps (formats with confidence only); default
        0.3, the level below which OpenPose and MediaPipe points are usually off the body.
    max_gap_s : float
        Longest gap bridged by linear interpolation, in seconds (default 0.2 s, 6 frames at
        30 fps). Longer gaps stay NaN and are reported.
    repair_glitches : bool
        Detect and repair outliers (default True).
    glitch_threshold : float, optional
        Distance from the window median, in the data's units, beyond which a sample is a
        glitch; default half the median shoulder width (or an eighth of the skeleton's
        size when there are no shoulders).
    glitch_window : int
        Half-width of the median window, in samples (default 3: excursions of up to 3
        samples are caught).
    smooth : {None, "savgol", "moving_average", "ema"}
        Optional smoothing filter (default None).
    smooth_window : int
        Filter window in frames, odd (default 7).
    smooth_order : int
        Polynomial degree for ``"savgol"`` (default 2).
    joints : sequence of str, optional
        Joints that decide trimming and pieces; default the arm joints (shoulders, elbows,
        wrists, hands) the format's mapping finds, else all joints.
    trim : bool
        Drop leading and trailing frames where a checked joint is missing (default True).

    Returns
    -------
    cleaned : Tracking
        The cleaned recording on a constant-rate grid; long gaps are NaN.
    report : CleaningReport
        Every change, counted.

    Raises
    ------
    ParameterError
        A parameter out of range, an unknown filter, an even window, or an unknown joint.

    Examples
    --------
    >>> import numpy as np
    >>> from primimit.io import Tracking, clean
    >>> t = np.arange(10) / 10.0
    >>> positions = np.stack([np.c_[t, t], np.c_[t, -t]], axis=1)  # two wrists
    >>> positions[4, 0] = np.nan                                    # one dropped sample
    >>> rec = Tracking(positions, t, 10.0, ("LWrist", "RWrist"), "px", "demo", "openpose")
    >>> cleaned, report = clean(rec)
    >>> report.short_gaps, report.interpolated_samples, report.long_gaps
    (1, 1, ())
    >>> float(cleaned.positions[4, 0, 0])
    0.4
    """
    rate = check_positive(rate_hz if rate_hz is not None else tracking.fps, "rate_hz")
    min_confidence, max_gap_s = _checked_options(
        min_confidence, max_gap_s, smooth, smooth_window, smooth_order, glitch_window
    )
    positions, masked = _masked(
        tracking, min_confidence, repair_glitches, glitch_threshold, glitch_window
    )
    times = tracking.timestamps_s
    n_in, n_joints, _ = positions.shape
    grid, regular = _output_grid(times, rate, n_joints, positions.shape[2])
    out, filled, raw_gaps, short = _on_grid(times, positions, grid, max_gap_s, regular)

    empty = {tracking.joint_names[j] for j in range(n_joints) if not np.isfinite(out[:, j]).any()}
    checked = _checked(tracking, joints, empty)
    checked_index = [tracking.index(n) for n in checked]
    complete = np.asarray(np.asarray(np.isfinite(out[:, checked_index]).all(axis=2)).all(axis=1))
    n_grid = len(grid)
    first, last = _kept_span(complete) if trim else (0, n_grid)
    out, grid, filled, complete = (
        out[first:last],
        grid[first:last],
        filled[first:last],
        complete[first:last],
    )

    confidence = None
    if tracking.confidence is not None:
        confidence = np.zeros(out.shape[:2])
        for j in range(n_joints):
            confidence[:, j] = np.interp(grid, times, tracking.confidence[:, j])
    smoothing, lag_s = _smoothed(out, smooth, smooth_window, smooth_order, rate)

    nominal = 1.0 / rate
    annotations, dropped = _remap(tracking.annotations, grid, nominal)
    cleaned = Tracking(
        positions=out,
        timestamps_s=grid if len(grid) else np.zeros(0),
        fps=rate,
        joint_names=tracking.joint_names,
        units=tracking.units,
        source=tracking.source,
        format=tracking.format,
        confidence=confidence,
        annotations=annotations,
        frame_size=tracking.frame_size,
    )
    steps = np.diff(times)
    report = CleaningReport(
        source=tracking.source,
        n_frames_in=n_in,
        n_frames_out=len(grid),
        rate_hz=rate,
        resampled=not regular,
        irregular_steps=int(((steps < 0.5 * nominal) | (steps > 1.5 * nominal)).sum()),
        max_step_s=float(steps.max()) if steps.size else 0.0,
        untracked_frames=masked.untracked,
        missing_samples=masked.missing,
        low_confidence_samples=masked.low_confidence,
        glitches=masked.glitches,
        short_gaps=short,
        interpolated_samples=int(filled.sum()),
        long_gaps=_long_gaps(raw_gaps, first, len(grid), tracking.joint_names),
        trimmed_leading_frames=first,
        trimmed_trailing_frames=n_grid - last,
        pieces=tuple((a, b - 1) for a, b in _runs(complete)),
        empty_joints=tuple(n for n in tracking.joint_names if n in empty),
        checked_joints=tuple(checked),
        smoothing=smoothing,
        smoothing_lag_s=lag_s,
        dropped_annotations=dropped,
    )
    return cleaned, report


def _on_grid(
    times: FloatArray, positions: FloatArray, grid: FloatArray, max_gap_s: float, regular: bool
) -> tuple[FloatArray, np.ndarray, list[tuple[int, int, int, float]], int]:
    """Every joint on the output grid, gaps up to ``max_gap_s`` bridged.

    Returns the positions, which samples were filled, the gaps left open as ``(joint, first,
    end, span_s)`` on the grid, and how many short gaps were bridged.
    """
    n_joints = positions.shape[1]
    out = np.full((len(grid), n_joints, positions.shape[2]), np.nan)
    filled = np.zeros((len(grid), n_joints), dtype=bool)
    raw_gaps: list[tuple[int, int, int, float]] = []
    short = 0
    for j in range(n_joints):
        column, was_filled, long_runs, n_short = _fill(
            times, positions[:, j], grid, max_gap_s, regular
        )
        out[:, j], filled[:, j] = column, was_filled
        short += n_short
        raw_gaps.extend((j, a, b, span) for a, b, span in long_runs)
    return out, filled, raw_gaps, short


def _kept_span(complete: np.ndarray) -> tuple[int, int]:
    """The frames ``[first, last)`` from the first complete frame to the last one."""
    hits = np.flatnonzero(complete)
    return (int(hits[0]), int(hits[-1]) + 1) if hits.size else (0, 0)


def _checked_options(
    min_confidence: float,
    max_gap_s: float,
    smooth: str | None,
    smooth_window: int,
    smooth_order: int,
    glitch_window: int,
) -> tuple[float, float]:
    """`clean`'s options checked; the confidence level and the longest bridged gap."""
    min_confidence = check_nonnegative(min_confidence, "min_confidence")
    if min_confidence > 1.0:
        raise ParameterError(
            f"min_confidence: expected a number in [0, 1], got {min_confidence!r}"
        )
    max_gap_s = check_nonnegative(max_gap_s, "max_gap_s")
    if smooth is not None:
        check_choice(smooth, "smooth", FILTERS)
        check_count(smooth_window, "smooth_window", minimum=3, maximum=_limits.WINDOW)
        if smooth_window % 2 == 0:
            raise ParameterError(
                f"smooth_window: expected an odd integer >= 3, got {smooth_window!r}"
            )
        if not isinstance(smooth_order, int) or not 0 <= smooth_order < smooth_window:
            raise ParameterError(
                f"smooth_order: expected an integer in [0, {smooth_window}), got {smooth_order!r}"
            )
    check_count(glitch_window, "glitch_window", minimum=1, maximum=_limits.WINDOW)
    return min_confidence, max_gap_s


@dataclass(frozen=True, slots=True)
class _Masked:
    """What `_masked` took out of a recording, counted for the report."""

    untracked: int
    missing: int
    low_confidence: int
    glitches: int


def _masked(
    tracking: Tracking,
    min_confidence: float,
    repair_glitches: bool,
    glitch_threshold: float | None,
    glitch_window: int,
) -> tuple[FloatArray, _Masked]:
    """The positions with every sample not to be trusted as NaN: missing, weak, glitches."""
    positions = tracking.positions.copy()
    present = np.isfinite(positions).all(axis=2)
    positions[~present] = np.nan
    untracked = int((~present.any(axis=1)).sum())
    missing = int((~present).sum())
    low = 0
    if tracking.confidence is not None:
        weak = present & ~(tracking.confidence >= min_confidence)
        low = int(weak.sum())
        positions[weak] = np.nan
    glitches = 0
    if repair_glitches:
        threshold = (
            check_positive(glitch_threshold, "glitch_threshold")
            if glitch_threshold is not None
            else 0.5 * _body_scale(tracking)
        )
        flagged = _glitches(positions, glitch_window, threshold)
        glitches = int(flagged.sum())
        positions[flagged] = np.nan
    return positions, _Masked(untracked, missing, low, glitches)


def _output_grid(
    times: FloatArray, rate: float, n_joints: int, n_dims: int
) -> tuple[FloatArray, bool]:
    """The cleaned recording's clock, and whether it is the input's own (no resampling).

    The grid's size comes from the file's clock and the caller's rate: it is bounded before
    it is allocated (one 3-year jump in a 60-line file asked for 22 GiB).
    """
    steps = np.diff(times)
    regular = bool(steps.size == 0 or np.all(np.abs(steps * rate - 1.0) <= 0.01))
    if regular:
        return times.copy(), True
    span_s = float(times[-1] - times[0])  # Python floats: an overflow is inf, not a warning
    frames_out = math.floor(span_s * rate + 1e-6) + 1.0 if span_s * rate < 2**62 else math.inf
    values_out = frames_out * n_joints * n_dims
    if not values_out <= _limits.VALUES:
        what = (
            f"rate_hz: resampling {span_s!r} s at {rate!r} Hz gives "
            f"{frames_out:.0f} frames of {n_joints} joints"
        )
        raise ParameterError(
            _limits.too_large(what, int(min(values_out, 2.0**63)), _limits.VALUES)
            + " (split the recording at its long pause, or pass a lower rate_hz)"
        )
    return times[0] + np.arange(int(frames_out)) / rate, False


def _smoothed(
    out: FloatArray, smooth: str | None, window: int, order: int, rate: float
) -> tuple[str, float]:
    """Smooth ``out`` in place, joint by joint; the filter's description and its lag in s."""
    if smooth is None:
        return "none", 0.0
    for j in range(out.shape[1]):
        out[:, j], _ = smooth_runs(out[:, j], smooth, window, order)
    lag_s = filter_lag_frames(smooth, window) / rate
    described = f"{smooth}(window={window}" + (f", order={order})" if smooth == "savgol" else ")")
    return described, lag_s


def _long_gaps(
    raw_gaps: list[tuple[int, int, int, float]],
    first: int,
    n_frames: int,
    joint_names: tuple[str, ...],
) -> tuple[Gap, ...]:
    """The gaps left open, on the trimmed grid's frames, in frame order."""
    gaps = []
    for j, a, b, span in raw_gaps:
        a, b = max(a - first, 0), min(b - first, n_frames)
        if a < b:
            gaps.append(Gap(joint_names[j], a, b - 1, span))
    gaps.sort(key=lambda g: (g.start_frame, g.joint))
    return tuple(gaps)


def _remap(
    annotations: tuple[Annotation, ...], grid: FloatArray, nominal_s: float
) -> tuple[tuple[Annotation, ...], int]:
    """Move annotations to the nearest cleaned frame; drop those outside its span."""
    kept = []
    for note in annotations:
        if not len(grid) or not grid[0] - nominal_s / 2 <= note.time_s <= grid[-1] + nominal_s / 2:
            continue
        frame = int(np.abs(grid - note.time_s).argmin())
        kept.append(dataclasses.replace(note, frame=frame))
    return tuple(kept), len(annotations) - len(kept)


def split_gaps(
    tracking: Tracking, *, joints: Sequence[str] | None = None, min_frames: int = 2
) -> list[Tracking]:
    """Cut a recording into the runs of frames in which every checked joint is present.

    Parameters
    ----------
    tracking : Tracking
        Normally a cleaned recording, whose remaining gaps are the long ones.
    joints : sequence of str, optional
        The joints that must be present; default the arm joints, as in `clean`.
    min_frames : int
        Shorter runs are dropped (default 2, the fewest that have a gradient).

    Returns
    -------
    list of Tracking
        The pieces, in order, each with its own annotations.

    Examples
    --------
    >>> import numpy as np
    >>> from primimit.io import Tracking, split_gaps
    >>> positions = np.zeros((6, 2, 2)); positions[2:4] = np.nan
    >>> rec = Tracking(positions, np.arange(6.0), 1.0, ("LWrist", "RWrist"), "px", "d", "openpose")
    >>> [piece.n_frames for piece in split_gaps(rec)]
    [2, 2]
    """
    empty = {
        n
        for j, n in enumerate(tracking.joint_names)
        if not np.isfinite(tracking.positions[:, j]).any()
    }
    index = [tracking.index(n) for n in _checked(tracking, joints, empty)]
    complete = np.asarray(
        np.asarray(np.isfinite(tracking.positions[:, index]).all(axis=2)).all(axis=1)
    )
    pieces = []
    for a, b in _runs(complete):
        if b - a < min_frames:
            continue
        notes = tuple(
            dataclasses.replace(n, frame=n.frame - a)
            for n in tracking.annotations
            if a <= n.frame < b
        )
        pieces.append(
            dataclasses.replace(
                tracking,
                positions=tracking.positions[a:b].copy(),
                timestamps_s=tracking.timestamps_s[a:b].copy(),
                confidence=None
                if tracking.confidence is None
                else tracking.confidence[a:b].copy(),
                annotations=notes,
            )
        )
    return pieces
