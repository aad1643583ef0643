"""Checks shared by every classifier mode: one stream's options, and its finite runs."""

from __future__ import annotations

import numpy as np

from ._typing import FloatArray
from ._validate import check_choice, check_nonnegative
from .errors import ParameterError, ShapeError
from .primitives import ARMS, PrimitiveSet

__all__ = ["KERNELS", "check_stream_options", "finite_runs"]

KERNELS = ("fast", "direct")
"""Response kernels: ``"fast"`` (correlation form, SIMD, threads) and ``"direct"`` (the
formula as written; the reference)."""


def check_stream_options(
    checked: FloatArray,
    primitives: PrimitiveSet,
    *,
    arm: str | None,
    arms: str,
    keep_responses: bool,
    min_step: float,
    kernel: str,
    threads: int,
) -> tuple[float, list[int] | None]:
    """Validate the options of classifying one coerced stream.

    Returns ``min_step`` as a float and, for ``arms="same"``, the indices of the
    descriptions that compete (None: all of them).
    """
    if checked.shape[1] != primitives.n_dims:
        raise ShapeError(
            f"trajectory: expected n_dims {primitives.n_dims} to match the primitive set,"
            f" got shape {checked.shape}"
        )
    step = check_nonnegative(min_step, "min_step")
    check_choice(kernel, "kernel", KERNELS)
    check_choice(arms, "arms", ("all", "same"))
    if arm is not None:
        check_choice(arm, "arm", ARMS)
    if isinstance(threads, bool) or not isinstance(threads, int | np.integer) or threads < 0:
        raise ParameterError(f"threads: expected an integer >= 0, got {threads!r}")
    if not isinstance(keep_responses, bool):
        raise ParameterError(f"keep_responses: expected a bool, got {keep_responses!r}")
    if arms != "same":
        return step, None
    if arm is None:
        raise ParameterError('arm: expected "left", "right" or "any" with arms="same"')
    competing = primitives.indices_for_arm(arm)
    if not competing:
        raise ParameterError(f"arm: the primitive set has no descriptions for {arm!r}")
    return step, competing


def finite_runs(trajectory: FloatArray) -> list[tuple[int, int]]:
    """Maximal runs ``[a, b)`` of frames without NaN, at least two frames long.

    Raises ParameterError when no frame is finite.
    """
    finite = np.isfinite(trajectory).all(axis=1)
    if not finite.any():
        raise ParameterError("trajectory: expected some finite frames, got only NaN")
    edges = np.flatnonzero(np.diff(np.r_[0, finite.astype(np.int8), 0]))
    return [
        (a, b)
        for a, b in zip(edges[::2].tolist(), edges[1::2].tolist(), strict=True)
        if b - a >= 2
    ]
