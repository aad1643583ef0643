"""Benchmarks of the synthetic performer (pytest-benchmark; run with ``make bench``).

The target (issue 3): ten minutes of both-arm motion at 30 fps in under a second.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from primimit import synth

TEN_MINUTES_S = 600.0


def _repeats(once_s: float) -> int:
    # 15 % spare: each repetition's duration varies with the seed.
    return int(np.ceil(1.15 * TEN_MINUTES_S / once_s))


def _training_repeats() -> int:
    return _repeats(synth.training_motion(seed=0, repeat=3).duration_s / 3.0)


def test_bench_training_ten_minutes(benchmark: Any) -> None:
    repeats = _training_repeats()
    motion = benchmark(synth.training_motion, seed=1, repeat=repeats)
    assert motion.duration_s >= TEN_MINUTES_S


def test_bench_roof_circular_ten_minutes(benchmark: Any) -> None:
    repeats = _repeats(synth.test_motion("roof_circular", seed=0, repeat=3).duration_s / 3.0)
    motion = benchmark(synth.test_motion, "roof_circular", seed=1, repeat=repeats)
    assert motion.duration_s >= TEN_MINUTES_S


def test_bench_training_one_minute_clean(benchmark: Any) -> None:
    motion = benchmark(synth.training_motion, seed=1, repeat=3, clean=True)
    assert motion.duration_s >= 55.0


def test_bench_distort_ten_minutes(benchmark: Any) -> None:
    ends = synth.training_motion(seed=0, repeat=_training_repeats()).endpoints
    out = benchmark(synth.distort, ends, 5.0, seed=0)
    assert out["left"].shape == ends["left"].shape
