"""The classification modes: paper (Eq. 5 and 6, the default), decoder and its other name
"calibrated", their shared checks, and the match modes."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import pytest

import primimit
from primimit.errors import ParameterError, ShapeError


def test_paper_mode_is_the_default_and_unchanged() -> None:
    motion = primimit.synth.default_training_motion()
    ps = primimit.PrimitiveSet.default()
    x = motion.endpoints["left"]
    a, b = primimit.classify(x, ps), primimit.classify(x, ps, mode="paper")
    assert (
        np.array_equal(a.best, b.best) and a.table["weight"].tolist() == b.table["weight"].tolist()
    )


def test_match_modes() -> None:
    ps = primimit.PrimitiveSet.geometric()
    t = np.linspace(0, 1, 45)
    segment = np.column_stack([np.zeros(45), -100 * t])
    for mode in ("paper", "calibrated", "dtw"):
        assert primimit.match(segment, ps, mode=mode).kind == "line"
    with pytest.raises(ParameterError):
        primimit.match(segment, ps, mode="x")


@pytest.mark.parametrize("mode", primimit.classification.MODES)
def test_any_finite_scale_reads_the_same(mode: str) -> None:
    # Squared steps of coordinates beyond 1e154 overflow and under 1e-162 underflow; the
    # encoding and the decoder rescale where needed, so units do not matter.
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
def test_the_decoder_accepts_runs_of_two_frames_like_the_paper_mode(gap: int | None) -> None:
    # A run of two frames has one gradient but a single position at stride 2: it raised
    # "trajectory: expected at least 2 frames, got shape (1, 2)" for a stream of 2 or more.
    primitives = primimit.PrimitiveSet.default()
    path = np.column_stack([np.arange(9.0), np.zeros(9)])[: 2 if gap is None else 9]
    if gap is not None:
        path[gap] = np.nan
    for mode in primimit.classification.MODES:
        c = primimit.classify(path, primitives, mode=mode, nan="split")
        assert c.n_frames == len(path) and c.best.shape == (len(path) - 1,)
        if mode == "paper":  # no description fits one gradient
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


@pytest.fixture(scope="module")
def waves() -> dict[str, npt.NDArray[np.float64]]:
    return primimit.pipeline.motion_streams(primimit.synth.test_motion("arm_waves")).endpoints


def test_calibrated_is_another_name_of_the_decoder(
    waves: dict[str, npt.NDArray[np.float64]],
) -> None:
    # the chance-calibrated classifier and its rules are gone; its name reads the decoder
    ps, x = primimit.PrimitiveSet.default(), waves
    left = x["left"][:400]
    a = primimit.classify(left, ps, mode="calibrated")
    b = primimit.classify(left, ps, mode="decoder")
    assert a.decoding is not None and repr(a).startswith("Classification(mode='decoder'")
    assert [s.to_dict() for s in a.segments] == [s.to_dict() for s in b.segments]
    assert a.idle is not None and b.idle is not None
    assert np.array_equal(a.best, b.best) and np.array_equal(a.idle, b.idle)
    body = primimit.classify_body(x, ps, mode="calibrated")
    assert [s.to_dict() for s in body["left"].segments] == [
        s.to_dict() for s in primimit.classify_body(x, ps, mode="decoder")["left"].segments
    ]


def test_respond_in_decoder_mode_is_the_classification_s_q_and_l(
    waves: dict[str, npt.NDArray[np.float64]],
) -> None:
    ps, left = primimit.PrimitiveSet.default(), waves["left"][:300]
    c = primimit.classify(left, ps, mode="decoder")
    r = primimit.respond(left, ps, mode="decoder")
    assert np.array_equal(r.best, c.best) and np.array_equal(r.best_response, c.best_response)
    assert r.responses is None
    with pytest.raises(ParameterError, match=r"^keep_responses:"):
        primimit.respond(left, ps, mode="decoder", keep_responses=True)


def test_decoder_nan_split_and_errors() -> None:
    ps = primimit.PrimitiveSet.default()
    x = np.column_stack([np.arange(80.0), np.zeros(80)])
    x[40:43] = np.nan
    c = primimit.classify(x, ps, mode="decoder", nan="split")
    assert c.best.shape == (79,)
    with pytest.raises(ParameterError):
        primimit.classify(x, ps, mode="decoder")
    with pytest.raises(ParameterError, match=r"^mode:"):
        primimit.classify(x[:30], ps, mode="nope")
    with pytest.raises(ParameterError, match=r"^scales:"):
        primimit.classify(x[:30], ps, mode="calibrated", scales=np.ones(len(ps)))
    with pytest.raises(ShapeError):
        primimit.classify(np.zeros((30, 3)), ps, mode="calibrated")
    for mode in primimit.classification.MODES:  # typed errors in every mode, option named
        with pytest.raises(ParameterError, match=r"^primitives: expected a PrimitiveSet"):
            primimit.classify(x[:30], "set.json", mode=mode)  # type: ignore[arg-type]
        with pytest.raises(ParameterError, match=r"^threads:"):
            primimit.respond(x[:30], ps, mode=mode, threads=-1)
        with pytest.raises(ParameterError, match=r"^nan:"):
            primimit.classify(x[:30], ps, mode=mode, nan="drop")
