"""`GapBridge` and `GlitchFilter` against `clean`: the same frames, any chunking."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from primimit.errors import ShapeError
from primimit.io import GapBridge, GlitchFilter, Tracking, clean


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    chunk=st.integers(1, 50),
    max_gap_s=st.sampled_from([0.0, 0.1, 0.2, 0.5]),
)
def test_the_bridge_is_cleanings_gap_filling(seed: int, chunk: int, max_gap_s: float) -> None:
    rng = np.random.default_rng(seed)
    n = 200
    x = np.cumsum(rng.normal(size=(n, 2, 2)), axis=0)
    for _ in range(8):  # gaps of 1 to 25 frames in either hand
        a, length, hand = int(rng.integers(0, n)), int(rng.integers(1, 26)), int(rng.integers(2))
        x[a : a + length, hand] = np.nan
    bridge = GapBridge(30.0, max_gap_s, n_streams=2)
    parts = [bridge.push(x[i : i + chunk]) for i in range(0, n, chunk)]
    out = np.concatenate([*parts, bridge.flush()])
    tracking = Tracking(x, np.arange(n) / 30.0, 30.0, ("L", "R"), "px", "test", "table")
    cleaned, _ = clean(tracking, max_gap_s=max_gap_s, repair_glitches=False, trim=False)
    assert out.shape == x.shape
    np.testing.assert_array_equal(np.isnan(out), np.isnan(cleaned.positions))
    np.testing.assert_allclose(out, cleaned.positions, atol=1e-9)


def test_a_frame_is_held_at_most_max_gap_s() -> None:
    bridge = GapBridge(10.0, 0.5, n_streams=1)
    assert len(bridge.push([[[0.0]]])) == 1
    held = [len(bridge.push([[[np.nan]]])) for _ in range(6)]
    assert held == [0, 0, 0, 0, 5, 1]  # 4 missing frames could still be bridged, not 5


def test_frames_of_another_shape_are_refused() -> None:
    bridge = GapBridge(30.0)
    with pytest.raises(ShapeError, match="frames"):
        bridge.push(np.zeros((1, 3, 2)))
    bridge.push(np.zeros((1, 2, 2)))
    with pytest.raises(ShapeError, match="frames"):
        bridge.push(np.zeros((1, 2, 3)))


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), chunk=st.integers(1, 40), half=st.integers(1, 4))
def test_the_glitch_filter_flags_what_cleaning_flags(seed: int, chunk: int, half: int) -> None:
    rng = np.random.default_rng(seed)
    n = 150
    x = np.cumsum(rng.normal(size=(n, 2, 2)), axis=0)
    for a in rng.integers(0, n, 10):  # excursions of 1 to 3 frames, and a gap
        x[a : a + int(rng.integers(1, 4)), int(rng.integers(2))] += 40.0
    x[60:63, 0] = np.nan
    glitches = GlitchFilter(10.0, half, n_streams=2)
    parts = [glitches.push(x[i : i + chunk]) for i in range(0, n, chunk)]
    out = np.concatenate([*parts, glitches.flush()])
    tracking = Tracking(x, np.arange(n) / 30.0, 30.0, ("L", "R"), "px", "test", "table")
    cleaned, _ = clean(
        tracking, glitch_threshold=10.0, glitch_window=half, max_gap_s=0.0, trim=False
    )
    assert out.shape == x.shape
    np.testing.assert_array_equal(out, cleaned.positions)


def test_the_glitch_filter_delays_by_its_half_window() -> None:
    glitches = GlitchFilter(1.0, 3, n_streams=1)
    out = [len(glitches.push([[[float(k), 0.0]]])) for k in range(6)]
    assert out == [0, 0, 0, 1, 1, 1]
    assert len(glitches.flush()) == 3
