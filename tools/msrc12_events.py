"""The MSRC-12 takes against their own action points (issue 21), with `evaluate_events`.

For each of the 48 shared takes, as ``primimit evaluate TAKE.csv --expect KIND`` measures
it: per action point the kind of the valid segment covering it on either hand and the
distance to the nearest segment boundary (the nearer hand); per take the share of action
points covered by the gesture's expected kind and the runs of that kind found against the
points tagged. Printed per gesture as the markdown table of docs/evaluation.md.

The data is research-use only and never copied into the project: the script reads it from
``../shared/data/msrc12`` beside the repository (or ``--data``). Run:
``python tools/msrc12_events.py [--classifier paper] [--json out.json]``.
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
from primimit.event_evaluation import evaluate_events
from primimit.pipeline import streams_from_file

DEFAULT_DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "msrc12"
# What the hands trace, from the data's README (its author plotted subject p01); gestures
# it does not map onto a primitive have no expected kind.
EXPECTED = {
    "lift outstretched arms": "line",
    "Push right": "line",
    "Wind it up": "circle",
    "Throw": "arc",
    "Had enough": "arc",
    "Beat both": "arc",
}


def measure(path: Path, expect: str | None, classifier: str) -> dict[str, Any]:
    streams = streams_from_file(path)
    found = primimit.classify_body(
        streams.endpoints, primimit.PrimitiveSet.default(), nan="split", mode=classifier
    )
    tags = streams.annotations
    result = evaluate_events(found, [a.frame for a in tags], fps=streams.fps, expect=expect)
    kinds: Counter[str] = Counter()  # each hand's covering kind
    distances, covered = [], 0
    for instance in result.instances:
        kinds.update(instance.kinds.values())
        covered += any(k not in ("none", "idle") for k in instance.kinds.values())
        distances.append(np.nanmin(list(instance.boundary_frames.values())) / streams.fps)
    return {
        "tags": result.n_instances,
        "covered": covered,
        "kinds": dict(kinds),
        "expected": round(result.share_covered["either"] * result.n_instances) if expect else None,
        "repetitions": max(result.repetitions.values()) if expect else None,
        "distances_s": distances,
    }


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--data", type=Path, default=DEFAULT_DATA)
    parser.add_argument("--classifier", default="paper")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    with (args.data / "sequences.csv").open() as handle:
        gestures = {row["seq_name"]: row["gesture"] for row in csv.DictReader(handle)}
    per_gesture: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for name, gesture in sorted(gestures.items()):
        take = measure(args.data / "data" / f"{name}.csv", EXPECTED.get(gesture), args.classifier)
        per_gesture[gesture].append(take | {"take": name})
    print(
        "| gesture | expected | action points | covered (either hand) | commonest kind (hands) "
        "| covered by expected | runs found / points | median to boundary s |"
    )
    print("|---|---|---:|---:|---|---:|---:|---:|")
    for gesture, takes in per_gesture.items():
        tags = sum(t["tags"] for t in takes)
        kinds: Counter[str] = Counter()
        for t in takes:
            kinds.update(t["kinds"])
        common = max(kinds, key=kinds.__getitem__)  # over both hands, "none" and "idle" too
        expect = EXPECTED.get(gesture)
        hit = f"{sum(t['expected'] for t in takes) / tags:.0%}" if expect else "-"
        runs = f"{sum(t['repetitions'] for t in takes)} / {tags}" if expect else "-"
        distance = np.median([d for t in takes for d in t["distances_s"]])
        covered = sum(t["covered"] for t in takes) / tags
        print(
            f"| {gesture} | {expect or '-'} | {tags} | {covered:.0%} | {common} | {hit} "
            f"| {runs} | {distance:.2f} |"
        )
    if args.json:
        args.json.write_text(json.dumps(per_gesture, indent=1))


if __name__ == "__main__":
    main()
