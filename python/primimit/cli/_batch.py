"""``primimit batch`` and ``primimit report RESULTS_DIR``: a corpus on Dask, and its report.

Kept apart from :mod:`primimit.cli`, which only registers them (`add_batch_command`,
`report_or_corpus`). Nothing here imports Dask or pyarrow until a command runs, so the
other commands work without the ``batch`` extra.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from .._common.paths import input_file
from ..classification import DEFAULT_THRESHOLD, MODES
from ..robot.actuation import ENGINES
from ._input import arms_option, reconstruction_options
from ._progress import Progress

__all__ = ["add_batch_command", "cmd_batch", "report_or_corpus"]

_SHOWN_FAILURES = 10
"""Failures named one per line at the end of a run; the rest are counted (all are stored)."""


def add_batch_command(sub: Any) -> None:
    """Register ``primimit batch`` on the command line's subparsers."""
    p = sub.add_parser("batch", help="a corpus on Dask: every file classified, into Parquet")
    p.add_argument("inputs", help="a folder of recordings (searched recursively) or a pattern")
    p.add_argument("--out", default="primimit-batch", help="results folder (default: %(default)s)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler's address")
    p.add_argument("--workers", type=int, help="local worker processes (default: one per core)")
    p.add_argument("--dashboard", action="store_true", help="serve the Dask dashboard")
    p.add_argument("--force", action="store_true", help="redo files already done")
    p.add_argument("--imitate", action="store_true", help="also drive the simulated torso")
    p.add_argument(
        "--engine", choices=ENGINES, default="rapier", help="torso physics with --imitate"
    )
    p.add_argument(
        "--evaluate",
        action="store_true",
        help="also measure each file against its own labels (truth segments, time tags)",
    )
    p.add_argument("--primitives", help="primitive-set JSON (default: the shipped set)")
    p.add_argument("--format", help="every file's format (default: guessed per file)")
    p.add_argument("--projection", choices=("frontal", "3d"), help="3D recordings' projection")
    p.add_argument("--threshold", type=float, default=DEFAULT_THRESHOLD, help="validation a")
    arms_option(p)
    p.add_argument(
        "--classifier",
        "--mode",
        dest="classifier",
        choices=MODES,
        help="the classifier (default: primimit.classify's default, as `primimit classify`)",
    )
    reconstruction_options(p)
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(run=cmd_batch, paths={"--out": "folder", "--primitives": "input"})


def cmd_batch(args: argparse.Namespace) -> int:
    """Run the batch; print what it did. Ctrl-C: exit 130, every stored result whole."""
    from ..batch import BatchConfig, run

    config = BatchConfig(
        classifier=args.classifier,
        threshold=args.threshold,
        arms=args.arms,
        primitives=args.primitives,
        format=args.format,
        projection=args.projection,
        reconstruction=args.reconstruction,
        blend=args.blend,
        anchor=args.anchor,
        imitate=args.imitate,
        engine=args.engine,
        evaluate=args.evaluate,
        workers=args.workers,
        scheduler=args.scheduler,
        dashboard=args.dashboard,
        force=args.force,
    )
    progress = Progress(quiet=args.quiet)

    def connected(client: Any) -> None:
        if args.dashboard:
            Progress.print_line(f"primimit batch: dashboard: {client.dashboard_link}")

    try:
        summary = run(
            args.inputs, args.out, config=config, progress=progress.update, on_client=connected
        )
    except KeyboardInterrupt:
        progress.finish()
        print(
            f"primimit batch: interrupted; the files stored in {args.out} are whole: run the "
            "same command again to do the rest",
            file=sys.stderr,
        )
        return 130
    progress.finish()
    print(
        f"{summary.n_files} files: {summary.n_done} done ({summary.n_failed} failed), "
        f"{summary.n_skipped} already done; {summary.n_frames} frames in "
        f"{summary.wall_s:.1f} s; results: {summary.out}/"
    )
    for path, kind, message in summary.failures[:_SHOWN_FAILURES]:
        print(
            f"failed: {kind}: {message}"
            if path in message
            else f"failed: {kind}: {message}: {path}"
        )
    if len(summary.failures) > _SHOWN_FAILURES:
        more = len(summary.failures) - _SHOWN_FAILURES
        print(f"... and {more} more failures (the files table has them all)")
    return 0


def cmd_corpus_report(args: argparse.Namespace) -> int:
    """``primimit report RESULTS_DIR``: the corpus report of a batch's results."""
    from ..report import write_corpus_report

    page = write_corpus_report(Path(args.results), Path(args.out))
    print(f"report: {page}")
    return 0


def report_or_corpus(
    command: Callable[[argparse.Namespace], int],
) -> Callable[[argparse.Namespace], int]:
    """``primimit report``: a batch's results folder gets the corpus report, else ``command``."""

    def report(args: argparse.Namespace) -> int:
        if Path(args.results).is_dir():
            return cmd_corpus_report(args)
        input_file(args.results, "results")
        return command(args)

    return report
