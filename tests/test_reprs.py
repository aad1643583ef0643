"""Result objects print a short summary, as numpy and pandas objects do, never whole arrays.

The dataclasses' generated ``repr`` printed every array: a classification of the throwing
motion was about 17,000 characters, an imitation 42,000, a demo's results 2.4 million.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
import tracking_fixtures as FX

import primimit
from primimit.experiment import paper_experiment
from primimit.pipeline import motion_streams

# A summary is a line or two: far below the arrays it stands for.
LONGEST = 400


def _short(text: str) -> str:
    assert len(text) <= LONGEST, text[:500]
    assert "array(" not in text and "\n" not in text, text
    return text


@pytest.fixture(scope="module")
def throwing() -> Any:
    return primimit.synth.test_motion("throwing", seed=0)


@pytest.mark.parametrize("mode", ["paper", "decoder"])
def test_classification_repr_names_mode_arm_frames_and_valid_kinds(
    throwing: Any, mode: str
) -> None:
    stream = motion_streams(throwing).endpoints["right"]
    found = primimit.classify(
        stream,
        primimit.PrimitiveSet.default(),
        arm="right",
        mode=mode,
        keep_responses=mode != "decoder",
    )
    text = _short(repr(found))
    assert text.startswith(f"Classification(mode='{mode}', arm='right', n_frames=467,")
    counts = {kind: sum(s.kind == kind for s in found.valid) for kind in ("line", "circle")}
    assert f"n_valid={len(found.valid)}" in text
    for kind, n in counts.items():
        assert (f"'{kind}': {n}" in text) == (n > 0), text
    assert ("idle_share=" in text) == (mode != "paper")
    responses = primimit.respond(stream, primimit.PrimitiveSet.default(), keep_responses=True)
    assert _short(repr(responses)) == "Responses(best=int64(466,), responses=float64(24, 466))"


def test_motion_tracking_and_attention_reprs_give_frames_and_rate(
    throwing: Any, tmp_path: Path
) -> None:
    text = _short(repr(throwing))
    assert text.startswith("Motion(name='throwing', n_frames=467, fps=30, n_joints=10,")
    tracking = primimit.read_tracking(FX.write_kinect(tmp_path))
    text = _short(repr(tracking))
    assert "format='kinect', n_frames=120, n_joints=20, n_dims=3, fps=" in text
    assert "n_annotations=3" in text
    text = _short(repr(primimit.attend(primimit.clean(tracking)[0])))
    assert "endpoints={'left': float64(" in text


def test_imitation_repr_gives_frames_rate_start_and_error() -> None:
    torso = primimit.Torso()
    via = {
        arm: np.tile(p + np.array([0.3, 0.0, -0.1]), (30, 1))
        for arm, p in torso.shoulder_positions().items()
    }
    text = _short(repr(primimit.actuate(via, fps=30, torso=torso)))
    assert text.startswith("Imitation(n_frames=30, fps=30, duration_s=")
    assert "started_from='home'" in text and "tracking_rms_m={'left': " in text


def test_experiment_results_and_their_parts_are_summaries() -> None:
    def fake_actuate(via_points: Mapping[str, np.ndarray], *, fps: float) -> Any:
        return SimpleNamespace(hand_positions=via_points, targets=via_points)

    results = paper_experiment(
        motions=("egyptian",), sweep_levels=(0.0, 5.0), sweep_seeds=1, imitator=fake_actuate
    )
    text = _short(repr(results))
    assert "motions='training, egyptian'" in text and "PrimitiveSet(24 descriptions" in text
    motion = results.tests[0]
    assert _short(repr(motion)).startswith("MotionResult(name='egyptian', n_frames=")
    stream = motion.streams["left"]
    assert _short(repr(stream)).startswith("StreamResult(arm='left', n_frames=")
    assert motion.robot is not None
    assert _short(repr(motion.robot)).startswith("RobotResult(source=")
    if stream.trace is not None:
        assert _short(repr(stream.trace)).startswith("StreamTrace(trajectory=float64(")
    assert _short(repr(results.sweep)).startswith("NoiseSweep(motion='training'")
    assert "levels=(0, 5)" in repr(results.sweep)
    assert _short(repr(results.sweep.levels[0])).startswith("SweepLevel(level=0, n_seeds=1,")
