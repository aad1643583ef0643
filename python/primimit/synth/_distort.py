"""The paper's distortion of a motion (Sec. 6; DESIGN.md 3.10)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from typing import overload

import numpy as np

from .._common import limits as _limits
from .._common.arrays import ArrayLike, FloatArray
from .._common.validate import as_float_array, check_choice, check_nonnegative, check_seed
from ..errors import ShapeError
from ._motion import Motion

__all__ = ["DISTORTION_KINDS", "distort"]

DISTORTION_KINDS = ("uniform", "gaussian")
"""``"uniform"`` is the paper's; ``"gaussian"`` is the zero-mean variant."""


@overload
def distort(
    trajectory: Motion, level: float, *, seed: int | None = ..., kind: str = ...
) -> Motion: ...
@overload
def distort(
    trajectory: Mapping[str, ArrayLike], level: float, *, seed: int | None = ..., kind: str = ...
) -> dict[str, FloatArray]: ...
@overload
def distort(
    trajectory: ArrayLike, level: float, *, seed: int | None = ..., kind: str = ...
) -> FloatArray: ...


def distort(
    trajectory: Motion | Mapping[str, ArrayLike] | ArrayLike,
    level: float,
    *,
    seed: int | None = 0,
    kind: str = "uniform",
) -> Motion | dict[str, FloatArray] | FloatArray:
    r"""Add the paper's random offsets to every coordinate of every frame.

    .. math:: I_d(t) = d\,y(t) + I(t), \qquad y(t) \sim U[0, 1)

    drawn independently for each coordinate of each frame, ``d`` in the data's units
    (pixels for the synthetic performer). This noise has mean ``d / 2`` (a shift plus
    jitter): that is the paper's definition. ``kind="gaussian"`` instead adds zero-mean
    Gaussian noise with the same variance, standard deviation ``d / sqrt(12)``. NaN frames
    stay NaN.

    Parameters
    ----------
    trajectory : array of shape (n_frames, n_dims), mapping of such arrays, or Motion
        What to distort. A mapping (such as ``{"left": ..., "right": ...}``) is distorted
        key by key in sorted key order from one random stream; a Motion has all its joints
        distorted (so its end-points too) and its ground truth kept.
    level : float
        The distortion level ``d`` >= 0; 0 returns an unchanged copy.
    seed : int or None
        Seed of ``numpy.random.default_rng``.
    kind : {"uniform", "gaussian"}
        The paper's uniform offsets, or the zero-mean Gaussian variant.

    Returns
    -------
    Same type as ``trajectory``
        A distorted copy; the input is not modified.

    Raises
    ------
    ParameterError
        Negative or non-finite level, unknown kind, or non-numeric data.
    ShapeError
        An array that is not 2-d.

    References
    ----------
    O. C. Jenkins, M. J. Matarić and S. Weber. Primitive-based movement classification for
    humanoid imitation. Humanoids 2000, Sec. 6.

    Examples
    --------
    >>> import numpy as np
    >>> path = np.zeros((4, 2))
    >>> noisy = distort(path, 5.0, seed=0)
    >>> bool(((noisy >= 0.0) & (noisy < 5.0)).all())
    True
    >>> np.array_equal(distort(path, 5.0, seed=0), noisy)
    True
    """
    d = check_nonnegative(level, "level", maximum=_limits.NOISE)
    check_choice(kind, "kind", DISTORTION_KINDS)
    rng = np.random.default_rng(check_seed(seed))
    if isinstance(trajectory, Motion):
        return replace(trajectory, figure=_noisy(trajectory.figure, d, kind, rng, "trajectory"))
    if isinstance(trajectory, Mapping):
        return {
            key: _noisy(_as_2d(trajectory[key], f"trajectory[{key!r}]"), d, kind, rng, "")
            for key in sorted(trajectory)
        }
    return _noisy(_as_2d(trajectory, "trajectory"), d, kind, rng, "")


def _as_2d(value: ArrayLike, name: str) -> FloatArray:
    array = as_float_array(value, name)
    if array.ndim != 2:
        raise ShapeError(f"{name}: expected shape (n_frames, n_dims), got shape {array.shape}")
    return array


def _noisy(
    array: FloatArray, d: float, kind: str, rng: np.random.Generator, _name: str
) -> FloatArray:
    if kind == "uniform":
        noise = rng.random(array.shape)
    else:
        noise = rng.standard_normal(array.shape) / np.sqrt(12.0)
    return np.asarray(array + d * noise, dtype=np.float64)
