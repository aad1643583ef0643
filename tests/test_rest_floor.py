"""The calibrated mode's rest floor counts rest only where the slow steps last (issue #7)."""

from __future__ import annotations

import numpy as np
import pytest

import primimit
from primimit import calibration as cal
from primimit.evaluate import segment_validity


def _bound(x: np.ndarray) -> float:
    """The rest floor's upper bound at stride 2: REST_FACTOR times the lowest tenth."""
    white = cal.noise_floor(x, rest_factor=0.0, stride=2)
    return float(max(white, cal.REST_FACTOR * cal.rest_step(cal.smooth(x)[::2])))


def test_runs_of_at_least_the_length() -> None:
    mask = np.array([1, 1, 0, 1, 1, 1, 0, 1, 1, 1, 1], dtype=bool)
    assert cal._in_runs(mask, 3).tolist() == [0, 0, 0, 1, 1, 1, 0, 1, 1, 1, 1]
    assert cal._in_runs(mask, 5).tolist() == [0] * 11
    assert cal._in_runs(mask, 1).tolist() == mask.tolist()
    assert cal._in_runs(np.zeros(0, dtype=bool), 2).size == 0
    # rows have their own runs: two half-runs at a row's end and the next row's start
    rows = np.array([[0, 0, 1, 1], [1, 1, 0, 0], [1, 1, 1, 1]], dtype=bool)
    assert cal._in_runs(rows, 3).tolist() == [[0, 0, 0, 0], [0, 0, 0, 0], [1, 1, 1, 1]]
    assert [cal.rest_run_steps(s) for s in (1, 2, 3, 8, 100)] == [8, 4, 3, 1, 1]


def test_the_turning_points_of_fast_strokes_are_no_rest() -> None:
    # "raising the roof" 1.4x as fast, performance 2: it rests for under a tenth of its
    # frames, so its lowest tenth of steps holds the strokes' turning points and the bound
    # is 5 white floors. Counting runs of rest only, the floor drops towards the white one
    # and the lines are found (recall 0.47 with the bound as the floor).
    motion = primimit.synth.test_motion("roof_linear", 2, speed=1.4)
    streams = primimit.pipeline.motion_streams(motion).endpoints
    x = streams["left"]
    white = cal.noise_floor(x, rest_factor=0.0, stride=2)
    assert _bound(x) > 4 * white
    assert white < cal.noise_floor(x, stride=2) < 0.7 * _bound(x)
    ps = primimit.PrimitiveSet.default()
    for arm, path in streams.items():
        c = primimit.classify(path, ps, arm=arm, mode="calibrated")
        found = [s for s in c.valid if s.kind != "idle"]
        truth = [t for t in motion.truth if t.arm == arm]
        assert segment_validity(found, truth).recall >= 0.95, arm


def test_a_long_wandering_rest_keeps_its_floor() -> None:
    # Kinect-like wander for 8 s around one move: every slow step is rest, and the floor
    # is the bound, as before the runs were counted
    rng = np.random.default_rng(3)
    wander = np.cumsum(rng.normal(0, 0.15, (240, 2)), axis=0)
    up = np.column_stack([np.zeros(25), -4.0 * np.arange(1, 26)]) + wander[-1]
    x = np.vstack([wander, up, up[-1] + np.cumsum(rng.normal(0, 0.15, (60, 2)), axis=0)])
    assert cal.noise_floor(x, stride=2) == pytest.approx(_bound(x))
    assert cal.noise_floor(x, stride=2) > 2 * cal.noise_floor(x, rest_factor=0.0, stride=2)


def test_slow_steps_in_short_bursts_only_give_the_white_floor() -> None:
    # strokes of 10-unit steps reversing through one slow step each: the lowest tenth
    # (the slow steps, 1.0) bounds the floor at 5.5; were one step a rest, the floor would
    # be 3.5 of them, but no slow step lasts, so the floor is the white one; add a rest of
    # 6 steps and its median sets the floor
    strokes = np.tile([10.0, 10.0, 10.0, 10.0, 1.0], 40)
    white = 0.5
    one = cal._rest_floors(strokes[None], white, cal.REST_FACTOR, 1)
    assert one[0] == pytest.approx(cal.REST_RUN_FACTOR * 1.0)
    assert cal._rest_floors(strokes[None], white, cal.REST_FACTOR, 4)[0] == white
    rested = np.r_[np.full(6, 0.6), strokes]
    floor = cal._rest_floors(rested[None], white, cal.REST_FACTOR, 4)[0]
    assert floor == pytest.approx(cal.REST_RUN_FACTOR * 0.6)
    # two rows at once, as the local floor asks
    rows = cal._rest_floors(np.vstack([strokes, rested[:200]]), white, cal.REST_FACTOR, 4)
    assert rows.tolist() == pytest.approx([white, cal.REST_RUN_FACTOR * 0.6])
