"""Cleaning: gaps, glitches, timing, smoothing, and the counts in the report."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from primimit.errors import ParameterError
from primimit.io import Annotation, Tracking, clean, split_gaps

NAMES = ("LShoulder", "RShoulder", "LWrist", "RWrist")


def _recording(
    n: int = 100,
    *,
    rate: float = 30.0,
    jitter_s: float = 0.0,
    seed: int = 0,
    confidence: bool = False,
) -> Tracking:
    rng = np.random.default_rng(seed)
    t = np.arange(n) / rate + rng.uniform(-jitter_s, jitter_s, n) * (np.arange(n) > 0)
    t = np.sort(t)
    positions = np.zeros((n, 4, 2))
    positions[:, 0] = (120.0, 100.0)
    positions[:, 1] = (80.0, 100.0)
    positions[:, 2] = np.c_[140 + 20 * np.cos(2 * np.pi * t), 60 + 20 * np.sin(2 * np.pi * t)]
    positions[:, 3] = np.c_[60 + 20 * np.cos(2 * np.pi * t), 60 + 20 * np.sin(2 * np.pi * t)]
    conf = np.full((n, 4), 0.9) if confidence else None
    return Tracking(positions, t, rate, NAMES, "px", "test", "openpose", conf)


def test_clean_recording_is_unchanged() -> None:
    rec = _recording()
    cleaned, report = clean(rec)
    assert np.array_equal(cleaned.positions, rec.positions)
    assert not report.resampled
    assert report.glitches == 0
    assert report.short_gaps == 0
    assert report.pieces == ((0, 99),)
    assert report.long_gaps == ()
    assert report.smoothing == "none"
    assert report.smoothing_lag_s == 0.0


def test_short_gap_is_interpolated_and_counted() -> None:
    rec = _recording()
    positions = rec.positions.copy()
    positions[40:43, 2] = np.nan  # 3 frames = 0.13 s between valid samples 39 and 43
    cleaned, report = clean(
        Tracking(positions, rec.timestamps_s, 30.0, NAMES, "px", "t", "openpose")
    )
    assert report.short_gaps == 1
    assert report.interpolated_samples == 3
    assert report.missing_samples == 3
    expected = positions[39, 2] + (positions[43, 2] - positions[39, 2]) * 0.5
    assert cleaned.positions[41, 2] == pytest.approx(expected)


def test_long_gap_is_never_bridged() -> None:
    rec = _recording()
    positions = rec.positions.copy()
    positions[40:60, 3] = np.nan  # 0.7 s
    cleaned, report = clean(
        Tracking(positions, rec.timestamps_s, 30.0, NAMES, "px", "t", "openpose")
    )
    assert np.isnan(cleaned.positions[40:60, 3]).all()
    assert len(report.long_gaps) == 1
    gap = report.long_gaps[0]
    assert (gap.joint, gap.start_frame, gap.end_frame) == ("RWrist", 40, 59)
    assert gap.duration_s == pytest.approx(21 / 30)
    assert report.pieces == ((0, 39), (60, 99))
    pieces = split_gaps(cleaned)
    assert [p.n_frames for p in pieces] == [40, 40]


def test_untracked_edges_are_trimmed() -> None:
    rec = _recording()
    positions = rec.positions.copy()
    positions[:5] = np.nan
    positions[-3:, 2] = np.nan
    notes = (
        Annotation(1, float(rec.timestamps_s[1]), "early"),
        Annotation(50, float(rec.timestamps_s[50]), "mid"),
    )
    cleaned, report = clean(
        Tracking(
            positions, rec.timestamps_s, 30.0, NAMES, "px", "t", "openpose", annotations=notes
        )
    )
    assert report.untracked_frames == 5
    assert (report.trimmed_leading_frames, report.trimmed_trailing_frames) == (5, 3)
    assert cleaned.n_frames == 92
    assert np.isfinite(cleaned.positions).all()
    assert [a.label for a in cleaned.annotations] == ["mid"]
    assert cleaned.annotations[0].frame == 45
    assert report.dropped_annotations == 1


def test_low_confidence_becomes_a_gap() -> None:
    rec = _recording(confidence=True)
    assert rec.confidence is not None
    conf = rec.confidence.copy()
    conf[30, 2] = 0.1
    noisy = Tracking(rec.positions, rec.timestamps_s, 30.0, NAMES, "px", "t", "openpose", conf)
    _, report = clean(noisy)
    assert report.low_confidence_samples == 1
    assert report.short_gaps == 1
    _, report = clean(noisy, min_confidence=0.0)
    assert report.low_confidence_samples == 0


def test_glitch_is_detected_and_repaired() -> None:
    rec = _recording()
    positions = rec.positions.copy()
    truth = positions[50, 2].copy()
    positions[50, 2] += (0.0, 60.0)  # 1.5 shoulder widths for one frame
    cleaned, report = clean(
        Tracking(positions, rec.timestamps_s, 30.0, NAMES, "px", "t", "openpose")
    )
    assert report.glitches == 1
    assert cleaned.positions[50, 2] == pytest.approx(truth, abs=0.5)
    _, untouched = clean(
        Tracking(positions, rec.timestamps_s, 30.0, NAMES, "px", "t", "openpose"),
        repair_glitches=False,
    )
    assert untouched.glitches == 0


def test_unknown_joint_names_with_untracked_frames_clean_quietly() -> None:
    # Without shoulders by name the glitch threshold comes from the skeleton's size; the
    # untracked frames of a real recording made numpy warn "All-NaN slice encountered".
    rec = _recording()
    positions = rec.positions.copy()
    positions[:5] = np.nan
    custom = Tracking(positions, rec.timestamps_s, 30.0, ("A", "B", "C", "D"), "px", "t", "table")
    cleaned, report = clean(custom)  # filterwarnings = error: a RuntimeWarning fails here
    assert report.trimmed_leading_frames == 5 and cleaned.n_frames == 95


def test_fast_smooth_motion_is_not_a_glitch() -> None:
    t = np.arange(200) / 30.0
    positions = np.zeros((200, 4, 2))
    positions[:, 0], positions[:, 1] = (120.0, 100.0), (80.0, 100.0)
    for j in (2, 3):  # radius 30 px (0.75 shoulder widths) at 2 turns per second
        positions[:, j] = np.c_[100 + 30 * np.cos(4 * np.pi * t), 60 + 30 * np.sin(4 * np.pi * t)]
    _, report = clean(Tracking(positions, t, 30.0, NAMES, "px", "t", "openpose"))
    assert report.glitches == 0


def test_irregular_timestamps_are_resampled() -> None:
    rec = _recording(300, jitter_s=0.008)
    cleaned, report = clean(rec)
    assert report.resampled
    assert cleaned.fps == 30.0
    assert np.allclose(np.diff(cleaned.timestamps_s), 1 / 30.0)
    t = cleaned.timestamps_s
    expected = np.c_[140 + 20 * np.cos(2 * np.pi * t), 60 + 20 * np.sin(2 * np.pi * t)]
    assert np.abs(cleaned.joint("LWrist") - expected).max() < 0.3
    assert report.interpolated_samples == 0


def test_a_long_time_step_is_a_long_gap() -> None:
    rec = _recording(60)
    t = rec.timestamps_s.copy()
    t[30:] += 0.5  # the device dropped 0.5 s without writing rows
    _cleaned, report = clean(Tracking(rec.positions, t, 30.0, NAMES, "px", "t", "openpose"))
    assert report.resampled
    assert report.max_step_s == pytest.approx(0.5 + 1 / 30)
    assert len(report.long_gaps) == 4  # every joint
    assert len(report.pieces) == 2


def test_rate_override() -> None:
    cleaned, report = clean(_recording(90), rate_hz=10.0)
    assert report.resampled
    assert cleaned.fps == 10.0
    assert cleaned.n_frames == 30


@pytest.mark.parametrize("method", ["savgol", "moving_average", "ema"])
def test_smoothing_reduces_jitter_with_stated_lag(method: str) -> None:
    rec = _recording(300)
    rng = np.random.default_rng(1)
    noisy = rec.positions + rng.normal(0, 1.0, rec.positions.shape)
    noisy_rec = Tracking(noisy, rec.timestamps_s, 30.0, NAMES, "px", "t", "openpose")
    smoothed, report = clean(noisy_rec, smooth=method, smooth_window=5, repair_glitches=False)
    residual_before = np.abs(noisy - rec.positions)[20:-20].mean()
    residual_after = np.abs(smoothed.positions - rec.positions)[20:-20].mean()
    if method == "ema":
        assert report.smoothing_lag_s == pytest.approx(2 / 30)
        assert np.abs(smoothed.positions[:, 0] - rec.positions[:, 0]).mean() < 0.6
    else:
        assert report.smoothing_lag_s == 0.0
        assert residual_after < 0.75 * residual_before
    assert method in report.smoothing


def test_smoothing_never_crosses_a_gap() -> None:
    rec = _recording()
    positions = rec.positions.copy()
    positions[50:80, 2] = np.nan
    cleaned, _ = clean(
        Tracking(positions, rec.timestamps_s, 30.0, NAMES, "px", "t", "openpose"), smooth="savgol"
    )
    assert np.isnan(cleaned.positions[50:80, 2]).all()


def test_savgol_keeps_a_quadratic_exactly() -> None:
    t = np.arange(40) / 30.0
    positions = np.zeros((40, 4, 2))
    positions[:, 0], positions[:, 1] = (120.0, 100.0), (80.0, 100.0)
    positions[:, 2, 0] = 3 * t**2 - t
    positions[:, 3, 1] = -(t**2)
    cleaned, _ = clean(
        Tracking(positions, t, 30.0, NAMES, "px", "t", "openpose"),
        smooth="savgol",
        repair_glitches=False,
    )
    assert np.allclose(cleaned.positions, positions)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [({"rate_hz": 0.0}, "rate_hz"), ({"max_gap_s": -1.0}, "max_gap_s"),
     ({"min_confidence": 2.0}, "min_confidence"), ({"smooth": "kalman"}, "smooth"),
     ({"smooth": "savgol", "smooth_window": 4}, "smooth_window"),
     ({"glitch_window": 0}, "glitch_window"), ({"joints": ["Nope"]}, "joint")],
)  # fmt: skip
def test_bad_parameters(kwargs: dict[str, object], name: str) -> None:
    with pytest.raises(ParameterError, match=name):
        clean(_recording(), **kwargs)  # type: ignore[arg-type]


@settings(max_examples=40, deadline=None)
@given(
    drop=st.lists(st.integers(0, 79), max_size=30),
    jitter=st.floats(0.0, 0.01),
    max_gap=st.floats(0.0, 0.5),
)
def test_report_accounts_for_every_sample(drop: list[int], jitter: float, max_gap: float) -> None:
    rec = _recording(80, jitter_s=jitter, seed=3)
    positions = rec.positions.copy()
    positions[drop, 2] = np.nan
    cleaned, report = clean(
        Tracking(positions, rec.timestamps_s, 30.0, NAMES, "px", "t", "openpose"),
        max_gap_s=max_gap,
    )
    assert report.missing_samples == len(set(drop))
    assert cleaned.n_frames == report.n_frames_out
    assert np.all(np.diff(cleaned.timestamps_s) > 0)
    nan_frames = int(np.isnan(cleaned.positions[:, 2, 0]).sum())
    in_gaps = sum(g.end_frame - g.start_frame + 1 for g in report.long_gaps if g.joint == "LWrist")
    assert nan_frames == in_gaps
    for a, b in report.pieces:
        assert np.isfinite(cleaned.positions[a : b + 1]).all()
