"""The calibrated mode in 3-D: ``tests/test_pipeline_3d.py``'s motion with rests and noise.

Per arm the test's hand path (three lines and two circles in different planes and one line
off the axes, metres, minimum-jerk timing) with 15 still frames inserted before,
between and after the pieces, white noise of ``sigma`` metres on every coordinate (seeds
0, 1, 2), classified in both modes with the two 3-D sets of the test (derived from the
clean chained motion by Eq. 4; ``PrimitiveSet.geometric(n_dims=3)``). Segment validity as
in ``modes_table.py`` (DESIGN.md section 7), both arms and the seeds pooled. Then the
same with each stream and set turned by a random rotation (``--rotated``: the figures
must not change) and the time of a 10^5-frame 3-D stream (the motion tiled). Variants of
the motion (``tests/test_calibrated_3d.py``, ``rested_motion``): as in the test; each
circle twice round from half-way; six loops in three planes side by side, no rests.

Last, MSRC-12's goal gestures (skipped when ``../shared/data/msrc12`` is absent): frame
shares as in ``modes_table.py``, calibrated mode, both halves of the persons, with
``geometric()`` on the frontal projection and ``geometric(n_dims=3)`` on
``attend(projection="3d")`` (forward, left, up).

Run: ``python benches/python/table_3d.py [--rotated] [--skip-msrc] [--json out.json]``.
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
sys.path.insert(0, str(Path(__file__).resolve().parent))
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


def msrc() -> dict[str, dict[str, float]]:
    """Goal gestures' frame shares, 2-D frontal (geometric) and 3-D (geometric 3-D)."""
    from collections import Counter, defaultdict

    from modes_table import DATA, GOAL_GESTURES, TUNING, gestures

    from primimit.pipeline import tracking_streams

    if not DATA.exists():
        return {}
    names = gestures()
    sets = {
        "2d": primimit.PrimitiveSet.geometric(),
        "3d": primimit.PrimitiveSet.geometric(n_dims=3),
    }
    shares: dict[str, dict[str, Counter[str]]] = defaultdict(lambda: {k: Counter() for k in sets})
    for path in sorted((DATA / "data").glob("*.csv")):
        gesture = names[path.stem]
        if gesture not in GOAL_GESTURES:
            continue
        tracking = primimit.read_tracking(path)
        half = "p01+p03" if path.stem.endswith(TUNING) else "p11+p28"
        for dim, ps in sets.items():
            st = tracking_streams(tracking, projection="frontal" if dim == "2d" else "3d")
            n = next(iter(st.endpoints.values())).shape[0]
            for arm, x in st.endpoints.items():
                c = primimit.classify(x, ps, arm=arm, nan="split", mode="calibrated")
                labels = np.full(n, "none", dtype=object)
                if c.idle is not None:
                    labels[1:][c.idle] = "idle"
                for s in c.valid:
                    labels[s.first_frame : s.last_frame + 1] = s.kind
                for key in (gesture, f"{gesture} @ {half}"):
                    shares[key][dim].update(labels.tolist())
    out: dict[str, dict[str, float]] = {}
    print("\n| gesture | set | line | circle | arc | idle | none |\n|---|---|---|---|---|---|---|")
    for key in sorted(shares):
        for dim in sets:
            counts = shares[key][dim]
            total = sum(counts.values())
            row = {k: counts[k] / total for k in ("line", "circle", "arc", "idle", "none")}
            out[f"{key} {dim}"] = row
            cells = " | ".join(f"{100 * v:.1f}%" for v in row.values())
            print(f"| {key} | {dim} | {cells} |", flush=True)
    return out


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--json")
    parser.add_argument("--rotated", action="store_true")
    parser.add_argument("--skip-msrc", action="store_true")
    args = parser.parse_args()
    print("| set, noise, mode | P | R | F1 |\n|---|---|---|---|")
    out = {
        "table": {v: table(args.rotated, v) for v in VARIANTS},
        "seconds_1e5": speed(),
        "msrc": {} if args.skip_msrc else msrc(),
    }
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
