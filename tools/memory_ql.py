"""Peak resident memory of the Q/L mode on a long stream (issue #2: T = 10^7 frames must stay
below 1 GiB; the N x T float64 response matrix alone would be 1.9 GB).

Run: ``python tools/memory_ql.py [--frames 10000000]``. Prints the peak RSS of a
fresh process before and after the call, and what the inputs themselves take.
"""

from __future__ import annotations

import argparse
import resource

import numpy as np

import primimit


def peak_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # Linux: KiB


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--frames", type=int, default=10_000_000)
    args = parser.parse_args()
    ps = primimit.PrimitiveSet.default()
    rng = np.random.default_rng(0)
    heading = np.cumsum(rng.normal(0.0, 0.3, args.frames))
    trajectory = np.cumsum(np.column_stack([np.cos(heading), np.sin(heading)]), axis=0)
    del heading
    before = peak_mib()
    winner = primimit.respond(trajectory, ps)
    after = peak_mib()
    matrix_gib = len(ps) * (args.frames - 1) * 8 / 2**30
    print(
        f"T = {args.frames}, N = {len(ps)}: peak RSS {before:.0f} MiB before the call"
        f" (trajectory {trajectory.nbytes / 2**20:.0f} MiB), {after:.0f} MiB after;"
        f" Q and L {(winner.best.nbytes + winner.best_response.nbytes) / 2**20:.0f} MiB;"
        f" the full R would need {matrix_gib:.2f} GiB"
    )


if __name__ == "__main__":
    main()
