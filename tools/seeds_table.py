"""Issue #7's synthetic goals over several performances, not only the table's seed 0.

``modes_table.py`` scores the training motion and the six test motions as the performer
draws them with seed 0. The performer varies amplitude, duration, curvature and jitter
from seed to seed (DESIGN.md section 5), so a rule tuned on seed 0 can hold there and fail
on the next performance. This scores both modes on the performances of ``--seeds``
(default 0 to 4), each at d = 0, d = 5 (distortion seeds 0, 1, 2), 0.7x and 1.4x, and
beyond the issue's speeds at 1.7x and 2x, the six test motions pooled, and the training
motion at d = 0; then the lowest and the pooled F1 over the seeds for each condition.

Run: ``python tools/seeds_table.py [--seeds 0 1 2 3 4]``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import primimit
from primimit import synth
from primimit.evaluate import Validity

sys.path.insert(0, str(Path(__file__).resolve().parent))
from modes_table import MODES, noisy_cells

CONDITIONS = {
    "d=0": (1.0, 0.0),
    "d=5": (1.0, 5.0),
    "0.7x": (0.7, 0.0),
    "1.4x": (1.4, 0.0),
    "1.7x": (1.7, 0.0),
    "2x": (2.0, 0.0),
}
EMPTY = Validity(0, 0, 0, 0)


def pooled_tests(seed: int, speed: float, level: float, ps: primimit.PrimitiveSet) -> dict:
    """Both modes' validity over the six test motions performed with ``seed``."""
    out = {mode: EMPTY for mode in MODES}
    for name in synth.TEST_MOTIONS:
        cell = noisy_cells(synth.test_motion(name, seed, speed=speed), level, ps)
        out = {mode: out[mode] + cell[mode] for mode in MODES}
    return out


def training(seed: int, ps: primimit.PrimitiveSet) -> dict:
    """Both modes' validity on the training motion performed with ``seed``, d = 0."""
    m = synth.default_training_motion() if seed == 0 else synth.training_motion(seed)
    return noisy_cells(m, 0.0, ps)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    args = parser.parse_args()
    ps = primimit.PrimitiveSet.default()
    columns = [*CONDITIONS, "training d=0"]
    cells: dict[str, dict[int, dict]] = {c: {} for c in columns}
    for seed in args.seeds:
        for cond, (speed, level) in CONDITIONS.items():
            cells[cond][seed] = pooled_tests(seed, speed, level, ps)
        cells["training d=0"][seed] = training(seed, ps)
    print("F1, paper / decoder; the test columns pool the six test motions")
    print("| performer seed | " + " | ".join(columns) + " |")
    print("|---|" + "---|" * len(columns))
    for seed in args.seeds:
        row = [" / ".join(f"{cells[c][seed][m].f1:.3f}" for m in MODES) for c in columns]
        print(f"| {seed} | " + " | ".join(row) + " |")
    lowest = [
        " / ".join(f"{min(cells[c][s][m].f1 for s in args.seeds):.3f}" for m in MODES)
        for c in columns
    ]
    print("| lowest | " + " | ".join(lowest) + " |")
    pooled = [
        " / ".join(f"{sum((cells[c][s][m] for s in args.seeds), EMPTY).f1:.3f}" for m in MODES)
        for c in columns
    ]
    print("| pooled | " + " | ".join(pooled) + " |")


if __name__ == "__main__":
    main()
