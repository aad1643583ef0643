"""Movement boundaries for learning: rests and speed minima of one hand stream.

The speed is the decoder's: the length of each smoothed step and the noise floor below
which a step is no motion, read by the same Rust estimator (``_core.stream_steps``,
``rust/decoder/prepare.rs``). A rest is a run of at least ``rest_frames`` steps at or
below the floor; inside the movement between rests, a speed minimum is a boundary when
it is deep against both of the peaks around it (its prominence, as a ratio). That is
Fod, Matarić and Jenkins' segmentation at zero-velocity crossings, read on the hand's
speed rather than on each joint angle, with the floor in place of their threshold.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from .. import _core
from .._common.arrays import FloatArray
from ._config import LearnConfig

__all__ = ["Cut", "cut_stream", "robust_extent", "smooth"]


@dataclass(frozen=True, slots=True)
class Cut:
    """One movement segment: its recording, stream, position frames and positions."""

    recording: int
    arm: str
    first_frame: int
    last_frame: int
    positions: FloatArray


def robust_extent(path: FloatArray) -> float:
    """The largest 2nd-to-98th percentile range of a coordinate (as the decoder's)."""
    finite = path[np.isfinite(path).all(axis=1)]
    if finite.shape[0] < 2:
        return 0.0
    low, high = np.percentile(finite, [2.0, 98.0], axis=0)
    return float(np.max(high - low))


def smooth(path: FloatArray, sigma_frames: float) -> FloatArray:
    """Gaussian smoothing along time, the kernel renormalised at the ends."""
    if sigma_frames <= 0.0 or path.shape[0] < 2:
        copied: FloatArray = path.copy()
        return copied
    radius = int(np.ceil(3.0 * sigma_frames))
    offsets = np.arange(-radius, radius + 1)
    kernel = np.exp(-0.5 * (offsets / sigma_frames) ** 2)
    weights = np.convolve(np.ones(path.shape[0]), kernel, mode="same")
    columns = [
        np.convolve(path[:, k], kernel, mode="same") / weights for k in range(path.shape[1])
    ]
    smoothed: FloatArray = np.column_stack(columns)
    return smoothed


def _runs(flags: np.ndarray) -> list[tuple[int, int]]:
    """Runs ``[a, b)`` of True in a boolean vector."""
    padded = np.concatenate([[False], flags, [False]])
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    return [(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def _minima(speed: FloatArray, ratio: float) -> list[int]:
    """Steps of ``speed`` that are minima deep against both neighbouring peaks.

    A minimum's peak on one side is the highest speed between it and the nearest lower
    minimum on that side (or the end): its prominence. It is a boundary when its speed is
    at most ``ratio`` times the lower of its two peaks.
    """
    n = speed.shape[0]
    if n < 3:
        return []
    inner = speed[1:-1]
    is_min = (inner <= speed[:-2]) & (inner < speed[2:])
    candidates = np.flatnonzero(is_min) + 1
    cuts = []
    for t in candidates.tolist():
        value = speed[t]
        left = speed[:t][::-1]
        lower = np.flatnonzero(left < value)
        left_peak = float(np.max(left[: lower[0]] if lower.size else left, initial=value))
        right = speed[t + 1 :]
        lower = np.flatnonzero(right < value)
        right_peak = float(np.max(right[: lower[0]] if lower.size else right, initial=value))
        if value <= ratio * min(left_peak, right_peak):
            cuts.append(t)
    return cuts


def cut_stream(
    stream: FloatArray, recording: int, arm: str, extent: float, config: LearnConfig
) -> tuple[list[Cut], bool]:
    """The movement segments of one hand stream (NaN rows split it into runs).

    Returns the segments and whether the hand moved at all: whether any piece of movement
    between boundaries spans ``config.min_noise`` noise standard deviations.
    ``extent`` is the recording's size (the largest of its streams' robust extents): a
    segment must span ``config.min_extent`` of it and ``config.min_noise`` noise standard
    deviations, and last ``config.min_frames`` frames.
    """
    finite: np.ndarray = np.asarray(np.isfinite(stream).all(axis=1))
    cuts: list[Cut] = []
    moved = False
    for a, b in _runs(finite):
        if b - a < 2:
            continue
        run = np.ascontiguousarray(stream[a:b])
        lengths, jitter, floor = _core.stream_steps(
            run, config.smoothing_frames, config.floor_sigmas
        )
        still: np.ndarray = np.asarray(lengths <= floor)
        rests = [(s, e) for s, e in _runs(still) if e - s >= config.rest_frames]
        moving = np.ones(lengths.shape[0], dtype=bool)
        for s, e in rests:
            moving[s:e] = False
        smoothed = smooth(run, config.smoothing_frames)
        for s, e in _runs(moving):
            bounds = [s, *(s + t for t in _minima(lengths[s:e], config.valley_ratio)), e]
            for first, last in itertools.pairwise(bounds):
                # steps first .. last - 1 move the hand from position first to position last
                piece = smoothed[first : last + 1]
                span = float(np.max(np.ptp(piece, axis=0)))
                above_noise = span >= config.min_noise * jitter and span > 0.0
                moved = moved or above_noise
                if (
                    above_noise
                    and last - first + 1 >= config.min_frames
                    and span >= config.min_extent * extent
                ):
                    cuts.append(Cut(recording, arm, a + first, a + last, piece))
    return cuts, moved
