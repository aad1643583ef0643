"""Timing profiles: how far along its path a movement is at each instant.

A profile maps normalised time ``tau`` in [0, 1] to normalised path progress ``s`` in
[0, 1], monotonically, with ``s(0) = 0`` and ``s(1) = 1``. Hand paths are evaluated at
``s``, so the profile sets the speed along the path and nothing else.

Discrete strokes (a reach, one circle, one figure-eight lobe) use the minimum-jerk profile
of Flash and Hogan (1985), the paper's reference 13: the smoothest rest-to-rest movement,
with a bell-shaped speed whose peak is 1.875 times the mean. Continuous cyclic movements
(several circles in a row) use a *ramped* profile: minimum-jerk acceleration over the
first and last ``ramp`` fraction of the time and constant speed in between, so the hand
does not stop at every turn.
"""

from __future__ import annotations

import numpy as np

from .._common.arrays import FloatArray

__all__ = ["PROFILES", "minimum_jerk", "profile", "ramped"]

PROFILES = ("minimum_jerk", "ramped")
"""Names of the timing profiles."""


def minimum_jerk(tau: FloatArray) -> FloatArray:
    r"""Minimum-jerk progress for normalised time ``tau``.

    .. math:: s(\tau) = 10\tau^3 - 15\tau^4 + 6\tau^5

    Parameters
    ----------
    tau : array of shape (n,)
        Normalised time; values outside [0, 1] are clipped.

    Returns
    -------
    array of shape (n,)
        Progress in [0, 1].

    References
    ----------
    T. Flash and N. Hogan. The coordination of arm movements: an experimentally confirmed
    mathematical model. Journal of Neuroscience 5(7):1688-1703, 1985.

    Examples
    --------
    >>> import numpy as np
    >>> minimum_jerk(np.array([0.0, 0.5, 1.0])).tolist()
    [0.0, 0.5, 1.0]
    """
    t = np.clip(tau, 0.0, 1.0)
    s = t * t * t * (10.0 + t * (-15.0 + 6.0 * t))
    return np.asarray(np.clip(s, 0.0, 1.0), dtype=np.float64)  # rounding can pass 1 by 1 ulp


def _smooth_integral(x: FloatArray) -> FloatArray:
    # Integral of the minimum-jerk progress 10x^3 - 15x^4 + 6x^5 from 0 to x.
    return np.asarray(x**4 * (2.5 + x * (-3.0 + x)), dtype=np.float64)


def ramped(tau: FloatArray, ramp: float) -> FloatArray:
    """Progress with smooth ramps of fraction ``ramp`` at each end and constant speed between.

    The speed rises along the minimum-jerk progress curve during the first ``ramp`` of the
    time, stays constant, and falls symmetrically during the last ``ramp``; progress is
    its integral, normalised so that ``s(1) = 1``.

    Parameters
    ----------
    tau : array of shape (n,)
        Normalised time; values outside [0, 1] are clipped.
    ramp : float
        Fraction of the time spent accelerating (and again decelerating), in (0, 0.5].

    Returns
    -------
    array of shape (n,)
        Progress in [0, 1].

    Examples
    --------
    >>> import numpy as np
    >>> s = ramped(np.linspace(0.0, 1.0, 5), 0.1)
    >>> bool(s[0] == 0.0 and abs(s[-1] - 1.0) < 1e-12 and abs(s[2] - 0.5) < 1e-12)
    True
    """
    t = np.clip(tau, 0.0, 1.0)
    r = float(ramp)
    area = 1.0 - r  # two ramps of area r/2 each plus the cruise 1 - 2r
    head = r * _smooth_integral(np.minimum(t, r) / r)
    cruise = np.clip(t - r, 0.0, 1.0 - 2.0 * r)
    tail_x = np.clip((t - (1.0 - r)) / r, 0.0, 1.0)
    # The falling speed is 1 - m(x) (m is antisymmetric), so its integral is x - F(x).
    tail = r * (tail_x - _smooth_integral(tail_x))
    return np.asarray(np.clip((head + cruise + tail) / area, 0.0, 1.0), dtype=np.float64)


def profile(name: str, tau: FloatArray, *, ramp: float = 0.1) -> FloatArray:
    """Evaluate the named timing profile (one of :data:`PROFILES`)."""
    if name == "minimum_jerk":
        return minimum_jerk(tau)
    return ramped(tau, ramp)
