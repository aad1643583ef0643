"""classify() against the numpy oracle of Eq. 1, 5 and 6, and its error and threading
contracts."""

from __future__ import annotations

import threading

import numpy as np
import numpy.typing as npt
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import oracle
import primimit
from primimit import ParameterError, PrimitiveSet, ShapeError, classify

Array = npt.NDArray[np.float64]


def _walk(steps: Array, still_every: int) -> Array:
    steps = steps.copy()
    if still_every:
        steps[::still_every] = 0.0  # zero-length steps: zero gradients
    return np.vstack([np.zeros((1, steps.shape[1])), np.cumsum(steps, axis=0)])


@st.composite
def problems(draw: st.DrawFn) -> tuple[Array, PrimitiveSet]:
    d = draw(st.sampled_from([2, 3]))
    n = draw(st.integers(1, 120))
    steps = draw(hnp.arrays(np.float64, (n, d), elements=st.floats(-3, 3, width=32)))
    trajectory = _walk(steps, draw(st.integers(0, 4)))
    if draw(st.booleans()):
        trajectory = np.zeros_like(trajectory)  # a constant trajectory
    gradients = oracle.encode(trajectory)
    descriptions = []
    for _ in range(draw(st.integers(1, 6))):
        kind = draw(st.sampled_from(["cut", "random", "long", "whole"]))
        if kind == "cut":  # cut from the stream: exact matches
            start = draw(st.integers(0, n - 1))
            length = draw(st.integers(1, n - start))
            descriptions.append(gradients[start : start + length])
        elif kind == "whole":
            descriptions.append(gradients)
        else:
            length = (
                draw(st.integers(n + 1, n + 10)) if kind == "long" else draw(st.integers(1, 40))
            )
            raw = draw(hnp.arrays(np.float64, (length, d), elements=st.floats(-1, 1, width=32)))
            descriptions.append(oracle.encode(_walk(raw, 0)))
    if draw(st.booleans()):
        descriptions.append(descriptions[0])  # a duplicate: exact ties
    return trajectory, PrimitiveSet.from_arrays(descriptions)


def _assert_matches_oracle(trajectory: Array, ps: PrimitiveSet, kernel: str) -> None:
    gradients = oracle.encode(trajectory)
    r_ref, dist = oracle.responses(gradients, ps.gradients)
    q_ref, l_ref = oracle.best(r_ref)
    c = classify(trajectory, ps, kernel=kernel, keep_responses=True, threshold=0.3)
    assert c.responses is not None
    np.testing.assert_array_equal(c.best, q_ref)
    sure = (dist > 1e-6) | (r_ref == 0)
    np.testing.assert_allclose(c.responses[sure], r_ref[sure], rtol=1e-9, atol=0)
    fitted = q_ref >= 0
    q_dist = np.where(fitted, dist[np.maximum(q_ref, 0), np.arange(len(q_ref))], 1.0)
    ok = q_dist > 1e-6
    np.testing.assert_allclose(c.best_response[ok], l_ref[ok], rtol=1e-9, atol=0)
    expected = oracle.segments(q_ref, c.best_response, 0.3)
    got = [(s.start, s.end, s.index, s.valid) for s in c.segments]
    assert got == [(s.start, s.end, s.index, s.valid) for s in expected]
    np.testing.assert_allclose([s.weight for s in c.segments], [s.weight for s in expected])
    lean = classify(trajectory, ps, kernel=kernel, threshold=0.3)
    np.testing.assert_array_equal(lean.best, c.best)
    np.testing.assert_array_equal(lean.best_response, c.best_response)
    assert lean.responses is None


@given(problems())
def test_fast_kernel_matches_oracle(problem: tuple[Array, PrimitiveSet]) -> None:
    _assert_matches_oracle(*problem, kernel="fast")


@given(problems())
def test_direct_kernel_matches_oracle(problem: tuple[Array, PrimitiveSet]) -> None:
    _assert_matches_oracle(*problem, kernel="direct")


def _line_set() -> PrimitiveSet:
    return PrimitiveSet.from_arrays(
        [np.tile([1.0, 0.0], (8, 1)), np.tile([0.0, -1.0], (12, 1))],
        names=["right", "up"],
        kinds=["line", "line"],
        arms=["left", "right"],
    )


def _long_walk(n: int, seed: int) -> Array:
    rng = np.random.default_rng(seed)
    heading = np.cumsum(rng.normal(0, 0.3, n))
    return _walk(np.column_stack([np.cos(heading), np.sin(heading)]), 0)


def test_one_frame_window_and_two_frames() -> None:
    ps = _line_set()
    c = classify([[0.0, 0.0], [1.0, 0.0]], ps)
    assert c.best.tolist() == [-1] and c.segments == ()
    c = classify(np.column_stack([np.arange(9.0), np.zeros(9)]), ps)
    assert c.best.tolist() == [0] + [-1] * 7 and c.valid[0].name == "right"


def test_threads_do_not_change_results() -> None:
    ps = PrimitiveSet.geometric()
    trajectory = _long_walk(5000, 1)
    reference = classify(trajectory, ps, threads=1, keep_responses=True)
    for threads in (2, 3, 0):
        other = classify(trajectory, ps, threads=threads, keep_responses=True)
        assert other.responses is not None and reference.responses is not None
        np.testing.assert_array_equal(other.responses, reference.responses)
        np.testing.assert_array_equal(other.best, reference.best)


def test_concurrent_python_threads_match_serial_runs() -> None:
    ps = PrimitiveSet.geometric()
    inputs = [_long_walk(20_000, seed) for seed in range(8)]
    serial = [classify(x, ps).best for x in inputs]
    results: dict[int, npt.NDArray[np.int64]] = {}

    def work(k: int) -> None:
        for j in range(k, len(inputs), 4):
            results[j] = classify(inputs[j], ps).best

    workers = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    for j, expected in enumerate(serial):
        np.testing.assert_array_equal(results[j], expected)


def test_arms_same_restricts_the_competition() -> None:
    ps = _line_set()
    path = np.column_stack([np.arange(40.0), np.zeros(40)])
    everyone = classify(path, ps, arm="right", keep_responses=True)
    assert {s.name for s in everyone.valid} == {"right"}
    own = classify(path, ps, arm="right", arms="same", keep_responses=True)
    assert {s.name for s in own.segments} == {"up"}
    assert own.responses is not None and not own.responses[0].any()
    with pytest.raises(ParameterError, match="arm"):
        classify(path, ps, arms="same")


def test_classify_body_keys_by_arm() -> None:
    ps = _line_set()
    path = np.column_stack([np.arange(40.0), np.zeros(40)])
    out = primimit.classify_body({"left": path, "right": path[::-1]}, ps, arms="same")
    assert set(out) == {"left", "right"}
    assert out["left"].arm == "left" and out["left"].valid[0].name == "right"


def test_to_dict_is_json_ready() -> None:
    import json

    c = classify(_long_walk(300, 2), PrimitiveSet.geometric())
    doc = json.loads(c.to_json(signals=True))
    assert len(doc["best"]) == c.n_frames - 1
    assert doc["valid"] and all(s["valid"] for s in doc["valid"])
    assert doc["segments"][0]["last_frame"] == c.segments[0].end + c.segments[0].length


@pytest.mark.parametrize(
    ("trajectory", "error", "pattern"),
    [
        ([[0.0, 0.0], [np.nan, 1.0], [2.0, 2.0]], ParameterError, "trajectory.*frame 1"),
        ([[0.0, 0.0], [1.0, np.inf]], ParameterError, "trajectory.*frame 1"),
        ([0.0, 1.0, 2.0], ShapeError, "trajectory"),
        ([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]], ShapeError, "n_dims 2 to match"),
        ([[0.0, 0.0]], ShapeError, "at least 2 frames"),
        ([["a", "b"], ["c", "d"]], ParameterError, "numeric"),
    ],
)
def test_bad_trajectories(trajectory: object, error: type[Exception], pattern: str) -> None:
    with pytest.raises(error, match=pattern):
        classify(trajectory, _line_set())  # type: ignore[arg-type]


@pytest.mark.parametrize("threshold", [0.0, -0.1, 1.01, float("nan"), float("inf")])
def test_threshold_outside_unit_interval(threshold: float) -> None:
    with pytest.raises(ParameterError, match="threshold"):
        classify(_long_walk(30, 0), _line_set(), threshold=threshold)


def test_bad_sets_and_options() -> None:
    with pytest.raises(ShapeError, match="primitives"):
        PrimitiveSet.from_arrays([])
    with pytest.raises(ShapeError, match="gradients"):
        PrimitiveSet.from_arrays([np.zeros((0, 2))])
    with pytest.raises(ParameterError, match="primitives"):
        classify(_long_walk(30, 0), "not a set")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="kernel"):
        classify(_long_walk(30, 0), _line_set(), kernel="gpu")
    with pytest.raises(ParameterError, match="threads"):
        classify(_long_walk(30, 0), _line_set(), threads=-1)


def test_integer_float32_and_strided_input_are_accepted() -> None:
    ps = _line_set()
    path = np.column_stack([np.arange(40), np.zeros(40, dtype=np.int32)])
    reference = classify(path.astype(np.float64), ps)
    for variant in (path, path.astype(np.float32), np.asfortranarray(path.astype(float))):
        np.testing.assert_array_equal(classify(variant, ps).best, reference.best)
    wide = np.zeros((40, 4))
    wide[:, ::2] = path
    np.testing.assert_array_equal(classify(wide[:, ::2], ps).best, reference.best)


def test_outputs_are_owned_contiguous_float64() -> None:
    trajectory = _long_walk(100, 3)
    before = trajectory.copy()
    c = classify(trajectory, _line_set(), keep_responses=True)
    np.testing.assert_array_equal(trajectory, before)
    for array, dtype in (
        (c.best, np.int64),
        (c.best_response, np.float64),
        (c.responses, np.float64),
    ):
        assert array is not None
        assert array.dtype == dtype and array.flags.c_contiguous and array.flags.writeable
        assert not np.shares_memory(array, trajectory)


def test_nan_split_classifies_each_finite_run() -> None:
    ps = PrimitiveSet.geometric()
    x = _long_walk(300, 4)
    gappy = x.copy()
    gappy[100:110] = np.nan
    with pytest.raises(ParameterError, match="frame 100"):
        classify(gappy, ps)
    # a recording's streams keep long tracker gaps: the error names the hand and the cure
    with pytest.raises(ParameterError, match=r"\(left hand\).*10 frames with NaN.*nan=\"split\""):
        primimit.classify_body({"left": gappy, "right": x}, ps)
    split = classify(gappy, ps, nan="split", keep_responses=True)
    first, second = classify(x[:100], ps), classify(x[110:], ps)
    np.testing.assert_array_equal(split.best[:99], first.best)
    np.testing.assert_array_equal(split.best[110:], second.best)
    assert (split.best[99:110] == -1).all()
    assert split.responses is not None
    assert not split.responses[:, 99:110].any()
    assert all(s.last_frame < 100 or s.first_frame >= 110 for s in split.segments)
    with pytest.raises(ParameterError, match="only NaN"):
        classify(np.full((5, 2), np.nan), ps, nan="split")


@given(problems(), st.lists(st.floats(0.1, 10.0), min_size=8, max_size=8))
def test_scales_multiply_responses_before_the_winner(
    problem: tuple[Array, PrimitiveSet], raw: list[float]
) -> None:
    trajectory, ps = problem
    scales = np.asarray(raw[: len(ps)] + [1.0] * max(0, len(ps) - len(raw)))
    r_ref, _ = oracle.responses(oracle.encode(trajectory), ps.gradients)
    q_ref, _ = oracle.best(r_ref * scales[:, None])
    for kernel in ("fast", "direct"):
        got = primimit.respond(trajectory, ps, scales=scales, kernel=kernel)
        np.testing.assert_array_equal(got.best, q_ref)


def test_bad_scales() -> None:
    ps = _line_set()
    path = _long_walk(30, 0)
    with pytest.raises(ShapeError, match="scales"):
        classify(path, ps, scales=[1.0])
    with pytest.raises(ParameterError, match="scales"):
        classify(path, ps, scales=[1.0, -1.0])
