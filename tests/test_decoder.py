"""The decoder (mode="decoder"): against a slow oracle, cyclic and warped descriptions,
thread counts, bad input."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import primimit
from decoder_oracle import alignment_cost, viterbi
from primimit import DecoderConfig, PrimitiveSet, classify
from primimit.classification._options import KERNELS
from primimit.decoder import decoder_model
from primimit.errors import ParameterError, ShapeError

RAW = DecoderConfig(smoothing_frames=0.0, floor_sigmas=0.0)


def _circle(n: int, turns: float, phase: float = 0.0, radius: float = 20.0) -> np.ndarray:
    a = phase + turns * 2 * np.pi * np.arange(n + 1) / n
    out: np.ndarray = np.column_stack([radius * np.cos(a), radius * np.sin(a)])
    return out


def _line(n: int, angle: float, step: float = 2.0) -> np.ndarray:
    k = np.arange(n + 1)[:, None]
    out: np.ndarray = step * k * np.array([[np.cos(angle), np.sin(angle)]])
    return out


def _set() -> PrimitiveSet:
    gradients = [
        primimit.encode(_line(20, 0.0)),
        primimit.encode(_line(20, np.pi / 2)),
        primimit.encode(_circle(40, 1.25)),
    ]
    return PrimitiveSet.from_arrays(
        gradients, names=["right", "down", "circle"], kinds=["line", "line", "circle"]
    )


@st.composite
def _cases(draw: st.DrawFn) -> tuple[PrimitiveSet, np.ndarray, DecoderConfig]:
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n_desc = draw(st.integers(1, 3))
    gradients, kinds = [], []
    for _ in range(n_desc):
        if draw(st.booleans()):
            path = _circle(int(rng.integers(8, 16)), 1.2, phase=rng.uniform(0, 6))
            kinds.append("circle")
        else:
            path = np.cumsum(rng.normal(size=(int(rng.integers(3, 9)), 2)), axis=0)
            kinds.append("line")
        gradients.append(primimit.encode(path))
    n = draw(st.integers(3, 40))
    # unit steps in random directions, and still frames for the idle state: with a
    # sampling step just under one step, every frame is exactly one sample
    angle = rng.uniform(0, 2 * np.pi, size=n)
    steps = np.column_stack([np.cos(angle), np.sin(angle)])
    steps[rng.random(n) < 0.2] = 0.0
    x = np.vstack([[0.0, 0.0], np.cumsum(steps, axis=0)])
    extent = float(np.ptp(x, axis=0).max())
    assume(extent >= 2.5)
    config = dataclasses.replace(
        RAW,
        segment_cost=draw(st.sampled_from([0.5, 2.0])),
        warp_cost=draw(st.sampled_from([0.0, 0.1, 0.4])),
        max_stays=draw(st.integers(0, 3)),
        max_skip=draw(st.integers(0, 2)),
        sample_step=0.999 / extent,
        tempo_range=draw(st.sampled_from([(1.0, 1.0), (0.7, 1.4), (0.5, 2.0)])),
        lap=draw(st.sampled_from([0.5, 0.75, 0.9])),
        rest_radius=draw(st.sampled_from([0.0, 0.1, 0.3])),
    )
    return PrimitiveSet.from_arrays(gradients, kinds=kinds), x, config


@settings(max_examples=150, deadline=None)
@given(_cases())
def test_decoder_equals_the_slow_oracle(
    case: tuple[PrimitiveSet, np.ndarray, DecoderConfig],
) -> None:
    ps, x, config = case
    c = classify(x, ps, mode="decoder", config=config)
    model = decoder_model(ps, list(range(len(ps))), config)
    gradients, weights, frame, positions, radius = model.prepared(x)
    assert frame.tolist() == list(range(x.shape[0] - 1))
    np.testing.assert_allclose(gradients, primimit.encode(x), atol=1e-12)
    np.testing.assert_array_equal(positions, x[1:])  # unsmoothed: each frame's end
    rest = (positions, radius)
    expected, idle = viterbi(model.graph(), gradients, weights, config.kappa, rest)
    described = model.descriptions()[0]  # the description of each tempo copy
    assert c.decoding is not None
    t = c.decoding.table
    got = list(zip(t["index"].tolist(), t["start"].tolist(), t["end"].tolist(), strict=True))
    assert got == [(described[s.description], s.first, s.last) for s in expected]
    np.testing.assert_allclose(
        np.asarray(t["cost"], dtype=float), np.array([s.cost for s in expected]), atol=1e-9, rtol=0
    )
    assert c.idle is not None
    assert c.idle.tolist() == idle
    costs = (config.kappa, config.segment_cost, config.warp_cost)
    for s in expected:
        phases = c.decoding.phases[s.first : s.last + 1].tolist()
        assert alignment_cost(
            model.graph(), gradients, weights, s.description, s.first, phases, costs
        ) == (pytest.approx(s.cost, abs=1e-9))


@pytest.mark.parametrize("turns", [1.0, 2.0, 3.5])
@pytest.mark.parametrize("phase", [0.0, 1.3, 4.0])
def test_a_circle_of_k_turns_at_any_phase_is_one_segment_of_k_turns(
    turns: float, phase: float
) -> None:
    x = _circle(int(30 * turns), turns, phase=phase)
    c = classify(x, _set(), mode="decoder")
    assert [(s.name, s.first_frame, s.last_frame) for s in c.segments] == [
        ("circle", 0, x.shape[0] - 1)
    ]
    assert c.segments[0].turns == pytest.approx(turns, abs=0.15)


def test_a_straight_stroke_is_a_line() -> None:
    c = classify(_line(30, 0.0), _set(), mode="decoder")
    assert [s.name for s in c.segments] == ["right"]


def test_a_quick_swing_back_and_forth_is_no_circle() -> None:
    # a hand up and back down a quarter circle in 9 frames each way, minimum jerk, four
    # times: read in frames, the default set's circles took it (turning through the cusps,
    # where the hand nearly stops); read along the path, a cusp yields no sample to turn on
    s = np.linspace(0.0, 1.0, 10)
    a = 0.25 * 2 * np.pi * (10 * s**3 - 15 * s**4 + 6 * s**5)
    half = 40 * np.column_stack([np.cos(a), np.sin(a)])
    swing = np.vstack([half, half[::-1][1:]] * 4)
    swing += np.random.default_rng(0).normal(scale=0.5, size=swing.shape)
    c = classify(swing, PrimitiveSet.default(), mode="decoder")
    assert "circle" not in [s.kind for s in c.segments]


def test_the_path_is_sampled_in_equal_steps_whatever_the_speed() -> None:
    # one stroke of 100 units, once at an even 2 units per frame and once with a pause and
    # a stretch 4x faster: read at a workspace of 100 units (a sampling step of 2), the
    # same 50 samples of path, and one still sample per paused frame
    model = decoder_model(_set(), [0, 1, 2], RAW)
    even = _line(50, 0.0, step=2.0)
    uneven = np.vstack(
        [
            _line(10, 0.0, step=2.0),
            np.tile([20.0, 0.0], (5, 1)),
            _line(5, 0.0, step=8.0)[1:] + np.array([20.0, 0.0]),
            _line(20, 0.0, step=2.0)[1:] + np.array([60.0, 0.0]),
        ]
    )
    # a step just under 2 units, so that rounding never drops a sample
    _, w_even, f_even, _, _ = model.prepared(even, 99.99)
    g, w, f, _, _ = model.prepared(uneven, 99.99)
    assert f_even.tolist() == list(range(50)) and (w_even == 1.0).all()
    assert np.count_nonzero(w == 0.0) == 5  # the pause
    assert np.count_nonzero(w == 1.0) == 50
    np.testing.assert_allclose(g[w == 1.0], np.tile([1.0, 0.0], (50, 1)))
    per_frame = np.bincount(f, minlength=uneven.shape[0] - 1)
    assert per_frame[15:20].sum() == 20 and set(per_frame[15:20].tolist()) <= {3, 4, 5}


def test_a_resting_arm_is_read_at_the_bodys_scale() -> None:
    # the left hand drifts a few units (a body's sway), the right draws strokes 60 units
    # long: together, the left's drift is far below a sample step and is idle; alone, it
    # would be read at its own small extent
    rng = np.random.default_rng(5)
    drift = np.cumsum(rng.normal(scale=0.1, size=(300, 2)), axis=0)
    from scipy.ndimage import gaussian_filter1d

    left = gaussian_filter1d(drift, 8.0, axis=0)
    strokes = [_line(30, 0.0), _line(30, np.pi / 2)[1:] + np.array([60.0, 0.0])]
    strokes.append(_line(30, 0.0)[1:] + np.array([60.0, 60.0]))
    right = np.vstack(strokes)
    right = np.vstack([right, np.repeat(right[-1:], 300 - right.shape[0], axis=0)])
    found = primimit.classify_body({"left": left, "right": right}, _set(), mode="decoder")
    assert found["left"].segments == ()
    assert classify(left, _set(), mode="decoder").segments != ()
    assert [s.name for s in found["right"].segments] == ["right", "down", "right"]
    with pytest.raises(ParameterError, match=r"^extent:"):
        classify(left, _set(), mode="decoder", extent=0.0)
    with pytest.raises(ParameterError, match=r"^extent:"):
        classify(left, _set(), extent=10.0)


def test_a_jittering_rest_is_idle_within_the_rest_radius() -> None:
    # a still hand, a stroke 60 units right, then the tracker jitters about the stroke's end
    # by up to 1.5 units a frame (a Kinect burst: far above the white-noise floor of the
    # still stretches), then stillness again
    rng = np.random.default_rng(3)
    still = np.zeros((100, 2)) + rng.normal(scale=0.01, size=(100, 2))
    stroke = _line(30, 0.0, step=2.0)[1:]
    burst = np.array([60.0, 0.0]) + rng.uniform(-1.5, 1.5, size=(40, 2))
    after = np.array([60.0, 0.0]) + rng.normal(scale=0.01, size=(100, 2))
    x = np.vstack([still, stroke, burst, after])
    frames = slice(131, 170)  # the burst's gradients, from its second frame
    idle, strokes = {}, {}
    for r in (0.0, 0.1):  # 0.1 of the extent: 6 units
        c = classify(x, _set(), mode="decoder", config=DecoderConfig(rest_radius=r))
        strokes[r] = [(s.name, s.first_frame, s.last_frame) for s in c.segments]
        assert c.idle is not None
        idle[r] = float(np.mean(c.idle[frames]))
    # the burst winds about where the stroke stopped: idle once it has drawn more path than
    # the radius; the stroke, which goes somewhere, keeps its frames
    assert idle[0.0] < 0.5 and idle[0.1] == 1.0, idle
    assert strokes[0.1] == strokes[0.0] and [s[0] for s in strokes[0.0]] == ["right"]


@pytest.mark.parametrize("speed", [0.5, 0.7, 1.4, 2.0])
def test_a_description_performed_faster_or_slower_is_one_segment_of_it(speed: float) -> None:
    ps = _set()
    n = round(20 / speed)
    x = np.vstack(
        [
            _line(n, 0.0, step=2.0 * speed),
            _line(n, np.pi / 2, step=2.0 * speed)[1:] + np.array([2.0 * speed * n, 0.0]),
        ]
    )
    c = classify(x, ps, mode="decoder")
    assert [s.name for s in c.segments] == ["right", "down"]


def test_results_do_not_depend_on_the_thread_count() -> None:
    rng = np.random.default_rng(3)
    x = np.vstack([_circle(60, 2.0), _line(40, 1.0)[1:] + np.array([20.0, 0.0])])
    x = np.vstack([x, x + 5.0]) + rng.normal(scale=0.3, size=(2 * x.shape[0], 2))
    x[50:53] = np.nan
    one = classify(x, _set(), mode="decoder", nan="split", threads=1)
    two = classify(x, _set(), mode="decoder", nan="split", threads=2)
    assert one.table.keys() == two.table.keys()
    for key in one.table:
        np.testing.assert_array_equal(one.table[key], two.table[key])
    assert one.decoding is not None and two.decoding is not None
    np.testing.assert_array_equal(one.decoding.phases, two.decoding.phases)


def test_every_instruction_set_decodes_the_same_bits() -> None:
    rng = np.random.default_rng(4)
    x = np.vstack([_circle(60, 2.0), _line(40, 1.0)[1:] + np.array([20.0, 0.0])])
    x = np.vstack([x, x + 5.0]) + rng.normal(scale=0.3, size=(2 * x.shape[0], 2))
    scalar = classify(x, _set(), mode="decoder", kernel="fast-scalar")
    assert scalar.decoding is not None and len(scalar.segments) > 0
    ran, refused = [], []
    for kernel in KERNELS:
        try:
            other = classify(x, _set(), mode="decoder", kernel=kernel)
        except ParameterError:  # an instruction set this CPU does not run
            refused.append(kernel)
            continue
        ran.append(kernel)
        assert other.decoding is not None
        for key in scalar.table:
            assert scalar.table[key].tobytes() == other.table[key].tobytes(), (kernel, key)
        np.testing.assert_array_equal(scalar.decoding.phases, other.decoding.phases)
        for a, b in zip(scalar.decoding.positions, other.decoding.positions, strict=True):
            assert a.tobytes() == b.tobytes()
    assert {"fast", "direct", "fast-scalar"} <= set(ran)
    assert all(kernel.startswith("fast-") for kernel in refused)


def test_nan_rows_split_the_stream_and_no_segment_spans_them() -> None:
    x = np.vstack([_circle(60, 2.0), _circle(60, 2.0)])
    x[58:63] = np.nan
    c = classify(x, _set(), mode="decoder", nan="split")
    assert c.decoding is not None
    assert c.decoding.runs["first_frame"].tolist() == [0, 63]
    for s in c.segments:
        assert s.last_frame < 58 or s.first_frame >= 63
    with pytest.raises(ParameterError, match="NaN"):
        classify(x, _set(), mode="decoder")


def test_bad_input_gets_typed_errors_naming_the_parameter() -> None:
    ps = _set()
    x = _line(10, 0.0)
    with pytest.raises(ParameterError, match=r"^kappa:"):
        classify(x, ps, mode="decoder", config=DecoderConfig(kappa=0.0))
    with pytest.raises(ParameterError, match=r"^max_skip:"):
        classify(x, ps, mode="decoder", config=DecoderConfig(max_skip=9))
    with pytest.raises(ParameterError, match=r"^config:"):
        classify(x, ps, config=DecoderConfig())
    with pytest.raises(ParameterError, match=r"^keep_responses:"):
        classify(x, ps, mode="decoder", keep_responses=True)
    with pytest.raises(ShapeError, match="trajectory"):
        classify(np.zeros((10, 3)), ps, mode="decoder")
    bad = x.copy()
    bad[3, 0] = np.inf
    with pytest.raises(ParameterError, match="trajectory"):
        classify(bad, ps, mode="decoder", nan="split")


def test_confidence_is_in_0_1_and_threshold_selects_on_it() -> None:
    x = np.vstack([_line(20, 0.0), _circle(40, 1.0, phase=np.pi)[1:] + np.array([60.0, 0.0])])
    c = classify(x, _set(), mode="decoder", threshold=0.5)
    for s in c.segments:
        assert s.confidence is not None and 0.0 <= s.confidence <= 1.0
        assert s.valid == (s.confidence >= 0.5)


def test_the_python_config_mirrors_the_rust_defaults() -> None:
    assert dataclasses.astuple(DecoderConfig()) == primimit._core.decoder_defaults()


@pytest.mark.parametrize("speed", [1.0, 1.4])
def test_a_circle_reconstructs_along_its_alignment(speed: float) -> None:
    # two turns at a speed varying 3x within each turn, at 1x and 1.4x the description's
    # pace; a lap has 16 positions, so a frame's laid point is off by up to a position
    # (22.5 degrees: 0.39 radii) where it skips: RMS within 0.2 radii (3.5 and 4.5 px
    # measured; 11.8 px at 2x, where every frame skips)
    n = round(64 / speed)
    u = np.arange(n + 1) / n
    phase = 2 * 2 * np.pi * (u + 0.04 * np.sin(2 * 2 * np.pi * u))
    x = 30.0 * np.column_stack([np.cos(phase), np.sin(phase)])
    c = classify(x, _set(), mode="decoder")
    assert [s.name for s in c.valid] == ["circle"]
    r = primimit.reconstruct_segments(x, c, _set(), mode="scaled")
    assert r.covered.all()
    assert primimit.evaluate.rms(x, r.trajectory) < 0.2 * 30.0
    basic = primimit.reconstruct(x, c, _set(), mode="basic")
    assert basic.shape == x.shape and np.isfinite(basic).all()


def test_reconstruction_of_a_decoder_classification_refuses_another_length() -> None:
    x = _circle(60, 2.0)
    c = classify(x, _set(), mode="decoder")
    with pytest.raises(ShapeError, match="frames"):
        primimit.reconstruct(x[:-1], c, _set(), mode="scaled")
