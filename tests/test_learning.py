"""Learning primitive sets from unlabelled recordings (issue 27): `primimit.learning`."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import primimit
from primimit.errors import LearningError, ParameterError, ShapeError
from primimit.learning import LearnConfig, learn, learn_clusters

MSRC = Path(__file__).resolve().parents[2] / "shared" / "data" / "msrc12" / "data"


def _min_jerk(n: int) -> np.ndarray:
    t: np.ndarray = np.linspace(0.0, 1.0, n)
    out: np.ndarray = 10 * t**3 - 15 * t**4 + 6 * t**5
    return out


def _line(angle: float) -> Callable[[np.ndarray], np.ndarray]:
    return lambda s: np.column_stack([np.cos(angle) * s, -np.sin(angle) * s])


def _turn(fraction: float) -> Callable[[np.ndarray], np.ndarray]:
    def path(s: np.ndarray) -> np.ndarray:
        a = 2 * np.pi * fraction * s
        out: np.ndarray = np.column_stack([np.sin(a), 1 - np.cos(a)]) / 2
        return out

    return path


SHAPES = {
    "line_right": ("line", _line(0.0)),
    "line_up": ("line", _line(np.pi / 2)),
    "line_down_left": ("line", _line(-3 * np.pi / 4)),
    "circle": ("circle", _turn(1.0)),
    "arc": ("arc", _turn(0.5)),
}


def planted(
    names: list[str], order: list[int], frames: list[int], sizes: list[float], seed: int
) -> tuple[np.ndarray, list[tuple[int, int, str]]]:
    """A stream performing ``names[order[i]]`` in turn, each over ``frames[i]`` frames at
    ``sizes[i]`` pixels, rests between; and each movement's (first, last frame, name)."""
    rng = np.random.default_rng(seed)
    here = np.array([160.0, 120.0])
    pieces = [np.repeat(here[None], 12, axis=0)]
    truth = []
    at = 12
    for i, which in enumerate(order):
        _, path = SHAPES[names[which]]
        stroke = here + sizes[i] * path(_min_jerk(frames[i]))
        here = stroke[-1]
        truth.append((at, at + frames[i] - 1, names[which]))
        pieces += [stroke, np.repeat(here[None], 12, axis=0)]
        at += frames[i] + 12
    x = np.concatenate(pieces)
    return x + rng.normal(0.0, 0.3, x.shape), truth


@st.composite
def performances(draw: st.DrawFn) -> tuple[list[str], np.ndarray, list[tuple[int, int, str]]]:
    names = draw(st.lists(st.sampled_from(sorted(SHAPES)), min_size=2, max_size=4, unique=True))
    order = draw(st.permutations([k for k in range(len(names)) for _ in range(3)]))
    n = len(order)
    frames = draw(st.lists(st.integers(20, 60), min_size=n, max_size=n))
    sizes = draw(st.lists(st.floats(60.0, 120.0), min_size=n, max_size=n))
    x, truth = planted(names, order, frames, sizes, draw(st.integers(0, 2**16)))
    return names, x, truth


@settings(max_examples=12, deadline=None)
@given(performances())
def test_recovers_planted_primitives(
    case: tuple[list[str], np.ndarray, list[tuple[int, int, str]]],
) -> None:
    names, x, truth = case
    learning = learn_clusters([x], seed=0)
    ps = learning.primitives
    assert len(ps) == len(names)
    assert len(learning.segments) == len(truth)
    planted_of: dict[int, set[str]] = {}
    for cut, label in zip(learning.segments, learning.labels, strict=True):
        first, last, name = min(truth, key=lambda t: abs(t[0] - cut.first_frame))
        # a minimum-jerk stroke's first and last tenth move slower than the noise floor,
        # and a rest's jitter may rise above it for a few frames
        slack = 6 + 0.15 * (last - first)
        assert abs(first - cut.first_frame) <= slack and abs(last - cut.last_frame) <= slack
        planted_of.setdefault(int(label), set()).add(name)
    # every cluster is one planted shape, of its kind
    assert all(len(found) == 1 for found in planted_of.values())
    assert sorted(n for found in planted_of.values() for n in found) == sorted(names)
    for label, (name,) in planted_of.items():
        assert ps.kinds[label] == SHAPES[name][0]


def _two_strokes() -> np.ndarray:
    x, _ = planted(["line_right", "line_up"], [0, 1, 0, 1], [30, 25, 40, 35], [80.0] * 4, 1)
    return x


def test_deterministic_for_a_seed_and_any_thread_count() -> None:
    x = _two_strokes()
    first = learn([x, x[::-1]], seed=3)
    assert learn([x, x[::-1]], seed=3, threads=1) == first
    assert learn([x, x[::-1]], seed=3).to_json() == first.to_json()


def test_named_by_geometry_and_usable_as_a_set(tmp_path: Path) -> None:
    x = _two_strokes()
    ps = learn([{"left": x, "right": x[::-1]}])
    assert sorted(ps.names) == ["line_down", "line_left", "line_right", "line_up"]
    assert set(ps.arms) == {"left", "right"}
    loaded = primimit.PrimitiveSet.load(ps.save(tmp_path / "set.json"))
    assert loaded == ps
    for mode in ("paper", "decoder"):
        c = primimit.classify(x, loaded, mode=mode)
        assert c.valid
        y = primimit.reconstruct(x, c, loaded, mode="scaled")
        assert y.shape == x.shape
    found = primimit.classify(x, loaded, mode="decoder")
    assert [s.name for s in found.valid] == ["line_right", "line_up", "line_right", "line_up"]


def test_three_dimensional_recordings() -> None:
    x = _two_strokes()
    depth = np.linspace(0.0, 5.0, x.shape[0])[:, None]
    ps = learn([np.hstack([x, depth])], n_primitives=2)
    assert ps.n_dims == 3 and set(ps.kinds) == {"line"}
    c = primimit.classify(np.hstack([x, depth]), ps, mode="decoder")
    assert len(c.valid) == 4


def test_a_circle_is_named_by_its_sense() -> None:
    # right, then down on the screen (y down): clockwise
    x, _ = planted(["circle", "line_right"], [0, 1, 0, 1], [50, 30, 50, 30], [80.0] * 4, 2)
    ps = learn([x])
    assert sorted(zip(ps.kinds, ps.names, strict=True)) == [
        ("circle", "circle_cw"),
        ("line", "line_right"),
    ]


def test_nan_rows_split_a_stream() -> None:
    x = _two_strokes()
    x[5:8] = np.nan
    assert len(learn([x], n_primitives=2)) == 2


@pytest.mark.parametrize(
    "still",
    [np.zeros((200, 2)), np.random.default_rng(0).normal(100.0, 0.5, (200, 2))],
    ids=["constant", "jitter"],
)
def test_a_still_recording_is_refused_saying_why(still: np.ndarray) -> None:
    with pytest.raises(LearningError, match="still recording"):
        learn([still])


def test_too_few_segments_are_refused_saying_why() -> None:
    stroke = np.concatenate(
        [np.zeros((10, 1)), 100 * _min_jerk(30)[:, None], np.full((10, 1), 100)]
    )
    x = np.hstack([stroke, np.zeros_like(stroke)])
    with pytest.raises(LearningError, match=r"at least 2 movement segments.*found 1"):
        learn([x])
    with pytest.raises(LearningError, match=r"at least 9 movement segments.*found 4"):
        learn([_two_strokes()], n_primitives=9)


def test_bad_input() -> None:
    x = _two_strokes()
    with pytest.raises(ParameterError, match="recordings: expected a sequence"):
        learn(x)  # type: ignore[arg-type]
    with pytest.raises(LearningError, match="at least one recording"):
        learn([])
    with pytest.raises(ShapeError, match=r"recordings\[1\]"):
        learn([x, np.hstack([x, x[:, :1]])])
    with pytest.raises(ShapeError, match="n_dims 2 or 3"):
        learn([x[:, :1]])
    with pytest.raises(ParameterError, match="n_primitives"):
        learn([x], n_primitives=0)
    with pytest.raises(ParameterError, match="seed"):
        learn([x], seed=-1)
    with pytest.raises(ParameterError, match="config: expected a LearnConfig"):
        learn([x], config={"length": 8})  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="circle_turn_rad"):
        LearnConfig(circle_turn_rad=0.5)
    with pytest.raises(ParameterError, match="valley_ratio"):
        LearnConfig(valley_ratio=0.0)
    inf = x.copy()
    inf[3, 0] = np.inf
    with pytest.raises(ParameterError, match="finite"):
        learn([inf])


def test_progress_is_reported_between_steps() -> None:
    calls: list[tuple[str, int, int]] = []
    learn([_two_strokes()], progress=lambda m, d, t: calls.append((m, d, t)))
    steps = [m for m, _, _ in calls]
    assert steps[0] == "segmenting" and "pairwise alignments" in steps
    assert all(0 < d <= t for _, d, t in calls)


@pytest.mark.slow
@pytest.mark.skipif(not MSRC.exists(), reason="the shared MSRC-12 recordings are absent")
def test_learns_from_msrc12_recordings() -> None:
    from primimit.pipeline import tracking_streams

    paths = sorted(MSRC.glob("*_p01.csv"))[:3]
    recordings = [tracking_streams(primimit.read_tracking(p)).endpoints for p in paths]
    ps = learn(recordings)
    assert 2 <= len(ps) <= LearnConfig().max_primitives
    c = primimit.classify_body(recordings[0], ps, nan="split", mode="decoder")
    assert any(result.valid for result in c.values())
