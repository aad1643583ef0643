"""Cheaper segment ends where the movement stops: the calibrated decoding's boundary costs.

The calibrated mode charges each decoded window a ``penalty`` (``primimit.calibration.PENALTY``)
times the larger :func:`boundary_costs` factor of its two ends: full where the movement goes on
at speed (mid-circle) or starts from rest, down to :data:`BOUNDARY_FLOOR` where it stops or
reverses between two fast stretches (one stroke ends and the next begins). Short fast
strokes (a line of 7 frames is 3 gradients at stride 2, whose best gain ``3 - penalty`` is
0) can pay for themselves; a chain of arcs round a circle cannot. ``docs/modes.md``,
"Cheaper windows between two stops", has the measurements.
"""

from __future__ import annotations

import numpy as np

from ._typing import FloatArray
from .errors import ParameterError

__all__ = ["BOUNDARY_FLOOR", "BOUNDARY_MOTION", "BOUNDARY_WINDOW", "boundary_costs"]

BOUNDARY_WINDOW = 3
"""Steps on each side of a gradient position (of the decimated stream) that
:func:`boundary_costs` compares its speed with (3 steps of 2 frames: a line of the test
motions performed 1.4x as fast lasts 7 to 10 frames).

Measured with :data:`BOUNDARY_MOTION` 3 and :data:`BOUNDARY_FLOOR` 0.5 (synthetic
performer, pooled F1 at 1.4x; d = 0, d = 5 and 0.7x do not move): 2 steps 0.907, 3 and 4
steps 0.911 (4: MSRC-12 p01+p03 "bow" 66.1 % idle or none against 66.6 %, "push right"
line 88.2 % of primitive frames against 89.0 %)."""

BOUNDARY_MOTION = 3.0
"""A stop counts only between stretches faster than this many noise floors.

:func:`boundary_costs` takes the speed at a stop to be at least this many noise floors, so
a stop is as cheap as :data:`BOUNDARY_FLOOR` only between stretches at least
``BOUNDARY_MOTION / BOUNDARY_FLOOR`` = 6 floors fast (the synthetic performer's lines at
1.4x: 5 to 7). Kinect hands that "rest" make small back-and-forth moves; without this
rule their stops were as cheap as the performer's. Measured (pooled F1 at 1.4x; MSRC-12
p01+p03 "bow" / "duck" idle or none, against 0.881 and 67.4 / 72.7 % with one cost
everywhere): 0 gives 0.922 but 61 / 64 % (training d = 5 0.724 -> 0.744); 2: 0.918,
66.0 / 71.5 %; 2.5: 0.918, 66.4 / 72.3 % ("push right" line 89.0 -> 88.2 % of primitive
frames); 3: 0.911, 66.6 / 72.4 %; 4: 0.900, 66.9 / 72.7 %."""

BOUNDARY_FLOOR = 0.5
"""The least fraction of ``penalty`` a window pays (:func:`boundary_costs`).

With :data:`BOUNDARY_MOTION` 3 the floor is rarely reached: 0, 0.3, 0.5 and 0.7 give the
same synthetic F1 (pooled 1.4x 0.911) and MSRC-12 p01+p03 "bow" 66.4 to 66.6 % idle or
none. It bounds the discount on streams without noise (a floor of 0 would make a stroke
between two stops free); 1 is the uniform cost."""


def boundary_costs(
    positions: FloatArray,
    *,
    window: int = BOUNDARY_WINDOW,
    floor: float = BOUNDARY_FLOOR,
    still: float = 0.0,
    motion: float = BOUNDARY_MOTION,
) -> FloatArray:
    """Cost factor of a segment end at each gradient position: low where the movement stops.

    Position ``k`` lies between steps ``k - 1`` and ``k`` of ``positions``. Its speed is the
    shorter of those two steps (but at least ``motion`` times ``still``, the noise floor),
    compared with the slower side: the longest of the ``window`` steps before ``k`` and the
    longest of the ``window`` steps after it, whichever is shorter. The factor is that
    ratio, between ``floor`` and 1. It is 1 wherever the movement goes on through ``k``
    (accelerating, decelerating, at a peak of speed: a circle), where a rest begins or
    ends (one slow side) and where the movement around ``k`` is within ``motion`` noise
    floors of still; it falls towards ``floor`` only at a stop or a reversal between two
    stretches that both move fast (one stroke ends and the next begins). The decoding
    charges a window ``penalty`` times the larger factor of its two ends
    (``primimit._core.decode``), so a stroke from one stop to the next pays less than a
    piece cut out of a longer movement.

    Parameters
    ----------
    positions : array of shape (n + 1, n_dims)
        The (smoothed, decimated) stream the decoding reads.
    window : int
        Steps on each side (>= 1).
    floor : float
        Least factor, in [0, 1].
    still : float
        The stream's noise floor (a step shorter than it is no motion), >= 0.
    motion : float
        The speed at a stop counts as at least this many ``still`` steps.

    Returns
    -------
    ndarray of shape (n + 1,)
        Factors in ``[floor, 1]``.

    Examples
    --------
    >>> import numpy as np
    >>> there_and_back = np.c_[[0.0, 2, 4, 5, 5.2, 5, 4, 2, 0], np.zeros(9)]
    >>> boundary_costs(there_and_back, window=2, floor=0.1).round(2)
    array([1. , 1. , 1. , 1. , 0.2, 1. , 1. , 1. , 1. ])
    >>> boundary_costs(there_and_back, window=2, floor=0.1, still=0.2).round(2)
    array([1. , 1. , 1. , 1. , 0.6, 1. , 1. , 1. , 1. ])
    >>> a = np.linspace(0, 2 * np.pi, 13)
    >>> float(boundary_costs(np.c_[np.cos(a), np.sin(a)]).min().round(9))  # no stop
    1.0
    """
    if window < 1 or not 0.0 <= floor <= 1.0:
        raise ParameterError(f"window >= 1 and floor in [0, 1], got {window!r}, {floor!r}")
    x = np.asarray(positions, dtype=np.float64)
    n = x.shape[0] - 1
    if n < 1:
        return np.ones(max(n + 1, 0))
    steps = np.sqrt(np.sum(np.diff(x, axis=0) ** 2, axis=1))
    # position k: steps k - window .. k - 1 before it, k .. k + window - 1 after it
    padded = np.pad(steps, window, mode="edge")
    before = padded[: n + 1].copy()
    after = padded[2 * window - 1 : 2 * window + n].copy()
    for j in range(1, window):
        np.maximum(before, padded[j : j + n + 1], out=before)
        np.maximum(after, padded[2 * window - 1 - j : 2 * window - 1 - j + n + 1], out=after)
    here = np.maximum(
        np.minimum(padded[window - 1 : window + n], padded[window : window + n + 1]),
        motion * still,
    )
    side = np.minimum(before, after)
    ratio = np.divide(here, side, out=np.ones(n + 1), where=side > 0)
    out: FloatArray = np.clip(ratio, floor, 1.0)
    return out
