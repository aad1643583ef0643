"""The calibrated mode's noise floor per stretch of a stream (``docs/modes.md``).

:func:`primimit.calibration.noise_floor` is one number per stream; Kinect's tracking noise
changes with the body's posture (a hand that rests quietly before a gesture wobbles while
the body crouches or kicks), so :func:`local_floor` raises the floor in the stretches that
are clearly noisier than the whole stream, and :func:`floored_path` zeroes the steps below
it before the decoding (``primimit._core.decode`` takes one scalar ``min_step``).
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
    noise_floor,
    rest_run_steps,
    smooth,
)

__all__ = ["LOCAL_BLOCK", "LOCAL_RAISE", "floored_path", "local_floor"]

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
    >>> wobble = quiet[-1] + smooth(rng.normal(0, 3.0, (600, 2)), 3.0)
    >>> x = np.vstack([quiet, wobble])
    >>> f = local_floor(x, stride=2)
    >>> f.shape, bool(f[0] == noise_floor(x, stride=2)), bool(f[-1] > 3 * f[0])
    ((499,), True, True)
    """
    if smoothed is None:
        smoothed = smooth(trajectory, sigma_frames)
    x = np.asarray(smoothed, dtype=np.float64)[::stride]
    steps = np.sqrt(np.sum(np.diff(x, axis=0) ** 2, axis=1))
    return _local_floor(trajectory, steps, stride, sigma_frames, sigmas, rest_factor)[0]


def _local_floor(
    trajectory: FloatArray,
    steps: FloatArray,
    stride: int,
    sigma_frames: float = SMOOTH_FRAMES,
    sigmas: float = STEP_SIGMAS,
    rest_factor: float = REST_FACTOR,
) -> tuple[FloatArray, float]:
    """:func:`local_floor` given the decimated stream's step lengths; and the stream's floor."""
    n = steps.size
    white = _white_floor(trajectory, sigma_frames, sigmas, stride)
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
    trajectory: FloatArray, smoothed: FloatArray, stride: int
) -> tuple[FloatArray, float]:
    """The stream read every ``stride``-th smoothed frame, steps below the local floor zeroed.

    Steps shorter than :func:`local_floor` are set to zero and the path is rebuilt as the
    running sum of the kept steps (gradients see differences only), for encoding with
    ``min_step`` 0. Also returns the stream's :func:`~primimit.calibration.noise_floor`
    (for steps of ``stride`` frames), for what takes one floor for the whole stream.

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
        return out, noise_floor(trajectory, smoothed=smoothed, stride=stride)
    dy = np.diff(y, axis=0)
    steps = np.sqrt(np.sum(dy * dy, axis=1))
    floors, whole = _local_floor(trajectory, steps, stride)
    dy[steps < floors] = 0.0
    np.cumsum(dy, axis=0, out=out[1:])
    out[1:] += y[0]
    return out, whole
