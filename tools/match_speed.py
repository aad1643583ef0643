"""Issue #20's ``match`` row: description comparisons per second, 45-frame 2-D gestures.

N seeded gestures (lines, arcs and circles of random size, direction and phase, minimum-jerk
timing, 1 px jitter), 45 frames each, in pixels. In the same run, the modes taking turns,
median of ``--repeat`` runs each:

- dtaidistance: ``dtw_ndim.distance_matrix_fast(gestures, window=5, parallel=True)`` on the
  positions, N (N - 1) / 2 comparisons per call (dtaidistance is a dev tool here, never a
  dependency of primimit: ``pip install dtaidistance``);
- primimit: every gesture against all N as descriptions (``PrimitiveSet.from_arrays`` of
  their gradients), N^2 comparisons, once as N ``match`` calls and once as one
  ``match_many`` call, in ``mode="dtw"`` (unbanded) and ``mode="calibrated"`` (band
  ``max(1, length // 16)``), at the default ``length=32`` and at ``length=44`` (each
  gesture's own number of gradients).

Prints the CPU (``lscpu``), the commit and the table; ``--json`` writes the figures.

Run: ``python tools/match_speed.py [--n 180] [--repeat 5] [--json out.json]``.
"""

from __future__ import annotations

import argparse
import functools
import json
import subprocess
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

import primimit
from primimit.matching import match_many

FRAMES = 45


def gestures(n: int, seed: int) -> list[np.ndarray]:
    """``n`` seeded 2-D gestures of ``FRAMES`` frames, in pixels."""
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 1.0, FRAMES)
    s = 10 * s**3 - 15 * s**4 + 6 * s**5  # minimum jerk
    out = []
    for _ in range(n):
        kind = rng.integers(3)
        size = rng.uniform(40.0, 120.0)
        phase = rng.uniform(0.0, 2 * np.pi)
        if kind == 0:
            path = np.outer(s, [np.cos(phase), np.sin(phase)]) * size
        else:
            sweep = 2 * np.pi if kind == 1 else rng.uniform(0.5, 1.5) * np.pi
            sweep *= rng.choice([-1.0, 1.0])
            angle = phase + sweep * s
            path = size / 2 * np.column_stack([np.cos(angle), np.sin(angle)])
        out.append(path + rng.normal(0.0, 1.0, path.shape))
    return out


def calls(
    series: list[np.ndarray], ps: primimit.PrimitiveSet, mode: str, length: int
) -> list[primimit.Match]:
    """One ``match`` call per gesture."""
    return [primimit.match(g, ps, mode=mode, length=length) for g in series]


def timed(run: Callable[[], object]) -> float:
    start = time.perf_counter()
    run()
    return time.perf_counter() - start


def machine() -> dict[str, str]:
    lscpu = subprocess.run(["lscpu"], capture_output=True, text=True, check=False).stdout
    fields = dict(line.split(":", 1) for line in lscpu.splitlines() if ":" in line)
    repo = Path(__file__).resolve().parents[1]
    commit = subprocess.run(
        ["git", "-C", str(repo), "rev-parse", "--short", "HEAD"],
        capture_output=True,
        text=True,
        check=False,
    ).stdout.strip()
    return {
        "cpu": fields.get("Model name", "?").strip(),
        "cpus": fields.get("CPU(s)", "?").strip(),
        "commit": commit,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=180, help="gestures (default 180)")
    parser.add_argument("--repeat", type=int, default=5, help="runs per row (median)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", type=Path, help="write the figures here")
    args = parser.parse_args()
    from dtaidistance import dtw_ndim  # type: ignore[import-untyped]

    info = machine()
    print(f"CPU: {info['cpu']} ({info['cpus']} CPUs), commit {info['commit']}")
    series = gestures(args.n, args.seed)
    ps = primimit.PrimitiveSet.from_arrays([primimit.encode(g) for g in series])
    n = args.n
    rows: list[tuple[str, Callable[[], object], int]] = [
        (
            "dtaidistance distance_matrix_fast, window=5, parallel",
            lambda: dtw_ndim.distance_matrix_fast(series, window=5, parallel=True),
            n * (n - 1) // 2,
        )
    ]
    for mode in ("dtw", "calibrated"):
        for length in (32, FRAMES - 1):
            one = functools.partial(calls, series, ps, mode, length)
            many = functools.partial(match_many, series, ps, mode=mode, length=length)
            rows.append((f"primimit match, mode={mode!r}, length={length}, {n} calls", one, n * n))
            rows.append(
                (f"primimit match_many, mode={mode!r}, length={length}, one call", many, n * n)
            )
    for _, run, _ in rows:  # warm up: thread pools, caches
        run()
    # the rows take turns, so that load from other work spreads over all of them
    times: list[list[float]] = [[] for _ in rows]
    for _ in range(args.repeat):
        for k, (_, run, _) in enumerate(rows):
            times[k].append(timed(run))
    reference = n * (n - 1) / 2 / float(np.median(times[0]))
    results: list[dict[str, Any]] = []
    print(f"{n} gestures of {FRAMES} frames, median of {args.repeat}")
    print(f"{'row':<66} {'comparisons/s':>14} {'vs dtaidistance':>16}")
    for (name, _, comparisons), seconds in zip(rows, times, strict=True):
        rate = comparisons / float(np.median(seconds))
        results.append({"row": name, "comparisons_per_s": rate, "ratio": rate / reference})
        print(f"{name:<66} {rate:>14.3g} {rate / reference:>15.2f}x")
    if args.json is not None:
        args.json.write_text(json.dumps({"machine": info, "n": n, "rows": results}, indent=2))


if __name__ == "__main__":
    main()
