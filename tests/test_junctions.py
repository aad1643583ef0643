"""Junction blending of the scaled reconstruction (``blend=``), what ``primimit imitate``
uses: against the per-frame oracle, on two segments whose laid paths do not meet, its
error contract, and the Eq. 7 default left untouched."""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt
import pytest
from hypothesis import given
from hypothesis import strategies as st

import oracle_reconstruct as oracle
from primimit import ParameterError, PrimitiveSet
from primimit.classification import Segment
from primimit.reconstruction import reconstruct, reconstruct_segments
from test_reconstruction import PATH, PS, _laid, _segment, problems

Array = npt.NDArray[np.float64]


@given(problems(), st.integers(1, 12), st.sampled_from(["hold", "nan"]))
def test_blended_matches_oracle(
    problem: tuple[Array, PrimitiveSet, list[Segment]], blend: int, fill: str
) -> None:
    trajectory, primitives, segments = problem
    if np.isnan(trajectory).all():
        return
    got = reconstruct_segments(
        trajectory, segments, primitives, mode="scaled", fill=fill, blend=blend
    )
    want = oracle.blended(trajectory, _laid(segments, primitives), blend, fill=fill)
    np.testing.assert_allclose(got.trajectory, want, rtol=1e-9, atol=1e-9)
    assert got.blend == blend
    if fill == "hold":
        assert np.isfinite(got.trajectory).all()


def _two_segments_that_do_not_meet() -> tuple[Array, PrimitiveSet, list[Segment]]:
    """A stream going right for 20 frames, then up for 20; the first segment's description
    goes right and then doubles back, so that its laid path ends short of where the
    second one starts (at the input)."""
    right = np.tile([1.0, 0.0], (20, 1))
    there_and_back = np.vstack([np.tile([1.0, 0.0], (15, 1)), np.tile([-1.0, 0.0], (5, 1))])
    up = np.tile([0.0, -1.0], (20, 1))
    primitives = PrimitiveSet.from_arrays([there_and_back, up], names=["out_back", "up"])
    stream = np.vstack([np.zeros((1, 2)), np.cumsum(np.vstack([right, up]), axis=0)])
    segments = [_segment(0, 0, 0, primitives), _segment(20, 20, 1, primitives)]
    return stream, primitives, segments


def test_blending_removes_the_step_where_laid_paths_do_not_meet() -> None:
    stream, primitives, segments = _two_segments_that_do_not_meet()
    plain = reconstruct(stream, segments, primitives, mode="scaled")
    blended = reconstruct(stream, segments, primitives, mode="scaled", blend=5)
    steps_plain = np.linalg.norm(np.diff(plain, axis=0), axis=1)
    steps_blended = np.linalg.norm(np.diff(blended, axis=0), axis=1)
    # Eq. 7 (scaled by 4/3): frame 20 averages the first path's end, 6.7 px short of the
    # input, with the second's start; the frame after has the second path alone: a 3.5 px
    # step where the paths move 1.33 and 1 px per frame.
    assert steps_plain.max() > 3.4
    assert steps_blended.max() < 1.8
    # away from the junction the blended path is the paths themselves
    np.testing.assert_allclose(blended[6:15], plain[6:15], atol=1e-12)
    np.testing.assert_allclose(blended[27:36], plain[27:36], atol=1e-12)


def test_frames_no_segment_covers_follow_the_input() -> None:
    stream, primitives, segments = _two_segments_that_do_not_meet()
    only_first = segments[:1]
    blended = reconstruct(stream, only_first, primitives, mode="scaled", blend=3)
    held = reconstruct(stream, only_first, primitives, mode="scaled")
    np.testing.assert_allclose(blended[21:], stream[21:], atol=1e-12)
    assert (held[21:] == held[20]).all()  # Eq. 7 with fill="hold" holds still


def test_no_segments_give_the_input() -> None:
    np.testing.assert_allclose(reconstruct(PATH, [], PS, mode="scaled", blend=4), PATH)


def test_blend_zero_is_eq7() -> None:
    stream, primitives, segments = _two_segments_that_do_not_meet()
    np.testing.assert_array_equal(
        reconstruct(stream, segments, primitives, mode="scaled", blend=0),
        reconstruct(stream, segments, primitives, mode="scaled"),
    )


@pytest.mark.parametrize(
    "kwargs",
    [
        {"blend": -1, "mode": "scaled"},
        {"blend": 2.5, "mode": "scaled"},
        {"blend": True, "mode": "scaled"},
        {"blend": "10", "mode": "scaled"},
        {"blend": 3, "mode": "basic"},
    ],
)
def test_bad_blend(kwargs: dict[str, Any]) -> None:
    with pytest.raises(ParameterError, match=r"^blend: "):
        reconstruct_segments(PATH, [], PS, **kwargs)
