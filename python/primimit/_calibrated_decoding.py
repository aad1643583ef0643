"""The calibrated mode's decoding of one stream (``classify(..., mode="calibrated")``).

:func:`decode_calibrated` splits the stream at NaN gaps and decodes each finite run: the
smoothed stream, read every :data:`~primimit.calibration.STRIDE`-th frame with steps below
the local noise floor zeroed (:mod:`primimit.floor`), is explained by the non-overlapping
windows of the duration bank with the largest total chance-calibrated gain
(``primimit._core.decode``, a window between two stops paying less:
:func:`~primimit.calibration.boundary_costs`); loops take over the windows that go on
turning their way (:mod:`primimit.turns`), and windows of one description merge
(:func:`~primimit.validation.merge_windows`). Validation is the caller's
(``primimit.classification``, :func:`~primimit.validation.local_valid`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from . import _core
from . import calibration as cal
from ._options import StreamOptions, check_stream, finite_runs
from ._typing import ArrayLike, FloatArray
from .classification import Responses, _Decoded, respond
from .encoding import in_range
from .errors import ParameterError
from .floor import floored_path
from .primitives import PrimitiveSet
from .turns import continue_loops
from .validation import MERGE_GAP, merge_windows

__all__ = ["decode_calibrated"]


def decode_calibrated(
    trajectory: ArrayLike, primitives: PrimitiveSet, options: StreamOptions
) -> _Decoded:
    """The calibrated mode's Q, L and (unvalidated) segment table, NaN gaps split."""
    checked, pieces, opts = _check_options(trajectory, primitives, options)
    n = checked.shape[0] - 1
    best = np.full(n, -1, dtype=np.int64)
    response = np.zeros(n)
    idle = np.zeros(n, dtype=bool)
    matrix = np.zeros((len(primitives), n)) if opts["keep_responses"] else None
    columns: list[list[npt.NDArray[Any]]] = [[], [], [], [], []]
    for a, b in pieces:
        if b - a <= cal.STRIDE:
            # fewer than two decimated positions: no gradient to explain (Q = -1, as the
            # paper mode leaves a run too short for any description)
            continue
        x, factor = in_range(checked[a:b])
        piece = _decode_piece(x, primitives, dict(opts, min_step=opts["min_step"] * factor))
        best[a : b - 1], response[a : b - 1] = piece.responses.best, piece.responses.best_response
        idle[a : b - 1] = piece.idle
        if matrix is not None and piece.responses.responses is not None:
            matrix[:, a : b - 1] = piece.responses.responses
        t = piece.table
        for column, key in zip(
            columns, ("start", "end", "index", "weight", "length"), strict=True
        ):
            column.append(t[key] + (a if key in ("start", "end") else 0))
    keys = ("start", "end", "index", "weight", "length")
    dtypes = (np.int64, np.int64, np.int64, np.float64, np.int64)
    table = {
        k: np.concatenate(c).astype(dt) if c else np.zeros(0, dtype=dt)
        for k, c, dt in zip(keys, columns, dtypes, strict=True)
    }
    return _Decoded(Responses(best, response, matrix), table, idle)


def _decode_piece(x: FloatArray, primitives: PrimitiveSet, opts: dict[str, Any]) -> _Decoded:
    """Decode one finite run of frames (at least two)."""
    stride = cal.STRIDE
    bank = cal.duration_bank(primitives, stride=stride)
    allowed = np.ones(len(bank.gradients), dtype=bool)
    if opts["competing"] is not None:
        allowed = np.isin(bank.owner, [*opts["competing"], -1])
    smoothed = cal.smooth(x)
    # a step of the decimated stream spans `stride` frames: a per-frame min_step scales;
    # else steps below the local floor are zeroed in the path (`floor`: the stream's)
    path, step = smoothed[::stride], opts["min_step"] * stride
    path, floor = (path, step) if step > 0 else floored_path(x, smoothed, stride)
    chosen = np.flatnonzero(allowed)
    starts, which, gains = _core.decode(
        np.ascontiguousarray(path),
        [bank.gradients[i] for i in chosen],
        np.ascontiguousarray(bank.chance[chosen]),
        cal.KAPPA,
        cal.PENALTY / stride,
        float(step),
        opts["kernel"],
        int(opts["threads"]),
        # stops are read on the smoothed stream against its one floor (as measured)
        cal.boundary_costs(np.ascontiguousarray(smoothed[::stride]), still=float(floor)),
    )
    which = chosen[which]
    starts, lengths, gains = starts * stride, bank.lengths[which] * stride, gains * stride
    starts, owner, lengths = continue_loops(
        smoothed, starts, bank.owner[which], lengths, MERGE_GAP, floor / stride
    )
    n = x.shape[0] - 1
    # every decoded window's gradients, in order (windows are disjoint)
    covered = np.repeat(starts, lengths) + (
        np.arange(int(lengths.sum())) - np.repeat(np.cumsum(lengths) - lengths, lengths)
    )
    best = np.full(n, -1, dtype=np.int64)
    best[covered] = np.repeat(owner, lengths)
    response = np.zeros(n)
    response[covered] = np.repeat(gains / lengths, lengths)
    idle = np.zeros(n, dtype=bool)
    idle[covered] = np.repeat(owner < 0, lengths)
    matrix = None
    if opts["keep_responses"]:
        # Eq. 5 divided by each description's chance response l / sqrt(mu).
        factors = np.sqrt(cal.chance_levels(primitives.gradients)) / np.asarray(primitives.lengths)
        matrix = respond(
            smoothed, primitives, min_step=floor / stride, keep_responses=True, scales=factors
        ).responses
    keep = owner >= 0
    table = merge_windows(starts[keep], owner[keep], gains[keep], lengths[keep], MERGE_GAP)
    return _Decoded(Responses(best, response, matrix), table, idle)


def _check_options(
    trajectory: ArrayLike, primitives: PrimitiveSet, options: StreamOptions
) -> tuple[FloatArray, list[tuple[int, int]], dict[str, Any]]:
    """Validate the calibrated mode's inputs; the finite runs of at least two frames."""
    stream = check_stream(trajectory, primitives, options)
    if options.scales is not None:
        raise ParameterError('scales: calibrated mode sets its own; use mode="paper"')
    pieces = finite_runs(stream.trajectory)
    opts = {
        "competing": stream.competing,
        "keep_responses": options.keep_responses,
        "min_step": stream.min_step,
        "kernel": options.kernel,
        "threads": stream.threads,
    }
    return stream.trajectory, pieces, opts
