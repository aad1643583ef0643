"""The calibrated mode's loops drawn in pieces (``primimit.revolutions``): a run of windows
turning one way through a revolution is one circle, unless an opposite loop beside it makes
it a figure eight's lobe or the path turns back within it; so is one turning less that the
undecoded frames it runs on over complete, unless it bends like a hairpin."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import oracle
from primimit import (
    PrimitiveSet,
    _calibrated_decoding,
    calibration,
    classify,
    lobes,
    read_tracking,
    revolutions,
    turns,
)
from primimit._typing import FloatArray
from primimit.encoding import encode
from primimit.errors import ParameterError, ShapeError
from primimit.matching import resample_path
from primimit.pipeline import tracking_streams
from rule_switches import without_runs_run_on


def _ellipse(n: int = 50, uneven: float = 0.7) -> FloatArray:
    """Once round an ellipse (``n`` frames, speed varying by ``uneven``), rests either end."""
    t = np.linspace(0.0, 2.0 * np.pi, n + 1)
    a = t + uneven * np.sin(t)
    loop = np.column_stack([320 + 70 * np.cos(a), 240 + 49 * np.sin(a)])
    return np.vstack([np.repeat(loop[:1], 15, axis=0), loop, np.repeat(loop[-1:], 15, axis=0)])


def _zero(gradients: FloatArray) -> FloatArray:
    return np.vstack([np.zeros((1, gradients.shape[1])), gradients])


def _kinds(path: FloatArray) -> list[str]:
    c = classify(path, PrimitiveSet.default(), mode="calibrated")
    return [s.kind for s in c.valid if s.kind != "idle"]


def test_an_uneven_loop_is_one_circle(monkeypatch: pytest.MonkeyPatch) -> None:
    path = _ellipse()
    assert _kinds(path) == ["circle"]
    # without the rule the default set reads it as an arc, a line and an arc
    monkeypatch.setattr(_calibrated_decoding, "revolution_runs", lambda *a, **k: [])
    assert _kinds(path) == ["arc", "line", "arc"]


def test_runs_need_a_revolution_one_way_and_no_opposite_loop_beside() -> None:
    t = np.linspace(0.0, 2.0 * np.pi, 41)
    once = np.column_stack([np.cos(t), np.sin(t)])
    starts, lengths, owner = np.array([0, 20]), np.array([20, 20]), np.array([5, 6])
    assert revolutions.revolution_runs(once, starts, owner, lengths, 3) == [(0, 1)]
    half = np.column_stack([np.cos(t[:21]), np.sin(t[:21])])  # half round: too little
    assert revolutions.revolution_runs(half, np.array([0, 10]), owner, np.array([10, 10]), 3) == []
    # the same loop followed by one round the other way beside it: a figure eight
    other = np.column_stack([2.0 - np.cos(t[1:]), np.sin(t[1:])])
    eight = np.vstack([once, other])
    s8, n8, o8 = np.array([0, 20, 40, 60]), np.array([20, 20, 20, 20]), np.array([5, 6, 7, 8])
    assert revolutions.revolution_runs(eight, s8, o8, n8, 3) == []
    # a path that turns back within the run (a zigzag inside) is no revolution
    wobble = once.copy()
    wobble[10] += np.array([0.3, 0.3])
    assert revolutions.revolution_runs(wobble, starts, owner, lengths, 3) == []


def test_steps_under_the_floor_do_not_turn_back() -> None:
    # once round (steps of 0.157), then three steps of 0.01 bending back by 90 degrees: a
    # hand slowing to rest, its last directions noise; the run is kept when the floor
    # (per frame) says those steps are noise, and not when they are real steps
    t = np.linspace(0.0, 2.0 * np.pi, 41)
    once = np.column_stack([np.cos(t), np.sin(t)])
    for size, floor, kept in ((0.01, 0.05, True), (0.01, 0.0, False), (0.1, 0.05, False)):
        tail = once[-1] + size * np.array([[0.0, 1.0], [1.0, 1.0], [1.0, 0.0]])
        path = np.vstack([once, tail])
        starts, lengths, owner = np.array([0, 20]), np.array([20, 23]), np.array([5, 6])
        runs = revolutions.revolution_runs(path, starts, owner, lengths, 3, floor=floor)
        assert runs == ([(0, 1)] if kept else []), (size, floor)
    for bad in (-0.1, float("nan"), float("inf")):  # refused, named
        with pytest.raises(ParameterError, match="floor"):
            revolutions.revolution_runs(once, starts, owner, lengths, 3, floor=bad)


def test_the_nearest_closed_copy_is_a_circle() -> None:
    ps = PrimitiveSet.default()
    bank = calibration.duration_bank(ps, stride=calibration.STRIDE)
    allowed = np.ones(len(bank.gradients), dtype=bool)
    path = _ellipse()[::2]
    spans = np.array([[7, 33], [8, 30]])  # the loop (frames 15 to 66), and most of it
    owners = revolutions.nearest_closed(path, spans, bank, allowed)
    assert [ps[int(k)].kind for k in owners] == ["circle", "circle"]
    # one span at a time, by resample_path and encode: the same copies
    closed = np.flatnonzero(lobes.closed_copies(bank))
    m = revolutions.COMPARED + 1
    shapes = [
        encode(resample_path(np.cumsum(_zero(bank.gradients[c]), axis=0), m)) for c in closed
    ]
    for (a, b), k in zip(spans, owners, strict=True):
        seen = encode(resample_path(path[a : b + 1], m))
        ratio = [np.sum((seen - g) ** 2) for g in shapes]
        assert bank.owner[closed[int(np.argmin(ratio))]] == k
    none = revolutions.nearest_closed(path, spans, bank, np.zeros_like(allowed))
    assert none.tolist() == [-1, -1]


def test_one_window_turning_a_loop_as_an_arc_is_a_revolution() -> None:
    # 300 degrees in one decoded window (then a rest): a loop whose slow ends fell under
    # the floor; decoded as a description with no closed copy, it is a revolution, unless
    # it is a figure eight's lobe; decoded as a closed one, `continue_loops` has it already
    t = np.linspace(0.0, np.radians(300.0), 31)
    loop = np.column_stack([np.cos(t), np.sin(t)])
    path = np.vstack([loop, np.repeat(loop[-1:], 10, axis=0)])
    starts, lengths, owner = np.array([0, 30]), np.array([30, 10]), np.array([5, -1])
    runs = revolutions.revolution_runs
    assert runs(path, starts, owner, lengths, 3, unclosed=np.array([True, False])) == [(0, 0)]
    assert runs(path, starts, owner, lengths, 3, unclosed=np.array([False, False])) == []
    assert runs(path, starts, owner, lengths, 3) == []
    with pytest.raises(ShapeError, match="unclosed"):
        runs(path, starts, owner, lengths, 3, unclosed=np.array([True]))
    # the same loop with one round the other way beside it: a lobe, left alone
    other = 2.0 * loop[-1] - loop[::-1]  # turned half round about the end: the other way
    eight = np.vstack([loop, other[1:]])
    s8, n8, o8 = np.array([0, 30]), np.array([30, 30]), np.array([5, 6])
    assert runs(eight, s8, o8, n8, 3, unclosed=np.array([True, True])) == []


def _rested(points: FloatArray, rest: int = 10) -> FloatArray:
    """``points`` with ``rest`` still frames before and after."""
    return np.vstack([np.repeat(points[:1], rest, 0), points, np.repeat(points[-1:], rest, 0)])


def test_a_run_turns_a_revolution_with_the_undecoded_frames_it_runs_on_over() -> None:
    # 350 degrees from rest to rest; the decoding explained only the middle 175 degrees
    # (one arc window) and left the loop's ends undecoded. Run on over them, as a loop
    # runs on, the stretch turns a revolution; with straight ends, or run on over nothing
    # (a floor above every step), it does not
    t = np.linspace(0.0, np.radians(350.0), 41)
    loop = np.column_stack([np.cos(t), np.sin(t)])
    starts, lengths, owner = np.array([0, 20]), np.array([5, 20]), np.array([-1, 5])
    runs = revolutions.revolution_runs
    assert runs(_rested(loop), starts, owner, lengths, 3, floor=0.01) == [(1, 1)]
    assert runs(_rested(loop), starts, owner, lengths, 3, floor=1.0) == []
    # the arc's own frames, then on along its tangents at either end
    before = loop[10] - np.outer(np.arange(10, 0, -1), [-np.sin(t[10]), np.cos(t[10])]) * 0.15
    after = loop[30] + np.outer(np.arange(1, 11), [-np.sin(t[30]), np.cos(t[30])]) * 0.15
    straight = np.vstack([before, loop[10:31], after])
    assert runs(_rested(straight), starts, owner, lengths, 3, floor=0.01) == []


def test_two_runs_with_a_turning_gap_between_them_are_one_revolution(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # 350 degrees from rest to rest, decoded as a line window turning 60 degrees and an arc
    # of 180 with 6 undecoded frames between them (more than the gap): neither turns a
    # revolution run on alone, the two with the frames between do; with the hand pausing
    # in those frames (steps under the floor) they do not, nor without the rule
    t = np.radians(np.arange(71) * 5.0)
    loop = np.column_stack([np.cos(t), np.sin(t)])
    owner, lengths = np.array([-1, 3, 5]), np.array([5, 12, 36])
    runs = revolutions.revolution_runs
    assert runs(_rested(loop), np.array([0, 15, 33]), owner, lengths, 3, floor=0.01) == [(1, 2)]
    paused = _rested(np.vstack([loop[:21], np.repeat(loop[20:21], 4, 0), loop[21:]]))
    assert runs(paused, np.array([0, 15, 37]), owner, lengths, 3, floor=0.01) == []
    monkeypatch.setattr(revolutions, "_bridged", lambda *a: [])
    assert runs(_rested(loop), np.array([0, 15, 33]), owner, lengths, 3, floor=0.01) == []


def test_a_hairpin_run_on_is_no_loop(monkeypatch: pytest.MonkeyPatch) -> None:
    # a stroke out, a turn back (175 degrees in one frame), a stroke back and a curve on
    # through 125 degrees: 359 degrees at equal path length, one way frame by frame, but
    # its quarters bend 175 degrees where it turns back (a stroke and its return)
    heading = np.radians(np.r_[np.zeros(11), np.full(12, 175.0), np.linspace(175, 300, 22)])
    path = np.vstack(
        [[0.0, 0.0], np.cumsum(np.column_stack([np.cos(heading), np.sin(heading)]), 0)]
    )
    starts, lengths, owner = np.array([0, 33]), np.array([5, 22]), np.array([-1, 5])
    runs = revolutions.revolution_runs
    assert runs(_rested(path), starts, owner, lengths, 3, floor=0.01) == []
    monkeypatch.setattr(revolutions, "HAIRPIN", np.pi)
    assert runs(_rested(path), starts, owner, lengths, 3, floor=0.01) == [(1, 1)]


MSRC12 = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "msrc12" / "data"


def _circle_shares(arm: str, loops: tuple[tuple[int, int], ...]) -> list[float]:
    """Share of each of ``loops`` (frames) in a circle segment: MSRC-12 P3_2_5_p11's
    ("wind it up") ``arm`` hand, calibrated mode."""
    take = MSRC12 / "P3_2_5_p11.csv"
    if not take.is_file():
        pytest.skip(f"MSRC-12 data not found at {MSRC12}")
    hand = tracking_streams(read_tracking(take)).endpoints[arm]
    c = classify(hand, PrimitiveSet.default(), arm=arm, nan="split", mode="calibrated")
    circle = np.zeros(len(hand), dtype=bool)
    for s in c.valid:
        circle[s.first_frame : s.last_frame] |= s.kind == "circle"
    return [float(circle[a:b].mean()) for a, b in loops]


def test_wind_it_up_loops_decoded_as_arcs_are_circles(monkeypatch: pytest.MonkeyPatch) -> None:
    # MSRC-12 "wind it up" (P3_2_5_p11), right hand: three of its loops (frames 0-28,
    # 227-256, 516-550) go round unevenly; the decoding explains each one's fast part by
    # an arc and leaves its slow ends undecoded. Run on over them, each is one circle
    loops = ((0, 28), (227, 256), (516, 550))

    def circle_shares() -> list[float]:
        return _circle_shares("right", loops)

    assert min(circle_shares()) >= 0.9  # 1.0 each
    without_runs_run_on(monkeypatch)
    assert sorted(circle_shares())[:2] == [0.0, 0.0], "without the rule"  # 0, 0, 0.71


def test_wind_it_up_loops_read_as_a_line_and_an_arc_are_circles(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # the same recording's left hand: two loops (frames 73-107, 300-337) decoded as a line
    # and an arc 4 frames apart, the frames between moving on round; one circle each
    loops = ((73, 107), (300, 337))
    assert min(_circle_shares("left", loops)) >= 0.8  # 0.88, 0.86
    monkeypatch.setattr(revolutions, "_bridged", lambda *a: [])
    assert _circle_shares("left", loops) == [0.0, 0.0], "without the rule"


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), dims=st.sampled_from([2, 3]), count=st.integers(1, 6))
def test_path_turns_are_the_oracles(seed: int, dims: int, count: int) -> None:
    # stretches of a curling path with pauses (repeated points) and wild steps, read at
    # equal path length all at once, turn as tests/oracle.py reads each one
    rng = np.random.default_rng(seed)
    steps = rng.normal(0.0, 0.5, (80, dims)) * rng.choice([0.0, 0.2, 1.0], (80, 1))
    curl = np.cumsum(rng.normal(0.25, 0.4, 80))
    moving = rng.random(80) < 0.9
    steps[:, 0] += np.cos(curl) * moving
    steps[:, 1] += np.sin(curl) * moving
    path = np.vstack([np.zeros((1, dims)), np.cumsum(steps, axis=0)])
    first = rng.integers(0, 70, count)
    end = np.minimum(first + rng.integers(0, 40, count), 80)
    sense = rng.choice([-1.0, 1.0], count)
    axes = None
    if dims == 3:
        axes = rng.normal(size=(count, 3))
        axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    stream = (path, revolutions._travelled(path))
    got = revolutions._path_turns(stream, (first, end), sense, axes)
    for k in range(count):
        axis = None if axes is None else axes[k]
        want = oracle.path_turn(path[first[k] : end[k] + 1], float(sense[k]), axis)
        assert got[k] == pytest.approx(want, abs=1e-9), k


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    dims=st.sampled_from([2, 3]),
    count=st.integers(2, 12),
    floor=st.floats(0.0, 0.5),
)
def test_runs_are_ordered_disjoint_windows_and_closed_ones_add_nothing(
    seed: int, dims: int, count: int, floor: float
) -> None:
    # a curling path cut into windows, some idle, with undecoded frames between some: the
    # runs are in order, disjoint and within the windows; a run of one window is an
    # unclosed one or no loop on its own (one that turns a revolution with the frames it
    # runs on over); marking no window unclosed is the same as not passing the mask; the
    # same input gives the same runs
    rng = np.random.default_rng(seed)
    lengths = rng.integers(3, 24, count)
    gaps = rng.integers(0, 10, count)
    starts = np.cumsum(gaps + np.r_[0, lengths[:-1]])
    owner = np.where(rng.random(count) < 0.1, -1, rng.integers(0, 6, count))
    # a path that curls about once in 20 frames, wobbling (of 3000 such draws, 30 % have a
    # run of several windows, 67 % a window that turns a loop on its own and 43 % a single
    # window that is no loop on its own but turns a revolution run on)
    steps = rng.normal(0.0, 0.1, (int(starts[-1] + lengths[-1] + gaps[0]), dims))
    turning = np.cumsum(rng.normal(0.3, 0.1, steps.shape[0]))
    steps[:, 0] += np.cos(turning)
    steps[:, 1] += np.sin(turning)
    path = np.vstack([np.zeros((1, dims)), np.cumsum(steps, axis=0)])
    unclosed = (owner >= 0) & (rng.random(count) < 0.5)
    runs = revolutions.revolution_runs(
        path, starts, owner, lengths, 3, floor=floor, unclosed=unclosed
    )
    ends = [b for _, b in runs]
    assert all(0 <= a <= b < count for a, b in runs)
    assert all(b < c for b, (c, _) in zip(ends, runs[1:], strict=False))
    assert all(owner[a] >= 0 for a, _ in runs)
    own = np.abs(turns.window_turns(path, starts, lengths))
    assert all(unclosed[a] or own[a] < turns.LOOP_TURN for a, b in runs if a == b)
    none = revolutions.revolution_runs(path, starts, owner, lengths, 3, floor=floor)
    marked = np.zeros(count, dtype=bool)
    assert (
        revolutions.revolution_runs(path, starts, owner, lengths, 3, floor=floor, unclosed=marked)
        == none
    )
    again = revolutions.revolution_runs(
        path, starts, owner, lengths, 3, floor=floor, unclosed=unclosed
    )
    assert again == runs
