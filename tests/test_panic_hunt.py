"""Random shapes, dtypes and values thrown at every public function of the core API: only a
primimit error or a TypeError may come back. A Rust panic (pyo3's PanicException, a
BaseException) or any other exception fails the test."""

from __future__ import annotations

import contextlib
from typing import Any

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import primimit
from primimit import PrimimitError, PrimitiveSet

SET = PrimitiveSet.geometric(line_frames=(5,), circle_frames=(8,), arc_frames=(6,))

dtypes: st.SearchStrategy[Any] = st.sampled_from(
    [np.float64, np.float32, np.int64, np.int8, np.uint8, np.bool_, np.complex128, "U3", object]
)
shapes = hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=12)


@st.composite
def arrays(draw: st.DrawFn) -> Any:
    dtype: Any = draw(dtypes)
    shape = draw(shapes)
    if dtype is object:
        return np.empty(shape, dtype=object)
    if dtype == "U3":
        return np.full(shape, "ab", dtype="U3")
    elements = None
    if np.dtype(dtype).kind == "f":
        elements = st.floats(allow_nan=True, allow_infinity=True, width=32)
    return draw(hnp.arrays(dtype, shape, elements=elements))


anything = st.one_of(
    arrays(),
    st.none(),
    st.integers(-5, 5),
    st.floats(allow_nan=True),
    st.text(max_size=4),
    st.lists(st.lists(st.floats(), max_size=3), max_size=4),
)
numbers = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-3, 5), st.none())


def _only_our_errors(call: Any) -> None:
    with contextlib.suppress(PrimimitError, TypeError):
        call()


@given(anything, numbers)
def test_encode(value: Any, min_step: Any) -> None:
    _only_our_errors(lambda: primimit.encode(value, min_step=min_step))


# Streams of the right width, so the calls get past the shape checks into the kernels:
# NaN gaps, infinities, huge and tiny steps, a few frames or a few hundred.
streams = hnp.arrays(
    np.float64,
    st.tuples(st.integers(0, 300), st.just(2)),
    elements=st.floats(allow_nan=True, allow_infinity=True),
) | hnp.arrays(
    np.float64,
    st.tuples(st.integers(0, 300), st.just(2)),
    elements=st.floats(-50.0, 50.0) | st.just(np.nan),
)
modes = st.sampled_from([*primimit.classification.MODES, "x"])


@given(
    anything | streams,
    numbers,
    st.sampled_from(["fast", "direct", "x"]),
    st.integers(-1, 3),
    modes,
    st.sampled_from(["raise", "split"]),
    numbers,
)
def test_classify(
    value: Any, threshold: Any, kernel: str, threads: int, mode: str, nan: str, min_step: Any
) -> None:
    _only_our_errors(
        lambda: primimit.classify(
            value,
            SET,
            threshold=threshold,
            kernel=kernel,
            threads=threads,
            mode=mode,
            nan=nan,
            min_step=min_step,
        )
    )


@given(st.dictionaries(st.sampled_from(["left", "right", "x"]), anything, max_size=2))
def test_classify_body(streams: dict[str, Any]) -> None:
    _only_our_errors(lambda: primimit.classify_body(streams, SET))


@given(
    anything | streams, st.integers(-2, 40), st.sampled_from(["paper", "calibrated", "dtw", "x"])
)
def test_match(value: Any, length: int, mode: str) -> None:
    _only_our_errors(lambda: primimit.match(value, SET, length=length, mode=mode))


@given(st.lists(arrays(), max_size=3), st.none() | st.lists(st.text(max_size=3), max_size=3))
def test_from_arrays(gradients: list[Any], names: Any) -> None:
    _only_our_errors(lambda: PrimitiveSet.from_arrays(gradients, names=names))


@given(anything, st.lists(st.tuples(st.text(max_size=5), numbers, numbers), max_size=3))
def test_from_segments(value: Any, rows: list[tuple[Any, Any, Any]]) -> None:
    table = [
        {"arm": arm, "start_frame": a, "end_frame": b, "name": "n", "kind": "line"}
        for arm, a, b in rows
    ]
    _only_our_errors(lambda: PrimitiveSet.from_segments(value, table))
