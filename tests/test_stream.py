"""primimit.Stream: the decoder live against the batch, chunked, with gaps and bad input."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import primimit
from primimit import PrimitiveSet, Segment, Stream, StreamConfig, classify, synth
from primimit.errors import ParameterError, PrimimitError, ShapeError
from primimit.synth import TrackerNoise

LONG = StreamConfig(max_lag_s=86_400.0, beam=float("inf"))


def _right_hand(seed: int = 0, name: str = "arm_waves") -> tuple[np.ndarray, float]:
    motion = synth.test_motion(name, seed=seed, tracker=TrackerNoise(dropout_rate=0.0))
    return motion.endpoints["right"][:900], motion.fps


def _key(s: Segment) -> tuple[object, ...]:
    return (s.start, s.end, s.index, s.name, s.arm, s.weight, s.confidence, s.turns, s.valid)


def _stream_all(stream: Stream, x: np.ndarray, sizes: list[int]) -> list[Segment]:
    out: list[Segment] = []
    t, k = 0, 0
    while t < len(x):
        n = max(1, sizes[k % len(sizes)])
        out += stream.push(x[t : t + n])
        t, k = t + n, k + 1
    return out + stream.flush()


def test_a_long_lag_gives_the_batch_segments() -> None:
    x, fps = _right_hand()
    primitives = PrimitiveSet.default()
    extent = 150.0
    batch = classify(x, primitives, mode="decoder", arm="right", extent=extent)
    assert batch.decoding is not None
    floor = float(batch.decoding.runs["floor"][0])
    stream = Stream(primitives, config=LONG, fps=fps, arm="right", floor=floor, extent=extent)
    live = _stream_all(stream, x, [37, 1, 200])
    assert [_key(s) for s in live] == [_key(s) for s in batch.segments]
    assert stream.levels == (floor, extent)
    # the hand is the decision's; a segment's arm is its description's, as in the batch
    again = Stream(primitives, config=LONG, fps=fps, arm="right", floor=floor, extent=extent)
    decisions = again.push_decisions(x) + again.flush_decisions()
    assert {d.arm for d in decisions} == {"right"}
    assert [d.segment.arm for d in decisions] == [primitives.arms[s.index] for s in batch.segments]


@settings(max_examples=5, deadline=None)
@given(st.lists(st.integers(1, 300), min_size=1, max_size=4))
def test_chunk_sizes_never_change_the_final_segments(sizes: list[int]) -> None:
    x, fps = _right_hand(seed=1)
    x = x[:400]
    primitives = PrimitiveSet.default()
    config = StreamConfig(max_lag_s=0.5, warmup_s=1.0)
    one = _stream_all(Stream(primitives, config=config, fps=fps), x, [400])
    chunked = _stream_all(Stream(primitives, config=config, fps=fps), x, sizes)
    assert [_key(s) for s in chunked] == [_key(s) for s in one]


def test_strided_frames_are_read_as_contiguous_ones() -> None:
    x, fps = _right_hand(seed=1)
    x = x[:300]
    wide = np.zeros((2 * len(x), 3), order="F")
    wide[::2, 1:] = x  # every other row of a column-major array: neither stride is 1 element
    config = StreamConfig(max_lag_s=0.5, warmup_s=1.0)
    contiguous = _stream_all(Stream(PrimitiveSet.default(), config=config, fps=fps), x, [7])
    strided = _stream_all(
        Stream(PrimitiveSet.default(), config=config, fps=fps), wide[::2, 1:], [7]
    )
    assert contiguous
    assert [_key(s) for s in strided] == [_key(s) for s in contiguous]


def test_decisions_come_within_the_lag_and_partial_guesses_ahead() -> None:
    x, fps = _right_hand(seed=2)
    stream = Stream(PrimitiveSet.default(), config=StreamConfig(max_lag_s=0.5), fps=fps)
    lag = int(np.ceil(0.5 * fps))
    warmup = int(np.ceil(stream_config_warmup() * fps))
    guessed = False
    decisions = []
    for t in range(len(x)):
        decisions += stream.push_decisions(x[t])
        guessed = guessed or bool(stream.partial())
    assert guessed
    assert decisions
    for d in decisions:
        if d.segment.last_frame >= warmup:
            assert d.decided_frame <= d.segment.last_frame + lag
        assert d.positions.shape == (d.segment.last_frame - d.segment.first_frame + 1, 2)


def stream_config_warmup() -> float:
    return StreamConfig().warmup_s


def test_tracker_gaps_end_a_run_and_the_stream_goes_on() -> None:
    motion = synth.test_motion("arm_waves", seed=0)
    x = motion.endpoints["right"][:320].copy()  # it has its own gaps at 52, 139, 179
    x[200:205] = np.nan
    stream = Stream(PrimitiveSet.default(), fps=motion.fps, extent=150.0)
    live = _stream_all(stream, x, [25])
    assert any(s.end < 200 for s in live) and any(s.start > 205 for s in live)
    assert all(a.end < b.start for a, b in itertools.pairwise(live))
    assert not any(s.start <= 202 <= s.end for s in live)


def test_bad_input_is_refused_with_typed_errors() -> None:
    stream = Stream(PrimitiveSet.default(), fps=30.0)
    with pytest.raises(ShapeError, match="frames"):
        stream.push(np.zeros((3, 3)))
    bad = np.zeros((3, 2))
    bad[1, 0] = np.inf
    with pytest.raises(PrimimitError, match="frame 1"):
        stream.push(bad)
    assert stream.received == 0
    with pytest.raises(ParameterError, match="max_lag_s"):
        Stream(PrimitiveSet.default(), config=StreamConfig(max_lag_s=0.0), fps=30.0)
    with pytest.raises(ParameterError, match="fps"):
        Stream(PrimitiveSet.default(), fps=-1.0)
    with pytest.raises(ParameterError, match="floor"):
        Stream(PrimitiveSet.default(), fps=30.0, floor=-1.0)
    with pytest.raises(ParameterError, match="arms"):
        Stream(PrimitiveSet.default(), fps=30.0, arms="both")


def test_the_public_name_is_exported() -> None:
    assert primimit.Stream is Stream
    assert StreamConfig().decoder == primimit.DecoderConfig()
