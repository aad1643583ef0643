"""``primimit live --replay`` against ``primimit classify --classifier decoder``, end to end.

Each recording is classified twice through the command line, as a user would: the batch
(`primimit classify --classifier decoder --json`: cleaned, attended on the whole recording,
decoded with the whole run's noise floor and extent) and the live path (`primimit live
--replay --json`: each frame a line, cleaned as it comes, the body frame and the decoder's
floor and extent from the warm-ups, decided with the default lag and beam). A batch valid
segment is reproduced when the live run has a valid segment of the same arm and description
whose first and last frames are within ``--frames`` frames of its own (compared by time:
the two runs number frames from different starts). Prints the share reproduced and the live
decisions' latency, per source and pooled.

Run: ``python tools/live_replay.py [--msrc N] [--synthetic] [--frames 2] [--warmup-s 3]
[--batch-extent]`` (docs/live.md).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

import primimit
from primimit import synth
from primimit.io import Tracking
from primimit.pipeline import streams_from_file

sys.path.insert(0, str(Path(__file__).resolve().parent))
from live_stream import _extent as body_extent  # classify_body's extent, as there

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "msrc12" / "data"

Segment = tuple[str, str, float, float]  # arm, name, first and last frame's time (s)


def _cli(*args: str) -> str:
    done = subprocess.run(
        [sys.executable, "-m", "primimit", *args], capture_output=True, text=True, check=False
    )
    if done.returncode:
        raise SystemExit(f"primimit {' '.join(args)}: {done.stderr.strip()}")
    return done.stdout


def batch(path: Path, out: Path) -> list[Segment]:
    """The batch decoder's valid segments, timed on the recording's clock."""
    _cli("classify", str(path), "--classifier", "decoder", "--json", str(out), "--quiet")
    doc = json.loads(out.read_text(encoding="utf-8"))
    # a recording's frames carry their times; a synthetic motion's start at 0
    n = max(stream["n_frames"] for stream in doc["streams"].values())
    times = doc.get("timestamps_s") or [k / doc["fps"] for k in range(n)]
    return [
        (arm, s["name"], times[s["first_frame"]], times[s["last_frame"]])
        for arm, stream in doc["streams"].items()
        for s in stream["segments"]
        if s["valid"]
    ]


def batch_extent(path: Path, tracking: Tracking) -> float:
    """The extent the batch reads the recording at, in the input's units.

    `classify_body`'s, times the streams' unit (a shoulder width, or 1 for a synthetic
    motion).
    """
    streams = streams_from_file(path)
    scale = 1.0
    if streams.units == "shoulder_width":
        scale = primimit.attend(primimit.clean(tracking)[0]).scale
    return body_extent(streams.endpoints) * scale


def live(
    path: Path, tracking: Tracking, extent: float | None, warmup_s: float
) -> tuple[list[Segment], list[float]]:
    """The live run's valid segments (timed from the first frame's time) and latencies."""
    t0, rate = float(tracking.timestamps_s[0]), float(tracking.fps)
    given = () if extent is None else ("--extent", repr(extent))
    warmup = ("--warmup-s", repr(warmup_s))
    lines = _cli("live", "--replay", str(path), "--json", *warmup, *given).splitlines()
    docs = [json.loads(line) for line in lines]
    segments = [
        (d["arm"], d["name"], t0 + d["first_frame"] / rate, t0 + d["last_frame"] / rate)
        for d in docs
        if d["valid"]
    ]
    return segments, [d["latency_s"] for d in docs]


def reproduced(truth: list[Segment], found: list[Segment], tolerance_s: float) -> int:
    """How many of ``truth`` have a segment in ``found`` of the same arm and name, both ends
    within the tolerance."""
    return sum(
        any(
            f[:2] == t[:2] and abs(f[2] - t[2]) <= tolerance_s and abs(f[3] - t[3]) <= tolerance_s
            for f in found
        )
        for t in truth
    )


def main() -> None:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--msrc", type=int, default=48, help="the first N MSRC-12 recordings")
    parser.add_argument("--synthetic", action="store_true", help="the six test motions too")
    parser.add_argument("--frames", type=int, default=2, help="boundary tolerance, frames")
    parser.add_argument("--warmup-s", type=float, default=3.0, help="live --warmup-s")
    parser.add_argument(
        "--batch-extent",
        action="store_true",
        help="give the live run the batch's extent (--extent) instead of its warm-up's",
    )
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        sources: list[tuple[str, list[Path]]] = []
        if args.synthetic:
            motions = [
                synth.test_motion(name, seed=0).save(Path(tmp) / f"{name}.npz")
                for name in synth.TEST_MOTIONS
            ]
            sources.append(("synthetic", [Path(m) for m in motions]))
        if args.msrc:
            sources.append(("MSRC-12", sorted(DATA.glob("*.csv"))[: args.msrc]))
        pooled = [0, 0]
        for label, paths in sources:
            hits = total = 0
            latencies: list[float] = []
            for path in paths:
                tracking = primimit.read_tracking(path)
                truth = batch(path, Path(tmp) / "batch.json")
                extent = batch_extent(path, tracking) if args.batch_extent else None
                found, lat = live(path, tracking, extent, args.warmup_s)
                hits += reproduced(truth, found, (args.frames + 0.5) / tracking.fps)
                total += len(truth)
                latencies += lat
            pooled[0] += hits
            pooled[1] += total
            q = np.percentile(latencies, [50, 95]) if latencies else [np.nan, np.nan]
            print(
                f"{label}: {len(paths)} recordings, {hits} of {total} batch segments "
                f"reproduced ({100 * hits / max(total, 1):.1f} %), latency median "
                f"{q[0]:.2f} s, p95 {q[1]:.2f} s"
            )
        print(f"pooled: {100 * pooled[0] / max(pooled[1], 1):.1f} % of {pooled[1]}")


if __name__ == "__main__":
    main()
