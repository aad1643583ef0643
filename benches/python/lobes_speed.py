"""The figure-eight rule's worst case: a stream of nothing but figure eights.

The training motion's left hand at d = 5 (seed 0), tiled end to end (each copy starting
where the last ended) to 10^6 frames, about 1700 figure eights, each of whose spans
``primimit.lobes`` has decoded a second time. ``classify(mode="calibrated")`` with the rule
and with ``_unclose_lobes`` replaced by the identity, taking turns, median of 3 each.

Run: ``python benches/python/lobes_speed.py``.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

import primimit
from primimit import _calibrated_decoding, synth
from primimit.pipeline import motion_streams

FRAMES = 1_000_000


def stream() -> np.ndarray:
    x = synth.distort(motion_streams(synth.default_training_motion()).endpoints, 5.0, seed=0)
    left = x["left"]
    copies = int(np.ceil(FRAMES / len(left)))
    return np.vstack([left + (left[-1] - left[0]) * k for k in range(copies)])[:FRAMES]


def main() -> None:
    x = stream()
    primitives = primimit.PrimitiveSet.default()
    rule = _calibrated_decoding._unclose_lobes

    def without(smoothed: Any, windows: Any, *args: Any, **kwargs: Any) -> Any:
        return windows

    times: dict[str, list[float]] = {"with the rule": [], "without": []}
    for _ in range(3):
        for name, fn in (("with the rule", rule), ("without", without)):
            _calibrated_decoding._unclose_lobes = fn  # type: ignore[assignment]
            start = time.perf_counter()
            primimit.classify(x, primitives, mode="calibrated")
            times[name].append(time.perf_counter() - start)
    _calibrated_decoding._unclose_lobes = rule
    rates = {name: FRAMES / float(np.median(t)) for name, t in times.items()}
    for name, rate in rates.items():
        print(f"{name}: {rate:.3g} frames/s")
    print(f"ratio {rates['with the rule'] / rates['without']:.2f}")


if __name__ == "__main__":
    main()
