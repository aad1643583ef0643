"""Issue 20's goal rows for ``mode="decoder"``, with ``mode="paper"`` beside it.

Pooled segment validity (DESIGN.md section 7 rule) over the six test motions, seeds 0-2,
both arms, the default set; a detected line that is not a true positive but overlaps a
pose-to-pose ``transition`` of the truth by half of the shorter of the two counts neither
true nor false (the truth marks transitions; the set has no description for them). Then
the training motion, and the speed of one stream of T frames against the paper mode.

Run: ``python tools/decoder_table.py [--frames 100000] [--set FIELD=VALUE ...]``
Rows: d = 0, 5; 0.5x-2x speed; circles and arcs tilted 60 degrees from the image plane
(``Variability.circle_tilt_rad``); circle speed varying 10x within a revolution
(``Variability.circle_speed_ratio``); d = 15; the training motion.
(``--set`` changes a field of the decoder's ``DecoderConfig``, e.g. ``--set max_stays=5``).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

import primimit
from primimit import synth
from primimit.evaluate import Validity, segment_validity

sys.path.insert(0, str(Path(__file__).resolve().parent))
from modes_table import streams

MODES = ("paper", "decoder")


def _overlaps(d: Any, t: Any) -> bool:
    shorter = min(d.last_frame - d.first_frame, t.end_frame - t.start_frame) + 1
    overlap = min(d.last_frame, t.end_frame) - max(d.first_frame, t.start_frame) + 1
    return overlap >= 0.5 * shorter


CONFIG = primimit.DecoderConfig()


def validity(m: Any, mode: str, ps: primimit.PrimitiveSet, d: float, seed: int) -> Validity:
    """One motion, both arms (classified together, as ``classify_body`` does); transitions
    read as lines are left out."""
    total = Validity(0, 0, 0, 0)
    xs = {arm: synth.distort(x, d, seed=seed) if d else x for arm, x in streams(m).items()}
    config = CONFIG if mode == "decoder" else None
    found_by_arm = primimit.classify_body(xs, ps, mode=mode, config=config)
    for arm, c in found_by_arm.items():
        truth = [t for t in m.truth if t.arm == arm]
        found = []
        for s in c.valid:
            tp = segment_validity([s], truth).true_positives
            moved = s.kind == "line" and any(
                t.kind == "transition" and _overlaps(s, t) for t in truth
            )
            if tp or not moved:
                found.append(s)
        v = segment_validity(found, truth)
        total = add(total, v)
    return total


def add(a: Validity, b: Validity) -> Validity:
    """Pooled counts."""
    return Validity(
        a.true_positives + b.true_positives,
        a.false_positives + b.false_positives,
        a.false_negatives + b.false_negatives,
        a.n_truth + b.n_truth,
    )


def pooled(
    mode: str,
    ps: primimit.PrimitiveSet,
    *,
    d: float = 0.0,
    speed: float = 1.0,
    variability: synth.Variability | None = None,
) -> float:
    v = Validity(0, 0, 0, 0)
    for name in synth.TEST_MOTIONS:
        for seed in (0, 1, 2):
            m = synth.test_motion(name, seed, speed=speed, variability=variability)
            v = add(v, validity(m, mode, ps, d, seed))
    return v.f1


def speed(frames: int, kernels: list[str], repeat: int = 3) -> dict[str, float]:
    """Median frames/s of the paper mode and of the decoder on each kernel, taking turns."""
    rng = np.random.default_rng(0)
    x = np.cumsum(rng.normal(size=(frames, 2)), axis=0)
    ps = primimit.PrimitiveSet.default()
    rates: dict[str, list[float]] = {"paper": []} | {k: [] for k in kernels}
    for _ in range(repeat):
        for case in rates:
            mode, kernel = ("paper", "fast") if case == "paper" else ("decoder", case)
            t = time.perf_counter()
            primimit.classify(x, ps, mode=mode, threads=2, kernel=kernel)
            rates[case].append(frames / (time.perf_counter() - t))
    return {case: float(np.median(r)) for case, r in rates.items()}


def config_from(settings: list[str]) -> primimit.DecoderConfig:
    """The default ``DecoderConfig`` with ``FIELD=VALUE`` changes (a tuple as ``a,b``)."""
    fields = {f.name: f.type for f in dataclasses.fields(primimit.DecoderConfig)}
    changes: dict[str, Any] = {}
    for item in settings:
        name, _, value = item.partition("=")
        kind = fields.get(name)
        if kind == "int":
            changes[name] = int(value)
        elif kind == "tuple[float, float]":
            changes[name] = tuple(float(v) for v in value.split(","))
        else:
            changes[name] = float(value)
    return dataclasses.replace(primimit.DecoderConfig(), **changes)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--frames", type=int, default=100_000)
    parser.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE")
    parser.add_argument("--only", default="", help="run only the rows whose label contains this")
    parser.add_argument("--modes", default="paper,decoder", help="comma-separated modes")
    parser.add_argument(
        "--kernels",
        default="fast",
        help="comma-separated kernels the speed row times the decoder on (fast-scalar, ...)",
    )
    args = parser.parse_args()
    global CONFIG, MODES
    MODES = tuple(args.modes.split(","))
    CONFIG = config_from(args.set)
    print(f"decoder: {CONFIG}")
    ps = primimit.PrimitiveSet.default()
    rows = [("d = 0", {}), ("d = 5", {"d": 5.0})]
    rows += [(f"{s}x speed", {"speed": s}) for s in (0.5, 0.7, 1.4, 2.0)]
    tilted = dataclasses.replace(synth.Variability(), circle_tilt_rad=math.radians(60.0))
    uneven = dataclasses.replace(synth.Variability(), circle_speed_ratio=10.0)
    rows += [("circles tilted 60 degrees", {"variability": tilted})]
    rows += [("circle speed varying 10x", {"variability": uneven})]
    rows += [("d = 15", {"d": 15.0})]
    print("| six test motions pooled, seeds 0-2 | " + " | ".join(MODES) + " |")
    print("|---|" + "---|" * len(MODES))
    for label, kw in rows:
        if args.only not in label:
            continue
        cells = [f"{pooled(mode, ps, **kw):.3f}" for mode in MODES]
        print(f"| {label} | " + " | ".join(cells) + " |")
    training = synth.default_training_motion()
    cells = [f"{validity(training, mode, ps, 0.0, 0).f1:.3f}" for mode in MODES]
    print("| training motion, d = 0 | " + " | ".join(cells) + " |")
    kernels = args.kernels.split(",")
    rate = speed(args.frames, kernels)
    cells = [f"paper {rate['paper']:.3g} frames/s"]
    for kernel in kernels:
        name = "decoder" if kernel == "fast" else f"decoder ({kernel})"
        cells.append(
            f"{name} {rate[kernel]:.3g} frames/s, ratio {rate[kernel] / rate['paper']:.4f}"
        )
    print(f"speed, T = {args.frames}, N = 24, 2 threads: " + "; ".join(cells))


if __name__ == "__main__":
    main()
