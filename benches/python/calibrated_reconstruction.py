"""Eq. 7 from the calibrated classifier's segments: laid as stored against laid as matched
(docs/reconstruction.md, "Calibrated segments").

``reconstruct_segments(x, classification, ...)`` with a calibrated ``Classification`` lays
every window of a chain, each the copy of its description the classifier matched (moving
part, and for a circle its phase and revolutions); given the same segments bare
(``classification.valid``) it lays each segment once from its start, the stored
description resampled to the last window's length, scaled to the whole chain's box (the
paper mode's reading, and what primimit did for both modes before).

Rows: the synthetic performer's motions (seed 0) at d = 0 and d = 5 (seeds 0-2), whole-motion
RMS in pixels, mean of both arms; and, where the data is beside the repository, every
MSRC-12 recording (both hands; median and mean RMS in shoulder widths). With ``--time``,
also the time of both on one long stream (the six test motions' left arms, 40 times over;
median of 3). Run: ``python benches/python/calibrated_reconstruction.py [--msrc DIR] [--time]``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

import primimit
from primimit import synth
from primimit.evaluate import rms
from primimit.pipeline import motion_streams, streams_from_file

Array = npt.NDArray[np.float64]
DEFAULT_MSRC = Path(__file__).resolve().parents[3] / "shared" / "data" / "msrc12" / "data"


def both(x: Array, c: Any, ps: primimit.PrimitiveSet) -> tuple[float, float]:
    """RMS of the scaled reconstruction laid as stored and as matched."""
    stored = primimit.reconstruct_segments(x, c.valid, ps, mode="scaled").trajectory
    matched = primimit.reconstruct_segments(x, c, ps, mode="scaled").trajectory
    return rms(x, stored), rms(x, matched)


def timing(ps: primimit.PrimitiveSet) -> None:
    """Seconds to reconstruct one long calibrated stream, as stored and as matched."""
    pieces = [
        motion_streams(synth.test_motion(n, 0)).endpoints["left"] for n in synth.TEST_MOTIONS
    ]
    x = np.vstack(pieces * 40)
    x = x[np.isfinite(x).all(axis=1)]
    c = primimit.classify(x, ps, mode="calibrated")
    cells = []
    for label, given in (("as stored", c.valid), ("as matched", c)):
        times = []
        for _ in range(3):
            t0 = time.perf_counter()
            primimit.reconstruct(x, given, ps, mode="scaled")
            times.append(time.perf_counter() - t0)
        cells.append(f"{label} {np.median(times):.2f} s")
    print(f"\n{x.shape[0]} frames, {len(c.valid)} valid segments: " + ", ".join(cells))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--msrc", type=Path, default=DEFAULT_MSRC)
    parser.add_argument("--time", action="store_true")
    options = parser.parse_args()
    ps = primimit.PrimitiveSet.default()
    print("| motion | d = 0: as stored | as matched | d = 5: as stored | as matched |")
    print("|---|---:|---:|---:|---:|")
    for name in ("training", *synth.TEST_MOTIONS):
        m = synth.default_training_motion() if name == "training" else synth.test_motion(name, 0)
        clean = motion_streams(m).endpoints
        cells = []
        for d in (0.0, 5.0):
            pairs = []
            for seed in (0, 1, 2) if d else (0,):
                streams = synth.distort(clean, d, seed=seed) if d else clean
                for arm, x in streams.items():
                    c = primimit.classify(x, ps, arm=arm, mode="calibrated", nan="split")
                    pairs.append(both(np.asarray(x, dtype=np.float64), c, ps))
            cells += [
                f"{np.mean([p[0] for p in pairs]):.1f}",
                f"{np.mean([p[1] for p in pairs]):.1f}",
            ]
        print(f"| {name} | " + " | ".join(cells) + " |", flush=True)
    files = sorted(options.msrc.glob("*.csv")) if options.msrc.is_dir() else []
    pairs = []
    for path in files:
        streams = streams_from_file(path)
        results = primimit.classify_body(streams.endpoints, ps, nan="split", mode="calibrated")
        pairs += [both(streams.endpoints[arm], c, ps) for arm, c in results.items()]
    if pairs:
        stored, matched = np.array(pairs).T
        print(
            f"\nMSRC-12, {len(files)} recordings, {len(pairs)} hands, RMS in shoulder widths:"
            f" as stored median {np.median(stored):.3f} mean {np.mean(stored):.3f};"
            f" as matched median {np.median(matched):.3f} mean {np.mean(matched):.3f};"
            f" better on {int((matched < stored).sum())}, worse on {int((matched > stored).sum())}"
        )
    if options.time:
        timing(ps)


if __name__ == "__main__":
    main()
