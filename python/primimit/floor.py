"""The calibrated mode's noise floor per stretch of a stream (``docs/modes.md``).

:func:`primimit.calibration.noise_floor` is one number per stream; Kinect's tracking noise
changes with the body's posture (a hand that rests quietly before a gesture wobbles while
the body crouches or kicks), so :func:`local_floor` raises the floor in the stretches that
are clearly noisier than the whole stream, and :func:`floored_path` zeroes the steps below
it before the decoding (``primimit._core.decode`` takes one scalar ``min_step``).
:func:`adaptive_path` widens the smoothing first where the stream's white jitter is large
against its movement (:func:`smoothing_width`).
"""

from __future__ import annotations

import numpy as np

from ._typing import FloatArray
from .calibration import (
    REST_FACTOR,
    SMOOTH_FRAMES,
    STEP_SIGMAS,
    _rest_floors,
    _white_floor,
    jitter,
    noise_floor,
    rest_run_steps,
    smooth,
)

__all__ = [
    "LOCAL_BLOCK",
    "LOCAL_RAISE",
    "SMOOTH_MAX",
    "SMOOTH_NOISE",
    "SMOOTH_QUANTUM",
    "adaptive_path",
    "floored_path",
    "local_floor",
    "smoothing_width",
]

LOCAL_BLOCK = 112
"""Steps of the decimated stream per stretch of :func:`local_floor` (at stride 2, 224
frames: 7.5 s at MSRC-12's 30 frames/s). Measured with :data:`LOCAL_RAISE` 1.5: 64 costs the
synthetic performer's pooled F1 at 0.7x 0.906 -> 0.891 (circular roof 0.81 -> 0.68: the
lowest tenth of 64 steps is too noisy an estimate) and at d = 5 0.901 -> 0.897; 96 costs
the training sweep at d = 1 0.838 -> 0.819; 112 and 128 leave every synthetic row as it was
and give MSRC-12 p01+p03 "duck" / "bow" / "kick" 80.8 / 70.4 / 80.8 and 80.3 / 70.0 /
80.8 % idle or none (73 / 67 / 76 % with the stream's floor alone; ``docs/modes.md``)."""

LOCAL_RAISE = 1.5
"""A stretch's own floor replaces the stream's where it is more than this many times as
large (:func:`local_floor`; 0 turns the local floor off).

The lowest tenth of 112 steps is a noisy estimate: on the synthetic performer (test and
training motions at d = 0 and 5, 0.7x and 1.4x: 112 stretches) a stretch's floor is up to
1.44 times its stream's (one of the training sweep's at d = 1: 1.61), on MSRC-12 p01+p03 it
is above 1.5 in 32 % of the stretches (posture changes the Kinect noise). Measured at
:data:`LOCAL_BLOCK` 112: 1.25 costs the training motion at d = 5 0.724 -> 0.704 (sweep at
d = 1 0.838 -> 0.800), 1.4 the sweep at d = 3 0.780 -> 0.761; 1.5 and 1.6 leave every
synthetic row as it was; p01+p03 "duck" / "bow" / "kick" are 80.8 / 72.2 / 83.4, 80.8 /
71.2 / 80.8, 80.8 / 70.4 / 80.8 and 77.2 / 70.3 / 80.8 % idle or none at 1.25, 1.4, 1.5
and 1.6. At
:data:`LOCAL_BLOCK` 96, 1.0 cost the training motion 0.86 -> 0.80 at d = 0."""


def local_floor(
    trajectory: FloatArray,
    *,
    smoothed: FloatArray | None = None,
    stride: int = 1,
    sigma_frames: float = SMOOTH_FRAMES,
    sigmas: float = STEP_SIGMAS,
    rest_factor: float = REST_FACTOR,
) -> FloatArray:
    """``min_step`` for each step of the stream read every ``stride``-th smoothed frame.

    The stream's :func:`~primimit.calibration.noise_floor`, raised in stretches that are
    noisier than the whole: the steps are cut into ``len // LOCAL_BLOCK`` stretches of
    equal length; a stretch whose own floor (the rest estimate of its steps, the white one
    of the whole stream) exceeds :data:`LOCAL_RAISE` times the stream's keeps its own, and
    the floors are interpolated linearly between the stretches' centres. A Kinect hand
    that rests quietly and then wobbles while the body moves (crouching, kicking) has a
    stream floor set by the quiet rest; the wobble's stretches get their own. Streams
    shorter than two stretches keep the stream's floor.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> quiet = np.cumsum(rng.normal(0, 0.05, (400, 2)), axis=0)
    >>> wobble = quiet[-1] + smooth(rng.normal(0, 3.0, (600, 2)), 1.5)
    >>> x = np.vstack([quiet, wobble])
    >>> f = local_floor(x, stride=2)
    >>> f.shape, bool(f[0] == noise_floor(x, stride=2)), bool(f[-1] > 3 * f[0])
    ((499,), True, True)
    """
    if smoothed is None:
        smoothed = smooth(trajectory, sigma_frames)
    x = np.asarray(smoothed, dtype=np.float64)[::stride]
    steps = np.sqrt(np.sum(np.diff(x, axis=0) ** 2, axis=1))
    return _local_floor(jitter(trajectory), steps, stride, sigma_frames, sigmas, rest_factor)[0]


def _local_floor(
    noise: float,
    steps: FloatArray,
    stride: int,
    sigma_frames: float = SMOOTH_FRAMES,
    sigmas: float = STEP_SIGMAS,
    rest_factor: float = REST_FACTOR,
) -> tuple[FloatArray, float]:
    """:func:`local_floor` given the decimated stream's step lengths; and the stream's floor."""
    n = steps.size
    white = _white_floor(noise, sigma_frames, sigmas, stride)
    if n == 0 or rest_factor <= 0:
        return np.full(n, white), white
    run = rest_run_steps(stride)
    whole = float(_rest_floors(steps[None, :], white, rest_factor, run)[0])
    count = n // LOCAL_BLOCK if LOCAL_RAISE > 0 else 0
    if count < 2:
        return np.full(n, whole), whole
    size = n // count
    own = _rest_floors(steps[: count * size].reshape(count, size), white, rest_factor, run)
    floors = np.where(own > LOCAL_RAISE * whole, own, whole)
    out: FloatArray = np.interp(np.arange(n) + 0.5, (np.arange(count) + 0.5) * size, floors)
    return out, whole


def floored_path(
    trajectory: FloatArray,
    smoothed: FloatArray,
    stride: int,
    sigma_frames: float = SMOOTH_FRAMES,
    *,
    noise: float | None = None,
) -> tuple[FloatArray, float]:
    """The stream read every ``stride``-th smoothed frame, steps below the local floor zeroed.

    Steps shorter than :func:`local_floor` are set to zero and the path is rebuilt as the
    running sum of the kept steps (gradients see differences only), for encoding with
    ``min_step`` 0. Also returns the stream's :func:`~primimit.calibration.noise_floor`
    (for steps of ``stride`` frames), for what takes one floor for the whole stream.
    ``smoothed`` is ``trajectory`` smoothed by ``sigma_frames``; ``noise`` is the stream's
    :func:`~primimit.calibration.jitter` if it is at hand.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.column_stack([np.arange(10.0), np.zeros(10)])
    >>> path, floor = floored_path(x, x, 2)
    >>> bool(np.allclose(path, x[::2])), floor  # noiseless: nothing is cut
    (True, 0.0)
    """
    y = np.asarray(smoothed, dtype=np.float64)[::stride]
    out: FloatArray = np.array(y)
    if y.shape[0] < 2:
        return out, noise_floor(
            trajectory, smoothed=smoothed, stride=stride, sigma_frames=sigma_frames
        )
    dy = np.diff(y, axis=0)
    steps = np.sqrt(np.sum(dy * dy, axis=1))
    sigma = jitter(trajectory) if noise is None else noise
    floors, whole = _local_floor(sigma, steps, stride, sigma_frames)
    dy[steps < floors] = 0.0
    np.cumsum(dy, axis=0, out=out[1:])
    out[1:] += y[0]
    return out, whole


SMOOTH_NOISE = 0.12
"""Relative jitter (:func:`smoothing_width`) above which the smoothing widens.

The synthetic performer's noiseless streams are at 0.03 to 0.15 (a resting arm up to 0.5),
at d = 5 at 0.12 to 0.35 (a resting arm 0.9), the training motion at d = 9 / 15 / 25 at
0.26 to 0.28 / 0.36 to 0.41 / 0.47 to 0.58; MSRC-12's 96 hand streams at 0.017 to 0.152.
Of 0.1, 0.12 and 0.15, 0.12 gave the training sweep at d = 15 0.80 (0.85, 0.78) and the six
test motions at d = 5 on performer seed 2 0.913 (0.916, 0.906); 0.15 cost seed 2 at d = 0
0.910 -> 0.906, and 0.1 widens Kinect hands from 0.117 rather than 0.141 (three MSRC-12
streams at 0.12; ``docs/modes.md``)."""

SMOOTH_MAX = 3.0
"""The widest smoothing (frames). Smoothing every stream by 3 frames gave the training
sweep at d = 15 its best F1 (0.83, against 0.76 at 2 and 2.5 and 0.81 at 4) but cost the
six test motions at 1.4x 0.927 -> 0.800: a wide Gaussian blurs fast strokes' turns."""

SMOOTH_QUANTUM = 0.25
"""Widths are rounded to multiples of this (frames), so that streams share banks."""


def smoothing_width(trajectory: FloatArray, path: FloatArray, noise: float | None = None) -> float:
    """The Gaussian width (frames) that a stream's white jitter asks for.

    ``path`` is the stream smoothed by :data:`~primimit.calibration.SMOOTH_FRAMES`, read
    every ``stride``-th frame, steps below the floor zeroed (:func:`floored_path`). Its
    relative jitter ``r`` is :func:`~primimit.calibration.jitter` over the median of the
    path's non-zero steps: the tracker's noise against the movement's own speed, free of
    units and of how long the stream rests. The width is ``SMOOTH_FRAMES sqrt(r /
    SMOOTH_NOISE)``, rounded to :data:`SMOOTH_QUANTUM`, between ``SMOOTH_FRAMES`` and
    :data:`SMOOTH_MAX`: a noisier stream is smoothed more, since its steps' directions are
    noise at the light smoothing, and a still one keeps the light smoothing. The jitter is
    the stream's median (``noise`` if it is at hand): a tracker whose noise changes within
    a stream gets the width of the majority of its frames.

    Examples
    --------
    >>> import numpy as np
    >>> from primimit.calibration import smooth
    >>> t = np.arange(600.0)
    >>> x = np.column_stack([60 * np.cos(t / 20), 60 * np.sin(t / 20)])
    >>> noisy = x + np.random.default_rng(0).normal(0, 1.5, x.shape)
    >>> [smoothing_width(y, floored_path(y, smooth(y), 2)[0]) for y in (x, noisy)]
    [1.5, 2.0]
    """
    y = np.asarray(path, dtype=np.float64)
    steps = np.sqrt(np.sum(np.diff(y, axis=0) ** 2, axis=1)) if y.shape[0] > 1 else y[:0, 0]
    moving = steps[steps > 0]
    if moving.size == 0:
        return SMOOTH_FRAMES
    relative = (jitter(trajectory) if noise is None else noise) / float(np.median(moving))
    width = SMOOTH_FRAMES * np.sqrt(relative / SMOOTH_NOISE)
    width = np.round(width / SMOOTH_QUANTUM) * SMOOTH_QUANTUM
    return float(np.clip(width, SMOOTH_FRAMES, SMOOTH_MAX))


def adaptive_path(
    trajectory: FloatArray, stride: int
) -> tuple[float, FloatArray, FloatArray, float]:
    """The stream smoothed by its own :func:`smoothing_width`, read for the decoding.

    Returns the width, the smoothed stream, its :func:`floored_path` (every ``stride``-th
    frame, steps below the local floor zeroed) and the stream's floor, all for that width
    (the floor's white estimate is for jitter smoothed by it).

    Examples
    --------
    >>> import numpy as np
    >>> x = np.column_stack([np.arange(50.0), np.zeros(50)])
    >>> width, smoothed, path, floor = adaptive_path(x, 2)
    >>> width, path.shape, floor
    (1.5, (25, 2), 0.0)
    """
    noise = jitter(trajectory)
    smoothed = smooth(trajectory)
    path, floor = floored_path(trajectory, smoothed, stride, noise=noise)
    width = smoothing_width(trajectory, path, noise)
    if width > SMOOTH_FRAMES:
        smoothed = smooth(trajectory, width)
        path, floor = floored_path(trajectory, smoothed, stride, width, noise=noise)
    return width, smoothed, path, floor
