"""The synthetic performer: motions, ground truth, determinism, realism and script errors."""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from primimit import synth
from primimit.errors import ParameterError
from primimit.synth import (
    Arc,
    Circle,
    FigureEight,
    Hold,
    Move,
    Reach,
    Spline,
    TrackerNoise,
    Variability,
)
from primimit.synth._figure import BODY, arm_elbows
from primimit.synth._timing import minimum_jerk, ramped

ALL_MOTIONS = ("training", *synth.TEST_MOTIONS)


def make(name: str, **options: object) -> synth.Motion:
    if name == "training":
        return synth.training_motion(**options)  # type: ignore[arg-type]
    return synth.test_motion(name, **options)  # type: ignore[arg-type]


# --- determinism -------------------------------------------------------------------------


@pytest.mark.parametrize("name", ALL_MOTIONS)
def test_same_seed_gives_identical_arrays(name: str) -> None:
    a, b = make(name, seed=3), make(name, seed=3)
    assert np.array_equal(a.figure, b.figure, equal_nan=True)
    assert a.truth == b.truth


@pytest.mark.parametrize("name", ALL_MOTIONS)
def test_different_seeds_differ(name: str) -> None:
    a, b = make(name, seed=1), make(name, seed=2)
    n = min(a.n_frames, b.n_frames)
    assert not np.array_equal(a.figure[:n], b.figure[:n], equal_nan=True)


def test_switching_dropouts_off_changes_only_the_dropped_frames() -> None:
    full = synth.training_motion(seed=5)
    gapless = synth.training_motion(seed=5, tracker=TrackerNoise(dropout_rate=0.0))
    lost = np.isnan(full.figure).any(axis=(1, 2))
    assert lost.any()
    assert not np.isnan(gapless.figure).any() or gapless.figure.size == 0
    assert np.array_equal(full.figure[~lost], gapless.figure[~lost])


def test_clean_motion_is_noise_free_and_reproducible() -> None:
    a = synth.training_motion(seed=1, clean=True)
    b = synth.training_motion(seed=99, clean=True)
    assert np.isfinite(a.figure).all()
    assert np.array_equal(a.figure, b.figure)  # nothing random is left


# --- shapes, camera, sides ---------------------------------------------------------------


@pytest.mark.parametrize("name", ALL_MOTIONS)
def test_motion_shapes_and_types(name: str) -> None:
    motion = make(name, seed=0)
    n = motion.n_frames
    assert motion.figure.shape == (n, len(synth.JOINT_NAMES), 2)
    assert motion.figure.dtype == np.float64
    assert motion.joint_names == synth.JOINT_NAMES
    assert motion.fps == 30.0
    assert motion.image_size == (320, 240)
    for arm, path in motion.endpoints.items():
        assert arm in ("left", "right")
        assert path.shape == (n, 2)
        assert path.dtype == np.float64
        assert path.flags.c_contiguous
        assert path.flags.writeable
    finite = motion.figure[np.isfinite(motion.figure).all(axis=2)]
    assert (finite[:, 0] > -5).all()
    assert (finite[:, 0] < 325).all()
    assert (finite[:, 1] > -5).all()
    assert (finite[:, 1] < 245).all()


def test_performer_faces_the_camera() -> None:
    motion = synth.training_motion(seed=0, clean=True)
    left, right = motion.endpoints["left"], motion.endpoints["right"]
    # The performer's left hand is on the image's right; "up" is towards y = 0.
    assert (left[:, 0] > 160).all()
    assert (right[:, 0] < 160).all()
    up = next(s for s in motion.truth if s.arm == "left" and s.name == "up")
    assert left[up.end_frame, 1] < left[up.start_frame, 1] - 100


def test_camera_size_and_fps_are_configurable() -> None:
    small = synth.training_motion(seed=0, clean=True)
    big = synth.training_motion(seed=0, clean=True, image_size=(640, 480), fps=60.0)
    assert big.image_size == (640, 480)
    assert big.fps == 60.0
    assert big.n_frames == pytest.approx(2 * small.n_frames, abs=2)
    # Same pose at the same time, at twice the scale.
    assert np.allclose(big.figure[::2][: small.n_frames], 2.0 * small.figure, atol=1.0)


def test_arm_lengths_are_kept() -> None:
    motion = synth.training_motion(seed=0, clean=True)
    scale = synth.Camera().px_per_m
    for arm in ("left", "right"):
        shoulder = motion.joint(f"{arm}_shoulder")
        elbow = motion.joint(f"{arm}_elbow")
        wrist = motion.joint(f"{arm}_wrist")
        upper = np.hypot(*(elbow - shoulder).T) / scale
        fore = np.hypot(*(wrist - elbow).T) / scale
        # Projected segments are never longer than the real ones.
        assert (upper <= BODY.upper_arm_m + 1e-9).all()
        assert (fore <= BODY.forearm_m + 1e-9).all()
        assert (np.hypot(*(wrist - shoulder).T) / scale <= BODY.arm_m + 1e-9).all()


@given(
    st.floats(-math.pi, math.pi),
    st.floats(0.05, 0.999),
)
def test_elbow_solves_the_chain(angle: float, fraction: float) -> None:
    distance = fraction * BODY.arm_m
    wrist = np.array([[distance * math.cos(angle), distance * math.sin(angle)]])
    elbow = arm_elbows(wrist)
    assert np.hypot(*elbow[0]) <= BODY.upper_arm_m + 1e-9
    assert np.hypot(*(wrist[0] - elbow[0])) <= BODY.forearm_m + 1e-9
    # Where the wrist is far enough to stay in the body plane, the chain is exact in 3-D.
    if distance >= BODY.min_reach_m:
        depth = math.sqrt(max(BODY.upper_arm_m**2 - float(np.sum(elbow[0] ** 2)), 0.0))
        fore3 = math.sqrt(float(np.sum((wrist[0] - elbow[0]) ** 2)) + depth**2)
        assert fore3 == pytest.approx(BODY.forearm_m, abs=1e-9)


def test_elbow_is_continuous_along_a_full_turn() -> None:
    angle = np.linspace(-math.pi, math.pi, 2001)
    wrist = 0.45 * np.column_stack([np.cos(angle), np.sin(angle)])
    elbow = arm_elbows(wrist)
    assert np.hypot(*np.diff(elbow, axis=0).T).max() < 0.01  # no flip


# --- ground truth ------------------------------------------------------------------------


@pytest.mark.parametrize("name", ALL_MOTIONS)
def test_truth_partitions_each_arm(name: str) -> None:
    motion = make(name, seed=0)
    for arm in ("left", "right"):
        segs = sorted((s for s in motion.truth if s.arm == arm), key=lambda s: s.start_frame)
        assert segs[0].start_frame == 0
        assert segs[-1].end_frame == motion.n_frames - 1
        for a, b in itertools.pairwise(segs):
            assert b.start_frame == a.end_frame + 1
        labels = motion.frame_labels(arm)
        assert (labels >= 0).all()
        assert all(motion.truth[i].arm == arm for i in np.unique(labels))


def test_training_truth_matches_table_1() -> None:
    motion = synth.training_motion(seed=0)
    for arm in ("left", "right"):
        prims = [s for s in motion.truth if s.arm == arm and s.is_primitive]
        assert tuple(s.name for s in prims) == synth.TRAINING_DESCRIPTIONS
        kinds = [s.kind for s in prims]
        assert kinds.count("line") == 6
        assert kinds.count("circle") == 2
        assert kinds.count("arc") == 4
        for seg in prims:
            assert 10 <= seg.n_frames - 1 <= 90  # description length in gradients


@pytest.mark.parametrize(
    ("name", "kinds"),
    [
        ("throwing", {"arc", "line"}),
        ("aerobic_thrusts", {"line"}),
        ("arm_waves", {"line"}),
        ("egyptian", {"line"}),
        ("roof_linear", {"line"}),
        ("roof_circular", {"circle"}),
    ],
)
def test_test_motions_have_their_primitives(name: str, kinds: set[str]) -> None:
    motion = synth.test_motion(name, seed=0)
    found = {s.kind for s in motion.truth if s.is_primitive}
    assert found == kinds
    assert sum(s.is_primitive for s in motion.truth) >= 4


def test_throwing_is_one_handed_sky_hook() -> None:
    motion = synth.test_motion("throwing", seed=0, clean=True)
    assert not any(s.is_primitive for s in motion.truth if s.arm == "left")
    wrist, shoulder = motion.endpoints["right"], motion.joint("right_shoulder")
    scale = synth.Camera().px_per_m
    for seg in (s for s in motion.truth if s.name == "throw"):
        start, end = wrist[seg.start_frame], wrist[seg.end_frame]
        head_y = motion.joint("head")[seg.end_frame, 1]
        assert end[1] < head_y  # ends above the head
        assert start[1] > shoulder[seg.start_frame, 1] + 0.3 * scale  # starts at waist level
        reach = np.hypot(*(wrist[seg.start_frame : seg.end_frame + 1] - shoulder[0]).T)
        assert (reach / scale > 0.85 * BODY.arm_m).all()  # near full extension


def test_egyptian_hands_move_the_same_way() -> None:
    motion = synth.test_motion("egyptian", seed=0, clean=True)
    left, right = motion.endpoints["left"][:, 0], motion.endpoints["right"][:, 0]
    strokes = [s for s in motion.truth if s.arm == "left" and s.is_primitive]
    for seg in strokes:
        dl = left[seg.end_frame] - left[seg.start_frame]
        dr = right[seg.end_frame] - right[seg.start_frame]
        assert np.sign(dl) == np.sign(dr)
        assert 0.5 < abs(dr / dl) < 2.0  # similar speed


def test_segment_table_and_csv(tmp_path: pytest.TempPathFactory) -> None:
    motion = synth.training_motion(seed=0)
    rows = motion.segment_table(kinds=synth.PRIMITIVE_KINDS)
    assert len(rows) == 24
    assert rows[0][0] in ("left", "right")
    path = motion.write_segment_table(tmp_path / "truth.csv", kinds=synth.PRIMITIVE_KINDS)  # type: ignore[operator]
    lines = path.read_text().splitlines()
    assert lines[0] == "arm,start_frame,end_frame,name,kind"
    assert len(lines) == 25
    with pytest.raises(ParameterError, match="kinds"):
        motion.segment_table(kinds=["wiggle"])


def test_frame_kinds_and_names() -> None:
    motion = synth.training_motion(seed=0)
    kinds = motion.frame_kinds("left")
    names = motion.frame_names("left")
    up = next(s for s in motion.truth if s.arm == "left" and s.name == "up")
    assert set(kinds[up.start_frame : up.end_frame + 1]) == {"line"}
    assert set(names[up.start_frame : up.end_frame + 1]) == {"up"}
    with pytest.raises(ParameterError, match="arm"):
        motion.frame_labels("middle")


# --- speed, repeat -----------------------------------------------------------------------


@pytest.mark.parametrize("name", ALL_MOTIONS)
@pytest.mark.parametrize("speed", [0.7, 1.4])
def test_speed_factor_scales_time(name: str, speed: float) -> None:
    base = make(name, seed=0, clean=True)
    fast = make(name, seed=0, clean=True, speed=speed)
    assert fast.duration_s == pytest.approx(base.duration_s / speed, abs=2.0 / 30.0)
    assert len(fast.truth) == len(base.truth)


def test_repeat_repeats_the_script() -> None:
    once = synth.training_motion(seed=0)
    twice = synth.training_motion(seed=0, repeat=2)
    assert sum(s.is_primitive for s in twice.truth) == 2 * sum(s.is_primitive for s in once.truth)


# --- realism -----------------------------------------------------------------------------


def _still_frames(motion: synth.Motion, arm: str) -> np.ndarray:
    labels = motion.frame_kinds(arm)
    return np.flatnonzero(labels == "rest")


def test_tracker_jitter_is_of_the_measured_order() -> None:
    # DESIGN.md section 5: 0.5-1.4 px frame-to-frame RMS at 576x576 and 1.5-3 px at 640x480,
    # i.e. about 0.2-1.5 px scaled to 240 rows.
    noisy = synth.training_motion(seed=0, tracker=TrackerNoise(dropout_rate=0, glitch_rate=0))
    clean = synth.training_motion(seed=0, tracker=TrackerNoise.off())
    error = noisy.endpoints["left"] - clean.endpoints["left"]
    steps = np.hypot(*np.diff(error, axis=0).T)
    rms = float(np.sqrt(np.mean(steps**2)))
    assert 0.2 < rms < 1.5


def test_tremor_is_sub_pixel_and_in_band() -> None:
    only_tremor = Variability(
        amplitude_cv=0, duration_cv=0, position_sd_m=0, curvature_sd=0, sway_sd_m=0
    )
    a = synth.training_motion(seed=0, variability=only_tremor, tracker=TrackerNoise.off())
    b = synth.training_motion(seed=0, clean=True)
    tremor = a.endpoints["left"] - b.endpoints["left"]
    rms = float(np.sqrt(np.mean(np.sum(tremor**2, axis=1))))
    assert 0.01 < rms < 1.0
    spectrum = np.abs(np.fft.rfft(tremor[:, 0])) ** 2
    freq = np.fft.rfftfreq(tremor.shape[0], d=1.0 / 30.0)
    band = (freq >= 7.5) & (freq <= 12.5)
    assert spectrum[band].sum() > 0.9 * spectrum.sum()


def test_dropout_rate_is_about_one_percent() -> None:
    motion = synth.training_motion(seed=0, repeat=10)
    lost = np.isnan(motion.figure).any(axis=(1, 2)).mean()
    assert 0.004 < lost < 0.02


def test_repetitions_vary() -> None:
    motion = synth.training_motion(seed=0, repeat=2, tracker=TrackerNoise.off())
    ups = [s for s in motion.truth if s.arm == "left" and s.name == "up"]
    wrist = motion.endpoints["left"]
    ends = [wrist[s.end_frame] for s in ups]
    assert np.hypot(*(ends[0] - ends[1])) > 0.5  # pixels
    assert len({s.n_frames for s in ups}) == 2 or ends[0][0] != ends[1][0]


def test_minimum_jerk_hand_speed_is_bell_shaped() -> None:
    motion = synth.training_motion(seed=0, clean=True)
    up = next(s for s in motion.truth if s.arm == "left" and s.name == "up")
    path = motion.endpoints["left"][up.start_frame : up.end_frame + 1]
    speed = np.hypot(*np.diff(path, axis=0).T)
    peak = int(np.argmax(speed))
    assert 0.3 * len(speed) < peak < 0.7 * len(speed)
    assert speed[0] < 0.1 * speed[peak]
    assert speed[-1] < 0.1 * speed[peak]


@settings(max_examples=50)
@given(st.lists(st.floats(0.0, 1.0), min_size=2, max_size=50), st.floats(0.01, 0.5))
def test_timing_profiles_are_monotone(taus: list[float], ramp: float) -> None:
    tau = np.sort(np.asarray(taus))
    for s in (minimum_jerk(tau), ramped(tau, ramp)):
        assert (np.diff(s) >= -1e-12).all()
        assert ((s >= 0.0) & (s <= 1.0)).all()
    ends = np.array([0.0, 1.0])
    assert ramped(ends, ramp).tolist() == pytest.approx([0.0, 1.0])


# --- scripts and errors ------------------------------------------------------------------


def test_all_actions_perform() -> None:
    script: list[synth.Action | dict[str, Any]] = [
        Hold(0.3),
        Reach((0.2, 0.3), duration_s=0.6, name="up"),
        Move((0.2, 0.0), duration_s=0.5),
        Circle((0.2, 0.1), 0.1, duration_s=1.0, turns=2),
        Arc((0.2, 0.0), 0.15, 0.0, math.pi, duration_s=0.8),
        FigureEight((0.2, 0.0), 0.08, duration_s=2.0, angle=math.pi / 2),
        Spline(((0.3, 0.1), (0.1, 0.2)), duration_s=1.0, kind="line", name="curve"),
        {"action": "hold", "duration_s": 0.2},
    ]
    motion = synth.perform(script, [Hold(1.0)], seed=0)
    left = [(s.name, s.kind) for s in motion.truth if s.arm == "left"]
    assert ("circle", "circle") in left
    assert left.count(("circle", "circle")) == 2
    assert [n for n, _ in left if n.startswith("arc_")] == ["arc_1", "arc_2", "arc_3", "arc_4"]
    assert ("curve", "line") in left
    right = [s for s in motion.truth if s.arm == "right"]
    assert {s.kind for s in right} == {"rest"}


@pytest.mark.parametrize(
    ("action", "field"),
    [
        (Reach((0.9, 0.0)), "target_m"),
        (Reach((0.1, 0.1), duration_s=-1.0), "duration_s"),
        (Reach((0.1, 0.1), duration_s=0.0), "duration_s"),
        (Circle((0.2, 0.0), 0.0), "radius_m"),
        (Circle((0.2, 0.0), 0.5), "center_m, radius_m"),
        (Circle((0.2, 0.0), 0.1, turns=0), "turns"),
        (Arc((0.2, 0.0), 0.1, 0.0, 0.0), "sweep"),
        (FigureEight((0.3, 0.0), 0.2), "center_m, radius_m"),
        (Spline(((0.9, 0.9),)), "points_m"),
        (Spline(((0.1, 0.1),), kind="wiggle"), "kind"),
        (Hold(float("nan")), "duration_s"),
        (Reach((0.1, 0.1), name="a,b"), "name"),
    ],
)
def test_bad_scripts_name_action_and_field(action: synth.Action, field: str) -> None:
    with pytest.raises(ParameterError) as info:
        synth.perform([Hold(0.2), action], seed=0)
    message = str(info.value)
    assert "action 1" in message
    assert type(action).__name__ in message
    assert field in message


def test_unknown_action_is_refused() -> None:
    with pytest.raises(ParameterError, match=r"action 0: action: expected one of .*'wobble'"):
        synth.perform([{"action": "wobble", "duration_s": 1.0}], seed=0)
    with pytest.raises(ParameterError, match="unknown field"):
        synth.perform([{"action": "hold", "duration": 1.0}], seed=0)
    with pytest.raises(ParameterError, match="target_m"):
        synth.perform([{"action": "reach", "target_m": "up"}], seed=0)
    with pytest.raises(ParameterError, match="action 0"):
        synth.perform(["reach"], seed=0)  # type: ignore[list-item]


def test_bad_options_are_refused() -> None:
    with pytest.raises(ParameterError, match="speed"):
        synth.training_motion(speed=0.0)
    with pytest.raises(ParameterError, match="repeat"):
        synth.training_motion(repeat=0)
    with pytest.raises(ParameterError, match="image_size"):
        synth.training_motion(image_size=(320,))  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="name"):
        synth.test_motion("moonwalk")
    with pytest.raises(ParameterError, match="amplitude_cv"):
        Variability(amplitude_cv=-0.1)
    with pytest.raises(ParameterError, match="dropout_rate"):
        TrackerNoise(dropout_rate=0.9)
    with pytest.raises(ParameterError, match="tracker"):
        synth.training_motion(tracker="none")  # type: ignore[arg-type]


def test_scripts_are_checked_before_variability() -> None:
    # The nominal script decides; a reachable script never fails whatever the seed.
    for seed in range(5):
        synth.perform([Reach((0.0, 0.58))], seed=seed)


def test_hand_path_plots_are_written(tmp_path: Any) -> None:
    pytest.importorskip("matplotlib")
    written = synth.save_hand_path_plots(tmp_path, seed=0)
    assert [p.name for p in written] == [f"{n}.png" for n in ALL_MOTIONS]
    assert all(p.stat().st_size > 1000 for p in written)
