"""Resampler: clean's constant-rate grid sample by sample, bit for bit, for any chunking."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from primimit.errors import ParameterError, ShapeError
from primimit.io import Resampler, Tracking, clean, read_tracking

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "msrc12" / "data"
NAMES = ("a", "b", "c")


def _irregular(seed: int, n: int = 120) -> Tracking:
    """Samples at a jittery ~30 Hz clock with jumps, three joints with gaps of any length."""
    rng = np.random.default_rng(seed)
    steps = rng.uniform(0.025, 0.045, n - 1)
    steps[rng.random(n - 1) < 0.05] = rng.uniform(0.06, 0.4)  # the tracker skips
    times = 1000.0 + np.concatenate([[0.0], np.cumsum(steps)])
    positions = np.cumsum(rng.normal(0.0, 1.0, (n, len(NAMES), 2)), axis=0)
    for j in range(len(NAMES)):
        for _ in range(3):
            a = int(rng.integers(0, n))
            positions[a : a + int(rng.integers(1, 12)), j] = np.nan
    return Tracking(positions, times, 30.0, NAMES, "px", "irregular", "table")


def _resampled(rec: Tracking, cuts: list[int]) -> np.ndarray:
    r = Resampler(rec.fps, 0.2, n_streams=rec.positions.shape[1])
    edges = [0, *sorted({c % (rec.n_frames + 1) for c in cuts}), rec.n_frames]
    parts = [
        r.push(rec.timestamps_s[a:b], rec.positions[a:b]) for a, b in itertools.pairwise(edges)
    ]
    return np.concatenate([*parts, r.flush()])


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), cuts=st.lists(st.integers(0, 200), max_size=10))
def test_the_grid_is_cleans_for_any_chunking(seed: int, cuts: list[int]) -> None:
    rec = _irregular(seed)
    cleaned, report = clean(rec, repair_glitches=False, trim=False, joints=list(NAMES))
    assert report.resampled
    out = _resampled(rec, cuts)
    assert out.shape == cleaned.positions.shape
    assert np.array_equal(out, cleaned.positions, equal_nan=True)


def test_rows_wait_for_a_gap_at_most_max_gap_s() -> None:
    r = Resampler(10.0, 0.2, n_streams=2)
    both = np.array([[0.0, 0.0], [0.0, 0.0]])
    assert len(r.push([0.0], [both])) == 1
    lost = np.array([[1.0, 1.0], [np.nan, np.nan]])
    assert len(r.push([0.1], [lost])) == 0  # the second stream may come back
    assert len(r.push([0.2], [lost])) == 0
    out = r.push([0.35], [lost])  # 0.35 s without it: a long gap, rows 1 to 3 are NaN
    assert len(out) == 3 and np.isnan(out[:, 1]).all()
    assert np.allclose(out[:, 0, 0], [1.0, 1.0, 1.0])
    assert len(r.flush()) == 0


def test_bad_input_is_a_typed_error() -> None:
    r = Resampler(30.0, n_streams=2)
    with pytest.raises(ShapeError, match=r"expected \(1, 2, n_dims\)"):
        r.push([0.0], np.zeros((1, 3, 2)))
    r.push([0.0], np.zeros((1, 2, 2)))
    with pytest.raises(ParameterError, match="expected each after the one before"):
        r.push([0.0], np.zeros((1, 2, 2)))
    with pytest.raises(ParameterError, match="finite seconds"):
        r.push([np.nan], np.zeros((1, 2, 2)))
    with pytest.raises(ShapeError, match="expected 2 coordinates as before, got 3"):
        r.push([1.0], np.zeros((1, 2, 3)))
    with pytest.raises(ParameterError, match="fps"):
        Resampler(0.0)


def test_a_real_kinect_recording_is_gridded_as_clean_grids_it() -> None:
    files = sorted(DATA.glob("*.csv"))
    if not files:
        pytest.skip(f"MSRC-12 data not found at {DATA}")
    rec = read_tracking(files[0])
    cleaned, report = clean(rec, repair_glitches=False, trim=False)
    assert report.resampled
    out = _resampled(rec, list(range(0, rec.n_frames, 29)))
    assert np.array_equal(out, cleaned.positions, equal_nan=True)
