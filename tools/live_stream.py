"""Issue 24's goals table for ``primimit.Stream``, in one command.

``python tools/live_stream.py`` (``--msrc N`` recordings of the shared MSRC-12
set, 8 by default, 0 for none; ``--rss-frames`` for the memory run). On the six synthetic
test motions (seed 0) and the MSRC-12 recordings, both hands, each stream is decoded by
the batch decoder (``classify(..., mode="decoder")``) and live at the default config:

- decision latency: frames from a segment's last frame to the frame at which it was final
  (segments the final flush decided, or that ended in the warm-up, left out);
- segments identical to the batch's (same description, same first and last frame), and
  within 2 frames at both ends, with the floor given (the lag alone) and with the floor
  measured on the warm-up (the default);
- throughput at 1 frame per ``push`` and 1,000 frames per ``push``, against the batch;
- RSS over a stream of ``--rss-frames`` frames (the synthetic motions back to back).

The extent is the body's (the largest of the two hands' robust extents, what
``classify_body`` takes), given to both.
"""

from __future__ import annotations

import argparse
import platform
import subprocess
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

import primimit
from primimit import PrimitiveSet, Stream, StreamConfig, synth
from primimit.pipeline import tracking_streams

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "msrc12"


def _extent(hands: dict[str, np.ndarray]) -> float:
    ranges = []
    for x in hands.values():
        finite = x[np.all(np.isfinite(x), axis=1)]
        if len(finite):
            hi, lo = np.percentile(finite, [98.0, 2.0], axis=0)
            ranges.append(float(np.max(hi - lo)))
    return max(ranges)


def _recordings(n_msrc: int) -> list[tuple[str, dict[str, np.ndarray], float]]:
    out = []
    for name in synth.TEST_MOTIONS:
        m = synth.test_motion(name, seed=0)
        out.append((name, dict(m.endpoints), float(m.fps)))
    if n_msrc and DATA.exists():
        for path in sorted((DATA / "data").glob("*.csv"))[:n_msrc]:
            st = tracking_streams(primimit.read_tracking(path))
            out.append((path.stem, dict(st.endpoints), float(st.fps)))
    return out


def _key(s: primimit.Segment) -> tuple[int, int, int]:
    return (s.index, s.first_frame, s.last_frame)


def _matched(live: list[primimit.Segment], batch: Sequence[primimit.Segment]) -> tuple[int, int]:
    """Live segments identical to a batch one, and within 2 frames at both ends."""
    exact = {_key(s) for s in batch}
    same = sum(_key(s) in exact for s in live)
    near = sum(
        any(
            b.index == s.index
            and abs(b.first_frame - s.first_frame) <= 2
            and abs(b.last_frame - s.last_frame) <= 2
            for b in batch
        )
        for s in live
    )
    return same, near


CONFIG = StreamConfig()


def _live(
    x: np.ndarray, fps: float, extent: float, floor: float | None, chunk: int
) -> tuple[list[primimit.Decision], int]:
    stream = Stream(PrimitiveSet.default(), config=CONFIG, fps=fps, extent=extent, floor=floor)
    decisions: list[primimit.Decision] = []
    for a in range(0, len(x), chunk):
        decisions += stream.push_decisions(x[a : a + chunk])
    flushed = len(decisions)
    decisions += stream.flush_decisions()
    return decisions, flushed


def equivalence_and_latency(n_msrc: int) -> None:
    config = CONFIG
    latencies: dict[str, list[float]] = {"synthetic": [], "msrc": []}
    counts = {"lag alone": [0, 0, 0], "default": [0, 0, 0]}
    for name, hands, fps in _recordings(n_msrc):
        extent = _extent(hands)
        source = "synthetic" if name in synth.TEST_MOTIONS else "msrc"
        warmup = int(np.ceil(config.warmup_s * fps))
        for arm, x in hands.items():
            batch = primimit.classify(
                x, PrimitiveSet.default(), mode="decoder", extent=extent, nan="split"
            )
            assert batch.decoding is not None
            floor = float(batch.decoding.runs["floor"][0])
            for label, given in (("lag alone", floor), ("default", None)):
                decisions, flushed = _live(x, fps, extent, given, 1000)
                live = [d.segment for d in decisions]
                same, near = _matched(live, batch.segments)
                counts[label][0] += same
                counts[label][1] += near
                counts[label][2] += max(len(live), len(batch.segments))
                if label == "default":
                    latencies[source] += [
                        (d.decided_frame - d.segment.last_frame) / fps
                        for d in decisions[:flushed]
                        if d.segment.last_frame >= warmup
                    ]
            del arm
    print("| decision latency, s | median | 95th percentile | segments |")
    print("|---|---|---|---|")
    for source, values in latencies.items():
        if values:
            v = np.asarray(values)
            print(f"| {source} | {np.median(v):.2f} | {np.percentile(v, 95):.2f} | {len(v)} |")
    print()
    print("| default lag, segments vs the batch's | identical | within 2 frames | of |")
    print("|---|---|---|---|")
    for label, (same, near, total) in counts.items():
        print(
            f"| floor {'given' if label == 'lag alone' else 'from the warm-up'} "
            f"| {100 * same / total:.1f} % | {100 * near / total:.1f} % | {total} |"
        )


def throughput() -> None:
    m = synth.test_motion("arm_waves", seed=0)
    x = np.nan_to_num(np.tile(m.endpoints["right"], (10, 1)), nan=160.0)[:3000]
    extent, fps = _extent({"right": x}), float(m.fps)
    ps = PrimitiveSet.default()
    start = time.perf_counter()
    primimit.classify(x, ps, mode="decoder", extent=extent)
    batch = len(x) / (time.perf_counter() - start)
    rates = {}
    for chunk in (1000, 1):
        start = time.perf_counter()
        _live(x, fps, extent, None, chunk)
        rates[chunk] = len(x) / (time.perf_counter() - start)
    print()
    print(f"| throughput ({len(x)} frames), frames/s | value | against the batch |")
    print("|---|---|---|")
    print(f"| batch decoder | {batch:,.0f} | 1.00x |")
    for chunk, rate in rates.items():
        print(
            f"| {chunk} frame{'s' if chunk > 1 else ''} per push "
            f"| {rate:,.0f} | {rate / batch:.2f}x |"
        )


def _rss_mib() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def memory(n_frames: int) -> None:
    parts = [synth.test_motion(name, seed=0).endpoints["right"] for name in synth.TEST_MOTIONS]
    one = np.concatenate(parts)
    x = np.tile(one, (n_frames // len(one) + 1, 1))[:n_frames]
    fps = 30.0
    stream = Stream(PrimitiveSet.default(), config=CONFIG, fps=fps, extent=_extent({"right": one}))
    minute, peak, n_segments = float("nan"), 0.0, 0
    start = time.perf_counter()
    for a in range(0, n_frames, 1000):
        n_segments += len(stream.push(x[a : a + 1000]))
        rss = _rss_mib()
        if a + 1000 >= 60 * fps and np.isnan(minute):
            minute = rss
        peak = max(peak, rss)
    n_segments += len(stream.flush())
    took = time.perf_counter() - start
    print()
    print(
        f"| memory over {n_frames:,} frames ({n_frames / fps / 60:.0f} min at 30 fps) | RSS, MiB |"
    )
    print("|---|---|")
    print(f"| after the first minute | {minute:.1f} |")
    print(f"| peak | {peak:.1f} |")
    print(f"| growth after the first minute | {peak - minute:.1f} |")
    print(f"({n_segments} segments, {took:.0f} s)")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--msrc", type=int, default=8, help="MSRC-12 recordings (0: none)")
    parser.add_argument("--rss-frames", type=int, default=108_000)
    parser.add_argument("--beam", type=float, help="StreamConfig.beam (default: its default)")
    parser.add_argument("--max-lag-s", type=float, help="StreamConfig.max_lag_s")
    parser.add_argument("--warmup-s", type=float, help="StreamConfig.warmup_s")
    parser.add_argument("--skip", default="", help="comma-separated: throughput,memory")
    args = parser.parse_args()
    global CONFIG
    fields = {"beam": args.beam, "max_lag_s": args.max_lag_s, "warmup_s": args.warmup_s}
    CONFIG = StreamConfig(**{k: v for k, v in fields.items() if v is not None})
    cpu = subprocess.run(["lscpu"], capture_output=True, text=True, check=False).stdout
    model = next(
        (ln.split(":", 1)[1].strip() for ln in cpu.splitlines() if ln.startswith("Model name")),
        platform.processor(),
    )
    print(f"CPU: {model}; primimit {primimit.__version__}; {CONFIG}")
    print()
    equivalence_and_latency(args.msrc)
    if "throughput" not in args.skip:
        throughput()
    if "memory" not in args.skip:
        memory(args.rss_frames)


if __name__ == "__main__":
    main()
