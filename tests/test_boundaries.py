"""Cheaper segment ends where the movement stops (``calibration.boundary_costs``)."""

from __future__ import annotations

import numpy as np
import pytest

import oracle
import primimit
from primimit import _core, calibration
from primimit.calibration import boundary_costs, chance_levels
from primimit.errors import ParameterError, ShapeError
from recall import calibrated_recall


@pytest.mark.parametrize("seed", range(6))
def test_decode_with_boundaries_matches_the_oracle(seed: int) -> None:
    rng = np.random.default_rng(seed)
    trajectory, descriptions = oracle.decode_case(rng)
    factors = np.where(rng.uniform(size=61) < 0.5, 1.0, rng.uniform(0, 1, 61))
    kappa, penalty = 0.8, float(rng.uniform(0, 4))
    chance = chance_levels(descriptions)
    expected = oracle.decode(
        oracle.window_gains(trajectory, descriptions, kappa, penalty, factors),
        [p.shape[0] for p in descriptions],
    )
    for kernel, threads in (("direct", 1), ("fast", 0)):
        starts, which, gains = _core.decode(
            trajectory, descriptions, chance, kappa, penalty, 0.0, kernel, threads, factors
        )
        assert list(zip(starts.tolist(), which.tolist(), strict=True)) == expected
        assert np.all(gains > 0)
    ones = _core.decode(
        trajectory, descriptions, chance, kappa, penalty, 0.0, "direct", 1, np.ones(61)
    )
    plain = _core.decode(trajectory, descriptions, chance, kappa, penalty, 0.0, "direct", 1)
    assert all(np.array_equal(a, b) for a, b in zip(ones, plain, strict=True))


def test_decode_checks_the_boundaries() -> None:
    x = np.column_stack([np.arange(6.0), np.zeros(6)])
    d = [np.array([[1.0, 0.0], [1.0, 0.0]])]
    with pytest.raises(ShapeError, match="boundaries"):
        _core.decode(x, d, chance_levels(d), 0.5, 1.0, 0.0, "direct", 1, np.ones(5))
    with pytest.raises(ParameterError, match="boundaries"):
        _core.decode(x, d, chance_levels(d), 0.5, 1.0, 0.0, "direct", 1, np.full(6, 1.5))


def test_stops_are_cheap_circles_and_small_wander_are_not() -> None:
    # strokes of minimum-jerk shape, back and forth: each reversal is a stop
    u = np.linspace(0.0, 1.0, 9)
    stroke = 10 * u**3 - 15 * u**4 + 6 * u**5
    y = np.concatenate([stroke[:-1] if k % 2 == 0 else 1 - stroke[:-1] for k in range(6)])
    zigzag = np.column_stack([np.zeros(y.size), 20.0 * y])
    c = boundary_costs(zigzag, floor=0.0)
    reversals = np.arange(8, y.size - 1, 8)
    assert np.all(c[reversals] < 0.2)
    mid_stroke = np.arange(10, y.size - 10)
    mid_stroke = mid_stroke[np.abs((mid_stroke + 4) % 8 - 4) >= 2]  # 2+ steps from a stop
    assert np.all(c[mid_stroke] == 1.0)
    # the same strokes within a few noise floors are no stops
    assert np.all(boundary_costs(zigzag, floor=0.0, still=4.0) == 1.0)
    assert np.all(boundary_costs(zigzag) >= calibration.BOUNDARY_FLOOR)
    a = np.linspace(0, 6 * np.pi, 60)
    assert np.allclose(boundary_costs(np.column_stack([np.cos(a), np.sin(a)])), 1.0)


@pytest.mark.parametrize("seed", [1, 2])
def test_fast_strokes_pay_less_and_are_found(monkeypatch: pytest.MonkeyPatch, seed: int) -> None:
    # roof linear 1.4x as fast: lines of 7 to 10 frames, 3 to 4 gradients at stride 2
    # (performances 1 and 2: 1.0 against 0.81 each; performance 0 is 1.0 against 0.94)
    motion = primimit.synth.test_motion("roof_linear", seed, speed=1.4)
    ps = primimit.PrimitiveSet.default()
    assert calibrated_recall(motion, ps) >= 0.95
    monkeypatch.setattr(calibration, "boundary_costs", lambda x, **_: np.ones(x.shape[0]))
    assert calibrated_recall(motion, ps) < 0.85
