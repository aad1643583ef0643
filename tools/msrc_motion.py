"""How much the hands move in each MSRC-12 gesture, measured without any classifier.

For every recording of ``../shared/data/msrc12`` (research use only, never copied) and both
hands, in the body frame the classifier sees (``tracking_streams``: shoulder-centre origin,
frontal projection, shoulder widths), the share of frames at which the hand's displacement
over a span of ``SPAN_S`` seconds centred on the frame exceeds each of ``THRESHOLDS``.

It is the yardstick for issue #7's goal that "duck", "bow" and "kick" ("gestures whose
hands barely move") be at least 80 % idle or none: a hand that travels half a shoulder width
in half a second (about 0.3 m/s) is moving, not jittering, so the share of such frames is a
lower bound, independent of any classifier, on the share an honest classifier labels as a
movement. Rows are per gesture and per half of the persons (p01+p03, on which the
calibrated mode was tuned; p11+p28 held out).

With ``--strokes`` it prints how straight each person's strokes are: a stroke is half of a
stretch of at least ``MIN_STROKE_FRAMES`` frames that moves more than 0.25 shoulder widths
over the span, split where the hand is furthest from the stretch's start (a push out, its
return), with a path of at least 0.3 shoulder widths; its bow is the largest distance of
the path from its chord over the chord's length (0 for a straight stroke; about 0.21 for a
quarter circle, 0.08 for a 36 degree arc).

With ``--classified`` it also prints, as a reference for the thresholds, the same
displacement's percentiles over the frames ``mode="decoder"`` labels idle, none, and a
primitive (all recordings, both hands).

With ``--resting`` it prints, per gesture, the share of the frames at which the hand moves
at most ``RESTING`` shoulder widths over the span (about 0.3 m/s: "barely moving") that
``mode="decoder"`` labels idle or none, and circle: the goal for "duck", "bow" and "kick"
read over the frames at which the hands do barely move.

Run: ``python tools/msrc_motion.py [--strokes] [--classified] [--resting]
[--json out.json]``.
"""

from __future__ import annotations

import argparse
import csv
import json
from collections import defaultdict
from collections.abc import Iterator
from pathlib import Path

import numpy as np

import primimit
from primimit.pipeline import tracking_streams

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "msrc12"
SPAN_S = 0.5
"""Span over which a hand's displacement is measured: about one primitive's duration."""
THRESHOLDS = (0.1, 0.25, 0.5)
RESTING = 0.5
"""Displacements over the span, in shoulder widths."""
TUNING = ("p01", "p03")
MIN_STROKE_FRAMES = 10
"""Shortest moving stretch that is split into strokes (a third of a second at 30 fps)."""


def displacements(path: np.ndarray, half: int) -> np.ndarray:
    """Per frame: the distance between the hand ``half`` frames before and after (NaN at
    the ends and where either frame is untracked)."""
    out = np.full(len(path), np.nan)
    if len(path) > 2 * half:
        out[half:-half] = np.linalg.norm(path[2 * half :] - path[: -2 * half], axis=1)
    return out


def measure(data: Path) -> dict[str, list[float]]:
    """Per gesture (and per gesture and half): frames counted, then frames above each
    threshold."""
    with (data / "sequences.csv").open() as handle:
        gesture = {row["seq_name"]: row["gesture"] for row in csv.DictReader(handle)}
    counts: dict[str, np.ndarray] = defaultdict(lambda: np.zeros(1 + len(THRESHOLDS)))
    for path in sorted((data / "data").glob("*.csv")):
        streams = tracking_streams(primimit.read_tracking(path))
        half = max(1, round(SPAN_S * streams.fps / 2))
        person = path.stem.rsplit("_", 1)[-1]
        group = "p01+p03" if person in TUNING else "p11+p28"
        name = gesture[path.stem]
        for hand in streams.endpoints.values():
            moved = displacements(hand, half)
            moved = moved[np.isfinite(moved)]
            row = [moved.size, *((moved > t).sum() for t in THRESHOLDS)]
            counts[name] += row
            counts[f"{name} @ {group}"] += row
    return {key: value.tolist() for key, value in counts.items()}


def bows(stream: np.ndarray, half: int) -> list[float]:
    """The bow of each stroke of one hand (the module's ``--strokes``)."""
    moving = np.nan_to_num(displacements(stream, half)) > 0.25
    edges = np.diff(np.concatenate([[0], moving.astype(np.int64), [0]]))
    out = []
    for a, b in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True):
        stretch = stream[a:b]
        if b - a < MIN_STROKE_FRAMES or not np.isfinite(stretch).all():
            continue
        far = int(np.argmax(np.linalg.norm(stretch - stretch[0], axis=1)))
        for stroke in (stretch[: far + 1], stretch[far:]):
            chord = stroke[-1] - stroke[0]
            span = float(np.linalg.norm(chord))
            if np.sum(np.linalg.norm(np.diff(stroke, axis=0), axis=1)) < 0.3 or span == 0.0:
                continue
            normal = np.array([-chord[1], chord[0]]) / span
            out.append(float(np.max(np.abs((stroke - stroke[0]) @ normal)) / span))
    return out


def stroke_bows(data: Path) -> dict[str, list[float]]:
    """Per gesture and person: strokes counted, then the median and 90th percentile bow."""
    with (data / "sequences.csv").open() as handle:
        gesture = {row["seq_name"]: row["gesture"] for row in csv.DictReader(handle)}
    pooled: dict[str, list[float]] = defaultdict(list)
    for path in sorted((data / "data").glob("*.csv")):
        streams = tracking_streams(primimit.read_tracking(path))
        half = max(1, round(SPAN_S * streams.fps / 2))
        person = path.stem.rsplit("_", 1)[-1]
        for hand in streams.endpoints.values():
            pooled[f"{gesture[path.stem]} @ {person}"] += bows(hand, half)
    return {
        key: [len(v), *np.percentile(v, [50, 90]).tolist()] if v else [0, np.nan, np.nan]
        for key, v in pooled.items()
    }


def labelled(data: Path) -> Iterator[tuple[str, np.ndarray, np.ndarray]]:
    """Per recording and hand: its gesture, each frame's decoder label ("idle", "none",
    or a primitive's kind) and its displacement over the span."""
    with (data / "sequences.csv").open() as handle:
        gesture = {row["seq_name"]: row["gesture"] for row in csv.DictReader(handle)}
    primitives = primimit.PrimitiveSet.default()
    for path in sorted((data / "data").glob("*.csv")):
        streams = tracking_streams(primimit.read_tracking(path))
        half = max(1, round(SPAN_S * streams.fps / 2))
        for arm, hand in streams.endpoints.items():
            c = primimit.classify(hand, primitives, arm=arm, nan="split", mode="decoder")
            labels = np.full(len(hand), "none", dtype=object)
            if c.idle is not None:
                labels[1:][c.idle] = "idle"
            for s in c.valid:
                labels[s.first_frame : s.last_frame + 1] = s.kind
            yield gesture[path.stem], labels, displacements(hand, half)


def by_label(data: Path) -> dict[str, list[float]]:
    """Percentiles 50, 90, 95 of the displacement over the frames the decoder labels
    idle, none and a primitive (line, circle or arc)."""
    pooled: dict[str, list[np.ndarray]] = defaultdict(list)
    for _gesture, labels, moved in labelled(data):
        primitive = (labels != "idle") & (labels != "none")
        for label, mask in (
            ("idle", labels == "idle"),
            ("none", labels == "none"),
            ("primitive", primitive),
        ):
            pooled[label].append(moved[np.isfinite(moved) & mask])
    return {
        label: np.percentile(np.concatenate(v), [50, 90, 95]).tolist()
        for label, v in pooled.items()
    }


def resting(data: Path) -> dict[str, list[float]]:
    """Per gesture: the frames at which the hand moves at most RESTING over the span, and
    the shares of them labelled idle or none, and circle."""
    counts: dict[str, np.ndarray] = defaultdict(lambda: np.zeros(3))
    for gesture, labels, moved in labelled(data):
        slow = np.isfinite(moved) & (moved <= RESTING)
        quiet = (labels == "idle") | (labels == "none")
        counts[gesture] += [slow.sum(), (slow & quiet).sum(), (slow & (labels == "circle")).sum()]
    return {g: [n, q / max(n, 1), c / max(n, 1)] for g, (n, q, c) in counts.items()}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--data", type=Path, default=DATA)
    parser.add_argument("--strokes", action="store_true")
    parser.add_argument("--classified", action="store_true")
    parser.add_argument("--resting", action="store_true")
    parser.add_argument("--json")
    args = parser.parse_args()
    counts = measure(args.data)
    heads = " | ".join(f"> {t:g}" for t in THRESHOLDS)
    print(f"share of frames (both hands) moving more than X shoulder widths in {SPAN_S:g} s")
    print(f"| gesture | frames | {heads} |")
    print("|---|---|" + "---|" * len(THRESHOLDS))
    shares = {}
    for key in sorted(counts, key=lambda k: (k.split(" @ ")[0].lower(), k)):
        n, *above = counts[key]
        shares[key] = [a / n for a in above]
        cells = " | ".join(f"{s:.0%}" for s in shares[key])
        print(f"| {key} | {n:.0f} | {cells} |")
    doc: dict[str, object] = {"span_s": SPAN_S, "thresholds": list(THRESHOLDS), "shares": shares}
    if args.strokes:
        doc["stroke_bows"] = table = stroke_bows(args.data)
        print("\nbow of each stroke (distance from its chord / chord length), both hands:")
        print("| gesture @ person | strokes | median | p90 |\n|---|---|---|---|")
        for key in sorted(table, key=str.lower):
            n, median, p90 = table[key]
            print(f"| {key} | {n:.0f} | {median:.2f} | {p90:.2f} |")
    if args.classified:
        doc["decoder_percentiles"] = percentiles = by_label(args.data)
        print(f"\ndisplacement in {SPAN_S:g} s (shoulder widths) over the decoder labels:")
        print("| label | p50 | p90 | p95 |\n|---|---|---|---|")
        for label, values in percentiles.items():
            print(f"| {label} | " + " | ".join(f"{v:.2f}" for v in values) + " |")
    if args.resting:
        doc["resting"] = rest = resting(args.data)
        print(f"\nframes moving at most {RESTING:g} shoulder widths in {SPAN_S:g} s, decoder:")
        print("| gesture | frames | idle or none | circle |\n|---|---|---|---|")
        for key in sorted(rest, key=str.lower):
            n, quiet, circle = rest[key]
            print(f"| {key} | {n:.0f} | {quiet:.0%} | {circle:.0%} |")
    if args.json:
        Path(args.json).write_text(json.dumps(doc, indent=1))


if __name__ == "__main__":
    main()
