"""Wall time and peak memory of ``primimit demo`` (issue #5's goal: under 2 minutes).

Runs the installed command ``--repeat`` times in fresh processes (what a user runs after
``pip install .``), each into its own temporary folder, and prints every run, the median
wall time and the largest peak RSS of a run. The demo's time is absolute by its goal, so no
reference run is needed; the host is shared, so read the median, not one run.

Run: ``python tools/demo_time.py [--repeat 3]``.
"""

from __future__ import annotations

import argparse
import resource
import statistics
import subprocess
import sys
import tempfile
import time


def run_once() -> tuple[float, float]:
    """(wall seconds, peak RSS MiB) of one ``python -m primimit demo --quiet``."""
    with tempfile.TemporaryDirectory() as out:
        before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        started = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "primimit", "demo", "--quiet", "--out", out],
            check=True,
            stdout=subprocess.DEVNULL,
        )
        wall = time.perf_counter() - started
        # ru_maxrss of the children is the largest of any finished child (KiB on Linux)
        peak = max(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, before)
    return wall, peak / 1024.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    walls = []
    peak = 0.0
    for k in range(args.repeat):
        wall, rss = run_once()
        walls.append(wall)
        peak = max(peak, rss)
        print(f"run {k + 1}: {wall:.1f} s")
    print(
        f"primimit demo: median {statistics.median(walls):.1f} s of {args.repeat} runs, "
        f"peak RSS {peak:.0f} MiB (goal: < 120 s)"
    )


if __name__ == "__main__":
    main()
