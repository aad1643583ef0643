"""Issue 27's goal rows: primitive sets learned from unlabelled recordings.

1. Learned from the synthetic training motion (seed 0, tracker artefacts on: jitter,
   dropouts filled as the CLI does, glitches repaired; no truth used): its kinds against
   Table 1's 12 lines, 4 circles and 8 arcs; the six test motions (seeds 0-2, both arms,
   ``mode="decoder"``) decoded with it and with the shipped default set, pooled F1 with
   kinds compared (``decoder_table.py``'s scoring); the same for ``mode="paper"``.
2. Learned on MSRC-12 persons p01 and p03 (``../shared/data/msrc12``, research use only,
   never copied), decoding persons p11 and p28: reconstruction along the classification
   (Eq. 7, ``mode="scaled"``), RMS per recording over both hands in shoulder widths,
   median and worst, against the default set's (``decoder_msrc.py``'s measure).
3. Learning time for all 48 shared recordings, 2 threads.

Run: ``python tools/learn_table.py [--set FIELD=VALUE ...] [--skip-msrc]``
(``--set`` changes a field of ``LearnConfig``).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

import primimit
from primimit import synth
from primimit.learning import LearnConfig, learn_clusters
from primimit.pipeline import tracking_streams

sys.path.insert(0, str(Path(__file__).resolve().parent))
from decoder_msrc import _squared_errors
from decoder_table import pooled
from modes_table import DATA, streams

TABLE_1 = {"line": 12, "circle": 4, "arc": 8}


def config_from(settings: list[str]) -> LearnConfig:
    """The default ``LearnConfig`` with ``FIELD=VALUE`` changes."""
    fields = {f.name: f.type for f in dataclasses.fields(LearnConfig)}
    changes: dict[str, Any] = {}
    for item in settings:
        name, _, value = item.partition("=")
        changes[name] = int(value) if fields.get(name) == "int" else float(value)
    return dataclasses.replace(LearnConfig(), **changes)


def synthetic(config: LearnConfig) -> None:
    motion = synth.training_motion(seed=0)  # the tracker's artefacts on
    learning = learn_clusters([streams(motion)], seed=0, config=config)
    learned = learning.primitives
    kinds = Counter(learned.kinds)
    print(f"learned from the training motion: {len(learning.segments)} segments,", end=" ")
    print(f"{len(learned)} descriptions: {', '.join(learned.names)}")
    print("| kind | Table 1 | learned |")
    print("|---|---|---|")
    for kind, n in TABLE_1.items():
        print(f"| {kind} | {n} | {kinds.get(kind, 0)} |")
    default = primimit.PrimitiveSet.default()
    print("| six test motions pooled F1, seeds 0-2 | default set | learned set |")
    print("|---|---|---|")
    for mode in ("decoder", "paper"):
        cells = [f"{pooled(mode, ps):.3f}" for ps in (default, learned)]
        print(f"| mode={mode} | " + " | ".join(cells) + " |")


def _person(path: Path) -> str:
    return path.stem.rsplit("_", 1)[-1]


def msrc(config: LearnConfig) -> None:
    if not DATA.exists():
        print(f"no MSRC-12 data at {DATA}")
        return
    paths = sorted((DATA / "data").glob("*.csv"))
    recordings = {p: tracking_streams(primimit.read_tracking(p)).endpoints for p in paths}
    train = [x for p, x in recordings.items() if _person(p) in ("p01", "p03")]
    learning = learn_clusters(train, seed=0, config=config)
    learned = learning.primitives
    print(
        f"learned on p01, p03: {len(train)} recordings, {len(learning.segments)} segments,"
        f" {len(learned)} descriptions ({dict(Counter(learned.kinds))})"
    )
    print("| decoding p11, p28: reconstruction RMS, shoulder widths | median | worst |")
    print("|---|---|---|")
    for label, ps in (("default set", primimit.PrimitiveSet.default()), ("learned", learned)):
        rms = []
        for p, x in recordings.items():
            if _person(p) not in ("p11", "p28"):
                continue
            found = primimit.classify_body(x, ps, nan="split", mode="decoder")
            errors = [
                _squared_errors(x[arm], primimit.reconstruct(x[arm], c, ps, mode="scaled"))
                for arm, c in found.items()
            ]
            rms.append(float(np.sqrt(np.mean(np.concatenate(errors)))))
        r = np.array(rms)
        print(f"| {label} ({r.size} recordings) | {np.median(r):.3f} | {r.max():.3f} |")
    everything = list(recordings.values())
    start = time.perf_counter()
    everyone = learn_clusters(everything, seed=0, config=config, threads=2)
    seconds = time.perf_counter() - start
    print(
        f"learning time, all {len(everything)} recordings, 2 threads:"
        f" {seconds:.1f} s ({len(everyone.segments)} segments,"
        f" {len(everyone.primitives)} descriptions)"
    )


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE")
    parser.add_argument("--skip-msrc", action="store_true")
    parser.add_argument("--skip-synth", action="store_true")
    args = parser.parse_args()
    config = config_from(args.set)
    print(f"learn: {config}")
    if not args.skip_synth:
        synthetic(config)
    if not args.skip_msrc:
        msrc(config)


if __name__ == "__main__":
    main()
