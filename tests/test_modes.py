"""The calibrated mode (issue #7): oracle agreement, paper mode untouched, idle, errors."""

from __future__ import annotations

import numpy as np
import pytest

import oracle
import primimit
from primimit import _core
from primimit.calibration import chance_levels, duration_bank, jitter
from primimit.errors import ParameterError, ShapeError
from primimit.validation import local_valid


@pytest.mark.parametrize("seed", range(8))
def test_decode_matches_the_oracle(seed: int) -> None:
    rng = np.random.default_rng(seed)
    trajectory, descriptions = oracle.decode_case(rng)
    kappa, penalty = 0.8, float(rng.uniform(0, 2))
    starts, which, gains = _core.decode(
        trajectory, descriptions, chance_levels(descriptions), kappa, penalty, 0.0, "direct", 1
    )
    expected = oracle.decode(
        oracle.window_gains(trajectory, descriptions, kappa, penalty),
        [p.shape[0] for p in descriptions],
    )
    assert list(zip(starts.tolist(), which.tolist(), strict=True)) == expected
    assert np.all(gains > 0)
    fast = _core.decode(
        trajectory, descriptions, chance_levels(descriptions), kappa, penalty, 0.0, "fast", 0
    )
    assert np.array_equal(fast[0], starts) and np.array_equal(fast[1], which)


def test_paper_mode_is_the_default_and_unchanged() -> None:
    motion = primimit.synth.default_training_motion()
    ps = primimit.PrimitiveSet.default()
    x = motion.endpoints["left"]
    a, b = primimit.classify(x, ps), primimit.classify(x, ps, mode="paper")
    assert (
        np.array_equal(a.best, b.best) and a.table["weight"].tolist() == b.table["weight"].tolist()
    )


def test_calibrated_finds_lines_and_leaves_rest_unexplained() -> None:
    ps = primimit.PrimitiveSet.default()
    rng = np.random.default_rng(0)
    still = np.full((60, 2), 100.0) + rng.uniform(0, 1, (60, 2))
    up = np.column_stack([np.full(20, 100.0), 100.0 - 4.0 * np.arange(1, 21)])
    x = np.vstack([still, up, np.repeat(up[-1:], 40, axis=0) + rng.uniform(0, 1, (40, 2))])
    c = primimit.classify(x, ps, mode="calibrated")
    kinds = [s.kind for s in c.valid]
    assert kinds and set(kinds) == {"line"}
    assert all(s.first_frame >= 50 and s.last_frame <= 90 for s in c.valid)
    assert np.all(c.best[:45] == -1)


def test_calibrated_nan_split_and_errors() -> None:
    ps = primimit.PrimitiveSet.default()
    x = np.column_stack([np.arange(80.0), np.zeros(80)])
    x[40:43] = np.nan
    c = primimit.classify(x, ps, mode="calibrated", nan="split")
    assert c.best.shape == (79,)
    with pytest.raises(ParameterError):
        primimit.classify(x, ps, mode="calibrated")
    with pytest.raises(ParameterError):
        primimit.classify(x[:30], ps, mode="nope")
    with pytest.raises(ParameterError):
        primimit.classify(x[:30], ps, mode="calibrated", scales=np.ones(len(ps)))
    with pytest.raises(ShapeError):
        primimit.classify(np.zeros((30, 3)), ps, mode="calibrated")
    for mode in primimit.classification.MODES:  # typed errors in both modes, option named
        with pytest.raises(ParameterError, match=r"^primitives: expected a PrimitiveSet"):
            primimit.classify(x[:30], "set.json", mode=mode)  # type: ignore[arg-type]
        with pytest.raises(ParameterError, match=r"^threads:"):
            primimit.respond(x[:30], ps, mode=mode, threads=-1)
        with pytest.raises(ParameterError, match=r"^nan:"):
            primimit.classify(x[:30], ps, mode=mode, nan="drop")
    with pytest.raises(ParameterError):
        _core.decode(x[:30], ps.gradients, chance_levels(ps.gradients), 0.0, 1.0, 0.0, "fast", 0)


def test_bank_jitter_and_local_validation() -> None:
    ps = primimit.PrimitiveSet.default()
    bank = duration_bank(ps)
    assert bank is duration_bank(ps)
    assert set(bank.owner.tolist()) == {*range(len(ps)), -1}
    rng = np.random.default_rng(1)
    assert jitter(rng.normal(0, 3.0, (5000, 2))) == pytest.approx(3.0, rel=0.05)
    assert local_valid([0, 5, 400], [10.0, 0.5, 0.5], 0.1, 120).tolist() == [True, False, True]


def test_match_modes() -> None:
    ps = primimit.PrimitiveSet.geometric()
    t = np.linspace(0, 1, 45)
    segment = np.column_stack([np.zeros(45), -100 * t])
    for mode in ("paper", "calibrated", "dtw"):
        assert primimit.match(segment, ps, mode=mode).kind == "line"
    with pytest.raises(ParameterError):
        primimit.match(segment, ps, mode="x")


def test_a_wandering_rest_is_not_a_primitive() -> None:
    # A Kinect hand at rest wanders (correlated noise): the white-jitter floor alone lets
    # its steps through as unit gradients that short lines fit; the rest floor does not.
    from primimit.calibration import noise_floor, rest_step, smooth

    ps = primimit.PrimitiveSet.default()
    rng = np.random.default_rng(3)
    wander = np.cumsum(rng.normal(0, 0.15, (240, 2)), axis=0)
    up = np.column_stack([np.zeros(25), -4.0 * np.arange(1, 26)]) + wander[-1]
    x = np.vstack([wander, up, up[-1] + np.cumsum(rng.normal(0, 0.15, (60, 2)), axis=0)])
    floor = noise_floor(x)
    assert floor >= 5.5 * rest_step(smooth(x)) > 0
    assert floor > 2 * noise_floor(x, rest_factor=0.0)
    c = primimit.classify(x, ps, mode="calibrated")
    assert [s.kind for s in c.valid if s.last_frame >= 240 and s.first_frame < 265] == ["line"]
    rest = np.zeros(x.shape[0] - 1, dtype=bool)
    for s in c.valid:
        rest[s.first_frame : s.last_frame] = True
    assert rest[:220].mean() < 0.1
    assert c.idle is not None and c.idle[:220].mean() > 0.8 and not c.idle[240:262].any()
    assert primimit.classify(x, ps).idle is None
    loose = primimit.classify(x, ps, mode="calibrated", min_step=noise_floor(x, rest_factor=0.0))
    covered = np.zeros(x.shape[0] - 1, dtype=bool)
    for s in loose.valid:
        covered[s.first_frame : s.last_frame] = True
    assert covered[:220].mean() > 0.3


def test_stride_scales_the_bank_and_the_floor() -> None:
    from primimit.calibration import noise_floor

    ps = primimit.PrimitiveSet.default()
    full, half = duration_bank(ps, stride=1), duration_bank(ps, stride=2)
    assert half.owner.tolist() == full.owner.tolist()
    ratio = half.lengths[:-1] / full.lengths[:-1]
    assert np.all((ratio > 0.3) & (ratio < 0.7)) and half.lengths[-1] == 4
    rng = np.random.default_rng(2)
    white = rng.normal(0, 1.0, (4000, 2))
    one, two = (noise_floor(white, rest_factor=0.0, stride=k) for k in (1, 2))
    assert two > 1.5 * one  # smoothed white noise is correlated over a frame or two


def _turning(n: int, total: float, start: float) -> np.ndarray:
    angle = start + np.arange(n) * total / n
    return np.column_stack([np.cos(angle), np.sin(angle)])


def test_a_circle_has_no_start(monkeypatch: pytest.MonkeyPatch) -> None:
    # Three revolutions starting half a turn after the description's own start: with the
    # bank's rotated copies one circle explains them; without, an arc takes the remainder.
    import primimit.calibration as cal
    from primimit import turns

    ps = primimit.PrimitiveSet.from_arrays(
        [
            _turning(40, 2 * np.pi, 0.0),
            _turning(20, 0.9 * np.pi, 0.0),
            _turning(20, 0.9 * np.pi, np.pi),
        ],
        names=["circle", "arc_a", "arc_b"],
        kinds=["circle", "arc", "arc"],
    )
    steps = 3.0 * _turning(120, 6 * np.pi, np.pi)
    x = np.vstack([np.zeros((1, 2)), np.cumsum(steps, axis=0)])
    x = np.vstack([np.repeat(x[:1], 20, axis=0), x, np.repeat(x[-1:], 20, axis=0)])
    assert len(cal._phases(ps[0].path())) == cal.PHASES == 2
    assert len(cal._phases(ps[1].path())) == 1
    c = primimit.classify(x, ps, mode="calibrated")
    # one circle over the three revolutions (frames 20 to 140), give or take the light
    # smoothing's blur of the start and the stop
    assert [s.name for s in c.valid] == ["circle"]
    assert abs(c.valid[0].first_frame - 20) <= 3 and abs(c.valid[0].last_frame - 140) <= 6
    monkeypatch.setattr(cal, "PHASES", 1)
    monkeypatch.setattr(cal, "_CACHE", {})
    # the loop merge (primimit.turns) alone also gives the arc to the circle it continues
    c = primimit.classify(x, ps, mode="calibrated")
    assert {s.kind for s in c.valid} == {"circle"}
    monkeypatch.setattr(turns, "LOOP_TURN", np.inf)
    c = primimit.classify(x, ps, mode="calibrated")
    assert {s.kind for s in c.valid} == {"circle", "arc"}


def test_a_rotated_circle_is_one_revolution() -> None:
    # A description that turns 440 degrees (as the default set's large circle does): its
    # rotated copy is cut to one revolution first, so it closes and chains round after round
    # (rotating all 440 degrees left a seam that an arc had to fill).
    import primimit.calibration as cal

    steps = _turning(44, np.radians(440.0), 0.0)
    path = np.vstack([np.zeros((1, 2)), np.cumsum(steps, axis=0)])
    plain, rotated = cal._phases(path)
    np.testing.assert_array_equal(plain, path)
    turned = np.diff(rotated, axis=0)
    assert turned.shape[0] == 36  # 360 / 440 of the 44 steps
    assert abs(cal._turn(turned)[0] - 2 * np.pi) < 0.05
    # it starts half a revolution round: heading 180 degrees
    assert abs(np.degrees(np.arctan2(turned[0, 1], turned[0, 0])) - 180.0) < 1e-6


def test_the_rest_floor_needs_noise_and_rest() -> None:
    from primimit.calibration import noise_floor, rest_step

    # noiseless pieces at two speeds: the slow one is not tracker noise
    slow_fast = np.column_stack(
        [np.r_[np.arange(0, 30, 0.5), np.arange(30, 150.0)], np.zeros(180)]
    )
    assert rest_step(slow_fast) > 0 and noise_floor(slow_fast) < 1e-9
    # steady motion with jitter: no rest, only the white floor
    rng = np.random.default_rng(4)
    steady = np.column_stack([2.0 * np.arange(500.0), np.zeros(500)]) + rng.normal(
        0, 0.1, (500, 2)
    )
    assert rest_step(steady) == 0.0
    assert noise_floor(steady) == noise_floor(steady, rest_factor=0.0)


def test_turn_is_robust_to_jittery_ends() -> None:
    # the default set's descriptions start and end at rest, where jitter picks directions:
    # step by step its lines turn up to 160 degrees, by quarter chords under 90
    from primimit.calibration import _moving_part, _turn, smooth

    for p in primimit.PrimitiveSet.default():
        turn = abs(np.degrees(_turn(np.diff(_moving_part(smooth(p.path())), axis=0))[0]))
        assert turn < 90 if p.kind == "line" else turn > 120, (p.name, turn)


def test_a_noisier_stretch_gets_its_own_floor(monkeypatch: pytest.MonkeyPatch) -> None:
    # A quiet rest sets the stream's floor; a longer stretch of Kinect-like wobble (posture
    # dependent noise) is then read as primitives unless its stretches get their own floor.
    # The real move after the wobble stays a line either way. (The wobble is white noise
    # smoothed by 1 frame: its fourth differences read 0.54 of its second, against 0.62 to
    # 1.04 for MSRC-12's hands; smoothed by 3 frames, 0.10, and the rest floor's cap of
    # REST_CAP white floors holds every stretch down.)
    import primimit.calibration as cal
    import primimit.floor as fl

    ps = primimit.PrimitiveSet.default()
    rng = np.random.default_rng(0)
    quiet = np.cumsum(rng.normal(0, 0.05, (400, 2)), axis=0)
    wobble = quiet[-1] + cal.smooth(rng.normal(0, 3.0, (600, 2)), 1.0)
    up = np.column_stack([np.zeros(25), -6.0 * np.arange(1, 26)]) + wobble[-1]
    x = np.vstack([quiet, wobble, up, up[-1] + cal.smooth(rng.normal(0, 3.0, (200, 2)), 1.0)])
    floors = fl.local_floor(x, stride=2)
    assert floors.shape == (x[::2].shape[0] - 1,)
    assert floors[:100].max() == pytest.approx(cal.noise_floor(x, stride=2))
    assert floors[250:450].min() > 2 * floors[0]

    def covered(c: primimit.Classification) -> float:
        mask = np.zeros(x.shape[0] - 1, dtype=bool)
        for s in c.valid:
            mask[s.first_frame : s.last_frame] = True
        return float(mask[420:990].mean())

    def move(c: primimit.Classification) -> list[str]:
        return [s.kind for s in c.valid if s.last_frame >= 1000 and s.first_frame < 1025]

    c = primimit.classify(x, ps, mode="calibrated")
    assert covered(c) < 0.1 and move(c) == ["line"]
    assert c.idle is not None and c.idle[420:990].mean() > 0.5
    monkeypatch.setattr(fl, "LOCAL_RAISE", 0.0)
    np.testing.assert_array_equal(fl.local_floor(x, stride=2), cal.noise_floor(x, stride=2))
    c = primimit.classify(x, ps, mode="calibrated")
    assert covered(c) > 0.4 and move(c) == ["line"]


@pytest.mark.parametrize("mode", primimit.classification.MODES)
def test_any_finite_scale_reads_the_same(mode: str) -> None:
    # Squared steps of coordinates beyond 1e154 overflow and under 1e-162 underflow; the
    # encoding and the calibrated decoding rescale where needed, so units do not matter.
    ps = primimit.PrimitiveSet.default()
    motion = primimit.synth.test_motion("arm_waves", seed=0)
    x = primimit.pipeline.motion_streams(motion).endpoints["left"][:300]
    reference = primimit.classify(x, ps, mode=mode)
    for scale in (2.0**-1000, 1e-200, 1e200, 2.0**1000):
        c = primimit.classify(x * scale, ps, mode=mode)
        assert np.array_equal(c.best, reference.best), scale
        assert [(s.first_frame, s.name) for s in c.valid] == [
            (s.first_frame, s.name) for s in reference.valid
        ]
    biggest = np.finfo(np.float64).max
    zigzag = np.tile([[biggest, 0.0], [-biggest, 0.0]], (20, 1))
    assert np.isfinite(primimit.encode(zigzag)).all()
    assert np.isfinite(primimit.classify(zigzag, ps, mode=mode).best_response).all()


def test_idle_runs_are_the_frames_of_each_run_of_idle_gradients() -> None:
    from primimit.classification import Classification

    path = np.column_stack([np.arange(12.0), np.zeros(12)])
    c = primimit.classify(path, primimit.PrimitiveSet.default())
    assert c.idle is None and c.idle_runs == () and "idle" not in c.to_dict()
    idle = np.array([True, True, False, False, True, False, False, False, False, True, True])
    marked = Classification(
        c.best, c.best_response, None, c.table, c.threshold, None, c.primitives, idle=idle
    )
    assert marked.idle_runs == ((0, 2), (4, 5), (9, 11))
    assert marked.to_dict()["idle"] == [[0, 2], [4, 5], [9, 11]]


@pytest.mark.parametrize("gap", [None, 2])
def test_calibrated_mode_accepts_runs_of_two_frames_like_the_paper_mode(gap: int | None) -> None:
    # A run of two frames has one gradient but a single position at stride 2: it raised
    # "trajectory: expected at least 2 frames, got shape (1, 2)" for a stream of 2 or more.
    primitives = primimit.PrimitiveSet.default()
    path = np.column_stack([np.arange(9.0), np.zeros(9)])[: 2 if gap is None else 9]
    if gap is not None:
        path[gap] = np.nan
    for mode in ("paper", "calibrated"):
        c = primimit.classify(path, primitives, mode=mode, nan="split")
        assert c.n_frames == len(path)
        assert (c.best[:1] == -1).all()


@pytest.mark.parametrize("mode", ["paper", "calibrated", "dtw"])
def test_match_reads_any_finite_scale_the_same(mode: str) -> None:
    ps = primimit.PrimitiveSet.default()
    motion = primimit.synth.test_motion("arm_waves", seed=0)
    x = primimit.pipeline.motion_streams(motion).endpoints["left"][:60]
    reference = primimit.match(x, ps, mode=mode).distances
    for scale in (2.0**-1000, 2.0**1000):
        assert np.array_equal(primimit.match(x * scale, ps, mode=mode).distances, reference)
    biggest = np.finfo(np.float64).max
    zigzag = np.tile([[biggest, 0.0], [-biggest, 0.0]], (20, 1))
    assert np.isfinite(primimit.match(zigzag, ps, mode=mode).distances).all()


def test_the_shortest_copies_find_lines_drawn_twice_as_fast(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # linear roof at 2x: lines of 5 to 8 frames, 2 to 4 gradients at stride 2; the bank's
    # copies of 0.2 of each description's duration fit them, its 0.3 copies mostly do not
    import primimit.calibration as cal
    from recall import calibrated_recall

    motion = primimit.synth.test_motion("roof_linear", 0, speed=2.0)
    ps = primimit.PrimitiveSet.default()

    assert min(cal.DEFAULT_FACTORS) == 0.2 and calibrated_recall(motion, ps) > 0.65
    monkeypatch.setattr(cal.duration_bank, "__defaults__", (cal.DEFAULT_FACTORS[1:],))
    assert calibrated_recall(motion, ps) < 0.3
