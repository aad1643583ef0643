"""The decoder run live: frames in, final segments out, in bounded memory.

:class:`Stream` feeds one end-point stream to the Rust decoder (``rust/decoder/stream.rs``)
a chunk at a time. The decoder's Viterbi runs sample by sample; a segment is final when
every surviving path of the pass agrees on it, or :attr:`StreamConfig.max_lag_s` after its
last frame at the latest. With a lag longer than the stream and the batch's noise floor and
extent, the segments are exactly ``classify(..., mode="decoder")``'s, for any chunking.
``docs/live.md`` says how the floor and extent are found live and what that costs.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import _core
from .._common.arrays import ArrayLike, FloatArray, IntArray
from ..errors import ParameterError, ShapeError
from ..primitives import PrimitiveSet
from ._classify import DEFAULT_THRESHOLD, Segment
from .decoder import DecoderConfig, decoder_model

__all__ = ["Decision", "Stream", "StreamConfig"]

_DEFAULTS = _core.stream_defaults()


@dataclass(frozen=True, slots=True)
class StreamConfig:
    """Every tunable of the live decoder (mirrors the Rust ``StreamConfig``).

    The Rust side validates it; ``docs/live.md`` says how each default was chosen.

    Attributes
    ----------
    max_lag_s : float
        In (0, 86400], seconds: the longest a segment waits, after its last frame, for
        every surviving path to agree on it. Past that the stream commits the best
        path's pieces that old and drops the hypotheses that disagree. Never shorter
        than the smoothing's look-ahead plus one frame.
    warmup_s : float
        In [0, 600], seconds: when the floor or the extent is not given, the stream holds
        its first ``warmup_s`` of finite frames, measures them there, then decodes.
    beam : float
        > 0, frame-cost units (``inf``: none): a hypothesis costlier than the best by more
        than this is dropped. Exact Viterbi keeps every state alive (a loop entered long
        ago runs on at a finite cost), so without a beam the survivors seldom agree before
        the lag; ``inf`` keeps the batch decoder's result exactly.
    decoder : DecoderConfig
        The decoder's own parameters.
    """

    max_lag_s: float = _DEFAULTS[0]
    warmup_s: float = _DEFAULTS[1]
    beam: float = _DEFAULTS[2]
    decoder: DecoderConfig = field(default_factory=DecoderConfig)


@dataclass(frozen=True, slots=True, eq=False)
class Decision:
    """A segment that became final, with what the live robot and the benches need.

    Attributes
    ----------
    segment : Segment
        The segment, as ``classify(..., mode="decoder")`` reports it (its ``arm`` is its
        description's, as there).
    arm : str
        The stream's arm, the hand the segment was found on (``Stream(arm=...)``; ``""``
        when the stream was given none).
    decided_frame : int
        The newest position frame received when it became final.
    positions : ndarray of shape (last_frame - first_frame + 1, n_dims)
        The description's path laid along the alignment (description units).
    phases : ndarray of int64
        The description's phase at each of the segment's gradients.
    """

    segment: Segment
    arm: str
    decided_frame: int
    positions: FloatArray
    phases: IntArray


class Stream:
    """The decoder fed frame by frame.

    Parameters
    ----------
    primitives : PrimitiveSet
        The descriptions.
    config : StreamConfig, optional
        The stream's and the decoder's parameters.
    fps : float
        Frame rate of the stream (frames per second), which turns the config's seconds
        into frames.
    arm : str, optional
        The performer's arm this stream is (reported on the decisions, `Decision.arm`; a
        segment's own ``arm`` is its description's, as in `classify`; with ``arms="same"``
        only that arm's descriptions compete).
    arms : {"all", "same"}
        Which descriptions compete (DESIGN.md section 3.4).
    threshold : float
        Confidence at or above which a segment is valid.
    floor, extent : float, optional
        The noise floor on smoothed steps and the workspace extent (trajectory units), as
        the batch decoder measures them (``Classification.decoding.runs``); each one not
        given is measured on the warm-up.

    Raises
    ------
    ParameterError
        For a config field, ``fps``, ``floor`` or ``extent`` out of range.

    Examples
    --------
    >>> import numpy as np, primimit
    >>> stream = primimit.Stream(primimit.PrimitiveSet.default(), fps=30.0, arm="right")
    >>> t = np.arange(200.0)
    >>> frames = np.column_stack([160 + 60 * np.cos(t / 10), 120 + 60 * np.sin(t / 10)])
    >>> final = [s for k in range(0, 200, 10) for s in stream.push(frames[k : k + 10])]
    >>> final += stream.flush()
    >>> sorted({s.kind for s in final})
    ['circle']
    """

    def __init__(
        self,
        primitives: PrimitiveSet,
        *,
        config: StreamConfig | None = None,
        fps: float,
        arm: str | None = None,
        arms: str = "all",
        threshold: float = DEFAULT_THRESHOLD,
        floor: float | None = None,
        extent: float | None = None,
    ) -> None:
        config = StreamConfig() if config is None else config
        if not isinstance(config, StreamConfig):
            raise ParameterError(f"config: expected a StreamConfig, got {type(config)}")
        if arms not in ("all", "same"):
            raise ParameterError(f"arms: expected 'all' or 'same', got {arms!r}")
        if arms == "same" and arm is None:
            raise ParameterError("arm: expected 'left' or 'right' with arms='same', got None")
        every_arm = primitives.arms  # a tuple of the whole set: built once
        competing = [i for i in range(len(primitives)) if arms == "all" or every_arm[i] == arm]
        if not competing:
            raise ParameterError(f"arm: expected an arm of the set, got {arm!r}")
        self._primitives = primitives
        self._competing = np.asarray(competing, dtype=np.int64)
        self._arm = "" if arm is None else arm
        self._threshold = float(threshold)
        self._n_dims = int(primitives.gradients[0].shape[1])
        model = decoder_model(primitives, competing, config.decoder)
        self._core = _core.DecoderStream(
            model, config.max_lag_s, config.warmup_s, config.beam, float(fps), floor, extent
        )

    @property
    def received(self) -> int:
        """Position frames received so far."""
        return self._core.received()

    @property
    def levels(self) -> tuple[float, float] | None:
        """The noise floor and extent in use (trajectory units), once known."""
        return self._core.levels()

    def push(self, frames: ArrayLike) -> list[Segment]:
        """Feed ``(n, n_dims)`` frames (NaN rows are tracker gaps); the segments that became final.

        Raises
        ------
        ShapeError
            For frames not ``(n, n_dims)`` (one frame may be ``(n_dims,)``).
        PrimimitError
            For an infinite value (nothing of the chunk is read then).
        """
        return [d.segment for d in self.push_decisions(frames)]

    def push_decisions(self, frames: ArrayLike) -> list[Decision]:
        """As :meth:`push`, with each segment's decision frame and laid path."""
        return self._decisions(self._core.push(self._frames(frames)))

    def flush(self) -> list[Segment]:
        """End the current run: every open piece becomes final (the stream may go on)."""
        return [d.segment for d in self.flush_decisions()]

    def flush_decisions(self) -> list[Decision]:
        """As :meth:`flush`, with each segment's decision frame and laid path."""
        return self._decisions(self._core.flush())

    def partial(self) -> list[Segment]:
        """The best guess beyond the final segments (no confidence; not valid yet)."""
        return [
            self._segment(int(i), first, last, cost, None, None)
            for i, first, last, cost in self._core.partial()
        ]

    def _frames(self, frames: ArrayLike) -> FloatArray:
        array = np.asarray(frames, dtype=np.float64)
        if array.ndim == 1:
            array = array[np.newaxis, :]
        if array.ndim != 2 or array.shape[1] != self._n_dims:
            raise ShapeError(
                f"frames: expected shape (n_frames, {self._n_dims}), got {array.shape}"
            )
        return array  # any strides: the binding copies the rows before decoding

    def _segment(
        self,
        index: int,
        first: int,
        last: int,
        cost: float,
        confidence: float | None,
        turns: float | None,
    ) -> Segment:
        i = int(self._competing[index])
        return Segment(
            start=first,
            end=last,
            index=i,
            name=self._primitives.names[i],
            kind=self._primitives.kinds[i],
            arm=self._primitives.arms[i],
            length=1,
            weight=-cost,
            valid=confidence is not None and confidence >= self._threshold,
            confidence=confidence,
            turns=turns,
        )

    def _decisions(self, out: Any) -> list[Decision]:
        table, positions, phases, decided, _idle = out
        if not positions:  # most pushes decide nothing
            return []
        index, first, last, cost, confidence, turns = (np.asarray(c).tolist() for c in table)
        return [
            Decision(
                segment=self._segment(i, a, b, c, p, n),
                arm=self._arm,
                decided_frame=int(f),
                positions=np.asarray(pos, dtype=np.float64),
                phases=np.asarray(ph, dtype=np.int64),
            )
            for i, a, b, c, p, n, f, pos, ph in zip(
                index,
                first,
                last,
                cost,
                confidence,
                turns,
                np.asarray(decided).tolist(),
                positions,
                phases,
                strict=True,
            )
        ]
