"""Real-data sanity on the MSRC-12 Kinect subset (issue #6): per gesture, the share of
action-point tags inside or within 0.5 s of a valid segment, and the share of valid-segment
frames of each primitive kind.

The data is research-use only and never copied into the project: the script reads it from
``../shared/data/msrc12`` beside the repository (or ``--data``). Run:
``python tools/msrc12_table.py [--mode paper] [--json out.json]``.
"""

from __future__ import annotations

import argparse
import csv
import json
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

import numpy as np

import primimit
from primimit.pipeline import tracking_streams

DEFAULT_DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "msrc12"
KINDS = ("line", "circle", "arc", "idle", "none")


def gesture_names(data: Path) -> dict[str, str]:
    with (data / "sequences.csv").open() as handle:
        return {row["seq_name"]: row["gesture"] for row in csv.DictReader(handle)}


def measure(path: Path, primitives: primimit.PrimitiveSet, tolerance_s: float) -> dict[str, Any]:
    tracking = primimit.read_tracking(path)
    streams = tracking_streams(tracking)
    results = primimit.classify_body(streams.endpoints, primitives, nan="split")
    n = next(iter(streams.endpoints.values())).shape[0]
    covered = np.zeros(n, dtype=bool)
    kind_frames: Counter[str] = Counter()
    for c in results.values():
        labels = np.full(n, "none", dtype=object)
        for s in c.valid:
            labels[s.first_frame : s.last_frame + 1] = s.kind
            covered[s.first_frame : s.last_frame + 1] = True
        kind_frames.update(labels.tolist())
    cleaned, _ = primimit.clean(tracking)
    times = cleaned.timestamps_s
    tags = [a for a in cleaned.annotations if a.kind == "action_point"]
    pad = round(tolerance_s * streams.fps)
    hits = 0
    for tag in tags:
        frame = int(np.clip(np.searchsorted(times, tag.time_s), 0, n - 1))
        lo, hi = max(0, frame - pad), min(n, frame + pad + 1)
        hits += bool(covered[lo:hi].any())
    return {"tags": len(tags), "hits": hits, "kind_frames": dict(kind_frames)}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--data", type=Path, default=DEFAULT_DATA)
    parser.add_argument("--tolerance-s", type=float, default=0.5)
    parser.add_argument("--json")
    args = parser.parse_args()
    names = gesture_names(args.data)
    primitives = primimit.PrimitiveSet.default()
    per_gesture: dict[str, dict[str, Any]] = defaultdict(
        lambda: {"tags": 0, "hits": 0, "kind_frames": Counter()}
    )
    for path in sorted((args.data / "data").glob("*.csv")):
        out = measure(path, primitives, args.tolerance_s)
        g = per_gesture[names[path.stem]]
        g["tags"] += out["tags"]
        g["hits"] += out["hits"]
        g["kind_frames"].update(out["kind_frames"])
    print(f"| gesture | tags near a valid segment | {' | '.join(KINDS)} |")
    print("|---|---|" + "---|" * len(KINDS))
    table = {}
    for gesture in sorted(per_gesture, key=str.lower):
        g = per_gesture[gesture]
        total = sum(g["kind_frames"].values())
        shares = {k: g["kind_frames"].get(k, 0) / total for k in KINDS}
        table[gesture] = {"tags": g["tags"], "hits": g["hits"], "shares": shares}
        cells = " | ".join(f"{100 * shares[k]:.0f}%" for k in KINDS)
        near = f"{g['hits']}/{g['tags']} ({100 * g['hits'] / g['tags']:.0f}%)"
        print(f"| {gesture} | {near} | {cells} |")
    if args.json:
        Path(args.json).write_text(json.dumps(table, indent=1))


if __name__ == "__main__":
    main()
