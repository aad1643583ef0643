"""Classification of end-point movement into primitives (Sec. 5.3 and 5.4 of the paper).

:func:`classify` runs the Encoding layer on one end-point stream: unit gradients (Eq. 1),
the sliding-window response of every description (Eq. 5), the winner ``Q(t)`` and its
response ``L(t)``, the segments ``U`` (connected components of ``Q``) and the valid segments
``W`` (Eq. 6). :func:`classify_body` does both arms of a body at once. DESIGN.md section 3
states how each equation is read; ``docs/classify.md`` adds the measured default threshold.
"""

from __future__ import annotations

import functools
import json
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from .. import _core
from .._common.arrays import ArrayLike, FloatArray, IntArray
from .._common.validate import as_float_array, check_choice, check_fraction, check_positive
from ..errors import ParameterError, ShapeError
from ..primitives import PrimitiveSet
from ._bank import bank as native_bank
from ._options import KERNELS, StreamOptions, check_stream, finite_runs
from .decoder import DecoderConfig, DecoderOutput, run_decoder

__all__ = [
    "DEFAULT_THRESHOLD",
    "KERNELS",
    "MODES",
    "Classification",
    "Responses",
    "Segment",
    "classify",
    "classify_body",
    "respond",
]

DEFAULT_THRESHOLD = 0.02
"""Default validation fraction ``a`` of Eq. 6 (a segment is valid when its weight exceeds
``a`` times the stream's largest weight). The paper gives no value; ``docs/classify.md``
says how this one was chosen, with the command that measures it."""

MODES = ("paper", "decoder", "calibrated")
"""Classification modes: ``"paper"`` is Eq. 5 and 6 exactly; ``"decoder"`` is one dynamic
programme over the descriptions' states (:mod:`primimit.decoder`, ``docs/decoder.md``);
``"calibrated"`` is another name of ``"decoder"`` (the chance-calibrated mode it replaced,
kept so that earlier scripts and command lines still run)."""

DEFAULT_MODE = "paper"
"""The default mode (``docs/modes.md`` says why)."""


@dataclass(frozen=True, slots=True)
class Segment:
    """One segment of ``U``: a maximal run of window starts with the same winner.

    ``start`` and ``end`` are window-start indices (inclusive); the segment explains
    position frames ``first_frame ..= last_frame`` = ``start ..= end + length``.
    """

    start: int
    end: int
    index: int
    name: str
    kind: str
    arm: str
    length: int
    weight: float
    valid: bool
    confidence: float | None = None
    turns: float | None = None

    @property
    def first_frame(self) -> int:
        """First position frame the segment explains."""
        return self.start

    @property
    def last_frame(self) -> int:
        """Last position frame the segment explains (inclusive): ``end + length``."""
        return self.end + self.length

    def to_dict(self) -> dict[str, Any]:
        """Plain fields, for JSON."""
        return {
            "start": self.start,
            "end": self.end,
            "first_frame": self.first_frame,
            "last_frame": self.last_frame,
            "index": self.index,
            "name": self.name,
            "kind": self.kind,
            "arm": self.arm,
            "length": self.length,
            "weight": self.weight,
            "valid": self.valid,
            **({} if self.confidence is None else {"confidence": self.confidence}),
            **({} if self.turns is None else {"turns": self.turns}),
        }


@dataclass(frozen=True, slots=True, eq=False)
class Responses:
    """The winner of Eq. 5 for one stream (and the full matrix when asked).

    Attributes
    ----------
    best : ndarray of int64, shape (n_frames - 1,)
        ``Q(t)``: index of the winning description, -1 where none fits.
    best_response : ndarray of float64, shape (n_frames - 1,)
        ``L(t)``: the winner's response, 0 where none fits.
    responses : ndarray of float64, shape (N, n_frames - 1), or None
        ``R_i(t)`` when ``keep_responses=True``; rows of descriptions that did not compete
        (``arms="same"``) are 0.
    """

    best: IntArray
    best_response: FloatArray
    responses: FloatArray | None

    def __repr__(self) -> str:
        """A summary: the arrays' shapes only."""
        from .._common.reprs import summary

        return summary("Responses", best=self.best, responses=self.responses)


@dataclass(frozen=True, eq=False)
class Classification:
    """The result of :func:`classify` for one end-point stream of ``n_frames`` positions.

    Attributes
    ----------
    best : ndarray of int64, shape (n_frames - 1,)
        ``Q(t)``: index of the winning description, -1 where none fits.
    best_response : ndarray of float64, shape (n_frames - 1,)
        ``L(t)``: the winner's response, 0 where none fits.
    responses : ndarray of float64, shape (N, n_frames - 1), or None
        ``R_i(t)`` when ``keep_responses=True``; rows of descriptions that did not compete
        (``arms="same"``) are 0.
    table : dict of str to ndarray
        ``U`` as columns ``start``, ``end``, ``index`` (int64), ``weight`` (float64) and
        ``valid`` (bool), one row per segment ordered by start: the arrays behind
        :attr:`segments`, for vectorised use.
    threshold : float
        The validation fraction ``a`` used.
    arm : str or None
        The stream's arm, if given.
    primitives : PrimitiveSet
        The set classified against.
    idle : ndarray of bool, shape (n_frames - 1,), or None
        Decoder mode: the gradients the idle state explains (a resting hand; ``Q = -1``
        there, and no segment, since the set has no such description). None in paper mode.
    decoding : DecoderOutput or None
        Decoder mode: the decoder's own output (costs, confidences, turns, the per-frame
        alignment and each segment's laid path). None in the other modes.
    """

    best: IntArray
    best_response: FloatArray
    responses: FloatArray | None
    table: dict[str, npt.NDArray[Any]]
    threshold: float
    arm: str | None
    primitives: PrimitiveSet
    idle: npt.NDArray[np.bool_] | None = None
    decoding: DecoderOutput | None = None

    @functools.cached_property
    def segments(self) -> tuple[Segment, ...]:
        """``U``: every segment, ordered by start (built on first access)."""
        names, kinds = self.primitives.names, self.primitives.kinds
        arms, lengths = self.primitives.arms, self.primitives.lengths
        t = self.table
        own = t.get("length")
        seg_lengths = (
            own.tolist() if own is not None else [lengths[i] for i in t["index"].tolist()]
        )
        n_rows = len(seg_lengths)
        confidences = t["confidence"].tolist() if "confidence" in t else [None] * n_rows
        turns = t["turns"].tolist() if "turns" in t else [None] * n_rows
        return tuple(
            Segment(
                start=s,
                end=e,
                index=i,
                name=names[i],
                kind=kinds[i],
                arm=arms[i],
                length=n,
                weight=w,
                valid=v,
                confidence=c,
                turns=r,
            )
            for s, e, i, w, v, n, c, r in zip(
                t["start"].tolist(),
                t["end"].tolist(),
                t["index"].tolist(),
                t["weight"].tolist(),
                t["valid"].tolist(),
                seg_lengths,
                confidences,
                turns,
                strict=True,
            )
        )

    def __repr__(self) -> str:
        """A summary: mode, arm, frames, segments and the valid ones per kind; no arrays."""
        from .._common.reprs import kind_counts, summary

        mode = "paper" if self.decoding is None else "decoder"
        idle = None
        if self.idle is not None and self.idle.size:
            idle = f"{float(np.mean(self.idle)):.0%}"
        return summary(
            "Classification",
            mode=mode,
            arm=self.arm,
            n_frames=self.n_frames,
            n_segments=len(self.table["start"]),
            n_valid=len(self.valid),
            valid_kinds=kind_counts(s.kind for s in self.valid),
            idle_share=idle,
            threshold=self.threshold,
            responses=self.responses,
        )

    @functools.cached_property
    def valid(self) -> tuple[Segment, ...]:
        """``W``: the valid segments, ordered by start."""
        return tuple(s for s in self.segments if s.valid)

    @property
    def n_frames(self) -> int:
        """Positions in the classified stream (gradients + 1)."""
        return int(self.best.shape[0]) + 1

    @functools.cached_property
    def idle_runs(self) -> tuple[tuple[int, int], ...]:
        """Decoder mode: the idle runs as ``(first_frame, last_frame)``, inclusive.

        The position frames a resting hand covers; empty in paper mode.
        """
        if self.idle is None:
            return ()
        flags = np.concatenate([[False], np.asarray(self.idle, dtype=bool), [False]])
        edges = np.flatnonzero(np.diff(flags.astype(np.int8)))
        # gradient t joins frames t and t + 1, so gradients s ..= e cover frames s ..= e + 1
        return tuple((int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=True))

    def to_dict(self, *, signals: bool = False) -> dict[str, Any]:
        """Plain data for JSON: parameters, the segment lists, and ``Q``/``L`` if asked.

        In decoder mode also ``idle``: :attr:`idle_runs` as ``[first_frame, last_frame]``.
        """
        out: dict[str, Any] = {
            "arm": self.arm,
            "threshold": self.threshold,
            "n_frames": self.n_frames,
            "primitives": list(self.primitives.names),
            "segments": [s.to_dict() for s in self.segments],
            "valid": [s.to_dict() for s in self.valid],
        }
        if self.idle is not None:
            out["idle"] = [list(run) for run in self.idle_runs]
        if signals:
            out["best"] = self.best.tolist()
            out["best_response"] = self.best_response.tolist()
        return out

    def to_json(self, *, signals: bool = False) -> str:
        """:meth:`to_dict` as JSON text."""
        return json.dumps(self.to_dict(signals=signals), indent=1)


def respond(
    trajectory: ArrayLike,
    primitives: PrimitiveSet,
    *,
    arm: str | None = None,
    arms: str = "all",
    keep_responses: bool = False,
    min_step: float = 0.0,
    kernel: str = "fast",
    threads: int = 0,
    nan: str = "raise",
    scales: ArrayLike | None = None,
    mode: str = DEFAULT_MODE,
) -> Responses:
    """Eq. 5 and its winner for one stream, without segmentation.

    The options are those of :func:`classify`. With ``keep_responses=False`` memory grows
    with ``n_frames`` only: the ``N x n_frames`` matrix is never held. ``scales`` (one
    factor > 0 per description of the set) multiplies each description's response before
    the winner is taken: ``R_i -> scales[i] * R_i``; the paper's Eq. 5 is all ones.
    ``mode="decoder"`` returns the decoder's ``Q`` and ``L`` (see :func:`classify`) with no
    response matrix.

    Examples
    --------
    >>> import numpy as np
    >>> from primimit import PrimitiveSet, respond
    >>> ps = PrimitiveSet.from_arrays([np.tile([1.0, 0.0], (3, 1))])
    >>> respond(np.column_stack([np.arange(6.0), np.zeros(6)]), ps).best
    array([ 0,  0,  0, -1, -1])
    """
    mode = _mode(mode)
    options = StreamOptions(
        arm=arm,
        arms=arms,
        keep_responses=keep_responses,
        min_step=min_step,
        kernel=kernel,
        threads=threads,
        nan=nan,
        scales=scales,
    )
    if mode == "decoder":
        c = _classify_decoder(trajectory, primitives, options, 1.0, (DecoderConfig(), None))
        return Responses(c.best, c.best_response, None)
    return _respond_paper(trajectory, primitives, options)


def _mode(mode: str) -> str:
    """The mode checked, ``"calibrated"`` read as ``"decoder"``."""
    check_choice(mode, "mode", MODES)
    return "decoder" if mode == "calibrated" else mode


def _respond_paper(
    trajectory: ArrayLike, primitives: PrimitiveSet, options: StreamOptions
) -> Responses:
    """Eq. 5 and its winner; a stream with NaN rows (``nan="split"``) piece by piece."""
    # no copy: the kernels only read it, and copy what they keep before releasing the GIL
    stream = check_stream(trajectory, primitives, options, copy=False)
    checked, step, chosen = stream.trajectory, stream.min_step, stream.competing
    if options.nan == "split" and np.isnan(checked).any():
        return _respond_pieces(checked, primitives, options)
    scales, keep_responses, kernel = options.scales, options.keep_responses, options.kernel
    competing = list(range(len(primitives))) if chosen is None else chosen
    descriptions = native_bank(primitives, competing)
    if scales is not None:
        factors = as_float_array(scales, "scales")
        if factors.shape != (len(primitives),):
            raise ShapeError(f"scales: expected shape ({len(primitives)},), got {factors.shape}")
        descriptions = descriptions.with_scales(np.ascontiguousarray(factors[competing]))
    responses: FloatArray | None = None
    if keep_responses:
        local, best, response = _core.responses(
            checked, descriptions, step, kernel, stream.threads
        )
        if len(competing) == len(primitives):
            responses = local
        else:
            responses = np.zeros((len(primitives), local.shape[1]))
            responses[competing] = local
    else:
        best, response = _core.best_response(checked, descriptions, step, kernel, stream.threads)
    if len(competing) != len(primitives):
        to_global = np.asarray(competing, dtype=np.int64)
        best = np.where(best >= 0, to_global[np.maximum(best, 0)], -1).astype(np.int64)
    return Responses(best, response, responses)


def _respond_pieces(
    trajectory: FloatArray, primitives: PrimitiveSet, options: StreamOptions
) -> Responses:
    """Respond on each run of finite frames; windows never span a gap (Q = -1 there)."""
    n = trajectory.shape[0] - 1
    best = np.full(n, -1, dtype=np.int64)
    response = np.zeros(n)
    matrix = np.zeros((len(primitives), n)) if options.keep_responses else None
    for a, b in finite_runs(trajectory):  # a lone frame has no gradient: skipped
        piece = _respond_paper(trajectory[a:b], primitives, options)
        best[a : b - 1] = piece.best
        response[a : b - 1] = piece.best_response
        if matrix is not None and piece.responses is not None:
            matrix[:, a : b - 1] = piece.responses
    return Responses(best, response, matrix)


def classify(
    trajectory: ArrayLike,
    primitives: PrimitiveSet,
    *,
    threshold: float = DEFAULT_THRESHOLD,
    arm: str | None = None,
    arms: str = "all",
    keep_responses: bool = False,
    min_step: float = 0.0,
    kernel: str = "fast",
    threads: int = 0,
    nan: str = "raise",
    scales: ArrayLike | None = None,
    mode: str = DEFAULT_MODE,
    config: DecoderConfig | None = None,
    extent: float | None = None,
) -> Classification:
    r"""Classify one end-point stream into primitives.

    .. math::

        R_i(t) = \frac{l_i}{\max(\lVert E[t : t+l_i] - P_i \rVert, \epsilon)}, \quad
        Q(t) = \arg\max_i R_i(t), \quad L(t) = \max_i R_i(t)

    with ``eps = 1e-9`` and ``R_i(t) = 0`` where description ``i`` does not fit
    (``t > n_frames - 2 - l_i``). Responses within a relative ``1e-11`` of each other are
    tied and the lower index wins (floating point breaks exact ties at random otherwise).
    Segments are the runs of equal ``Q``; segment weight (Eq. 6) is
    ``(1 + end - start) * sum L`` and a segment is valid when its weight exceeds
    ``threshold`` times the largest weight in the stream.

    Parameters
    ----------
    trajectory : array_like of shape (n_frames, n_dims)
        End-point positions (pixels or metres), ``n_dims`` equal to the set's, finite,
        at least two frames. Clean tracker gaps first (``primimit.io.clean``).
    primitives : PrimitiveSet
        The descriptions.
    threshold : float, default DEFAULT_THRESHOLD
        Validation fraction ``a`` in (0, 1].
    arm : {"left", "right", "any"}, optional
        Which arm the stream is; recorded, and required by ``arms="same"``.
    arms : {"all", "same"}, default "all"
        ``"all"`` compares the stream with every description (the paper's Fig. 6);
        ``"same"`` only with its own arm's descriptions (and those of arm ``"any"``).
    keep_responses : bool, default False
        Also return the full ``(N, n_frames - 1)`` response matrix. Without it, memory grows
        with ``n_frames`` only.
    min_step : float, default 0.0
        Steps shorter than this count as still (see :func:`primimit.encode`).
    kernel : {"fast", "direct", "fast-scalar", "fast-avx2", "fast-avx512"}, default "fast"
        Response kernel; all give the same ``Q`` and segments. ``"fast-<set>"`` forces the
        fast kernel onto one instruction set (benchmarks; ``ParameterError`` where this CPU
        lacks it); ``"fast"`` takes the widest this CPU runs. In decoder mode it picks the
        instruction set of the decoder's Viterbi step the same way (``"direct"``: scalar);
        every choice decodes the same, bit for bit.
    threads : int, default 0
        Threads for the kernel; 0 uses every core. Results never depend on it.
    nan : {"raise", "split"}, default "raise"
        What NaN rows (tracker gaps left by cleaning) do: raise, or split the stream into
        its finite runs, each classified on its own (no window spans a gap; ``Q = -1`` and
        ``L = 0`` there) and validated together as one stream.
    scales : array_like of shape (N,), optional
        Per-description response factors (see :func:`respond`); default all ones, the
        paper's Eq. 5. Paper mode only.
    mode : {"paper", "decoder", "calibrated"}, default DEFAULT_MODE
        ``"paper"``: Eq. 5 and 6 as above. ``"decoder"``: one dynamic programme over the
        descriptions' states (:mod:`primimit.decoder`, ``docs/decoder.md``); ``Q(t)`` is
        the description whose segment explains gradient ``t`` (-1: idle or nothing),
        ``L(t)`` that segment's confidence, segment weights are their gains (minus their
        costs), and a segment is valid when its confidence reaches ``threshold``; the
        stream's noise floor is estimated from the stream (``min_step`` must stay 0) and
        NaN rows split it with ``nan="split"``. ``"calibrated"``: the same as
        ``"decoder"`` (the name of the mode it replaced).
    config : DecoderConfig, optional
        The decoder's parameters (``mode="decoder"`` only); default ``DecoderConfig()``.
    extent : float, optional
        ``mode="decoder"`` only: the size of the performer's workspace in the trajectory's
        units, > 0; the decoder reads the path in steps of ``config.sample_step`` of it.
        Default: the stream's own extent (its largest 2nd-to-98th percentile coordinate
        range). :func:`classify_body` passes the largest of its streams', so that an arm
        that barely moves is read at the scale of the body's movement.

    Returns
    -------
    Classification

    Raises
    ------
    ShapeError
        Bad trajectory shape, or ``n_dims`` different from the set's.
    ParameterError
        Non-finite or non-numeric values (the message names the first bad frame), a
        threshold outside (0, 1], unknown options.

    Examples
    --------
    >>> import numpy as np
    >>> from primimit import PrimitiveSet, classify
    >>> ps = PrimitiveSet.from_arrays(
    ...     [np.tile([1.0, 0.0], (10, 1)), np.tile([0.0, -1.0], (10, 1))],
    ...     names=["right", "up"], kinds=["line", "line"])
    >>> path = np.vstack([np.column_stack([np.arange(30.0), np.zeros(30)]),
    ...                   np.column_stack([np.full(30, 29.0), -np.arange(1.0, 31.0)])])
    >>> c = classify(path, ps, threshold=0.5)
    >>> [(s.name, s.first_frame, s.last_frame) for s in c.valid]
    [('right', 0, 34), ('up', 25, 59)]
    """
    a = check_fraction(threshold, "threshold")
    mode = _mode(mode)
    options = StreamOptions(
        arm=arm,
        arms=arms,
        keep_responses=keep_responses,
        min_step=min_step,
        kernel=kernel,
        threads=threads,
        nan=nan,
        scales=scales,
    )
    if config is not None and mode != "decoder":
        raise ParameterError(f"config: only mode='decoder' takes it, got mode={mode!r}")
    if extent is not None and mode != "decoder":
        raise ParameterError(f"extent: only mode='decoder' takes it, got mode={mode!r}")
    if mode == "decoder":
        return _classify_decoder(
            trajectory, primitives, options, a, (config or DecoderConfig(), extent)
        )
    winner = _respond_paper(trajectory, primitives, options)
    start, end, index, weight, valid = _core.segment(winner.best, winner.best_response, a)
    return Classification(
        best=winner.best,
        best_response=winner.best_response,
        responses=winner.responses,
        table={"start": start, "end": end, "index": index, "weight": weight, "valid": valid},
        threshold=a,
        arm=arm,
        primitives=primitives,
    )


def classify_body(
    endpoints: Mapping[str, ArrayLike] | Any,
    primitives: PrimitiveSet,
    **options: Any,
) -> dict[str, Classification]:
    """Classify every end-point stream of a body: ``{"left": ..., "right": ...}``.

    Parameters
    ----------
    endpoints : mapping of arm to array_like of shape (n_frames, n_dims), or an object with
        an ``endpoints`` attribute (a synthetic ``Motion``, the result of ``attend``)
        The streams, keyed by arm.
    primitives : PrimitiveSet
        The descriptions.
    **options
        Keyword options of :func:`classify` except ``arm`` (taken from the keys). With
        ``mode="decoder"`` and no ``extent``, every stream is read at the largest of the
        streams' extents (the body's workspace).

    Returns
    -------
    dict of str to Classification
        One classification per stream, same keys.
    """
    streams = getattr(endpoints, "endpoints", endpoints)
    if not isinstance(streams, Mapping) or not streams:
        raise ParameterError(
            f"endpoints: expected a non-empty mapping of arm to trajectory, got {type(streams)}"
        )
    if "arm" in options:
        raise ParameterError("arm: taken from the endpoint keys; do not pass it")
    if options.get("mode") in ("decoder", "calibrated") and options.get("extent") is None:
        options = {**options, "extent": _workspace(streams.values())}
    return {
        str(arm): classify(stream, primitives, arm=str(arm), **options)
        for arm, stream in streams.items()
    }


def _workspace(streams: Iterable[ArrayLike]) -> float | None:
    """The largest 2nd-to-98th percentile coordinate range of the streams' finite rows.

    ``None`` if there is none, or it is 0: each stream then takes its own.
    """
    ranges = []
    for stream in streams:
        x = np.asarray(stream, dtype=float)
        if x.ndim == 2 and x.shape[0] > 0:
            finite = x[np.isfinite(x).all(axis=1)]
            if finite.shape[0] > 0:
                hi, lo = np.percentile(finite, [98.0, 2.0], axis=0)
                ranges.append(float(np.max(hi - lo)))
    best = max(ranges, default=0.0)
    return best if best > 0.0 and np.isfinite(best) else None


def _classify_decoder(
    trajectory: ArrayLike,
    primitives: PrimitiveSet,
    options: StreamOptions,
    threshold: float,
    reading: tuple[DecoderConfig, float | None],
) -> Classification:
    """``mode="decoder"``: segments, idle runs and the alignment from the Rust decoder."""
    config, extent = reading
    if extent is not None:
        extent = check_positive(extent, "extent")
    if not isinstance(config, DecoderConfig):
        raise ParameterError(f"config: expected a DecoderConfig, got {type(config)}")
    if options.keep_responses:
        raise ParameterError("keep_responses: the decoder computes no Eq. 5 responses")
    if options.scales is not None:
        raise ParameterError("scales: paper mode only")
    if options.min_step != 0.0:
        raise ParameterError(
            f"min_step: the decoder estimates the noise floor itself, got {options.min_step}"
        )
    stream = check_stream(trajectory, primitives, options, copy=False)
    competing = list(range(len(primitives))) if stream.competing is None else stream.competing
    out = run_decoder(
        stream.trajectory,
        primitives,
        competing,
        config,
        stream.threads,
        extent,
        kernel=options.kernel,
    )
    t = out.table
    n = stream.trajectory.shape[0] - 1
    best = np.full(n, -1, dtype=np.int64)
    response = np.zeros(n)
    for i, s, e, c in zip(
        t["index"].tolist(),
        t["start"].tolist(),
        t["end"].tolist(),
        t["confidence"].tolist(),
        strict=True,
    ):
        best[s : e + 1] = i
        response[s : e + 1] = c
    table = {
        "start": t["start"],
        "end": t["end"],
        "index": t["index"],
        "weight": -t["cost"],
        "valid": t["confidence"] >= threshold,
        "length": np.ones_like(t["start"]),
        "confidence": t["confidence"],
        "turns": t["turns"],
    }
    return Classification(
        best=best,
        best_response=response,
        responses=None,
        table=table,
        threshold=threshold,
        arm=options.arm,
        primitives=primitives,
        idle=out.idle,
        decoding=out,
    )
