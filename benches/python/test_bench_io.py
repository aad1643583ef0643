"""Reading and cleaning a 10-minute, 30 fps, 20-joint Kinect recording (issue 6: < 1 s)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from pytest_benchmark.fixture import BenchmarkFixture

from primimit.io import clean, read_tracking

N_FRAMES = 10 * 60 * 30


def _write_stream(path: Path) -> Path:
    """A Kinect v1 stream of N_FRAMES rows with MSRC-12-like timing, dropouts and glitches."""
    rng = np.random.default_rng(0)
    t = np.arange(N_FRAMES) / 30.0
    joints = np.zeros((N_FRAMES, 20, 4))
    joints[:, :, 3] = 1.0
    base = rng.uniform(-0.5, 0.5, (20, 3)) + np.array([0.0, 0.0, 2.5])
    phase = 2 * np.pi * 0.7 * t[:, None]
    joints[:, :, 0] = base[:, 0] + 0.2 * np.cos(phase + np.arange(20))
    joints[:, :, 1] = base[:, 1] + 0.2 * np.sin(phase + np.arange(20))
    joints[:, :, 2] = base[:, 2]
    joints[:, :, :3] += rng.normal(0.0, 0.003, (N_FRAMES, 20, 3))
    joints[rng.choice(N_FRAMES, 200, replace=False)] = 0.0  # untracked frames
    glitch = rng.choice(N_FRAMES, 50, replace=False)
    joints[glitch, 7, 1] -= 0.8  # a hand flicks away for one frame
    steps = rng.choice([28_000, 33_000, 34_000, 45_000], size=N_FRAMES, p=[0.2, 0.5, 0.25, 0.05])
    stamps = 1_000_000 + np.cumsum(steps)
    table = np.concatenate([stamps[:, None], joints.reshape(N_FRAMES, 80)], axis=1)
    np.savetxt(path, table, fmt=["%d"] + ["%.6f"] * 80, delimiter=" ")
    return path


@pytest.fixture(scope="module")
def stream(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _write_stream(tmp_path_factory.mktemp("bench") / "ten_minutes.csv")


def test_bench_read_kinect_10min(benchmark: BenchmarkFixture, stream: Path) -> None:
    rec = benchmark(read_tracking, stream)
    assert rec.n_frames == N_FRAMES


def test_bench_read_and_clean_kinect_10min(benchmark: BenchmarkFixture, stream: Path) -> None:
    def run() -> int:
        _, report = clean(read_tracking(stream))
        return report.n_frames_out

    n_out = benchmark(run)
    assert n_out > N_FRAMES * 0.9


def test_bench_clean_with_smoothing_10min(benchmark: BenchmarkFixture, stream: Path) -> None:
    rec = read_tracking(stream)
    _, report = benchmark(clean, rec, smooth="savgol")
    assert report.glitches > 0
