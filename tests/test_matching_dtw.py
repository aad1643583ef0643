"""match()'s DTW modes in Rust against the former Python double loop (tests/oracle_matching.py),
match_many against match, thread counts, and the length limit at both layers."""

from __future__ import annotations

import contextlib
import time

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import oracle_matching
import primimit.matching
from primimit import ParameterError, PrimitiveSet, ShapeError, _core, match
from primimit.matching import match_many

MODES = ("calibrated", "dtw")


def native(
    segments: list[np.ndarray], gradients: list[np.ndarray], length: int, band: int | None
) -> np.ndarray:
    """``_core.match_distances`` on every core."""
    return _core.match_distances(segments, gradients, length, band, 0)


@st.composite
def cases(draw: st.DrawFn) -> tuple[np.ndarray, list[np.ndarray], int]:
    """A random segment (with repeated frames: zero steps) and descriptions."""
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    d = draw(st.sampled_from([2, 3]))
    frames = draw(st.integers(2, 60))
    steps = rng.normal(size=(frames - 1, d)) * rng.choice([0.0, 1.0, 1.0, 1.0], (frames - 1, 1))
    segment = np.vstack([np.zeros((1, d)), np.cumsum(steps, 0)]) * 10.0 ** rng.integers(-3, 4)
    descriptions = []
    for _ in range(draw(st.integers(1, 6))):
        g = rng.normal(size=(int(rng.integers(1, 40)), d))
        g *= rng.choice([0.0, 1.0, 1.0], (g.shape[0], 1))
        norms = np.linalg.norm(g, axis=1, keepdims=True)
        descriptions.append(np.divide(g, norms, out=np.zeros_like(g), where=norms > 0))
    return segment, descriptions, draw(st.integers(1, 48))


@given(cases(), st.sampled_from(MODES))
def test_the_rust_dtw_equals_the_python_double_loop(
    case: tuple[np.ndarray, list[np.ndarray], int], mode: str
) -> None:
    segment, descriptions, length = case
    ps = PrimitiveSet.from_arrays(descriptions)
    got = match(segment, ps, length=length, mode=mode).distances
    want = oracle_matching.match_distances(segment, descriptions, length, mode)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)


@given(cases(), st.sampled_from(MODES))
def test_match_many_equals_match_for_any_thread_count(
    case: tuple[np.ndarray, list[np.ndarray], int], mode: str
) -> None:
    segment, descriptions, length = case
    ps = PrimitiveSet.from_arrays(descriptions)
    segments = [segment, segment[::-1], segment[: max(2, len(segment) // 2)]]
    one = [match(s, ps, length=length, mode=mode, threads=1) for s in segments]
    for threads in (0, 1, 2, 3):
        many = match_many(segments, ps, length=length, mode=mode, threads=threads)
        assert [m.index for m in many] == [m.index for m in one]
        for a, b in zip(many, one, strict=True):
            assert np.array_equal(a.distances, b.distances)


def test_many_segments_and_descriptions_cross_the_work_tiles() -> None:
    # 70 x 40 pairs: tiles of 32 x 32 leave partial tiles on both axes
    rng = np.random.default_rng(3)
    paths = [np.cumsum(rng.normal(size=(int(rng.integers(5, 50)), 2)), 0) for _ in range(70)]
    ps = PrimitiveSet.from_arrays([primimit.encode(p[:20]) for p in paths[:40]])
    many = match_many(paths, ps, length=12, mode="calibrated", threads=2)
    for k in (0, 31, 32, 63, 64, 69):
        want = oracle_matching.match_distances(paths[k], ps.gradients, 12, "calibrated")
        np.testing.assert_allclose(many[k].distances, want, rtol=0, atol=1e-9)


def test_match_many_paper_mode_and_arm_and_empty_input() -> None:
    ps = PrimitiveSet.geometric()
    t = np.linspace(0, 1, 45)
    up = np.column_stack([0 * t, -100 * t])
    (m,) = match_many([up], ps, arm="left")
    ref = match(up, ps, arm="left")
    assert np.array_equal(m.distances, ref.distances) and m.name == ref.name
    assert match_many([], ps, mode="dtw") == []
    with pytest.raises(ShapeError, match=r"segments\[1\]"):
        match_many([up, np.zeros((1, 2))], ps, mode="dtw")
    with pytest.raises(ParameterError, match="segments"):
        match_many(up, ps)  # type: ignore[arg-type]


def test_a_huge_length_is_refused_before_anything_is_resampled(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    def refuse(*_: object) -> None:
        raise AssertionError("resampled before the length check")

    monkeypatch.setattr(primimit.matching, "resample_path", refuse)
    ps = PrimitiveSet.geometric()
    line = np.column_stack([np.arange(10.0), np.zeros(10)])
    assert _core.MATCH_MAX_LENGTH == 4096
    for mode in ("paper", *MODES):
        with pytest.raises(ParameterError, match="length: expected an integer from 1 to 4096"):
            match(line, ps, length=10**6, mode=mode)
    # the native layer refuses it too, with the same class and text, before copying input
    start = time.perf_counter()
    with pytest.raises(ParameterError, match="length: expected an integer from 1 to 4096"):
        native([line], ps.gradients, 10**6, None)
    assert time.perf_counter() - start < 0.5
    assert match(line, ps, length=4096, mode="calibrated").length == 4096


@pytest.mark.parametrize(
    ("call", "error", "pattern"),
    [
        (lambda s, g: native([s], g, 0, None), ParameterError, "length"),
        (lambda s, g: _core.match_distances([s], g, 8, None, 5000), ParameterError, "threads"),
        (lambda s, g: native([s], [], 8, None), ShapeError, "primitives"),
        (lambda s, g: native([s[:1]], g, 8, None), ShapeError, "segments"),
        (lambda s, g: native([np.zeros((4, 3))], g, 8, None), ShapeError, "n_dims 2"),
        (lambda s, g: native([s * np.nan], g, 8, None), ParameterError, "frame 0"),
        (lambda s, g: native([s], [g[0], g[1][:, :1]], 8, None), ShapeError, "primitives"),
        (lambda s, g: native([s], [g[0][:0]], 8, None), ShapeError, "primitives"),
        (lambda s, g: native([s], [g[0] + np.inf], 8, None), ParameterError, "primitives"),
    ],
)
def test_core_errors_map_to_the_python_classes(
    call: object, error: type[Exception], pattern: str
) -> None:
    line = np.column_stack([np.arange(10.0), np.zeros(10)])
    with pytest.raises(error, match=pattern):
        call(line, PrimitiveSet.geometric().gradients)  # type: ignore[operator]


def test_outputs_are_fresh_float64_and_strided_inputs_give_the_same_answer() -> None:
    ps = PrimitiveSet.geometric()
    rng = np.random.default_rng(5)
    base = np.cumsum(rng.normal(size=(40, 4)), 0)
    strided = base[::2, ::2]  # neither row- nor column-contiguous
    out = native([strided], ps.gradients, 16, 1)
    assert out.dtype == np.float64 and out.flags.c_contiguous and out.flags.writeable
    assert out.shape == (1, len(ps))
    dense = native([np.ascontiguousarray(strided)], ps.gradients, 16, 1)
    assert np.array_equal(out, dense)
    fortran = match(np.asfortranarray(strided), ps, mode="dtw").distances
    assert np.array_equal(fortran, match(strided.copy(), ps, mode="dtw").distances)


def test_band_zero_is_the_squared_eq3_distance() -> None:
    ps = PrimitiveSet.geometric()
    t = np.linspace(0, 2 * np.pi, 45)
    circle = np.column_stack([50 * np.sin(t), -40 * np.cos(t)])
    eq3 = match(circle, ps, length=20).distances
    banded = native([circle], ps.gradients, 20, 0)[0]
    np.testing.assert_allclose(np.sqrt(banded), eq3, rtol=1e-12, atol=1e-12)


@given(
    st.lists(
        st.one_of(
            st.none(),
            st.text(max_size=3),
            st.lists(st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=3)),
        ),
        max_size=3,
    )
    | st.none()
    | st.integers(),
    st.integers(-2, 5000) | st.floats() | st.booleans(),
    st.sampled_from(["paper", "calibrated", "dtw", "x"]),
    st.integers(-1, 3) | st.booleans() | st.none(),
)
def test_match_many_raises_only_our_errors(
    segments: object, length: object, mode: str, threads: object
) -> None:
    ps = PrimitiveSet.geometric(line_frames=(5,), circle_frames=(8,), arc_frames=(6,))
    # a Rust panic (pyo3's PanicException) is a BaseException: it is not suppressed
    with contextlib.suppress(primimit.PrimimitError, TypeError):
        match_many(segments, ps, length=length, mode=mode, threads=threads)  # type: ignore[arg-type]


def test_python_threads_share_the_native_call() -> None:
    # the GIL is released inside: two Python threads get the answers one thread gets
    from concurrent.futures import ThreadPoolExecutor

    ps = PrimitiveSet.geometric()
    rng = np.random.default_rng(9)
    paths = [np.cumsum(rng.normal(size=(45, 2)), 0) for _ in range(40)]
    alone = [m.distances for m in match_many(paths, ps, mode="dtw")]
    with ThreadPoolExecutor(2) as pool:
        both = list(pool.map(lambda _: match_many(paths, ps, mode="dtw"), range(4)))
    for run in both:
        for a, b in zip(run, alone, strict=True):
            assert np.array_equal(a.distances, b)
    inputs = [np.asarray(p) for p in paths]
    out = _core.match_distances(inputs, ps.gradients, 16, None, 0)
    assert not any(np.shares_memory(out, x) for x in inputs + ps.gradients)


@pytest.mark.parametrize("mode", MODES)
def test_bit_for_bit_the_former_loop_on_the_training_motion(mode: str) -> None:
    # with the package's own encode (the oracle's differs by an ulp), the distances are the
    # former Python loop's exactly
    from primimit import encode, synth

    ps = PrimitiveSet.default()
    motion = synth.default_training_motion()
    band = 2 if mode == "calibrated" else None
    for truth in motion.truth[:12]:
        x = motion.endpoints[truth.arm][truth.start_frame : truth.end_frame + 1]
        if np.isnan(x).any():
            continue
        target = encode(oracle_matching.resample_path(x, 33))
        want = np.array(
            [
                oracle_matching.dtw_distance(
                    target, encode(oracle_matching.resample_path(p.path(), 33)), band=band
                )
                for p in ps
            ]
        )
        want = want / 64.0 if mode == "calibrated" else want
        assert np.array_equal(match(x, ps, mode=mode).distances, want)
