"""The calibrated mode's decoding of one stream (``classify(..., mode="calibrated")``).

:func:`decode_calibrated` splits the stream at NaN gaps and decodes each finite run: the
stream, smoothed as its jitter asks (:func:`~primimit.floor.adaptive_path`), read every
:data:`~primimit.calibration.STRIDE`-th frame with steps below
the local noise floor zeroed (:mod:`primimit.floor`), is explained by the non-overlapping
windows of the duration bank with the largest total chance-calibrated gain
(``primimit._core.decode``, a window between two stops paying less:
:func:`~primimit.calibration.boundary_costs`); a figure eight's lobes are decoded again
without the closed copies (:mod:`primimit.lobes`); a revolution drawn in pieces becomes one
circle (:mod:`primimit.revolutions`); loops take over the windows that go on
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
from .floor import adaptive_path
from .lobes import LOBE_GAP, closed_copies, lobe_spans
from .primitives import PrimitiveSet
from .revolutions import nearest_closed, revolution_runs
from .turns import continue_loops, decoded_turns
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
    # a step of the decimated stream spans `stride` frames: a per-frame min_step scales
    # (and keeps the light smoothing it was given for); else the stream is smoothed as its
    # jitter asks and steps below the local floor are zeroed (`floor`: the stream's)
    step = opts["min_step"] * stride
    if step > 0:
        width, smoothed = cal.SMOOTH_FRAMES, cal.smooth(x)
        path, floor = smoothed[::stride], step
    else:
        width, smoothed, path, floor = adaptive_path(x, stride)
    # the descriptions are smoothed as the stream is, so that their turns blur alike
    bank = cal.duration_bank(primitives, stride=stride, sigma_frames=width)
    allowed = np.ones(len(bank.gradients), dtype=bool)
    if opts["competing"] is not None:
        allowed = np.isin(bank.owner, [*opts["competing"], -1])
    # stops are read on the smoothed stream against its one floor (as measured)
    costs = cal.boundary_costs(np.ascontiguousarray(smoothed[::stride]), still=float(floor))
    starts, which, gains = _windows(path, bank, allowed, costs, step, opts)
    starts, which, gains = _unclose_lobes(
        smoothed, (starts, which, gains), (path, costs), bank, allowed, step, opts
    )
    starts, lengths, gains = starts * stride, bank.lengths[which] * stride, gains * stride
    owner = bank.owner[which]
    # the decoded windows' turns (3-D: and turn vectors), read by both steps below
    turns, vectors = decoded_turns(smoothed, starts, lengths, owner)
    loops = np.zeros(starts.size, dtype=bool)  # revolutions drawn in pieces
    # windows of descriptions with no closed copy (closed_copies marks every copy of a
    # closed description): one of them turning a loop is a candidate
    unclosed = (owner >= 0) & ~closed_copies(bank)[which]
    runs = revolution_runs(
        smoothed, starts, owner, lengths, MERGE_GAP, turns, vectors, floor / stride, unclosed
    )
    spans = [(starts[i] // stride, (starts[j] + lengths[j]) // stride) for i, j in runs]
    circles = nearest_closed(smoothed[::stride], np.asarray(spans), bank, allowed)
    for (first, last), circle in zip(runs, circles.tolist(), strict=True):
        if circle >= 0:
            owner[first : last + 1], loops[first : last + 1] = circle, True
    starts, owner, lengths = continue_loops(
        smoothed, starts, owner, lengths, MERGE_GAP, floor / stride, loops, turns, vectors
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


def _windows(
    path: FloatArray,
    bank: cal.Bank,
    allowed: npt.NDArray[np.bool_],
    costs: FloatArray,
    step: float,
    opts: dict[str, Any],
    scale: float = 1.0,
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], FloatArray]:
    """The decoded windows of ``path`` among the ``allowed`` copies: starts, copies, gains.

    The penalty is ``scale`` times the mode's (for :func:`_windows_apart`).
    """
    chosen = np.flatnonzero(allowed)
    starts, which, gains = _core.decode(
        np.ascontiguousarray(path),
        [bank.gradients[i] for i in chosen],
        np.ascontiguousarray(bank.chance[chosen]),
        cal.KAPPA,
        cal.PENALTY / cal.STRIDE * scale,
        float(step),
        opts["kernel"],
        int(opts["threads"]),
        np.ascontiguousarray(costs),
    )
    return np.asarray(starts), chosen[which], np.asarray(gains)


def _unclose_lobes(
    smoothed: FloatArray,
    windows: tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], FloatArray],
    stream: tuple[FloatArray, FloatArray],
    bank: cal.Bank,
    allowed: npt.NDArray[np.bool_],
    step: float,
    opts: dict[str, Any],
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], FloatArray]:
    """The windows with each figure eight's span decoded again without closed copies.

    Spans by :func:`primimit.lobes.lobe_spans`, copies by
    :func:`primimit.lobes.closed_copies`; ``stream`` is the decoded path and its boundary
    costs, the windows are in its (decimated) gradients.
    """
    starts, which, gains = windows
    path, costs = stream
    stride = cal.STRIDE
    closed = closed_copies(bank)
    if not closed[which].any() or not (allowed & ~closed & (bank.owner >= 0)).any():
        return starts, which, gains  # nothing to take out, or nothing to explain lobes with
    spans = lobe_spans(
        smoothed, starts * stride, bank.owner[which], bank.lengths[which] * stride, LOBE_GAP
    )
    keep = np.ones(starts.size, dtype=bool)
    redo: list[tuple[int, int]] = []
    for first, last in spans:  # disjoint, in order; each holds whole windows
        a, b = first // stride, last // stride
        lo, hi = np.searchsorted(starts, (a, b))  # the windows inside (starts sorted)
        if closed[which[lo:hi]].any():  # else the decoding there is already without them
            keep[lo:hi] = False
            redo.append((a, b))
    if not redo:
        return starts, which, gains
    s2, w2, g2 = _windows_apart(path, redo, bank, allowed & ~closed, costs, step, opts)
    starts = np.concatenate([starts[keep], s2])
    order = np.argsort(starts, kind="stable")
    return (
        starts[order],
        np.concatenate([which[keep], w2])[order],
        np.concatenate([gains[keep], g2])[order],
    )


BARRIER = 1e6
""":func:`_windows_apart` divides the boundary factors by this and multiplies the penalty
by it, so that a window starting or ending between two spans pays ``BARRIER`` penalties
(the factors must lie in [0, 1]) and a window in a span pays what it pays alone."""


def _windows_apart(
    path: FloatArray,
    spans: list[tuple[int, int]],
    bank: cal.Bank,
    allowed: npt.NDArray[np.bool_],
    costs: FloatArray,
    step: float,
    opts: dict[str, Any],
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], FloatArray]:
    """The windows of each span ``path[a ..= b]`` decoded on its own, in one call.

    The spans are laid end to end, each followed by the path standing still for longer
    than any copy (so no window reaches from one span into the next), where no window may
    start or end (:data:`BARRIER`); starts are returned in ``path``'s gradients.
    """
    gap = int(bank.lengths[allowed].max()) + 1  # longer than any copy that may fit
    rows: list[FloatArray] = []
    factors: list[FloatArray] = []
    offsets: list[int] = []
    at = 0
    for a, b in spans:
        offsets.append(at - a)
        rows += [path[a : b + 1], np.repeat(path[b : b + 1], gap, axis=0)]
        factors += [costs[a : b + 1] / BARRIER, np.ones(gap)]
        at += b - a + 1 + gap
    s2, w2, g2 = _windows(
        np.vstack(rows), bank, allowed, np.concatenate(factors), step, opts, BARRIER
    )
    # each window back to its span: the last span starting at or before it
    bounds = np.asarray([o + a for o, (a, _) in zip(offsets, spans, strict=True)])
    shift = np.asarray(offsets)[np.searchsorted(bounds, s2, side="right") - 1]
    return s2 - shift, w2, g2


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
