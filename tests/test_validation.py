"""Local validation and the merge of decoded windows against plain-loop oracles."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from primimit.errors import ParameterError, ShapeError
from primimit.validation import local_valid, merge_windows


def _valid_oracle(starts: list[int], weights: list[float], a: float, window: int) -> list[bool]:
    return [
        w > a * max(v for s2, v in zip(starts, weights, strict=True) if abs(s2 - s) <= window)
        for s, w in zip(starts, weights, strict=True)
    ]


def _merge_oracle(
    windows: list[tuple[int, int, float, int]], gap: int
) -> list[tuple[int, int, int, float, int]]:
    rows: list[list[float]] = []
    for s, o, g, n in windows:
        if rows and rows[-1][2] == o and s - (rows[-1][1] + rows[-1][4]) <= gap:
            rows[-1][1], rows[-1][3], rows[-1][4] = s, rows[-1][3] + g, n
        else:
            rows.append([s, s, o, g, n])
    return [(int(r[0]), int(r[1]), int(r[2]), r[3], int(r[4])) for r in rows]


@given(
    st.lists(st.tuples(st.integers(0, 50), st.floats(0.0, 100.0, allow_nan=False)), max_size=40),
    st.floats(0.01, 1.0),
    st.integers(0, 60),
)
def test_local_valid_is_the_neighbourhood_rule(
    pairs: list[tuple[int, float]], a: float, window: int
) -> None:
    starts = np.cumsum([p[0] for p in pairs]).tolist()
    weights = [p[1] for p in pairs]
    got = local_valid(starts, weights, a, window).tolist()
    assert got == _valid_oracle(starts, weights, a, window)


@given(
    st.lists(
        st.tuples(
            st.integers(0, 6),  # gap after the previous window
            st.integers(0, 2),  # owner
            st.floats(0.0, 50.0, allow_nan=False),
            st.integers(1, 20),  # length
        ),
        max_size=40,
    ),
    st.integers(0, 4),
)
def test_merge_windows_joins_neighbours_of_one_description(
    drawn: list[tuple[int, int, float, int]], gap: int
) -> None:
    windows: list[tuple[int, int, float, int]] = []
    end = 0
    for before, who, gain, length in drawn:
        windows.append((end + before, who, gain, length))
        end += before + length
    expected = _merge_oracle(windows, gap)
    starts, owner, gains, lengths = (
        np.array([w[k] for w in windows], dtype=dt)
        for k, dt in enumerate((np.int64, np.int64, np.float64, np.int64))
    )
    t = merge_windows(starts, owner, gains, lengths, gap)
    got = list(
        zip(
            t["start"].tolist(),
            t["end"].tolist(),
            t["index"].tolist(),
            t["weight"].tolist(),
            t["length"].tolist(),
            strict=True,
        )
    )
    assert [r[:3] + r[4:] for r in got] == [r[:3] + r[4:] for r in expected]
    assert np.allclose([r[3] for r in got], [r[3] for r in expected])


def test_local_valid_names_its_bad_parameters() -> None:
    with pytest.raises(ParameterError, match="window"):
        local_valid([0], [1.0], 0.1, -1)
    with pytest.raises(ParameterError, match="threshold"):
        local_valid([0], [1.0], 0.0, 10)
    with pytest.raises(ShapeError, match="weights"):
        local_valid([0, 1], [1.0], 0.1, 10)
