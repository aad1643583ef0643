"""Unit gradients of a trajectory (Eq. 1 of Jenkins, Matarić and Weber 2000)."""

from __future__ import annotations

import numpy as np

from .. import _core
from .._common.arrays import ArrayLike, FloatArray
from .._common.validate import as_trajectory, check_nonnegative

__all__ = ["encode"]

RANGE = 1e100
"""Largest coordinate magnitude (and inverse of the smallest) used as given by the
decoder and by matching; beyond it a trajectory is rescaled (:func:`in_range`),
since its squared steps would over- or underflow."""


def encode(trajectory: ArrayLike, *, min_step: float = 0.0) -> FloatArray:
    r"""Unit gradients of a trajectory, the paper's encoding of movement.

    .. math::

        E(t) = \frac{M(t+1) - M(t)}{\lVert M(t+1) - M(t) \rVert}, \qquad t = 0 \dots T-2

    A step shorter than ``min_step`` (and any step of length exactly zero) becomes the zero
    vector, meaning "no motion"; the result is never NaN.

    Parameters
    ----------
    trajectory : array_like of shape (n_frames, n_dims)
        Positions, ``n_dims`` 2 or 3, at least two frames, finite. Any units (pixels or
        metres): the gradients are dimensionless.
    min_step : float, default 0.0
        Steps shorter than this (in the trajectory's units) count as still.

    Returns
    -------
    ndarray of shape (n_frames - 1, n_dims)
        Unit (or zero) gradients, float64.

    Raises
    ------
    ShapeError
        Wrong number of dimensions, ``n_dims`` not 2 or 3, or fewer than two frames.
    ParameterError
        Non-numeric or non-finite input (the message names the first bad frame), or a
        negative ``min_step``.

    Examples
    --------
    >>> import primimit
    >>> primimit.encode([[0, 0], [3, 4], [3, 4], [3, 2]])
    array([[ 0.6,  0.8],
           [ 0. ,  0. ],
           [ 0. , -1. ]])
    """
    checked = as_trajectory(trajectory)
    step = check_nonnegative(min_step, "min_step")
    return _core.encode(checked, step)


def in_range(x: FloatArray) -> tuple[FloatArray, float]:
    """Scale a finite trajectory by a power of two so its squared steps stay in range.

    Returns the trajectory and the factor. Coordinates up to ``RANGE`` in magnitude (and
    down to its inverse) are left as they are (factor 1); beyond, squared steps would over-
    or underflow. Whatever depends only on ratios of lengths (the decoder,
    matching) gives the same result on the scaled trajectory: a power of two scales every
    float operation exactly.
    """
    largest = float(np.max(np.abs(x)))
    if largest == 0.0 or 1.0 / RANGE <= largest <= RANGE:
        return x, 1.0
    # At most 2**1023, the largest power of two a double holds: a subnormal largest value
    # (1e-318) asked for 2**1056, an infinite factor, and NaN wherever it met a zero.
    factor = float(2.0 ** min(-np.floor(np.log2(largest)), 1023.0))
    return x * factor, factor
