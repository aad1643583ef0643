"""Evaluation against a recording's time tags (MSRC-12 action points), API and command."""

from __future__ import annotations

import importlib.util
import json
import subprocess
from pathlib import Path
from types import ModuleType, SimpleNamespace
from typing import Any, cast

import numpy as np
import pytest

from command import run_primimit
from conftest import SHARED_DATA
from primimit import ParameterError
from primimit.event_evaluation import evaluate_events

MSRC12 = SHARED_DATA / "msrc12" / "data"


def _stream(n_frames: int, segments: list[tuple[int, int, str, float]], idle: Any = ()) -> Any:
    """A classification as the measure reads it: valid segments, idle runs, frame count."""
    valid = [
        SimpleNamespace(first_frame=a, last_frame=b, kind=k, weight=w) for a, b, k, w in segments
    ]
    return SimpleNamespace(valid=tuple(valid), idle_runs=tuple(idle), n_frames=n_frames)


def test_each_instance_gets_the_covering_kind_and_the_nearest_boundary() -> None:
    left = _stream(100, [(10, 40, "line", 5.0), (30, 60, "circle", 9.0)], idle=[(70, 80)])
    right = _stream(100, [])
    result = evaluate_events(
        cast(Any, {"left": left, "right": right}), [35, 20, 75, 90], fps=30.0, expect="circle"
    )
    kinds = [i.kinds["left"] for i in result.instances]
    assert kinds == ["circle", "line", "idle", "none"]  # the heavier of two overlapping
    assert [i.boundary_frames["left"] for i in result.instances] == [5.0, 10.0, 15.0, 30.0]
    assert all(np.isnan(i.boundary_frames["right"]) for i in result.instances)
    assert result.share_covered == {"left": 0.25, "right": 0.0, "either": 0.25}
    doc = result.to_dict()
    assert doc["instances"][0]["boundary_s"]["left"] == pytest.approx(5 / 30)


def test_repetitions_are_runs_of_the_expected_kind() -> None:
    # overlapping circles are one run; a frame no circle covers ends it
    stream = _stream(200, [(0, 30, "circle", 1), (20, 50, "circle", 1), (60, 90, "circle", 1)])
    result = evaluate_events(cast(Any, {"left": stream}), [10, 70], fps=30.0, expect="circle")
    assert result.repetitions == {"left": 2} and result.share_covered["either"] == 1.0
    plain = evaluate_events(cast(Any, {"left": stream}), [10], fps=30.0)
    assert plain.repetitions == {"left": 0} and np.isnan(plain.share_covered["left"])


def test_frames_outside_the_streams_are_refused() -> None:
    with pytest.raises(ParameterError, match=r"frames: expected frames in 0\.\.9"):
        evaluate_events(cast(Any, {"left": _stream(10, [])}), [10], fps=30.0)
    with pytest.raises(ParameterError, match="labels: expected one per frame"):
        evaluate_events(cast(Any, {"left": _stream(10, [])}), [1], fps=30.0, labels=[])


def _fixtures() -> ModuleType:
    spec = importlib.util.spec_from_file_location(
        "tracking_fixtures", Path(__file__).parent / "data" / "tracking_fixtures.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _evaluate(cwd: Path, *argv: str) -> subprocess.CompletedProcess[str]:
    return run_primimit(cwd, "evaluate", *argv)


def test_evaluate_measures_a_kinect_take_against_its_action_points(tmp_path: Path) -> None:
    # It said "no ground truth", although the take's action points are read.
    from primimit import read_tracking

    take = _fixtures().write_kinect(tmp_path)
    run = _evaluate(tmp_path, str(take), "--expect", "circle", "--json", "tags.json")
    assert run.returncode == 0, run.stderr
    assert "share of instances inside a valid circle segment" in run.stdout
    doc = json.loads((tmp_path / "tags.json").read_text())
    rows = [a.frame for a in read_tracking(take).annotations]
    assert doc["n_instances"] == len(rows) == 3
    assert [i["frame"] for i in doc["instances"]] == rows  # the file's own rows
    assert doc["expect"] == "circle" and 0.0 <= doc["share_covered"]["either"] <= 1.0
    run = _evaluate(tmp_path, str(take), "--expect", "square")
    assert run.returncode == 1 and "--expect: expected a kind of the primitive set" in run.stderr


def test_evaluate_on_a_shared_msrc12_take() -> None:
    take = MSRC12 / "P3_1_5_p01.csv"
    if not take.is_file():
        pytest.skip(f"MSRC-12 data not found at {MSRC12}")
    run = _evaluate(Path.cwd(), str(take), "--expect", "circle")
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    assert lines[2].split()[:2] == ["1", "102"]  # instance 1 at the file's row 102
    assert "instances tagged: 10" in run.stdout
    assert "the cleaning kept rows 20..774" in run.stdout
