"""The calibrated mode smooths a stream as its own jitter asks (issue #7, ``primimit.floor``)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import primimit
from primimit import calibration as cal
from primimit import floor
from recall import calibrated_validity


def _width(x: np.ndarray) -> float:
    return floor.smoothing_width(x, floor.floored_path(x, cal.smooth(x), 2)[0])


def _circle(n: int, noise: float, seed: int = 0, rate: float = 0.05) -> np.ndarray:
    t = np.arange(float(n))
    x = np.column_stack([60 * np.cos(rate * t), 60 * np.sin(rate * t)])
    noisy: np.ndarray = x + np.random.default_rng(seed).normal(0, noise, x.shape)
    return noisy


def test_jitter_is_not_read_from_a_fast_curve() -> None:
    # A circle drawn at 0.4 rad per frame: its second differences are its acceleration
    # (60 * 0.4**2 = 9.6 px per frame^2), which reads as several pixels of jitter; the
    # fourth differences see the 0.5 px of white noise.
    x = _circle(3000, 0.5, rate=0.4)
    d2 = np.diff(x, 2, axis=0)
    second = np.mean(np.median(np.abs(d2 - np.median(d2, axis=0)), axis=0)) * 1.4826 / np.sqrt(6)
    assert second > 4 * 0.5
    assert cal.jitter(x) == pytest.approx(0.5, rel=0.15)


@settings(max_examples=25, deadline=None)
@given(sigma=st.floats(0.05, 20.0), seed=st.integers(0, 2**16))
def test_jitter_of_white_noise(sigma: float, seed: int) -> None:
    noise = np.random.default_rng(seed).normal(0, sigma, (4000, 3))
    assert cal.jitter(noise + np.linspace(0, 500, 4000)[:, None]) == pytest.approx(sigma, rel=0.1)


def test_width_grows_with_noise_and_is_bounded() -> None:
    widths = [_width(_circle(900, noise)) for noise in (0.0, 0.3, 1.0, 2.0, 4.0, 30.0)]
    assert widths[0] == widths[1] == cal.SMOOTH_FRAMES
    assert widths == sorted(widths)
    assert cal.SMOOTH_FRAMES < widths[2] < widths[3] < floor.SMOOTH_MAX == widths[-1]
    assert all(w / floor.SMOOTH_QUANTUM == round(w / floor.SMOOTH_QUANTUM) for w in widths)


def test_width_is_free_of_units_and_of_rest() -> None:
    x = _circle(900, 2.0)
    assert _width(100.0 * x) == _width(x) == _width(x / 7.0)
    # resting, as noisily, for 80 % of the frames: the rest's steps are mostly below the
    # floor, so the median moving step is still the movement's own
    clean = _circle(900, 0.0)
    rest = np.random.default_rng(5).normal(0, 2.0, (1800, 2))
    assert _width(np.vstack([clean[0] + rest, x, clean[-1] + rest])) == _width(x) == 2.5
    # a still stream keeps the light smoothing, as does a straight noiseless one
    assert _width(np.zeros((300, 2))) == cal.SMOOTH_FRAMES
    assert _width(np.column_stack([np.arange(300.0), np.zeros(300)])) == cal.SMOOTH_FRAMES


def test_adaptive_path_uses_the_width_throughout() -> None:
    x = _circle(900, 3.0)
    width, smoothed, path, whole = floor.adaptive_path(x, 2)
    assert width > cal.SMOOTH_FRAMES
    np.testing.assert_array_equal(smoothed, cal.smooth(x, width))
    again, floor_again = floor.floored_path(x, smoothed, 2, width)
    np.testing.assert_array_equal(path, again)
    stream = cal.noise_floor(x, smoothed=smoothed, stride=2, sigma_frames=width)
    assert whole == floor_again == stream


def test_noisy_small_lines_are_found(monkeypatch: pytest.MonkeyPatch) -> None:
    # "Egyptian", performance 2, at d = 5: lines of 22 to 29 px under 5 px of noise. At the
    # light smoothing their steps' directions are noise (recall 0.55); smoothed as their
    # jitter asks, 0.90.
    ps = primimit.PrimitiveSet.default()
    motion = primimit.synth.test_motion("egyptian", 2)
    assert calibrated_validity(motion, ps, 5.0).recall >= 0.85
    monkeypatch.setattr(floor, "SMOOTH_MAX", cal.SMOOTH_FRAMES)
    assert calibrated_validity(motion, ps, 5.0).recall < 0.7


def test_the_training_motion_under_heavy_noise(monkeypatch: pytest.MonkeyPatch) -> None:
    # d = 15: F1 0.62 at the light smoothing, 0.80 smoothed as the jitter asks
    ps = primimit.PrimitiveSet.default()
    motion = primimit.synth.default_training_motion()
    assert calibrated_validity(motion, ps, 15.0).f1 >= 0.75
    monkeypatch.setattr(floor, "SMOOTH_MAX", cal.SMOOTH_FRAMES)
    assert calibrated_validity(motion, ps, 15.0).f1 < 0.7


@settings(max_examples=20, deadline=None)
@given(
    noise=st.floats(0.0, 50.0),
    scale=st.floats(1e-3, 1e4),
    n=st.integers(3, 400),
    seed=st.integers(0, 2**16),
)
def test_any_noise_decodes_finitely_and_deterministically(
    noise: float, scale: float, n: int, seed: int
) -> None:
    x = scale * (_circle(n, noise, seed=seed) / 60.0)
    width, smoothed, path, whole = floor.adaptive_path(x, 2)
    assert cal.SMOOTH_FRAMES <= width <= floor.SMOOTH_MAX
    assert np.isfinite(smoothed).all() and np.isfinite(path).all()
    assert np.isfinite(whole) and whole >= 0
    ps = primimit.PrimitiveSet.geometric()
    first = primimit.classify(x, ps, mode="calibrated")
    again = primimit.classify(x, ps, mode="calibrated")
    assert np.isfinite(first.best_response).all()
    np.testing.assert_array_equal(first.best, again.best)
    assert [(s.first_frame, s.last_frame, s.name) for s in first.valid] == [
        (s.first_frame, s.last_frame, s.name) for s in again.valid
    ]
    assert all(0 <= s.first_frame <= s.last_frame <= n - 1 for s in first.valid)
