"""Metrics of primimit.evaluate on hand-computed cases, and their invariants."""

from __future__ import annotations

import json
import math
from types import SimpleNamespace as S

import numpy as np
import numpy.typing as npt
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from primimit import ParameterError, ShapeError, TrackingFormatError, evaluate, synth
from primimit.evaluate import (
    Validity,
    expected_distortion_rms,
    rms,
    segment_path_rms,
    segment_rms,
    segment_validity,
)

Array = npt.NDArray[np.float64]


def _line(n: int, step: tuple[float, float] = (1.0, 0.0)) -> Array:
    return np.outer(np.arange(n, dtype=np.float64), np.asarray(step, dtype=np.float64))


# -- rms --------------------------------------------------------------------------------------


def test_rms_of_a_one_frame_shift_is_the_step_length() -> None:
    # A constant-velocity path compared with itself one frame late: every frame is off by
    # one step, (3, 4) -> 5 px.
    path = _line(20, (3.0, 4.0))
    assert rms(path[1:], path[:-1]) == pytest.approx(5.0)


def test_rms_of_a_one_frame_shift_of_a_path_that_stops() -> None:
    # Moving one pixel per frame for 4 steps, then still for 5 frames: shifting by one
    # frame moves only the 4 moving frames, each by 1 px, out of 9 compared.
    path = np.vstack([_line(5), np.tile([[4.0, 0.0]], (5, 1))])
    assert rms(path[1:], path[:-1]) == pytest.approx(np.sqrt(4 / 9))


def test_rms_of_a_constant_offset_is_its_length() -> None:
    path = np.random.default_rng(0).normal(size=(50, 2)) * 40
    assert rms(path, path + np.array([3.0, -4.0])) == pytest.approx(5.0)
    assert rms(path, path + np.array([6.0, 0.0])) == pytest.approx(6.0)


def test_rms_in_3d() -> None:
    assert rms(np.zeros((4, 3)), np.full((4, 3), 2.0)) == pytest.approx(np.sqrt(12.0))


def test_rms_leaves_out_nan_frames() -> None:
    a = np.zeros((4, 2))
    b = np.array([[1.0, 0.0], [np.nan, np.nan], [1.0, 0.0], [100.0, 0.0]])
    a[3] = np.nan
    assert rms(a, b) == pytest.approx(1.0)
    assert np.isnan(rms(np.full((2, 2), np.nan), np.zeros((2, 2))))


def test_rms_refuses_mismatched_shapes_and_bad_values() -> None:
    with pytest.raises(ShapeError, match="estimate"):
        rms(np.zeros((4, 2)), np.zeros((5, 2)))
    with pytest.raises(ShapeError):
        rms(np.zeros(4), np.zeros(4))
    with pytest.raises(ParameterError):
        rms(np.zeros((2, 2)), np.array([[np.inf, 0.0], [0.0, 0.0]]))


paths = st.integers(1, 40).flatmap(
    lambda n: st.tuples(
        hnp.arrays(np.float64, (n, 2), elements=st.floats(-1e3, 1e3)),
        hnp.arrays(np.float64, (n, 2), elements=st.floats(-1e3, 1e3)),
    )
)


@given(paths)
def test_rms_of_a_trajectory_with_itself_is_zero_and_rms_is_symmetric(
    pair: tuple[Array, Array],
) -> None:
    a, b = pair
    assert rms(a, a) == 0.0
    assert rms(a, b) == rms(b, a)
    assert rms(a, b) >= 0.0


@given(paths, st.floats(-100, 100), st.floats(-100, 100))
def test_rms_is_translation_invariant(pair: tuple[Array, Array], dx: float, dy: float) -> None:
    a, b = pair
    shift = np.array([dx, dy])
    assert rms(a + shift, b + shift) == pytest.approx(rms(a, b), abs=1e-6)


# -- per-segment rms ---------------------------------------------------------------------------


def test_segment_rms_averages_per_segment_values() -> None:
    x = np.zeros((12, 2))
    y = x.copy()
    y[4:8] += [0.0, 3.0]  # segment 2: off by 3 everywhere
    y[8] += [4.0, 0.0]  # segment 3: one frame of four off by 4 -> sqrt(16 / 4) = 2
    segments = [
        S(first_frame=0, last_frame=3),
        S(first_frame=4, last_frame=7),
        S(first_frame=8, last_frame=11),
    ]
    assert segment_rms(x, y, segments) == pytest.approx((0.0 + 3.0 + 2.0) / 3)
    assert np.isnan(segment_rms(x, y, []))
    # Segments past the end are clipped, and one wholly past it is left out.
    assert segment_rms(
        x, y, [S(first_frame=8, last_frame=40), S(first_frame=50, last_frame=60)]
    ) == (pytest.approx(2.0))


def test_segment_path_rms_compares_each_path_over_its_frames() -> None:
    x = _line(10)
    paths = [
        S(frames=np.arange(0, 5), path=x[0:5] + np.array([0.0, 1.0])),  # off by 1
        S(frames=np.arange(5, 10), path=x[5:10]),  # exact
        S(frames=np.arange(8, 14), path=np.vstack([x[8:10], np.zeros((4, 2))])),  # clipped
    ]
    assert segment_path_rms(x, paths) == pytest.approx((1.0 + 0.0 + 0.0) / 3)
    with pytest.raises(ShapeError, match=r"paths\[0\]"):
        segment_path_rms(x, [S(frames=np.arange(3), path=np.zeros((4, 2)))])


# -- segment validity --------------------------------------------------------------------------


def _truth(kind: str, start: int, end: int, arm: str = "left") -> S:
    return S(kind=kind, start_frame=start, end_frame=end, arm=arm, name=kind)


def _found(kind: str, first: int, last: int) -> S:
    return S(kind=kind, first_frame=first, last_frame=last)


def test_validity_with_one_false_positive_and_one_miss() -> None:
    truth = [
        _truth("line", 0, 29),
        _truth("rest", 30, 39),  # not a segment to find
        _truth("circle", 40, 99),
        _truth("arc", 100, 129),  # missed
    ]
    found = [
        _found("line", 5, 30),  # overlaps the line by 25 of its 26 frames: TP
        _found("circle", 45, 95),  # TP
        _found("line", 100, 125),  # overlaps the arc but is the wrong kind: FP
    ]
    v = segment_validity(found, truth)
    assert (v.true_positives, v.false_positives, v.false_negatives, v.n_truth) == (2, 1, 1, 3)
    assert v.precision == pytest.approx(2 / 3)
    assert v.recall == pytest.approx(2 / 3)
    assert v.f1 == pytest.approx(2 / 3)


def test_validity_overlap_is_a_fraction_of_the_shorter_segment() -> None:
    truth = [_truth("line", 0, 9)]  # 10 frames
    assert segment_validity([_found("line", 5, 100)], truth).true_positives == 1  # 5 of 10
    assert segment_validity([_found("line", 6, 100)], truth).true_positives == 0  # 4 of 10
    assert segment_validity([_found("line", 6, 100)], truth, min_overlap=0.4).true_positives == 1
    with pytest.raises(ParameterError, match="min_overlap"):
        segment_validity([], truth, min_overlap=0.0)


def test_validity_counts_every_detection_of_one_truth_segment() -> None:
    truth = [_truth("circle", 0, 99)]
    v = segment_validity([_found("circle", 0, 40), _found("circle", 50, 99)], truth)
    assert (v.true_positives, v.false_positives, v.false_negatives) == (2, 0, 0)


def test_a_rate_with_nothing_to_count_is_not_defined() -> None:
    # Issue 22: nothing to find and nothing found scored precision = recall = F1 = 1.
    v = segment_validity([], [_truth("rest", 0, 10)])
    assert v.n_truth == 0
    assert all(math.isnan(x) for x in (v.precision, v.recall, v.f1))
    miss = segment_validity([], [_truth("line", 0, 10)])
    assert math.isnan(miss.precision) and (miss.recall, miss.f1) == (0.0, 0.0)
    wrong = segment_validity([_found("circle", 0, 10)], [_truth("rest", 0, 10)])
    assert (wrong.precision, wrong.f1) == (0.0, 0.0) and math.isnan(wrong.recall)


def test_rates_not_defined_pool_and_round_trip_through_json() -> None:
    nothing = Validity(0, 0, 0, 0)
    assert (nothing + Validity(1, 0, 0, 1)).recall == 1.0
    doc = json.loads(json.dumps(nothing.to_dict()).replace("NaN", "null"))
    assert Validity.from_dict(doc) == nothing


def test_validity_adds_and_round_trips() -> None:
    a, b = Validity(2, 1, 1, 3), Validity(3, 0, 2, 5)
    total = a + b
    assert total == Validity(5, 1, 3, 8)
    assert total.n_detected == 6
    assert Validity.from_dict(total.to_dict()) == total
    # a malformed dict is a malformed document, as for the other results types' from_dict
    # (it raised ParameterError, naming the bare key)
    for doc, message in (
        ({"true_positives": -1}, "validity.true_positives: expected an integer >= 0, got -1"),
        ({**total.to_dict(), "n_truth": 2.5}, "validity.n_truth: expected an integer >= 0"),
        ({**total.to_dict(), "f1": "1"}, "validity.f1: expected a finite number or null"),
        ([1, 2], "validity: expected an object, got a list"),
    ):
        with pytest.raises(TrackingFormatError) as info:
            Validity.from_dict(doc)  # type: ignore[arg-type]
        assert str(info.value).startswith(message), info.value
    with pytest.raises(TrackingFormatError, match=r"^streams\.left\.false_positives"):
        Validity.from_dict({"true_positives": 1}, path="streams.left")


# -- distortion --------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["uniform", "gaussian"])
@pytest.mark.parametrize("level", [1.0, 5.0, 15.0])
def test_expected_distortion_rms_matches_the_distortion(kind: str, level: float) -> None:
    path = np.zeros((20000, 2))
    measured = rms(path, synth.distort(path, level, seed=1, kind=kind))
    assert measured == pytest.approx(expected_distortion_rms(level, 2, kind=kind), rel=0.01)


def test_expected_distortion_rms_by_hand() -> None:
    assert expected_distortion_rms(0.0) == 0.0
    assert expected_distortion_rms(3.0, 3) == pytest.approx(3.0)  # sqrt(3 * 9 / 3)
    with pytest.raises(ParameterError):
        expected_distortion_rms(-1.0)
    with pytest.raises(ParameterError):
        expected_distortion_rms(1.0, 0)


def test_the_metrics_do_not_import_the_pipeline() -> None:
    # the experiment is built on the metrics; the metrics module names none of it (the
    # pipeline functions are primimit.experiment's, and primimit's)
    assert not hasattr(evaluate, "paper_experiment") and not hasattr(evaluate, "noise_sweep")
    with pytest.raises(AttributeError, match="no_such_name"):
        _ = evaluate.no_such_name  # type: ignore[attr-defined]
