"""``primimit learn FILES... --out set.json``: a primitive set learned from recordings."""

from __future__ import annotations

import argparse
from collections import Counter
from typing import Any

from .._common.paths import input_file
from ..learning import learn_clusters
from ..pipeline import streams_from_file
from ._progress import Progress

__all__ = ["add_learn", "cmd_learn"]


def cmd_learn(args: argparse.Namespace) -> int:
    """Read every file, learn a set, write it and print its descriptions."""
    for path in args.files:
        input_file(path, "FILES")
    progress = Progress(quiet=args.quiet)
    try:
        recordings = []
        for k, path in enumerate(args.files):
            progress.update("reading recordings", k, len(args.files))
            streams = streams_from_file(path, format=args.format, projection=args.projection)
            recordings.append(streams.endpoints)
        progress.update("reading recordings", len(args.files), len(args.files))
        learning = learn_clusters(
            recordings,
            n_primitives=args.n_primitives,
            seed=args.seed,
            threads=args.threads,
            progress=progress.update,
        )
    finally:
        progress.finish()
    primitives = learning.primitives
    primitives.save(args.out)
    members = Counter(learning.labels.tolist())
    print(
        f"{len(primitives)} descriptions from {len(learning.segments)} segments of "
        f"{len(recordings)} recordings: {args.out}"
    )
    print(f"{'name':<24} {'kind':<7} {'arm':<6} {'gradients':>9} {'segments':>8}")
    for i, p in enumerate(primitives):
        print(f"{p.name:<24} {p.kind:<7} {p.arm:<6} {p.length:>9} {members[i]:>8}")
    return 0


def add_learn(sub: Any) -> None:
    """Register the ``learn`` command on the CLI's subparsers."""
    ln = sub.add_parser(
        "learn", help="learn a primitive set from unlabelled recordings (docs/learn.md)"
    )
    ln.add_argument("files", nargs="+", metavar="FILES", help="tracking or motion files")
    ln.add_argument("--out", required=True, help="primitive-set JSON to write")
    ln.add_argument(
        "--n-primitives",
        type=int,
        help="number of descriptions (default: the fewest that explain 90%% of the segments)",
    )
    ln.add_argument("--seed", type=int, default=0, help="k-medoids seed (default 0)")
    ln.add_argument("--threads", type=int, default=0, help="alignment threads, 0: every core")
    ln.add_argument("--format", help="override the guessed file format")
    ln.add_argument(
        "--projection",
        choices=("frontal", "3d"),
        default="frontal",
        help="3D recordings: the front plane (2D, default) or forward, left, up (a 3D set)",
    )
    ln.add_argument("--quiet", action="store_true", help="no progress display")
    ln.set_defaults(run=cmd_learn, paths={"--out": "file"})
