"""How a performer's round shapes depart from the script: tilted planes and uneven speed.

Two optional effects (:class:`~primimit.synth.Variability` fields, both off by default):

* **Tilt.** A circle drawn in a plane tilted by ``tilt`` radians away from the image
  plane, about an axis in the image plane, reaches the camera as an ellipse: the path is
  compressed by ``cos(tilt)`` along the direction perpendicular to the tilt axis (aspect
  0.5 at 60 degrees). :func:`tilted` applies that to any path (a circle, an arc, a figure
  eight's two lobes, with one direction per action) about the shape's centre.
* **Uneven speed.** A real arm circle speeds up and slows down within each revolution.
  :func:`uneven` re-times a path of ``revolutions`` turns so that its phase advances at a
  rate ``1 + a cos(2 pi n s + phase)`` of its nominal rate, with ``a`` chosen so that the
  fastest to the slowest rate is ``ratio``. The rate averages to 1 over each revolution,
  so every revolution starts at the same instant as without it (the ground truth is
  unchanged) and the circle keeps its duration.

Both return the path unchanged when switched off, so the default motions stay
bit-identical.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from .._common.arrays import FloatArray

__all__ = ["PathFn", "speed_amplitude", "tilted", "uneven"]

PathFn = Callable[[FloatArray], FloatArray]
"""A hand path: progress ``s`` of shape (n,) in [0, 1] -> points of shape (n, 2), metres."""


def tilted(
    path: PathFn, center: tuple[float, float], *, cos_tilt: float, direction_rad: float
) -> PathFn:
    """Compress ``path`` by ``cos_tilt`` along ``direction_rad`` about ``center``.

    Parameters
    ----------
    path : callable
        The untilted path, ``s -> (n, 2)`` points in the shoulder frame (metres).
    center : tuple of float
        The fixed point of the projection (the shape's centre), metres.
    cos_tilt : float
        Cosine of the tilt of the drawing plane, in (0, 1]; 1 returns ``path`` itself.
    direction_rad : float
        Direction of the compression (perpendicular to the tilt axis), radians from
        "outward" toward "up".

    Returns
    -------
    callable
        The path as the camera sees it.

    Examples
    --------
    >>> import numpy as np
    >>> def ring(s):
    ...     return np.column_stack([np.cos(2 * np.pi * s), np.sin(2 * np.pi * s)])
    >>> seen = tilted(ring, (0.0, 0.0), cos_tilt=0.5, direction_rad=0.0)
    >>> seen(np.array([0.0, 0.25])).round(12).tolist()
    [[0.5, 0.0], [0.0, 1.0]]
    """
    if cos_tilt == 1.0:
        return path
    c = np.asarray(center, dtype=np.float64)
    u = np.array([math.cos(direction_rad), math.sin(direction_rad)])
    shrink = 1.0 - cos_tilt

    def seen(s: FloatArray) -> FloatArray:
        p = path(s) - c
        along = p @ u
        return np.asarray(c + p - shrink * along[:, None] * u, dtype=np.float64)

    return seen


def speed_amplitude(ratio: float) -> float:
    """Relative amplitude ``a`` of the rate ``1 + a cos(.)`` whose max/min is ``ratio``.

    Examples
    --------
    >>> speed_amplitude(1.0), round(speed_amplitude(10.0), 6)
    (0.0, 0.818182)
    """
    return (ratio - 1.0) / (ratio + 1.0)


def uneven(path: PathFn, *, revolutions: int, ratio: float, phase_rad: float) -> PathFn:
    r"""Re-time a path of ``revolutions`` turns so its speed varies ``ratio`` times per turn.

    .. math::

        w(s) = s + \frac{a}{2 \pi n} \left(\sin(2 \pi n s + \varphi) - \sin\varphi\right),
        \qquad a = \frac{r - 1}{r + 1}

    so ``w' = 1 + a cos(2 pi n s + phi)`` lies in ``[1 - a, 1 + a]`` (max/min ``r``),
    ``w`` is increasing and ``w(k / n) = k / n`` for every whole turn ``k``.

    Parameters
    ----------
    path : callable
        The evenly timed path, ``s -> (n, 2)`` points.
    revolutions : int
        Number of full turns the path makes over ``s`` in [0, 1].
    ratio : float
        Fastest over slowest rate of phase advance, >= 1; 1 returns ``path`` itself.
    phase_rad : float
        Where in each turn the rate peaks (``phi`` above), radians.

    Returns
    -------
    callable
        The re-timed path: same points, same turn boundaries, uneven speed.

    Examples
    --------
    >>> import numpy as np
    >>> def line(s):
    ...     return np.column_stack([s, 0.0 * s])
    >>> warped = uneven(line, revolutions=2, ratio=10.0, phase_rad=1.0)
    >>> warped(np.array([0.0, 0.5, 1.0]))[:, 0].round(12).tolist()
    [0.0, 0.5, 1.0]
    """
    if ratio == 1.0:
        return path
    a = speed_amplitude(ratio)
    omega = 2.0 * math.pi * revolutions
    offset = math.sin(phase_rad)

    def warped(s: FloatArray) -> FloatArray:
        w = s + (a / omega) * (np.sin(omega * s + phase_rad) - offset)
        return path(np.clip(w, 0.0, 1.0))

    return warped
