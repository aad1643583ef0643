"""Checks shared by every classifier mode: one stream's options, and its finite runs."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._common import limits as _limits
from .._common.arrays import ArrayLike, FloatArray
from .._common.validate import as_trajectory, check_choice, check_count, check_nonnegative
from ..errors import ParameterError, ShapeError
from ..primitives import ARMS, PrimitiveSet

__all__ = ["KERNELS", "CheckedStream", "StreamOptions", "check_stream", "finite_runs"]

KERNELS = ("fast", "direct", "fast-scalar", "fast-avx2", "fast-avx512")
"""Response kernels: ``"fast"`` (correlation form, SIMD, threads) and ``"direct"`` (the
formula as written; the reference). ``"fast-<set>"`` forces the fast kernel onto one
instruction set, for benchmarks and tests (:func:`primimit._core.instruction_sets` lists
those this CPU runs; the others raise :class:`~primimit.ParameterError`). In decoder mode
they pick the Viterbi step's instruction set the same way (``"direct"``: scalar), every
choice giving the same bits."""


@dataclass(frozen=True, slots=True)
class StreamOptions:
    """The keyword options of classifying one stream, as passed (unchecked).

    Both modes take them; :func:`primimit.classify` documents each.
    """

    arm: str | None = None
    arms: str = "all"
    keep_responses: bool = False
    min_step: float = 0.0
    kernel: str = "fast"
    threads: int = 0
    nan: str = "raise"
    scales: ArrayLike | None = None


@dataclass(frozen=True, slots=True, eq=False)
class CheckedStream:
    """A coerced stream with the options that checking turns into other values.

    ``min_step`` is a float and ``threads`` an int; ``competing`` lists the descriptions
    that compete under ``arms="same"`` (None: all of them).
    """

    trajectory: FloatArray
    min_step: float
    threads: int
    competing: list[int] | None


def check_stream(
    trajectory: ArrayLike, primitives: PrimitiveSet, options: StreamOptions, *, copy: bool = True
) -> CheckedStream:
    """Coerce one stream (NaN rows allowed with ``nan="split"``) and validate its options.

    ``scales`` is left to the mode (only the paper's takes it).
    """
    if not isinstance(primitives, PrimitiveSet):
        raise ParameterError(f"primitives: expected a PrimitiveSet, got {type(primitives)}")
    check_choice(options.nan, "nan", ("raise", "split"))
    try:
        checked = as_trajectory(trajectory, allow_nan=options.nan == "split", copy=copy)
    except ParameterError:
        _explain_nan(trajectory, options.arm)
        raise
    step, competing = _check_stream_options(checked, primitives, options)
    return CheckedStream(checked, step, int(options.threads), competing)


def _explain_nan(trajectory: ArrayLike, arm: str | None) -> None:
    """Raise the error for NaN rows with nan="raise", if that was the trouble.

    A recording's tracker gaps the cleaning kept (primimit.pipeline keeps them as NaN) are
    the usual cause: say which stream and what to do.
    """
    values = as_trajectory(trajectory, allow_nan=True)  # raises for infinities as before
    gaps = np.flatnonzero(np.isnan(values).any(axis=1))
    which = f" ({arm} hand)" if arm is not None else ""
    raise ParameterError(
        f"trajectory{which}: expected finite values, got {values[gaps[0]].tolist()} at frame "
        f'{gaps[0]} ({gaps.size} frames with NaN, e.g. tracker gaps); nan="split" '
        "classifies each run of finite frames on its own"
    )


def _check_stream_options(
    checked: FloatArray, primitives: PrimitiveSet, options: StreamOptions
) -> tuple[float, list[int] | None]:
    arm, arms, threads = options.arm, options.arms, options.threads
    keep_responses = options.keep_responses
    if checked.shape[1] != primitives.n_dims:
        raise ShapeError(
            f"trajectory: expected n_dims {primitives.n_dims} to match the primitive set,"
            f" got shape {checked.shape}"
        )
    step = check_nonnegative(options.min_step, "min_step")
    check_choice(options.kernel, "kernel", KERNELS)
    check_choice(arms, "arms", ("all", "same"))
    if arm is not None:
        check_choice(arm, "arm", ARMS)
    check_count(threads, "threads", maximum=_limits.THREADS)  # 2**64 overflowed in Rust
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
