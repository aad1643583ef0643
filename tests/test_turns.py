"""The calibrated mode's loop merge (``primimit.turns``): a circle takes over the windows
that go on turning its way, never those that turn back, and never another loop."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import oracle
from primimit import PrimitiveSet, classify, revolutions, turns
from primimit._typing import FloatArray


def _circle(revolutions: float, radius: float = 60.0) -> FloatArray:
    """A circle drawn ``revolutions`` times round at an uneven speed, at rest before and after."""
    n = round(40 * revolutions)
    t = np.linspace(0.0, 2.0 * np.pi * revolutions, n + 1)
    t = t + 0.25 * np.sin(t)
    path = np.column_stack([320 + radius * np.cos(t), 240 + radius * np.sin(t)])
    return np.vstack([np.repeat(path[:1], 15, axis=0), path, np.repeat(path[-1:], 15, axis=0)])


def test_a_loop_run_on_is_one_circle() -> None:
    # without the merge: an arc, a line and a circle (10-30, 30-40, 40-90)
    path = _circle(1.8)
    c = classify(path, PrimitiveSet.default(), mode="calibrated")
    found = [s for s in c.valid if s.kind != "idle"]
    assert [s.kind for s in found] == ["circle"]
    assert found[0].first_frame <= 15 and found[0].last_frame >= 85
    assert set(c.best[found[0].first_frame : found[0].last_frame].tolist()) == {found[0].index}


def _windows(path: FloatArray, bounds: list[int]) -> tuple[np.ndarray, np.ndarray]:
    starts = np.asarray(bounds[:-1], dtype=np.int64)
    return starts, np.diff(np.asarray(bounds, dtype=np.int64))


def test_a_run_spans_the_turning_frames_around_it_up_to_the_next_window() -> None:
    # once round (frames 0-40), one window at 10-30 and an idle one at 36-40: the run goes
    # back to the path's start and on to `gap` frames short of the idle window, only on
    # the sides asked for, and not at all over steps under the floor
    t = np.linspace(0.0, 2.0 * np.pi, 41)
    path = np.column_stack([np.cos(t), np.sin(t)])
    windows, run = (np.array([10, 36]), np.array([20, 4])), (np.array([0]), np.array([0]))

    def span(sense: float, floor: float, ends: tuple[bool, bool] = (True, True)) -> list[int]:
        way = (np.array([sense]), floor)
        return [int(e[0]) for e in turns.run_on_spans(path, windows, run, 3, way, None, ends)]

    assert span(1.0, 0.01) == [0, 32]
    assert span(1.0, 0.01, (False, True)) == [10, 32]
    assert span(1.0, 0.01, (True, False)) == [0, 30]
    assert span(1.0, 1.0) == [10, 30]  # every step under the floor
    assert span(-1.0, 0.01) == [9, 31]  # turning the other way: two frames each side


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    dims=st.sampled_from([2, 3]),
    walks=st.integers(1, 8),
    floor=st.floats(0.0, 0.3),
)
def test_run_on_is_the_frame_by_frame_walk(seed: int, dims: int, walks: int, floor: float) -> None:
    # many walks at once on a wobbling, curling path (some under the floor, some turning
    # back) end where tests/oracle.py's frame-by-frame walk ends, either way and at the
    # path's ends
    rng = np.random.default_rng(seed)
    size = int(rng.integers(3, 60))
    steps = rng.normal(0.0, 0.3, (size, dims)) * rng.choice([0.1, 1.0], (size, 1))
    curl = np.cumsum(rng.normal(0.2, 0.3, size))
    steps[:, 0] += np.cos(curl)
    steps[:, 1] += np.sin(curl)
    path = np.vstack([np.zeros((1, dims)), np.cumsum(steps, axis=0)])
    frames = rng.integers(0, size + 1, walks)
    limits = rng.integers(-3, size + 4, walks)
    sense = rng.choice([-1.0, 1.0], walks)
    axes = None
    if dims == 3:
        axes = rng.normal(size=(walks, 3))
        axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    got = turns.run_on(path, frames, limits, sense, floor, axes)
    for k in range(walks):
        axis = None if axes is None else axes[k]
        want = oracle.run_on(path, int(frames[k]), int(limits[k]), float(sense[k]), floor, axis)
        assert got[k] == want, k


def test_turning_back_is_not_merged() -> None:
    # a loop one way, then an arc the other way (a figure eight's second lobe)
    t = np.linspace(0.0, 2.0 * np.pi, 41)
    loop = np.column_stack([np.cos(t) - 1.0, np.sin(t)])
    u = np.linspace(np.pi, np.pi - 1.2 * np.pi, 25)[1:]
    back = np.column_stack([np.cos(u) + 1.0, np.sin(u)])
    path = np.vstack([loop, back])
    starts, lengths = _windows(path, [0, 40, 64])
    turned = turns.window_turns(path, starts, lengths)
    assert np.sign(turned[0]) == -np.sign(turned[1])
    owner = turns.continue_loops(path, starts, np.array([3, 7]), lengths, 3)[1]
    assert owner.tolist() == [3, 7]


def test_loops_keep_their_own_owners() -> None:
    # two loops and an arc between them: the arc joins the nearer (earlier on a tie) loop
    t = np.linspace(0.0, 4.5 * np.pi, 91)
    path = np.column_stack([np.cos(t), np.sin(t)])
    starts, lengths = _windows(path, [0, 40, 50, 90])
    owner = turns.continue_loops(path, starts, np.array([1, 2, 3]), lengths, 3)[1]
    assert owner.tolist() == [1, 1, 3]


def test_gaps_and_idle_stop_a_run_in_2d_and_3d() -> None:
    t = np.linspace(0.0, 3.0 * np.pi, 71)
    path = np.column_stack([np.cos(t), np.sin(t)])

    def merged(
        x: FloatArray, starts: list[int], lengths: list[int], owner: list[int]
    ) -> list[int]:
        s, n = np.asarray(starts), np.asarray(lengths)
        out: list[int] = turns.continue_loops(x, s, np.asarray(owner), n, 3)[1].tolist()
        return out

    assert merged(path, [0, 48], [40, 22], [1, 2]) == [1, 2]  # 8 frames apart
    assert merged(path, [0, 40], [40, 30], [1, -1]) == [1, -1]  # idle is never taken over
    flat = np.column_stack([path, np.zeros(len(path))])
    assert merged(flat, [0, 40], [40, 30], [1, 2]) == merged(path, [0, 40], [40, 30], [1, 2])


def test_a_loop_runs_on_over_undecoded_frames() -> None:
    t = np.linspace(0.0, 3.0 * np.pi, 61)
    path = np.column_stack([np.cos(t), np.sin(t)])

    def run_on(
        starts: list[int], lengths: list[int], owner: list[int], x: FloatArray = path
    ) -> tuple[list[int], list[int]]:
        s, _, n = turns.continue_loops(
            x, np.asarray(starts), np.asarray(owner), np.asarray(lengths), 3, floor=0.01
        )
        return s.tolist(), n.tolist()

    assert run_on([0], [40], [3]) == ([0], [60])  # on to the end of the path
    assert run_on([20], [40], [3]) == ([0], [60])  # and back to its start
    # it stops more than `gap` frames short of another window (idle here), so no two
    # segments merge that did not before
    assert run_on([0, 52], [40, 8], [3, -1]) == ([0, 52], [48, 8])
    # nor over a rest, nor without a floor (the default), nor where the path turns back
    still = np.vstack([path[:51], np.repeat(path[50:51], 10, axis=0)])
    assert run_on([0], [40], [3], still) == ([0], [50])
    s, _, n = turns.continue_loops(path, np.array([0]), np.array([3]), np.array([40]), 3)
    assert (s.tolist(), n.tolist()) == ([0], [40])
    u = np.linspace(0.0, np.pi, 21)[1:]  # on into a figure eight's other lobe
    eight = np.vstack([path[:41], np.column_stack([2.0 + np.cos(np.pi - u), np.sin(np.pi - u)])])
    assert run_on([0], [40], [3], eight) == ([0], [42])


def test_a_rest_between_two_turning_windows_ends_their_run() -> None:
    # once round in two halves, with a two-frame idle window between them (within the gap):
    # the hand rested, so the halves are two runs for every rule that reads runs
    t = np.linspace(0.0, 2.0 * np.pi, 41)
    once = np.column_stack([np.cos(t), np.sin(t)])
    path = np.vstack([once[:21], np.repeat(once[20:21], 2, axis=0), once[20:]])
    starts, lengths = np.array([0, 20, 22]), np.array([20, 2, 20])
    owner = np.array([5, -1, 6])
    head, tail, total, every = turns.turning_runs(path, starts, lengths, owner, 3)
    assert head.tolist() == [0, 2]
    assert tail.tolist() == [0, 2]
    assert np.degrees(total) == pytest.approx([180.0, 180.0], abs=15.0)
    assert every[1] == 0.0
    assert revolutions.revolution_runs(path, starts, owner, lengths, 3) == []
    # without the rest the two halves are one run of a whole revolution
    joined = turns.turning_runs(once, np.array([0, 20]), np.array([20, 20]), np.array([5, 6]), 3)
    assert joined[0].tolist() == [0]
    assert joined[1].tolist() == [1]
