"""The calibrated mode in 3-D: ``tests/test_pipeline_3d.py``'s motion with rests and noise.

Per arm the test's hand path (three lines and two circles in different planes and one line
off the axes, metres, minimum-jerk timing) with 15 still frames inserted before,
between and after the pieces, white noise of ``sigma`` metres on every coordinate (seeds
0, 1, 2), classified in both modes with the two 3-D sets of the test (derived from the
clean chained motion by Eq. 4; ``PrimitiveSet.geometric(n_dims=3)``). Segment validity as
in ``modes_table.py`` (DESIGN.md section 7), both arms and the seeds pooled. Then the
same with each stream and set turned by a random rotation (``--rotated``: the figures
must not change) and the time of a 10^5-frame 3-D stream (the motion tiled).

Run: ``python benches/python/table_3d.py [--json out.json]``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

import primimit
from primimit.evaluate import Validity, segment_validity

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests"))
from test_calibrated_3d import VARIANTS, rested_motion
from test_pipeline_3d import ARMS

SIGMAS = (0.0, 0.003, 0.006, 0.01, 0.02)


def rotation(seed: int) -> np.ndarray:
    q, r = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] *= -1.0
    return q


def turned(ps: primimit.PrimitiveSet, rot: np.ndarray) -> primimit.PrimitiveSet:
    return primimit.PrimitiveSet.from_arrays(
        [g @ rot.T for g in ps.gradients], names=ps.names, kinds=ps.kinds, arms=ps.arms
    )


def table(rotated: bool, variant: str) -> dict[str, Any]:
    from test_pipeline_3d import hand_motion

    clean, clean_truth = hand_motion()
    derived = primimit.PrimitiveSet.from_segments(
        clean, [row for arm in ARMS for row in clean_truth[arm]]
    )
    sets = {"derived": derived, "geometric": primimit.PrimitiveSet.geometric(n_dims=3)}
    paths, truth = rested_motion(variant)
    out: dict[str, Any] = {}
    for set_name, ps in sets.items():
        for sigma in SIGMAS:
            for mode in ("paper", "calibrated"):
                v = Validity(0, 0, 0, 0)
                for seed in (0, 1, 2) if sigma else (0,):
                    rot = rotation(seed + 10) if rotated else np.eye(3)
                    rps = turned(ps, rot) if rotated else ps
                    rng = np.random.default_rng(seed)
                    for arm in ARMS:
                        x = paths[arm] + rng.normal(0.0, sigma, paths[arm].shape)
                        c = primimit.classify(x @ rot.T, rps, arm=arm, mode=mode)
                        v = v + segment_validity(c.valid, truth[arm])
                key = f"{variant}, {set_name}, sigma={sigma:g} m, {mode}"
                out[key] = [v.precision, v.recall, v.f1]
                print(f"| {key} | {v.precision:.2f} | {v.recall:.2f} | {v.f1:.3f} |", flush=True)
    return out


def speed() -> float:
    paths, _ = rested_motion()
    x = np.tile(np.diff(paths["right"], axis=0), (1 + 100_000 // len(paths["right"]), 1))
    x = np.cumsum(x[:100_000], axis=0) + np.random.default_rng(0).normal(0, 0.001, (100_000, 3))
    ps = primimit.PrimitiveSet.geometric(n_dims=3)
    best = np.inf
    for _ in range(3):
        t = time.perf_counter()
        primimit.classify(x, ps, mode="calibrated")
        best = min(best, time.perf_counter() - t)
    print(f"10^5-frame 3-D stream (geometric set): {best:.2f} s (best of 3)")
    return best


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--json")
    parser.add_argument("--rotated", action="store_true")
    args = parser.parse_args()
    print("| set, noise, mode | P | R | F1 |\n|---|---|---|---|")
    out = {
        "table": {v: table(args.rotated, v) for v in VARIANTS},
        "seconds_1e5": speed(),
    }
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
