"""Distortion exactly as DESIGN.md 3.10: I_d = d * y + I, y ~ U[0, 1) per coordinate."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from primimit import synth
from primimit.errors import ParameterError, ShapeError


@settings(max_examples=30)
@given(
    st.integers(1, 200),
    st.sampled_from([2, 3]),
    st.floats(0.0, 30.0),
    st.integers(0, 2**32 - 1),
)
def test_uniform_is_the_papers_formula(n: int, dims: int, level: float, seed: int) -> None:
    trajectory = np.random.default_rng(1).normal(size=(n, dims)) * 50.0
    expected = level * np.random.default_rng(seed).random((n, dims)) + trajectory
    got = synth.distort(trajectory, level, seed=seed)
    assert np.array_equal(got, expected)
    offset = got - trajectory
    assert (offset >= 0.0).all()
    assert (offset <= level).all()


def test_uniform_noise_has_mean_half_the_level() -> None:
    offset = synth.distort(np.zeros((200_000, 2)), 10.0, seed=0)
    assert offset.mean() == pytest.approx(5.0, abs=0.05)
    assert offset.std() == pytest.approx(10.0 / np.sqrt(12.0), rel=0.01)


def test_gaussian_is_zero_mean_with_the_same_variance() -> None:
    offset = synth.distort(np.zeros((200_000, 2)), 10.0, seed=0, kind="gaussian")
    assert offset.mean() == pytest.approx(0.0, abs=0.05)
    assert offset.std() == pytest.approx(10.0 / np.sqrt(12.0), rel=0.01)


def test_seeded_and_input_untouched() -> None:
    trajectory = np.arange(20.0).reshape(10, 2)
    before = trajectory.copy()
    a = synth.distort(trajectory, 5.0, seed=3)
    b = synth.distort(trajectory, 5.0, seed=3)
    c = synth.distort(trajectory, 5.0, seed=4)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)
    assert np.array_equal(trajectory, before)
    assert np.array_equal(synth.distort(trajectory, 0.0, seed=3), trajectory)


def test_nan_frames_stay_nan() -> None:
    trajectory = np.zeros((5, 2))
    trajectory[2] = np.nan
    out = synth.distort(trajectory, 3.0)
    assert np.isnan(out[2]).all()
    assert np.isfinite(np.delete(out, 2, axis=0)).all()


def test_endpoint_dicts_and_motions() -> None:
    motion = synth.training_motion(seed=0)
    ends = synth.distort(motion.endpoints, 5.0, seed=7)
    assert set(ends) == {"left", "right"}
    rng = np.random.default_rng(7)
    expected_left = 5.0 * rng.random(motion.endpoints["left"].shape) + motion.endpoints["left"]
    assert np.array_equal(ends["left"], expected_left, equal_nan=True)
    noisy = synth.distort(motion, 5.0, seed=7)
    assert isinstance(noisy, synth.Motion)
    assert noisy.truth == motion.truth
    offset = noisy.figure - motion.figure
    finite = offset[np.isfinite(offset)]
    assert (finite >= 0.0).all()
    assert (finite <= 5.0).all()


def test_errors() -> None:
    with pytest.raises(ParameterError, match="level"):
        synth.distort(np.zeros((3, 2)), -1.0)
    with pytest.raises(ParameterError, match="level"):
        synth.distort(np.zeros((3, 2)), float("inf"))
    with pytest.raises(ParameterError, match="kind"):
        synth.distort(np.zeros((3, 2)), 1.0, kind="salt")
    with pytest.raises(ShapeError, match="trajectory"):
        synth.distort(np.zeros(3), 1.0)
    with pytest.raises(ParameterError, match="trajectory"):
        synth.distort(np.array([["a", "b"]]), 1.0)


@pytest.mark.parametrize(
    "call",
    [
        lambda: synth.distort(np.zeros((4, 2)), 1.0, seed=-1),
        lambda: synth.test_motion("arm_waves", seed=-1),
        lambda: synth.default_training_motion(-1),
    ],
)
def test_a_negative_seed_is_a_parameter_error(call: object) -> None:
    # NumPy's bare "ValueError: expected non-negative integer" named nothing, and escaped
    # `primimit demo --seed -1` as a traceback
    with pytest.raises(ParameterError, match=r"^seed: expected None or an integer >= 0, got -1"):
        call()  # type: ignore[operator]
