"""How straight the synthetic performer's transitions are, against its true lines.

The truth's "transition" segments are pose-to-pose moves between strokes, which a classifier
may read as lines. This measures, with no classifier, how far
each true line and each transition (d = 0, seed 0, both arms) points from the nearest line
description of the default set: the angle between the segment's chord (first to last
frame) and the description's (the sum of its unit gradients). A transition is told from a
line only if it points further off than the lines the truth counts.

Run: ``python tools/transition_angles.py``.
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np
import numpy.typing as npt

import primimit
from primimit import synth
from primimit.pipeline import motion_streams

Array = npt.NDArray[np.float64]


def line_directions(primitives: primimit.PrimitiveSet) -> Array:
    """Unit chord directions of the set's line descriptions, one per row."""
    pairs = zip(primitives.gradients, primitives.kinds, strict=True)
    rows = np.asarray([g.sum(axis=0) for g, k in pairs if k == "line"])
    return rows / np.linalg.norm(rows, axis=1, keepdims=True)


def off_angle(chord: Array, directions: Array) -> float:
    """Degrees between ``chord`` and the nearest of ``directions``."""
    cosine = directions @ (chord / np.linalg.norm(chord))
    return float(np.degrees(np.arccos(np.clip(cosine.max(), -1.0, 1.0))))


def main() -> None:
    directions = line_directions(primimit.PrimitiveSet.default())
    print("| motion | kind | segments | degrees off the nearest line: min / median / max |")
    print("|---|---|---:|---|")
    pooled: dict[str, list[float]] = defaultdict(list)
    for name in ("training", *synth.TEST_MOTIONS):
        motion = (
            synth.default_training_motion() if name == "training" else synth.test_motion(name, 0)
        )
        endpoints = motion_streams(motion).endpoints
        angles: dict[str, list[float]] = defaultdict(list)
        for t in motion.truth:
            if t.kind not in ("line", "transition"):
                continue
            path = endpoints[t.arm]
            chord = path[t.end_frame] - path[t.start_frame]
            if np.linalg.norm(chord) > 0:
                angles[t.kind].append(off_angle(chord, directions))
        for kind, values in sorted(angles.items()):
            a = np.asarray(values)
            print(
                f"| {name} | {kind} | {a.size} | "
                f"{a.min():.1f} / {np.median(a):.1f} / {a.max():.1f} |"
            )
            key = "training" if name == "training" else "six test motions"
            pooled[f"{key}: {kind}"].extend(values)
    print()
    for key, values in pooled.items():
        a = np.asarray(values)
        print(f"{key}: {a.size} segments, {a.min():.1f} / {np.median(a):.1f} / {a.max():.1f} deg")


if __name__ == "__main__":
    main()
