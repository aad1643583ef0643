"""Issue 20's MSRC-12 rows for ``mode="decoder"``, with ``mode="paper"`` beside it.

Over the 48 shared recordings (``../shared/data/msrc12``, research use only, never copied),
both hands, classified together (``classify_body``, ``nan="split"``):

1. per goal gesture, the share of frames of each kind (in a valid segment of that kind;
   "idle": explained by the idle state; "none": neither): wind it up's circle and push
   right's line as shares of the frames in valid primitive segments; duck / bow / kick's
   idle-or-none and circle shares of all frames;
2. the reconstruction along each classification (Eq. 7, ``mode="scaled"``), RMS against
   the hand over the frames both cover, in shoulder widths (the streams' units), per
   recording over both hands: median and worst.

Run: ``python tools/decoder_msrc.py [--set FIELD=VALUE ...]`` (as
``decoder_table.py``).
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

import primimit
from primimit.pipeline import tracking_streams

sys.path.insert(0, str(Path(__file__).resolve().parent))
from decoder_table import config_from
from modes_table import DATA, GOAL_GESTURES, gestures

MODES = ("paper", "decoder")


def _labels(c: primimit.Classification, n: int) -> np.ndarray:
    labels = np.full(n, "none", dtype=object)
    if c.idle is not None:
        labels[1:][c.idle] = "idle"
    for s in c.valid:
        labels[s.first_frame : s.last_frame + 1] = s.kind
    return labels


def _squared_errors(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    both = np.isfinite(x).all(axis=1) & np.isfinite(y).all(axis=1)
    out: np.ndarray = np.sum((x[both] - y[both]) ** 2, axis=1)
    return out


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE")
    parser.add_argument("--modes", default=",".join(MODES), help="comma-separated modes")
    args = parser.parse_args()
    config = config_from(args.set)
    modes = tuple(args.modes.split(","))
    print(f"decoder: {config}")
    if not DATA.exists():
        print(f"no MSRC-12 data at {DATA}")
        return
    ps = primimit.PrimitiveSet.default()
    names = gestures()
    shares: dict[str, dict[str, Counter[str]]] = defaultdict(lambda: {m: Counter() for m in modes})
    rms: dict[str, list[float]] = {m: [] for m in modes}
    for path in sorted((DATA / "data").glob("*.csv")):
        st = tracking_streams(primimit.read_tracking(path))
        gesture = names[path.stem]
        for mode in modes:
            found = primimit.classify_body(
                st.endpoints,
                ps,
                nan="split",
                mode=mode,
                config=config if mode == "decoder" else None,
            )
            errors = []
            for arm, c in found.items():
                x = st.endpoints[arm]
                shares[gesture][mode].update(_labels(c, x.shape[0]).tolist())
                y = primimit.reconstruct(x, c, ps, mode="scaled")
                errors.append(_squared_errors(x, y))
            rms[mode].append(float(np.sqrt(np.mean(np.concatenate(errors)))))
    print("| gesture, share of frames | " + " | ".join(modes) + " |")
    print("|---|" + "---|" * len(modes))
    for gesture in GOAL_GESTURES:
        cells = []
        for mode in modes:
            counts = shares[gesture][mode]
            total = sum(counts.values())
            moving = sum(counts[k] for k in ("line", "circle", "arc"))
            if gesture == "Wind it up":
                cells.append(f"circle {100 * counts['circle'] / max(moving, 1):.0f}% of moving")
            elif gesture == "Push right":
                cells.append(f"line {100 * counts['line'] / max(moving, 1):.0f}% of moving")
            else:
                still = counts["idle"] + counts["none"]
                cells.append(
                    f"idle or none {100 * still / total:.0f}%,"
                    f" circle {100 * counts['circle'] / total:.0f}%"
                )
        print(f"| {gesture} | " + " | ".join(cells) + " |")
    for mode in modes:
        r = np.array(rms[mode])
        print(
            f"{mode}: reconstruction RMS over {r.size} recordings, shoulder widths:"
            f" median {np.median(r):.3f}, worst {r.max():.3f}"
        )


if __name__ == "__main__":
    main()
