r"""The decoder: one dynamic programme over the descriptions' states (``mode="decoder"``).

Connected-template recognition by one-pass dynamic programming (Ney 1984), in Rust
(``rust/decoder/``). The stream is read in equal steps of path length (``sample_step``
of its extent; a still frame is one still sample), so a stroke drawn fast or slow, or a
circle whose speed varies within a turn, is read the same. Every description is a chain
of states per tempo (its path smoothed and resampled evenly along its length to ``l /
tempo`` positions, for tempos ``sqrt(2)`` apart across ``tempo_range``); a description
whose path winds a full turn is cyclic (entered at any phase, run any number of turns,
but at least ``lap`` of one before it may end). One idle state (a still hand; with
``rest_radius``, anchored where the hand stood still, so that jitter about there is still)
and one unexplained state. Each sample is aligned to one state: inside a description the state
stays (up to ``max_stays`` samples), advances, or skips up to ``max_skip`` states, so
size, speed changes and an ellipse's uneven turning are absorbed by the tempo and the
alignment. A sample costs

.. math:: c(g, p) = \lVert g - p \rVert^2 - \kappa \, (1 + \lVert p \rVert^2)

on a state of gradient ``p`` (the idle state is ``p = 0``), nothing when unexplained;
entering a description costs ``segment_cost``, a stay or a skipped state ``warp_cost``.
Viterbi with a traceback gives the segments, their turns, confidences and the per-frame
alignment (mapped back to frames). ``docs/decoder.md`` says how each default was chosen.

References
----------
H. Ney. "The use of a one-stage dynamic programming algorithm for connected word
recognition." IEEE Trans. ASSP 32(2), 1984.
"""

from __future__ import annotations

from dataclasses import astuple, dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from .. import _core
from .._common.arrays import FloatArray, IntArray
from .._common.validate import check_count
from ..primitives import PrimitiveSet
from ._bank import bank as native_bank

__all__ = ["DecoderConfig", "DecoderOutput", "decoder_model", "run_decoder"]

_DEFAULTS = _core.decoder_defaults()


@dataclass(frozen=True, slots=True)
class DecoderConfig:
    """Every tunable of the decoder (mirrors the Rust ``DecoderConfig``, which validates it).

    Attributes
    ----------
    kappa : float
        In (0, 1]: a frame matches a state when its squared distance is below ``kappa``
        times the chance level ``1 + ||p||^2`` (a unit gradient within about 45 degrees at
        0.3).
    segment_cost : float
        >= 0, in frame-cost units: what entering a description costs (a perfectly matched
        frame gains ``2 kappa``).
    warp_cost : float
        >= 0: the cost of a frame that stays on its state, and of each state skipped.
    max_stays : int
        In 0 ..= 16: the most samples a state may be held beyond the first (local speed
        down to ``1 / (1 + max_stays)`` states per sample). Bounded so that a loop cannot
        explain a straight stretch, or a stroke back and forth, by waiting on one state.
    max_skip : int
        In 0 ..= 8: the most states one sample may skip (local speed up to ``1 + max_skip``
        states per sample).
    sample_step : float
        In [0.001, 0.5]: the path length between two samples, as a fraction of the
        stream's extent (its largest 2nd-to-98th percentile coordinate range), and never
        below the noise floor.
    tempo_range : tuple of float
        ``(slowest, fastest)``, ``1/16 <= slowest <= fastest <= 16``: the description steps
        a performance may cover per sample. Each description is modelled at the tempos
        ``slowest * sqrt(2)**k`` up to ``fastest``, resampled to ``max(2, round(l /
        tempo))`` states (of one lap if cyclic).
    lap : float
        In [0.5, 1): the fraction of a turn a cyclic description runs before it can end.
    smoothing_frames : float
        In [0, 20]: Gaussian width (frames) the stream and the descriptions are smoothed
        with.
    floor_sigmas : float
        >= 0: steps shorter than this many standard deviations of a smoothed step of the
        stream's white tracker noise (estimated from its fourth differences) are "no
        motion" (zero gradients, which the idle state explains).
    rest_radius : float
        In [0, 0.5]: how far a resting hand wanders from where it stood still, as a
        fraction of the stream's extent (as ``sample_step``). The idle state is anchored
        at its last still sample (its first before any); a sample within this distance of
        the anchor costs it as a still one once the idle run has drawn at least this much
        path since the anchor, and as unexplained before (Kinect's resting hand sways and
        its tracker jitters in bursts well above a white-noise floor: path that goes
        nowhere). ``0``: only still samples do. ``docs/decoder.md`` measures the default,
        0.07.
    """

    kappa: float = _DEFAULTS[0]
    segment_cost: float = _DEFAULTS[1]
    warp_cost: float = _DEFAULTS[2]
    max_stays: int = _DEFAULTS[3]
    max_skip: int = _DEFAULTS[4]
    sample_step: float = _DEFAULTS[5]
    tempo_range: tuple[float, float] = _DEFAULTS[6]
    lap: float = _DEFAULTS[7]
    smoothing_frames: float = _DEFAULTS[8]
    floor_sigmas: float = _DEFAULTS[9]
    rest_radius: float = _DEFAULTS[10]

    def __post_init__(self) -> None:
        # The Rust validates every field; a count that is not an integer it can take (-1,
        # 2**64, 1.0) would fail in pyo3's conversion first, as OverflowError or TypeError.
        check_count(self.max_stays, "max_stays", maximum=16)
        check_count(self.max_skip, "max_skip", maximum=8)


@dataclass(frozen=True, slots=True, eq=False)
class DecoderOutput:
    """The decoder's explanation of one stream of ``n_frames`` positions.

    Attributes
    ----------
    table : dict of str to ndarray
        One row per segment: ``index`` (description, in the set's numbering), ``start``,
        ``end`` (first and last gradient; the segment explains position frames ``start ..=
        end + 1``), ``cost``, ``confidence`` and ``turns``.
    positions : tuple of ndarray
        Per segment, the description's path laid along the alignment, ``(end - start + 2,
        n_dims)``, in the description's units (unit steps).
    phases : ndarray of int64, shape (n_frames - 1,)
        The state (phase of its description) each gradient took; -1 outside segments.
    idle : ndarray of bool, shape (n_frames - 1,)
        Gradients the idle state explains.
    runs : dict of str to ndarray
        The finite runs decoded: ``first_frame``, ``last_frame``, ``jitter`` and
        ``floor`` (trajectory units).
    """

    table: dict[str, npt.NDArray[Any]]
    positions: tuple[FloatArray, ...]
    phases: IntArray
    idle: npt.NDArray[np.bool_]
    runs: dict[str, npt.NDArray[Any]]


def decoder_model(
    primitives: PrimitiveSet, competing: list[int], config: DecoderConfig, kernel: str = "fast"
) -> _core.DecoderModel:
    """The Rust model of the ``competing`` descriptions; groups are their kinds.

    ``kernel`` (as :func:`primimit.classify` takes it) picks the instruction set of the
    Viterbi step: ``"fast"`` the widest this CPU runs, ``"fast-<set>"`` that one,
    ``"direct"`` scalar; every choice decodes the same, bit for bit. Built once per set,
    competing descriptions, config and kernel, and kept on the set.
    """

    def build() -> _core.DecoderModel:
        every_kind = primitives.kinds  # a tuple of the whole set: read once, not per index
        kinds = [every_kind[i] for i in competing]
        group_of = {kind: g for g, kind in enumerate(dict.fromkeys(kinds))}
        return _core.DecoderModel(
            native_bank(primitives, competing),
            [group_of[k] for k in kinds],
            *astuple(config),
            kernel=kernel,
        )

    key = ("decoder", tuple(competing), config, kernel)
    try:
        hash(key)
    except TypeError:  # a field given as a list or an array: built, not kept
        return build()
    return primitives._cached(key, build)


def run_decoder(
    trajectory: FloatArray,
    primitives: PrimitiveSet,
    competing: list[int],
    config: DecoderConfig,
    threads: int,
    extent: float | None = None,
    kernel: str = "fast",
) -> DecoderOutput:
    """Decode one checked stream (NaN rows split it) against the competing descriptions.

    ``extent`` (trajectory units) sets the sampling step; default the stream's own.
    ``kernel`` picks the Viterbi step's instruction set (:func:`decoder_model`).
    """
    model = decoder_model(primitives, competing, config, kernel)
    table, positions, phases, idle, runs = model.decode(trajectory, threads, extent)
    index, start, end, cost, confidence, turns = table
    to_set = np.asarray(competing, dtype=np.int64)
    return DecoderOutput(
        table={
            "index": to_set[index] if index.size else index,
            "start": start,
            "end": end,
            "cost": cost,
            "confidence": confidence,
            "turns": turns,
        },
        positions=tuple(positions),
        phases=phases,
        idle=idle,
        runs=dict(zip(("first_frame", "last_frame", "jitter", "floor"), runs, strict=True)),
    )
