"""Worst cases of the calibrated decoding's two post-decoding rules, 10^6 frames each.

- ``lobes``: a stream of nothing but figure eights (``primimit.lobes`` decodes each span a
  second time). The training motion's left hand at d = 5 (seed 0), tiled end to end (each
  copy starting where the last ended), about 1700 figure eights; without the rule,
  ``_unclose_lobes`` is the identity.
- ``revolutions``: a stream of nothing but loops drawn in pieces. One turn round an
  ellipse (50 frames, speed varying by 0.7 of its mean, read by the default set as an arc,
  a line and an arc) with 15 frames of rest either side, tiled: about 12 000 runs that
  ``primimit.revolutions`` turns into circles; without the rule, ``revolution_runs`` finds
  none.

``classify(mode="calibrated")`` with and without the rule, taking turns, median of 3 each.

Run: ``python benches/python/rule_speed.py [lobes|revolutions]`` (default: both).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np

import primimit
from primimit import _calibrated_decoding, synth
from primimit.pipeline import motion_streams

FRAMES = 1_000_000


def figure_eights() -> np.ndarray:
    x = synth.distort(motion_streams(synth.default_training_motion()).endpoints, 5.0, seed=0)
    left = x["left"]
    copies = int(np.ceil(FRAMES / len(left)))
    return np.vstack([left + (left[-1] - left[0]) * k for k in range(copies)])[:FRAMES]


def loops_in_pieces() -> np.ndarray:
    t = np.linspace(0.0, 2.0 * np.pi, 51)
    a = t + 0.7 * np.sin(t)
    loop = np.column_stack([320 + 70 * np.cos(a), 240 + 49 * np.sin(a)])
    one = np.vstack([np.repeat(loop[:1], 15, axis=0), loop, np.repeat(loop[-1:], 15, axis=0)])
    return np.tile(one, (FRAMES // len(one) + 1, 1))[:FRAMES]


def _no_lobes(smoothed: Any, windows: Any, *args: Any, **kwargs: Any) -> Any:
    return windows


def _no_revolutions(*args: Any, **kwargs: Any) -> list[tuple[int, int]]:
    return []


CASES: dict[str, tuple[Callable[[], np.ndarray], str, Callable[..., Any]]] = {
    "lobes": (figure_eights, "_unclose_lobes", _no_lobes),
    "revolutions": (loops_in_pieces, "revolution_runs", _no_revolutions),
}


def compare(case: str) -> dict[str, float]:
    """Frames per second with and without the rule."""
    make, name, off = CASES[case]
    x, primitives = make(), primimit.PrimitiveSet.default()
    rule = getattr(_calibrated_decoding, name)
    times: dict[str, list[float]] = {"with the rule": [], "without": []}
    try:
        for _ in range(3):
            for label, fn in (("with the rule", rule), ("without", off)):
                setattr(_calibrated_decoding, name, fn)
                start = time.perf_counter()
                primimit.classify(x, primitives, mode="calibrated")
                times[label].append(time.perf_counter() - start)
    finally:
        setattr(_calibrated_decoding, name, rule)
    return {label: FRAMES / float(np.median(t)) for label, t in times.items()}


def main() -> None:
    for case in sys.argv[1:] or list(CASES):
        rates = compare(case)
        cells = ", ".join(f"{label} {rate:.3g} frames/s" for label, rate in rates.items())
        print(f"{case}: {cells}, ratio {rates['with the rule'] / rates['without']:.2f}")


if __name__ == "__main__":
    main()
