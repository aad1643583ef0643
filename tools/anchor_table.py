"""Eq. 7 on recordings with the paper's classifier: ``anchor="start"`` against ``"best"``
(docs/reconstruction.md; ``primimit imitate --anchor``).

For every MSRC-12 recording beside the repository (or ``--msrc DIR``), both hands, the
whole-stream RMS (shoulder widths, over finite frames) of the scaled reconstruction laid at
each segment's start (DESIGN.md's reading) and at its best-matching window. Run:
``python tools/anchor_table.py [--msrc DIR]``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import primimit
from primimit.evaluate import rms
from primimit.pipeline import streams_from_file

DEFAULT_MSRC = Path(__file__).resolve().parents[2] / "shared" / "data" / "msrc12" / "data"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--msrc", type=Path, default=DEFAULT_MSRC)
    options = parser.parse_args()
    ps = primimit.PrimitiveSet.default()
    pairs = []
    for path in sorted(options.msrc.glob("*.csv")):
        streams = streams_from_file(path)
        for arm, c in primimit.classify_body(streams.endpoints, ps, nan="split").items():
            x = streams.endpoints[arm]
            pairs.append(
                [
                    rms(x, primimit.reconstruct(x, c, ps, mode="scaled", anchor=a))
                    for a in ("start", "best")
                ]
            )
    if not pairs:
        raise SystemExit(f"no recordings in {options.msrc}")
    start, best = np.array(pairs).T
    print(
        f"{len(pairs)} hands: start median {np.median(start):.3f} mean {np.mean(start):.3f};"
        f" best median {np.median(best):.3f} mean {np.mean(best):.3f};"
        f" best closer on {int((best < start).sum())}, further on {int((best > start).sum())}"
    )


if __name__ == "__main__":
    main()
