"""Issue #2's speed table: the response kernel against its peers, in one run.

T = 10^6 gradient frames, N = 24 descriptions of lengths 15..60 (seeded), d = 2, Q and L
output. Prints frames per second (median of several runs) for

- primimit's fast kernel on 2 threads and on 1, in Q/L mode and with R returned;
- primimit's direct kernel;
- the numpy oracle (tests/oracle.py), timed on a slice (its rate does not depend on T);
- the best numpy formulation a user would write: one im2col matrix product per block;
- ``stumpy.mass(..., normalize=False)`` summed over the dimensions (if stumpy imports);
- the compute limit: this bench's FLOP count 2 d sum_i l_i (T - l_i) divided by numpy's
  measured float64 matrix-product rate on 2 threads;
- the fast kernel forced onto each instruction set this CPU runs (``kernel="fast-<set>"``),
  each against the compute limit.

The fast Q/L row on 2 threads and numpy's GEMM are timed in turns, so a busy host slows
both alike; the CPU model and its SIMD flags head the output.

Run: ``python tools/response_table.py [--frames 1000000] [--repeat 5]``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

import primimit
from primimit import _core

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import oracle


def inputs(frames: int, seed: int = 7) -> tuple[np.ndarray, primimit.PrimitiveSet]:
    rng = np.random.default_rng(seed)

    def path(n: int) -> np.ndarray:
        heading = np.cumsum(rng.normal(0.0, 0.3, n))
        steps = np.column_stack([np.cos(heading), np.sin(heading)]) * 2.0
        steps += rng.normal(0.0, 0.3, (n, 2))
        return np.vstack([np.zeros((1, 2)), np.cumsum(steps, axis=0)])

    trajectory = path(frames)
    source = path(4000)
    lengths = rng.integers(15, 61, 24)
    gradients = [
        primimit.encode(source[i * 150 : i * 150 + int(length) + 1])
        for i, length in enumerate(lengths)
    ]
    return trajectory, primimit.PrimitiveSet.from_arrays(gradients)


def median_time(call: Callable[[], Any], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def im2col_best(
    gradients: np.ndarray, descriptions: list[np.ndarray], block: int = 65536
) -> tuple[np.ndarray, np.ndarray]:
    """Q, L by one zero-padded im2col GEMM per block of window starts."""
    n, d = gradients.shape
    lengths = np.array([p.shape[0] for p in descriptions])
    width = int(lengths.max())
    padded = np.zeros((width * d, len(descriptions)))
    for i, p in enumerate(descriptions):
        padded[: p.size, i] = p.ravel()
    energy_p = np.array([float(np.sum(p**2)) for p in descriptions])
    stream = np.vstack([gradients, np.zeros((width, d))])
    prefix = np.concatenate([[0.0], np.cumsum(np.sum(stream**2, axis=1))])
    windows = sliding_window_view(stream, (width, d))[:, 0].reshape(
        stream.shape[0] - width + 1, width * d
    )
    best = np.empty(n, dtype=np.int64)
    response = np.empty(n)
    for t0 in range(0, n, block):
        t = np.arange(t0, min(n, t0 + block))
        corr = windows[t] @ padded
        window_energy = prefix[t[:, None] + lengths[None, :]] - prefix[t[:, None]]
        dist2 = np.maximum(window_energy + energy_p - 2 * corr, 0.0)
        r = lengths / np.maximum(np.sqrt(dist2), 1e-9)
        r[t[:, None] + lengths[None, :] > n] = 0.0
        best[t] = np.argmax(r, axis=1)
        response[t] = r[np.arange(len(t)), best[t]]
    return best, response


def stumpy_mass(gradients: np.ndarray, descriptions: list[np.ndarray]) -> np.ndarray:
    import stumpy

    n = gradients.shape[0]
    r = np.zeros((len(descriptions), n))
    for i, p in enumerate(descriptions):
        dist2 = sum(
            stumpy.mass(p[:, k], gradients[:, k], normalize=False) ** 2 for k in range(p.shape[1])
        )
        r[i, : dist2.shape[0]] = p.shape[0] / np.maximum(np.sqrt(dist2), 1e-9)
    return r.argmax(axis=0)


def in_turns(calls: list[Callable[[], Any]], repeat: int) -> list[float]:
    """Median seconds of each call, the calls taking turns (after one warm-up each).

    Each call is followed by a pause: OpenBLAS's threads spin for a while after a product
    returns, and would otherwise take the second core from the call after it.
    """
    times: list[list[float]] = [[] for _ in calls]
    for call in calls:
        call()
    for _ in range(repeat):
        for call, spent in zip(calls, times, strict=True):
            time.sleep(0.3)
            start = time.perf_counter()
            call()
            spent.append(time.perf_counter() - start)
    return [statistics.median(spent) for spent in times]


def gemm() -> Callable[[], Any]:
    """numpy's float64 2048 x 2048 matrix product (2 * 2048^3 FLOPs)."""
    a = np.random.default_rng(0).random((2048, 2048))
    b = np.random.default_rng(1).random((2048, 2048))
    return lambda: a @ b


def cpu() -> str:
    """The CPU model and its SIMD flags, from /proc/cpuinfo (Linux) or `platform`."""
    import platform

    model, flags = platform.processor() or platform.machine(), set()
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        text = ""
    for line in text.splitlines():
        key, _, value = line.partition(":")
        if key.strip() == "model name":
            model = value.strip()
        elif key.strip() in ("flags", "Features"):
            flags = set(value.split())
    simd = ("avx", "avx2", "fma", "avx512f", "avx512dq", "avx512bw", "avx512vl", "neon", "asimd")
    shown = " ".join(f for f in simd if f in flags) or "none listed"
    return f"{model} ({os.cpu_count()} cores; SIMD flags: {shown})"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--frames", type=int, default=1_000_000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--json", help="also write the figures here")
    args = parser.parse_args()
    trajectory, ps = inputs(args.frames)
    n = args.frames
    gradients = primimit.encode(trajectory)
    descriptions = ps.gradients
    rows: dict[str, float] = {}

    def rate(
        name: str, call: Callable[[], Any], frames: int = n, repeat: int = args.repeat
    ) -> None:
        call()  # warm-up (thread pools, JIT)
        rows[name] = frames / median_time(call, repeat)
        print(f"{name:<44}{rows[name]:>14.4g} frames/s", flush=True)

    print(cpu())
    print(
        f"T = {n} frames, N = {len(ps)}, lengths {min(ps.lengths)}..{max(ps.lengths)}, d = 2;"
        f" instruction sets this CPU runs: {', '.join(_core.instruction_sets())}"
    )
    flops = 2 * 2 * sum(length * (n - length) for length in ps.lengths)
    fast_s, gemm_s = in_turns(
        [lambda: primimit.respond(trajectory, ps, threads=2), gemm()], args.repeat
    )
    limit = n / (flops / (2 * 2048**3 / gemm_s))
    rows["primimit fast, Q/L, 2 threads"] = n / fast_s
    print(f"{'primimit fast, Q/L, 2 threads':<44}{n / fast_s:>14.4g} frames/s", flush=True)
    rate("primimit fast, Q/L, 1 thread", lambda: primimit.respond(trajectory, ps, threads=1))
    for isa in _core.instruction_sets():
        rate(
            f"primimit fast-{isa}, Q/L, 2 threads",
            lambda isa=isa: primimit.respond(trajectory, ps, threads=2, kernel=f"fast-{isa}"),
            n if isa != "scalar" else n // 10,
            args.repeat if isa != "scalar" else 1,
        )
    rate(
        "primimit fast, R + Q/L, 2 threads",
        lambda: primimit.respond(trajectory, ps, threads=2, keep_responses=True),
    )
    rate("primimit classify (Q/L + segments), 2 thr.", lambda: primimit.classify(trajectory, ps))
    small = trajectory[:10_001]
    rate(
        "primimit fast, Q/L, 2 threads, T = 10^4",
        lambda: primimit.respond(small, ps, threads=2),
        10_000,
        50,
    )
    rate(
        "primimit direct, Q/L, 2 threads",
        lambda: primimit.respond(trajectory, ps, threads=2, kernel="direct"),
        n,
        1,
    )
    rate("im2col matrix product (numpy)", lambda: im2col_best(gradients, descriptions), n, 3)
    cut = 2000
    rate(
        "numpy oracle (tests/oracle.py)",
        lambda: oracle.best(oracle.responses(gradients[:cut], descriptions)[0]),
        cut,
        1,
    )
    try:
        import stumpy  # noqa: F401

        part = min(n, 200_000)
        rate(
            "stumpy.mass(normalize=False), summed over d",
            lambda: stumpy_mass(gradients[:part], descriptions),
            part,
            1,
        )
    except ImportError:
        print("stumpy not installed: skipped")
    rows["compute limit (FLOPs / numpy GEMM rate)"] = limit
    print(f"{'compute limit (FLOPs / numpy GEMM rate)':<44}{limit:>14.4g} frames/s")
    print(
        f"  (numpy GEMM, 2 threads, in turns with the first row:"
        f" {2 * 2048**3 / gemm_s:.4g} FLOP/s)"
    )
    for isa in _core.instruction_sets():
        path = rows[f"primimit fast-{isa}, Q/L, 2 threads"]
        print(f"fast-{isa} Q/L, 2 threads, vs compute limit: {path / limit:.2f}x")
    fast = rows["primimit fast, Q/L, 2 threads"]
    print(
        f"\nfast Q/L vs compute limit: {fast / limit:.2f}x; vs im2col:"
        f" {fast / rows['im2col matrix product (numpy)']:.1f}x",
        end="",
    )
    if "stumpy.mass(normalize=False), summed over d" in rows:
        print(f"; vs stumpy: {fast / rows['stumpy.mass(normalize=False), summed over d']:.0f}x")
    else:
        print()
    assert np.array_equal(
        im2col_best(gradients[:5000], descriptions)[0][:4000],
        primimit.classify(trajectory[:5001], ps).best[:4000],
    ), "the im2col peer must agree with primimit"
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
