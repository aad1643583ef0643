"""reconstruct() against the per-frame loops of oracle_reconstruct, its invariants, its
error contract, and the whole-motion RMS figures of docs/reconstruction.md.

Run ``python tests/test_reconstruction.py`` to print the RMS table.
"""

from __future__ import annotations

import contextlib
import itertools
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import oracle_reconstruct as oracle
import primimit
from primimit import ParameterError, PrimimitError, PrimitiveSet, ShapeError, classify
from primimit.classification import Segment
from primimit.reconstruction import (
    Reconstruction,
    reconstruct,
    reconstruct_segments,
)

Array = npt.NDArray[np.float64]

MOTIONS = ("training", *primimit.synth.TEST_MOTIONS)


def _segment(start: int, end: int, index: int, primitives: PrimitiveSet) -> Segment:
    return Segment(
        start=start,
        end=end,
        index=index,
        name=primitives.names[index],
        kind=primitives.kinds[index],
        arm=primitives.arms[index],
        length=primitives.lengths[index],
        weight=1.0,
        valid=True,
    )


def _laid(segments: list[Segment], primitives: PrimitiveSet) -> list[oracle.Laid]:
    return [
        oracle.Laid(s.start, s.first_frame, s.last_frame, primitives.gradients[s.index])
        for s in segments
    ]


def _unit_rows(draw: st.DrawFn, length: int, d: int) -> Array:
    kind = draw(st.sampled_from(["random", "axis", "still", "mixed"]))
    if kind == "still":
        return np.zeros((length, d))
    if kind == "axis":  # moves along one axis only: the other axes' extent is zero
        rows = np.zeros((length, d))
        rows[:, draw(st.integers(0, d - 1))] = draw(st.sampled_from([-1.0, 1.0]))
        return rows
    raw = draw(hnp.arrays(np.float64, (length, d), elements=st.floats(-1, 1, width=32)))
    norm = np.linalg.norm(raw, axis=1, keepdims=True)
    rows = np.where(norm > 1e-3, raw / np.where(norm > 1e-3, norm, 1.0), 0.0)
    if kind == "mixed":
        rows[::2] = 0.0
    return rows


@st.composite
def problems(draw: st.DrawFn) -> tuple[Array, PrimitiveSet, list[Segment]]:
    d = draw(st.sampled_from([2, 3]))
    n = draw(st.integers(2, 60))
    steps = draw(hnp.arrays(np.float64, (n - 1, d), elements=st.floats(-5, 5, width=32)))
    trajectory = np.vstack([np.zeros((1, d)), np.cumsum(steps, axis=0)])
    if draw(st.booleans()):  # dropped frames, perhaps the first
        dropped = draw(st.lists(st.integers(0, n - 1), max_size=n - 1, unique=True))
        trajectory[dropped] = np.nan
    descriptions = [
        _unit_rows(draw, draw(st.integers(1, n - 1)), d) for _ in range(draw(st.integers(1, 5)))
    ]
    primitives = PrimitiveSet.from_arrays(descriptions)
    segments = []
    for _ in range(draw(st.integers(0, 6))):
        index = draw(st.integers(0, len(primitives) - 1))
        length = primitives.lengths[index]
        start = draw(st.integers(0, n - 1 - length))
        end = draw(st.integers(start, n - 1 - length))
        segments.append(_segment(start, end, index, primitives))
    return trajectory, primitives, segments


# -- oracle -------------------------------------------------------------------------------


@given(problems(), st.sampled_from(["hold", "nan"]), st.sampled_from([1.0, 0.37, "median"]))
def test_basic_matches_oracle(
    problem: tuple[Array, PrimitiveSet, list[Segment]], fill: str, step: float | str
) -> None:
    trajectory, primitives, segments = problem
    if np.isnan(trajectory).all():
        return
    got = reconstruct_segments(
        trajectory, segments, primitives, mode="basic", fill=fill, step_length=step
    )
    length = got.step_length if step == "median" else float(step)
    want = oracle.basic(trajectory, _laid(segments, primitives), length, fill=fill)
    np.testing.assert_allclose(got.trajectory, want, rtol=1e-9, atol=1e-9)
    assert (
        got.covered.tolist()
        == oracle.covered(len(trajectory), _laid(segments, primitives)).tolist()
    )


@given(problems(), st.sampled_from(["hold", "nan"]))
def test_scaled_matches_oracle(
    problem: tuple[Array, PrimitiveSet, list[Segment]], fill: str
) -> None:
    trajectory, primitives, segments = problem
    if np.isnan(trajectory).all():
        return
    got = reconstruct_segments(trajectory, segments, primitives, mode="scaled", fill=fill)
    laid = _laid(segments, primitives)
    want = oracle.scaled(trajectory, laid, fill=fill)
    np.testing.assert_allclose(got.trajectory, want, rtol=1e-9, atol=1e-9)
    for piece, s in zip(got.segments, laid, strict=True):
        np.testing.assert_allclose(piece.scale, oracle.scale(trajectory, s), rtol=1e-12)
        path = oracle.bridge(trajectory)[s.anchor] + piece.scale * oracle.unravel(s.gradients)
        np.testing.assert_allclose(piece.path, path, rtol=1e-12, atol=1e-12)


def _filled(path: Array) -> Array:
    return oracle.bridge(path)


@pytest.mark.parametrize("mode", ["basic", "scaled"])
@pytest.mark.parametrize("anchor", ["start", "best"])
def test_synthetic_motions_match_oracle(mode: str, anchor: str) -> None:
    primitives = PrimitiveSet.default()
    for name in ("training", "throwing"):
        motion = _motion(name)
        for arm in ("left", "right"):
            raw = motion.endpoints[arm]
            c = classify(_filled(raw), primitives)
            got = reconstruct_segments(raw, c, primitives, mode=mode, anchor=anchor)
            laid = [
                oracle.Laid(
                    int(p.frames[0]),
                    int(p.frames[0]) if anchor == "best" else p.segment.first_frame,
                    int(p.frames[-1]) if anchor == "best" else p.segment.last_frame,
                    primitives.gradients[p.segment.index],
                )
                for p in got.segments
            ]
            if anchor == "best":
                for p in got.segments:
                    s = p.segment
                    window = c.best_response[s.start : s.end + 1]
                    assert int(p.frames[0]) == s.start + int(np.argmax(window))
            want = (
                oracle.basic(raw, laid, 1.0, fill="hold")
                if mode == "basic"
                else oracle.scaled(raw, laid, fill="hold")
            )
            np.testing.assert_allclose(got.trajectory, want, rtol=1e-9, atol=1e-7)


# -- properties -----------------------------------------------------------------------------


@st.composite
def cut_streams(draw: st.DrawFn) -> tuple[Array, PrimitiveSet, list[Segment]]:
    """A stream of pieces, each at a constant speed, and a set cut from those pieces."""
    d = draw(st.sampled_from([2, 3]))
    pieces = []
    for _ in range(draw(st.integers(1, 6))):
        length = draw(st.integers(1, 25))
        speed = draw(st.sampled_from([0.0, 0.5, 1.0, 2.5, 7.0]))
        pieces.append(speed * _unit_rows(draw, length, d))
    origin = draw(hnp.arrays(np.float64, (1, d), elements=st.floats(-300, 300, width=32)))
    trajectory = origin + np.vstack([np.zeros((1, d)), np.cumsum(np.vstack(pieces), axis=0)])
    bounds = np.cumsum([0] + [p.shape[0] for p in pieces])
    table = [
        ("any", int(a), int(b), f"piece{k}", "line")
        for k, (a, b) in enumerate(itertools.pairwise(bounds))
    ]
    primitives = PrimitiveSet.from_segments(trajectory, table)
    segments = [_segment(int(a), int(a), k, primitives) for k, a in enumerate(bounds[:-1])]
    return trajectory, primitives, segments


@given(cut_streams())
def test_scaled_reproduces_a_stream_cut_into_its_own_descriptions(
    problem: tuple[Array, PrimitiveSet, list[Segment]],
) -> None:
    trajectory, primitives, segments = problem
    got = reconstruct(trajectory, segments, primitives, mode="scaled")
    np.testing.assert_allclose(got, trajectory, rtol=1e-9, atol=1e-7)
    assert primimit.evaluate.rms(trajectory, got) < 1e-7


@given(problems(), st.sampled_from(["basic", "scaled"]), st.floats(1.0, 240.0))
def test_shape_fps_and_no_nan_with_hold(
    problem: tuple[Array, PrimitiveSet, list[Segment]], mode: str, fps: float
) -> None:
    trajectory, primitives, segments = problem
    if np.isnan(trajectory).all():
        return
    got = reconstruct_segments(trajectory, segments, primitives, mode=mode, fps=fps)
    assert isinstance(got, Reconstruction)
    assert got.trajectory.shape == trajectory.shape
    assert got.trajectory.dtype == np.float64
    assert got.trajectory.flags.c_contiguous
    assert got.n_frames == trajectory.shape[0]
    assert got.fps == fps
    assert np.isfinite(got.trajectory).all()
    assert len(got.segments) == len(segments)
    for piece, s in zip(got.segments, segments, strict=True):
        assert piece.segment is s
        assert piece.path.shape == (s.length + 1, trajectory.shape[1])
        assert piece.frames.tolist() == list(range(s.start, s.start + s.length + 1))


@given(problems())
def test_basic_steps_are_unit_or_zero(problem: tuple[Array, PrimitiveSet, list[Segment]]) -> None:
    trajectory, primitives, segments = problem
    if np.isnan(trajectory).all():
        return
    got = reconstruct(trajectory, segments, primitives)
    steps = np.linalg.norm(np.diff(got, axis=0), axis=1)
    assert np.all((np.abs(steps - 1.0) < 1e-9) | (steps < 1e-9))
    first = oracle.bridge(trajectory)[0]
    np.testing.assert_array_equal(got[0], first)


def test_uncovered_frames_hold_or_nan() -> None:
    primitives = PrimitiveSet.from_arrays([np.tile([1.0, 0.0], (4, 1))], names=["right"])
    trajectory = np.column_stack([np.arange(12.0) * 2.0, np.zeros(12)])
    segments = [_segment(3, 3, 0, primitives)]
    held = reconstruct(trajectory, segments, primitives, mode="scaled")
    assert held[:3].tolist() == [[0.0, 0.0]] * 3  # before any segment: the first position
    assert held[3:8, 0].tolist() == [6.0, 8.0, 10.0, 12.0, 14.0]
    assert held[8:].tolist() == [[14.0, 0.0]] * 4  # after: the last reconstructed position
    gaps = reconstruct(trajectory, segments, primitives, mode="scaled", fill="nan")
    assert np.isnan(gaps[:3]).all() and np.isnan(gaps[8:]).all()
    assert np.isfinite(gaps[3:8]).all()
    basic = reconstruct(trajectory, segments, primitives)
    assert basic[:, 0].tolist() == [0, 0, 0, 0, 1, 2, 3, 4, 4, 4, 4, 4]


def test_overlaps_are_normalized_in_basic_and_averaged_in_scaled() -> None:
    primitives = PrimitiveSet.from_arrays(
        [np.tile([1.0, 0.0], (4, 1)), np.tile([0.0, 1.0], (4, 1))], names=["x", "y"]
    )
    trajectory = np.column_stack([np.arange(5.0), np.arange(5.0)]) * 3.0
    segments = [_segment(0, 0, 0, primitives), _segment(0, 0, 1, primitives)]
    basic = reconstruct(trajectory, segments, primitives)
    np.testing.assert_allclose(basic[-1], [4 / np.sqrt(2), 4 / np.sqrt(2)])
    scaled = reconstruct(trajectory, segments, primitives, mode="scaled")
    # x: its x scaled by 3, its y not moving (scale 1); y: the reverse. Mean of the two.
    np.testing.assert_allclose(scaled[-1], [6.0, 6.0])


def test_nan_rows_in_scaled_offsets_and_boxes() -> None:
    primitives = PrimitiveSet.from_arrays([np.tile([1.0, 0.0], (6, 1))], names=["right"])
    trajectory = np.column_stack([np.arange(7.0) * 2.0, np.zeros(7)])
    trajectory[0] = np.nan  # the offset frame is dropped: it is interpolated (held)
    trajectory[6] = np.nan  # the box's far end is dropped: the box ignores it
    piece = reconstruct_segments(
        trajectory, [_segment(0, 0, 0, primitives)], primitives, mode="scaled"
    ).segments[0]
    assert piece.offset.tolist() == [2.0, 0.0]
    np.testing.assert_allclose(piece.scale, [8.0 / 6.0, 1.0])


def test_median_step_length() -> None:
    primitives = PrimitiveSet.from_arrays([np.tile([1.0, 0.0], (4, 1))], names=["right"])
    trajectory = np.column_stack([np.arange(5.0) * 2.5, np.zeros(5)])
    got = reconstruct_segments(
        trajectory, [_segment(0, 0, 0, primitives)], primitives, step_length="median"
    )
    assert got.step_length == 2.5
    np.testing.assert_allclose(got.trajectory, trajectory)


def test_best_anchor_needs_a_classification() -> None:
    primitives = PrimitiveSet.from_arrays([np.tile([1.0, 0.0], (4, 1))], names=["right"])
    trajectory = np.column_stack([np.arange(5.0), np.zeros(5)])
    with pytest.raises(ParameterError, match="anchor"):
        reconstruct(trajectory, [_segment(0, 0, 0, primitives)], primitives, anchor="best")


# -- errors ---------------------------------------------------------------------------------

PS = PrimitiveSet.from_arrays([np.tile([1.0, 0.0], (4, 1))], names=["right"])
PATH = np.column_stack([np.arange(10.0), np.zeros(10)])


@pytest.mark.parametrize(
    ("kwargs", "error", "name"),
    [
        ({"trajectory": np.zeros(10)}, ShapeError, "trajectory"),
        ({"trajectory": np.zeros((10, 4))}, ShapeError, "trajectory"),
        ({"trajectory": np.zeros((10, 3))}, ShapeError, "trajectory"),
        ({"trajectory": np.zeros((1, 2))}, ShapeError, "trajectory"),
        ({"trajectory": np.full((10, 2), np.inf)}, ParameterError, "trajectory"),
        ({"trajectory": np.full((10, 2), np.nan)}, ParameterError, "trajectory"),
        ({"trajectory": np.full((10, 2), "a")}, ParameterError, "trajectory"),
        ({"primitives": "default"}, ParameterError, "primitives"),
        ({"classification": 3}, ParameterError, "classification"),
        ({"classification": "segments"}, ParameterError, "classification"),
        ({"classification": [object()]}, ParameterError, "classification"),
        ({"mode": "fancy"}, ParameterError, "mode"),
        ({"fill": "zero"}, ParameterError, "fill"),
        ({"anchor": "end"}, ParameterError, "anchor"),
        ({"step_length": 0.0}, ParameterError, "step_length"),
        ({"step_length": "mean"}, ParameterError, "step_length"),
        ({"step_length": True}, ParameterError, "step_length"),
        ({"fps": -1.0}, ParameterError, "fps"),
    ],
)
def test_bad_input(kwargs: dict[str, Any], error: type[Exception], name: str) -> None:
    args: dict[str, Any] = {"trajectory": PATH, "classification": [], "primitives": PS}
    args.update(kwargs)
    with pytest.raises(error, match=f"^{name}: "):
        reconstruct_segments(
            args.pop("trajectory"), args.pop("classification"), args.pop("primitives"), **args
        )


def test_bad_segments() -> None:
    # (a segment shorter or longer than its description is a time-warped match: laid
    # resampled, see test_time_warped_segments_lay_their_description_resampled)
    cases = [
        _segment(7, 7, 0, PS),  # 7 + 4 > 9
        _segment(3, 2, 0, PS),  # end < start
        Segment(0, 0, 5, "x", "line", "any", 4, 1.0, True),  # no description 5
    ]
    for bad in cases:
        with pytest.raises(ParameterError, match=r"^classification: segment 0"):
            reconstruct(PATH, [bad], PS)


def test_classification_must_fit_the_trajectory_and_set() -> None:
    c = classify(PATH, PS)
    with pytest.raises(ShapeError, match=r"^trajectory: expected 10 frames"):
        reconstruct(PATH[:8], c, PS)
    other = PrimitiveSet.from_arrays([np.tile([0.0, 1.0], (4, 1))], names=["down"])
    with pytest.raises(ParameterError, match=r"^primitives: "):
        reconstruct(PATH, c, other)


anything = st.one_of(
    st.none(),
    st.integers(-3, 3),
    st.floats(allow_nan=True),
    st.text(max_size=3),
    hnp.arrays(np.float64, hnp.array_shapes(min_dims=0, max_dims=3, max_side=6)),
)


@given(anything, anything, anything, anything)
def test_panic_hunt(trajectory: Any, mode: Any, fill: Any, step: Any) -> None:
    with contextlib.suppress(PrimimitError, TypeError):
        reconstruct_segments(trajectory, [], PS, mode=mode, fill=fill, step_length=step)
    with contextlib.suppress(PrimimitError, TypeError):
        reconstruct(PATH, trajectory, PS)


# -- the synthetic motions -----------------------------------------------------------------


def _motion(name: str) -> Any:
    if name == "training":
        return primimit.synth.training_motion(seed=0)
    return primimit.synth.test_motion(name, seed=0)


def rms_table() -> list[dict[str, Any]]:
    """Whole-motion RMS (px) of each reconstruction against the input, per motion and arm.

    NaN rows are bridged linearly before classifying (classify refuses NaN); the RMS is
    against the raw input, over its finite frames.
    """
    primitives = PrimitiveSet.default()
    rows = []
    for name in MOTIONS:
        motion = _motion(name)
        for arm in ("left", "right"):
            raw = motion.endpoints[arm]
            filled = _filled(raw)
            c = classify(filled, primitives)
            row: dict[str, Any] = {"motion": name, "arm": arm, "n_valid": len(c.valid)}
            variants: dict[str, dict[str, Any]] = {
                "basic": {"mode": "basic"},
                "basic_median": {"mode": "basic", "step_length": "median"},
                "scaled": {"mode": "scaled"},
                "scaled_best": {"mode": "scaled", "anchor": "best"},
            }
            for key, options in variants.items():
                r = reconstruct_segments(raw, c, primitives, **options)
                row[key] = primimit.evaluate.rms(raw, r.trajectory)
                if key == "scaled":
                    row["covered"] = float(r.covered.mean())
            covered = reconstruct(raw, c, primitives, mode="scaled", fill="nan")
            row["scaled_covered_only"] = primimit.evaluate.rms(raw, covered)
            rows.append(row)
    return rows


def test_rms_on_the_synthetic_motions() -> None:
    rows = rms_table()
    assert len(rows) == 2 * len(MOTIONS)
    for row in rows:
        assert row["n_valid"] > 0
        for key in ("basic", "basic_median", "scaled", "scaled_best"):
            assert np.isfinite(row[key])
        # Eq. 7 restores position and scale: it beats the basic overlay on every stream.
        assert row["scaled"] < row["basic"]


def _print_table() -> None:
    cols = ["basic", "basic_median", "scaled", "scaled_best", "scaled_covered_only"]
    print("| motion | arm | valid | covered | " + " | ".join(cols) + " |")
    print("|---|---|---:|---:|" + "---:|" * len(cols))
    for row in rms_table():
        values = " | ".join(f"{row[c]:.1f}" for c in cols)
        print(
            f"| {row['motion']} | {row['arm']} | {row['n_valid']} | {row['covered']:.0%} "
            f"| {values} |"
        )


if __name__ == "__main__":
    _print_table()


def test_time_warped_segments_lay_their_description_resampled() -> None:
    # a segment of another length than its description's (a match at another duration,
    # built by hand or read from another tool) lays the description resampled to it
    import dataclasses

    import primimit
    from primimit import synth

    streams = primimit.pipeline.motion_streams(synth.test_motion("roof_linear", seed=0))
    ps = primimit.PrimitiveSet.default()
    x = streams.endpoints["left"]
    valid = primimit.classify(x, ps).valid
    warped = [
        dataclasses.replace(s, length=max(1, round(s.length * f)))
        for s, f in zip(valid, itertools.cycle([0.5, 1.5]), strict=False)
        if s.end + round(s.length * f) <= x.shape[0] - 1
    ]
    assert any(s.length != ps.lengths[s.index] for s in warped)
    out = primimit.reconstruct_segments(x, warped, ps, mode="scaled")
    assert np.isfinite(out.trajectory).all()
    for piece, segment in zip(out.segments, warped, strict=True):
        assert len(piece.path) == segment.length + 1 == len(piece.frames)
        # the resampled path's unit gradients, unravelled (scaled as Eq. 7 scales any path)
        steps = primimit.encode(
            primimit.matching.resample_path(ps[segment.index].path(), segment.length + 1)
        )
        laid = np.vstack([np.zeros((1, 2)), np.cumsum(steps, axis=0)])
        np.testing.assert_allclose(piece.path, piece.offset + piece.scale * laid, atol=1e-9)


def _circle_set() -> PrimitiveSet:
    t = np.linspace(0.0, 2.0 * np.pi, 41)
    circle = np.column_stack([np.cos(t), np.sin(t)])
    line = np.column_stack([np.linspace(0.0, 1.0, 31), np.zeros(31)])
    return PrimitiveSet.from_arrays(
        [primimit.encode(circle), primimit.encode(line)],
        names=["circle", "right"],
        kinds=["circle", "line"],
    )


def _laps(phase: float, laps: int, radius: float = 30.0) -> Array:
    u = np.linspace(0.0, 2.0 * np.pi * laps, 40 * laps + 1) + phase
    loop = 100.0 + radius * np.column_stack([np.cos(u), np.sin(u)])
    return np.vstack([np.repeat(loop[:1], 15, axis=0), loop, np.repeat(loop[-1:], 15, axis=0)])


@pytest.mark.parametrize(("phase", "laps"), [(np.pi, 1), (np.pi, 3), (np.pi / 2, 2), (0.0, 2)])
def test_a_decoder_circle_is_laid_along_its_alignment(phase: float, laps: int) -> None:
    # The decoder matches a circle from any starting point, round after round, in one
    # segment. Laying the stored circle once from the segment's start, scaled to the whole
    # segment's box, put the reconstruction 54 to 84 px from a 30 px circle drawn from
    # half-way round or twice (the calibrated mode, before its windows were laid as matched).
    ps = _circle_set()
    x = _laps(phase, laps)
    c = classify(x, ps, mode="decoder")
    assert [s.name for s in c.valid] == ["circle"]
    assert c.valid[0].turns == pytest.approx(laps, abs=0.3)
    r = reconstruct_segments(x, c, ps, mode="scaled")
    assert len(r.segments) == 1
    piece = r.segments[0]  # Eq. 7 on the laid path: it spans the input's box there
    box = x[piece.frames[0] : piece.frames[-1] + 1]
    np.testing.assert_allclose(np.ptp(piece.path, axis=0), np.ptp(box, axis=0), rtol=1e-9)
    moving = slice(15, x.shape[0] - 15)  # 6.1 to 7.6 px measured (the calibrated: 5 to 9)
    assert primimit.evaluate.rms(x[moving], r.trajectory[moving]) < 0.3 * 30.0


@given(problems(), st.sampled_from([0, 10]))
def test_decoder_reconstruction_property(
    problem: tuple[Array, PrimitiveSet, list[Segment]], blend: int
) -> None:
    # Any stream and set: a decoder classification's reconstruction lays one path per valid
    # segment, one point per frame it explains, within the stream, finite with fill="hold".
    trajectory, primitives, _ = problem
    if np.isnan(trajectory).all(axis=1).sum() > trajectory.shape[0] - 2:
        return
    c = classify(trajectory, primitives, mode="decoder", nan="split")
    r = reconstruct_segments(trajectory, c, primitives, mode="scaled", blend=blend)
    assert np.isfinite(r.trajectory).all()
    assert [p.segment for p in r.segments] == list(c.valid)
    for piece in r.segments:
        assert len(piece.frames) == len(piece.path)
        assert piece.frames[0] == piece.segment.first_frame
        assert piece.frames[-1] == piece.segment.last_frame <= trajectory.shape[0] - 1
        assert np.isfinite(piece.path).all()
