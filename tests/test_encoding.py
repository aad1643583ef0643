"""encode() against the oracle, and its input contract."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import oracle
from primimit import ParameterError, ShapeError, encode


@given(
    hnp.arrays(
        np.float64,
        st.tuples(st.integers(2, 60), st.sampled_from([2, 3])),
        elements=st.floats(-1e3, 1e3),
    ),
    st.sampled_from([0.0, 0.5, 3.0]),
)
def test_matches_oracle_and_is_unit_or_zero(trajectory: np.ndarray, min_step: float) -> None:
    got = encode(trajectory, min_step=min_step)
    np.testing.assert_allclose(got, oracle.encode(trajectory, min_step), rtol=1e-12, atol=1e-15)
    norms = np.linalg.norm(got, axis=1)
    assert np.all((np.abs(norms - 1) < 1e-12) | (norms == 0))


@given(
    hnp.arrays(
        np.float64,
        st.tuples(st.integers(2, 30), st.sampled_from([2, 3])),
        elements=st.floats(allow_nan=False, allow_infinity=False),
    ),
    st.sampled_from([0.0, 1e-200, 1e200]),
)
def test_any_finite_positions_match_the_oracle(trajectory: np.ndarray, min_step: float) -> None:
    # tiny steps whose squares underflow, huge ones whose differences overflow
    got = encode(trajectory, min_step=min_step)
    assert np.isfinite(got).all()
    np.testing.assert_allclose(got, oracle.encode(trajectory, min_step), rtol=1e-9, atol=1e-12)


def test_constant_trajectory_is_all_zero() -> None:
    assert not encode(np.ones((10, 3))).any()


@pytest.mark.parametrize(
    ("value", "error", "pattern"),
    [
        (np.zeros((1, 2)), ShapeError, "at least 2 frames"),
        (np.zeros((5, 4)), ShapeError, "n_dims 2 or 3"),
        (np.zeros((5, 2, 1)), ShapeError, "2-d"),
        (np.array([[0.0, 0.0], [np.inf, 0.0]]), ParameterError, "frame 1"),
        (np.array([[True, False], [False, True]]), ParameterError, "numeric"),
    ],
)
def test_bad_input(value: np.ndarray, error: type[Exception], pattern: str) -> None:
    with pytest.raises(error, match=pattern):
        encode(value)


def test_negative_min_step() -> None:
    with pytest.raises(ParameterError, match="min_step"):
        encode(np.zeros((3, 2)), min_step=-1.0)
