"""The paper's experiment: what the numbers must show, the JSON form, the plug-in points."""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace as S
from typing import Any

import numpy as np
import pytest

import primimit
from primimit import ParameterError, PrimitiveSet, TrackingFormatError, synth
from primimit.evaluate import expected_distortion_rms
from primimit.experiment import (
    ExperimentResults,
    Reconstructor,
    evaluate_motion,
    noise_sweep,
    paper_experiment,
)


@pytest.fixture(scope="module")
def results(paper_results: ExperimentResults) -> ExperimentResults:
    return paper_results


def _dict_without_time(r: ExperimentResults) -> dict[str, Any]:
    doc = r.to_dict()
    doc.pop("elapsed_s")
    return doc


def test_defaults_are_the_papers(results: ExperimentResults) -> None:
    p = results.parameters
    assert p["mode"] == "paper"
    assert p["threshold"] == primimit.DEFAULT_THRESHOLD
    assert p["arms"] == "all"
    assert p["sweep_levels"] == [0.0, 1.0, 3.0, 5.0, 7.0, 9.0, 15.0, 25.0]
    assert p["distortion_levels"] == [5.0, 15.0]
    assert len(p["sweep_seeds"]) >= 3
    assert [m.name for m in results.tests] == list(synth.TEST_MOTIONS)
    assert len(results.primitives) == 24


def test_training_motion_scores_all_true_positives_without_noise(
    results: ExperimentResults,
) -> None:
    v = results.training.validity
    assert (v.true_positives, v.false_positives, v.false_negatives) == (24, 0, 0)
    level0 = results.sweep.levels[0]
    assert level0.level == 0.0
    assert level0.mean("precision") == level0.mean("recall") == 1.0
    assert level0.std("recall") == 0.0


def test_precision_and_recall_fall_as_noise_rises(results: ExperimentResults) -> None:
    sweep = results.sweep
    for metric in ("precision", "recall", "f1"):
        means = sweep.means(metric)
        assert means[-1] < means[0] - 0.5, metric
        # Non-increasing level to level, within the seeds' spread.
        slack = sweep.stds(metric)
        assert np.all(np.diff(means) <= slack[:-1] + slack[1:] + 1e-12), (metric, means)


def test_distortion_rms_is_what_the_level_adds(results: ExperimentResults) -> None:
    for m in results.motions:
        for d in (5.0, 15.0):
            assert m.mean("distortion_rms", d) == pytest.approx(
                expected_distortion_rms(d), rel=0.06
            ), (m.name, d)


def test_reconstruction_is_measured_when_importable(results: ExperimentResults) -> None:
    if results.modes:
        assert results.notes["reconstruction"].startswith("ran")
        for m in results.motions:
            for s in m.streams.values():
                assert set(s.reconstruction_rms) == {"basic", "scaled"}
                assert all(np.isfinite(v) and v >= 0 for v in s.reconstruction_rms.values())
    else:
        assert results.notes["reconstruction"].startswith("not available")
    assert results.notes["robot"].startswith(("not available", "not run", "ran"))


def test_save_load_round_trip_is_strict_json(results: ExperimentResults, tmp_path: Path) -> None:
    path = results.save(tmp_path / "results.json")

    def refuse(token: str) -> None:
        raise AssertionError(f"non-standard JSON token {token}")

    doc = json.loads(path.read_text(), parse_constant=refuse)
    assert doc["format"] == "primimit-experiment"
    loaded = ExperimentResults.load(path)
    assert _dict_without_time(loaded) == _dict_without_time(results)
    assert loaded.training.streams["left"].trace is not None
    assert loaded.primitives == results.primitives
    slim = ExperimentResults.load(results.save(tmp_path / "slim.json", traces=False))
    assert slim.training.streams["left"].trace is None
    assert slim.training.validity == results.training.validity


def test_load_refuses_what_is_not_results(tmp_path: Path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text("{ not json")
    with pytest.raises(TrackingFormatError, match="cannot read"):
        ExperimentResults.load(bad)
    bad.write_text(json.dumps({"format": "something-else"}))
    with pytest.raises(TrackingFormatError, match="format"):
        ExperimentResults.load(bad)
    bad.write_text(json.dumps({"format": "primimit-experiment", "format_version": 1}))
    with pytest.raises(
        TrackingFormatError, match=r"^results.version: expected a value, got none \(missing key\)"
    ):
        ExperimentResults.load(bad)
    with pytest.raises(TrackingFormatError):
        ExperimentResults.load(tmp_path / "missing.json")


def test_same_seed_same_numbers() -> None:
    a = paper_experiment(motions=("egyptian",), sweep_levels=(0.0, 5.0), sweep_seeds=2)
    b = paper_experiment(motions=("egyptian",), sweep_levels=(0.0, 5.0), sweep_seeds=2)
    assert _dict_without_time(a) == _dict_without_time(b)


def _offset_reconstructor(
    trajectory: Any, classification: Any, primitives: PrimitiveSet, *, mode: str
) -> Any:
    return np.asarray(trajectory) + ([3.0, 4.0] if mode == "basic" else [0.0, 1.0])


def _segments_reconstructor(
    trajectory: Any, classification: Any, primitives: PrimitiveSet, *, mode: str
) -> Any:
    x = np.asarray(trajectory)
    own = [
        S(
            frames=np.arange(s.start, s.start + s.length + 1),
            path=x[s.start : s.start + s.length + 1] + np.array([0.0, 2.0]),
            segment=s,
        )
        for s in classification.valid
    ]
    return S(trajectory=x, segments=own)


def test_a_reconstructor_can_be_plugged_in() -> None:
    recon: Reconstructor = _offset_reconstructor
    m = evaluate_motion(synth.default_training_motion(), reconstructor=recon)
    for s in m.streams.values():
        assert s.reconstruction_rms == pytest.approx({"basic": 5.0, "scaled": 1.0})
        assert s.segment_rms == pytest.approx({"basic": 5.0, "scaled": 1.0})
        assert s.trace is not None and s.trace.segment_paths == {}
    m = evaluate_motion(synth.default_training_motion(), reconstructor=_segments_reconstructor)
    for s in m.streams.values():
        assert s.reconstruction_rms == pytest.approx({"basic": 0.0, "scaled": 0.0})
        assert s.segment_rms == pytest.approx({"basic": 2.0, "scaled": 2.0})
        assert s.trace is not None
        assert [p.name for p in s.trace.segment_paths["scaled"]] == [v.name for v in s.valid]


def test_without_reconstruction_there_are_no_reconstruction_numbers() -> None:
    r = paper_experiment(motions=(), sweep_levels=(0.0,), sweep_seeds=1, reconstructor=None)
    assert r.modes == ()
    assert r.notes["reconstruction"] == "not run: reconstructor=None"
    assert r.training.streams["left"].reconstruction_rms == {}
    assert np.isnan(r.training.mean("reconstruction_rms", "basic"))
    assert all(":" not in k for k in r.sweep.metric_names)


def test_evaluate_motion_fills_gaps_of_plain_arrays_and_keeps_frames() -> None:
    motion = synth.default_training_motion()
    streams = {arm: x.copy() for arm, x in motion.endpoints.items()}
    streams["left"][[0, 100, 101, 598]] = np.nan
    m = evaluate_motion(streams, truth=motion.truth, name="mine", fps=30.0, reconstructor=None)
    assert m.name == "mine" and m.n_frames == 599
    assert m.streams["left"].n_filled == 4 and m.streams["right"].n_filled == 0
    trace = m.streams["left"].trace
    assert trace is not None and np.isfinite(trace.trajectory).all()
    assert m.validity.true_positives >= 23


def test_evaluate_motion_refuses_bad_input() -> None:
    motion = synth.default_training_motion()
    with pytest.raises(ParameterError, match="truth"):
        evaluate_motion(motion.endpoints)
    with pytest.raises(ParameterError, match="truth"):
        evaluate_motion({"left": motion.endpoints["left"]}, truth=motion.truth)
    with pytest.raises(ParameterError, match="threshold"):
        evaluate_motion(motion, threshold=0.0)
    with pytest.raises(ParameterError, match="motion"):
        evaluate_motion(42)
    with pytest.raises(ParameterError, match="motions"):
        paper_experiment(motions=("moonwalk",))
    with pytest.raises(ParameterError, match="reconstructor"):
        evaluate_motion(motion, reconstructor="yes")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match=r"^mode:"):
        evaluate_motion(motion, mode="dtw")
    with pytest.raises(ParameterError, match=r"^mode:"):
        noise_sweep(motion, levels=(0.0,), seeds=1, mode="dtw")


def test_the_decoder_is_evaluated_as_classify_gives_it() -> None:
    from primimit.evaluate import segment_validity

    motion = synth.test_motion("arm_waves", seed=0)
    result = evaluate_motion(motion, mode="decoder", reconstructor=None)
    paper = evaluate_motion(motion, reconstructor=None)
    sweep = noise_sweep(motion, levels=(0.0,), seeds=1, mode="decoder", reconstructor=None)
    for arm, stream in result.streams.items():
        x = primimit.pipeline.motion_streams(motion).endpoints[arm]
        c = primimit.classify(x, PrimitiveSet.default(), arm=arm, mode="decoder")
        truth = [t for t in motion.truth if t.arm == arm]
        assert stream.validity == segment_validity(c.valid, truth)
        assert stream.valid == c.valid
        assert stream.validity != paper.streams[arm].validity
    pooled = sum(s.validity.true_positives for s in result.streams.values())
    assert sweep.levels[0].mean("true_positives") == pooled

    decoded = paper_experiment(
        motions=("arm_waves",),
        sweep_levels=(0.0,),
        sweep_seeds=1,
        reconstructor=None,
        imitator=None,
        mode="decoder",
    )
    assert decoded.parameters["mode"] == "decoder"
    assert decoded.tests[0].validity == result.validity
    training = evaluate_motion(synth.default_training_motion(), mode="decoder")
    assert decoded.training.validity == training.validity


def test_noise_sweep_seeds_levels_and_progress() -> None:
    calls: list[tuple[str, int, int]] = []
    sweep = noise_sweep(
        synth.default_training_motion(),
        levels=(9.0, 0.0),
        seeds=[7, 8, 9],
        reconstructor=None,
        progress=lambda message, done, total: calls.append((message, done, total)),
    )
    assert [lv.level for lv in sweep.levels] == [0.0, 9.0]
    assert sweep.levels[1].seeds == (7, 8, 9)
    assert len(sweep.levels[1].values("recall")) == 3
    assert sweep.levels[1].std("recall") > 0.0
    assert calls == [("noise sweep d=0", 1, 2), ("noise sweep d=9", 2, 2)]
    assert set(sweep.levels[0].valid) == {"left", "right"}
    with pytest.raises(ParameterError, match="metric"):
        sweep.levels[0].values("accuracy")
    with pytest.raises(ParameterError, match="seeds"):
        noise_sweep(synth.default_training_motion(), seeds=0)
    with pytest.raises(ParameterError, match="levels"):
        noise_sweep(synth.default_training_motion(), levels=())


def test_paper_experiment_progress_counts_every_step() -> None:
    calls: list[tuple[int, int]] = []
    paper_experiment(
        motions=("throwing", "egyptian"),
        sweep_levels=(0.0, 3.0),
        sweep_seeds=1,
        progress=lambda _m, done, total: calls.append((done, total)),
    )
    assert calls == [(k, 5) for k in range(1, 6)]


def _fake_actuate(via_points: Any, *, fps: float) -> Any:
    # A stand-in for primimit.actuate: ten physics steps per frame, a hand 1 cm low.
    hands = {arm: np.repeat(v, 10, axis=0) - [0.0, 0.0, 0.01] for arm, v in via_points.items()}
    targets = {arm: np.repeat(v, 10, axis=0) for arm, v in via_points.items()}
    return S(hand_positions=hands, targets=targets)


def test_a_robot_can_be_plugged_in(tmp_path: Path) -> None:
    r = paper_experiment(
        motions=("throwing",), sweep_levels=(0.0,), sweep_seeds=1, imitator=_fake_actuate
    )
    assert r.notes["robot"].startswith("ran:")
    for m in r.motions:
        assert m.robot is not None
        assert m.robot.source == "scaled"
        assert m.robot.tracking_rms == pytest.approx({"left": 0.01, "right": 0.01})
        assert m.robot.hand_positions["left"].shape == (m.n_frames, 3)
    loaded = ExperimentResults.load(r.save(tmp_path / "r.json"))
    assert loaded.training.robot is not None
    assert loaded.training.robot.tracking_rms == r.training.robot.tracking_rms  # type: ignore[union-attr]
    none = paper_experiment(motions=(), sweep_levels=(0.0,), sweep_seeds=1, imitator=None)
    assert none.training.robot is None and none.notes["robot"] == "not run: imitator=None"
    without = paper_experiment(
        motions=(),
        sweep_levels=(0.0,),
        sweep_seeds=1,
        reconstructor=None,
        imitator=_fake_actuate,
    )
    assert without.training.robot is None
    assert "none ran" in without.notes["robot"]
