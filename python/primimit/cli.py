"""The ``primimit`` command line: ``demo``, ``classify`` (more commands as they land).

Errors of primimit (bad files, bad parameters) print one line to stderr and exit 1; usage
errors exit 2; ``--debug`` re-raises with the traceback.
"""

from __future__ import annotations

import argparse
import csv
import io as _io
import json
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, TextIO

from ._fileio import write_atomic
from .classification import DEFAULT_THRESHOLD, Classification, classify_body
from .errors import PrimimitError
from .pipeline import Streams, motion_streams, streams_from_file
from .primitives import PrimitiveSet

__all__ = ["main"]

SEGMENT_COLUMNS = (
    "arm",
    "start",
    "end",
    "first_frame",
    "last_frame",
    "index",
    "name",
    "kind",
    "length",
    "weight",
    "valid",
)


class Progress:
    """Step-by-step progress on stderr (silenced by ``--quiet``)."""

    def __init__(self, total: int, *, quiet: bool, stream: TextIO | None = None) -> None:
        self.total, self.done, self.quiet = total, 0, quiet
        self.stream = stream or sys.stderr
        self.started = time.perf_counter()

    def step(self, label: str) -> None:
        self.done += 1
        if not self.quiet:
            elapsed = time.perf_counter() - self.started
            bar = "#" * (20 * self.done // self.total)
            print(
                f"\r[{bar:<20}] {self.done}/{self.total} {label:<28} {elapsed:5.1f} s",
                end="\n" if self.done == self.total else "",
                file=self.stream,
                flush=True,
            )


def _segment_csv(results: dict[str, Classification]) -> str:
    buffer = _io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(SEGMENT_COLUMNS)
    for arm, c in results.items():
        for s in c.segments:
            d = s.to_dict()
            writer.writerow([arm] + [d[k] for k in SEGMENT_COLUMNS[1:]])
    return buffer.getvalue()


def _table(results: dict[str, Classification]) -> str:
    lines = [f"{'arm':<6}{'frames':>12}  {'description':<22}{'kind':<8}{'weight':>12}"]
    for arm, c in results.items():
        for s in c.valid:
            frames = f"{s.first_frame}-{s.last_frame}"
            lines.append(f"{arm:<6}{frames:>12}  {s.name:<22}{s.kind:<8}{s.weight:>12.4g}")
    return "\n".join(lines)


def _classify_streams(
    streams: Streams, primitives: PrimitiveSet, threshold: float, arms: str
) -> dict[str, Classification]:
    return classify_body(
        streams.endpoints, primitives, threshold=threshold, arms=arms, nan="split"
    )


def _load_primitives(path: str | None) -> PrimitiveSet:
    return PrimitiveSet.default() if path is None else PrimitiveSet.load(path)


def cmd_classify(args: argparse.Namespace) -> int:
    primitives = _load_primitives(args.primitives)
    streams = streams_from_file(args.trajectory, format=args.format)
    results = _classify_streams(streams, primitives, args.threshold, args.arms)
    print(_table(results))
    if args.json:
        doc = {
            "source": streams.source,
            "fps": streams.fps,
            "units": streams.units,
            "streams": {arm: c.to_dict(signals=True) for arm, c in results.items()},
        }
        write_atomic(args.json, json.dumps(doc, indent=1))
    if args.csv:
        write_atomic(args.csv, _segment_csv(results))
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    from . import evaluate, synth

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    primitives = PrimitiveSet.default()
    names = ["training", *synth.TEST_MOTIONS]
    progress = Progress(len(names), quiet=args.quiet)
    summary: dict[str, Any] = {
        "seed": args.seed,
        "threshold": args.threshold,
        "arms": args.arms,
        "primitives": dict(primitives.provenance),
        "motions": {},
    }
    rows = []
    for name in names:
        motion = (
            synth.training_motion(seed=args.seed)
            if name == "training"
            else synth.test_motion(name, seed=args.seed)
        )
        streams = motion_streams(motion)
        results = _classify_streams(streams, primitives, args.threshold, args.arms)
        folder = out / name
        folder.mkdir(exist_ok=True)
        motion.save(folder / "motion.npz")
        write_atomic(folder / "segments.csv", _segment_csv(results))
        motion.write_segment_table(folder / "truth.csv")
        doc = {arm: c.to_dict(signals=True) for arm, c in results.items()}
        write_atomic(folder / "classification.json", json.dumps(doc))
        validity = None
        for arm, c in results.items():
            v = evaluate.segment_validity(c.valid, [t for t in streams.truth if t.arm == arm])
            validity = v if validity is None else validity + v
        assert validity is not None
        summary["motions"][name] = {
            "frames": motion.endpoints["left"].shape[0],
            "valid_segments": {arm: len(c.valid) for arm, c in results.items()},
            "validity": validity.to_dict(),
            "cleaning": streams.cleaning.summary() if streams.cleaning else None,
        }
        rows.append((name, validity))
        progress.step(name)
    write_atomic(out / "summary.json", json.dumps(summary, indent=1))
    print(f"{'motion':<18}{'TP':>5}{'FP':>5}{'FN':>5}{'precision':>11}{'recall':>8}{'F1':>7}")
    for name, v in rows:
        print(
            f"{name:<18}{v.true_positives:>5}{v.false_positives:>5}{v.false_negatives:>5}"
            f"{v.precision:>11.2f}{v.recall:>8.2f}{v.f1:>7.2f}"
        )
    print(f"wrote {out}/")
    return 0


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="primimit",
        description="Primitive-based movement classification and humanoid imitation.",
    )
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    sub = parser.add_subparsers(dest="command", required=True)

    def common(p: argparse.ArgumentParser) -> None:
        p.add_argument(
            "--threshold",
            type=float,
            default=DEFAULT_THRESHOLD,
            help=f"validation fraction a of Eq. 6 (default {DEFAULT_THRESHOLD})",
        )
        p.add_argument(
            "--arms",
            choices=("all", "same"),
            default="all",
            help="compare each hand with all descriptions (paper) or its own arm's",
        )

    demo = sub.add_parser("demo", help="run the pipeline on the built-in synthetic motions")
    demo.add_argument(
        "--out", default="primimit-demo", help="output folder (default: %(default)s)"
    )
    demo.add_argument("--seed", type=int, default=0, help="performer seed (default 0)")
    demo.add_argument("--quiet", action="store_true", help="no progress display")
    common(demo)
    demo.set_defaults(run=cmd_demo)

    cls = sub.add_parser("classify", help="classify the hand movement in a tracking file")
    cls.add_argument("trajectory", help="tracking or motion file (any format read_tracking reads)")
    cls.add_argument("--primitives", help="primitive-set JSON (default: the shipped set)")
    cls.add_argument("--format", help="override the guessed file format")
    cls.add_argument("--json", help="write segments and the Q/L signals as JSON here")
    cls.add_argument("--csv", help="write the segment table as CSV here")
    common(cls)
    cls.set_defaults(run=cmd_classify)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``primimit`` console script; returns the exit status."""
    parser = _parser()
    args = parser.parse_args(argv)
    run: Callable[[argparse.Namespace], int] = args.run
    try:
        return run(args)
    except PrimimitError as exc:
        if args.debug:
            raise
        print(f"primimit {args.command}: error: {exc}", file=sys.stderr)
        return 1
