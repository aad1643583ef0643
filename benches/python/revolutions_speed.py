"""The revolution rule's worst case: a stream of nothing but loops drawn in pieces.

One turn round an ellipse (50 frames, speed varying by 0.7 of its mean, the default set
reads it as an arc, a line and an arc) with 15 frames of rest either side, tiled to 10^6
frames: about 12 000 runs that ``primimit.revolutions`` turns into circles.
``classify(mode="calibrated")`` with the rule and with ``revolution_runs`` finding none,
taking turns, median of 3 each.

Run: ``python benches/python/revolutions_speed.py``.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

import primimit
from primimit import _calibrated_decoding

FRAMES = 1_000_000


def stream() -> np.ndarray:
    t = np.linspace(0.0, 2.0 * np.pi, 51)
    a = t + 0.7 * np.sin(t)
    loop = np.column_stack([320 + 70 * np.cos(a), 240 + 49 * np.sin(a)])
    one = np.vstack([np.repeat(loop[:1], 15, axis=0), loop, np.repeat(loop[-1:], 15, axis=0)])
    return np.tile(one, (FRAMES // len(one) + 1, 1))[:FRAMES]


def main() -> None:
    x = stream()
    primitives = primimit.PrimitiveSet.default()
    rule = _calibrated_decoding.revolution_runs

    def without(*args: Any, **kwargs: Any) -> list[tuple[int, int]]:
        return []

    times: dict[str, list[float]] = {"with the rule": [], "without": []}
    for _ in range(3):
        for name, fn in (("with the rule", rule), ("without", without)):
            _calibrated_decoding.revolution_runs = fn  # type: ignore[assignment]
            start = time.perf_counter()
            primimit.classify(x, primitives, mode="calibrated")
            times[name].append(time.perf_counter() - start)
    _calibrated_decoding.revolution_runs = rule
    rates = {name: FRAMES / float(np.median(t)) for name, t in times.items()}
    for name, rate in rates.items():
        print(f"{name}: {rate:.3g} frames/s")
    print(f"ratio {rates['with the rule'] / rates['without']:.2f}")


if __name__ == "__main__":
    main()
