"""The ``primimit`` command line.

Commands: ``demo``, ``report``, ``imitate``, ``evaluate``, ``classify``, ``match``,
``learn``, ``live`` and ``batch``.
Errors of primimit (bad files, bad parameters) print one line to stderr and exit 1; usage
errors exit 2; ``--debug`` re-raises with the traceback. primimit's warnings print one line
too, ``primimit <command>: warning: ...``; both name the command's flags (``--fps``) where
the library's messages name its parameters (``fps=``). A closed stdout (``| head``) stops
quietly with status 141, as SIGPIPE would; output files are written before the table.
"""

from __future__ import annotations

import argparse
import io as _io
import json
import os
import sys
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from .. import __version__
from .._common.fileio import write_atomic
from .._common.json_fields import finite_or_none
from .._common.paths import check_paths
from ..classification import DEFAULT_THRESHOLD
from ..classification.matching import MATCH_MODES, match
from ..errors import ParameterError, PrimimitError, PrimimitWarning
from ..evaluation.metrics import Validity
from ..io import guess_format
from ..pipeline import FrameMap, untracked_runs
from ..robot.actuation import ENGINES
from ._batch import add_batch_command, report_or_corpus
from ._evaluate import cmd_evaluate
from ._imitate import cmd_imitate
from ._input import (
    arms_option,
    classifier_option,
    classify_streams,
    in_command_terms,
    input_options,
    load_primitives,
    read_streams,
    reconstruction_options,
)
from ._learn import add_learn
from ._live import add_live_parser
from ._output import (
    cell,
    classify_header,
    classify_summary,
    segment_csv,
    segment_table,
    strict_json,
)
from ._progress import Progress

__all__ = ["main"]


def cmd_classify(args: argparse.Namespace) -> int:
    primitives = load_primitives(args.primitives)
    streams = read_streams(args, primitives)
    results = classify_streams(streams, primitives, args)
    if args.json:
        doc = {
            "source": streams.source,
            "fps": streams.fps,
            "units": streams.units,
            "endpoint": streams.endpoint_joints,
            "streams": {arm: c.to_dict(signals=True) for arm, c in results.items()},
        }
        frames = FrameMap(streams)
        if streams.timestamps_s is not None:  # a recording: its frames' times and tags
            doc["timestamps_s"] = streams.timestamps_s.tolist()
            # the file's row of each stream frame: the signals and segments are on the
            # streams' frames, the table and the tags on the file's rows
            doc["file_rows"] = frames.to_rows(np.arange(frames.n_frames)).tolist()
            doc["annotations"] = [
                {
                    "frame": a.frame if frames.identity else frames.row_of_time(a.time_s),
                    "stream_frame": a.frame,
                    "time_s": a.time_s,
                    "label": a.label,
                    "kind": a.kind,
                }
                for a in streams.annotations
            ]
        write_atomic(args.json, strict_json(doc))
    if args.csv:
        write_atomic(args.csv, segment_csv({arm: c.segments for arm, c in results.items()}))
    # after the files: a reader that stops early (`| head`) must not cost them
    frames = FrameMap(streams)
    print(
        classify_header(
            source=streams.source,
            kind=args.format or guess_format(args.trajectory),
            n_rows=frames.n_rows,
            n_frames=frames.n_frames,
            fps=streams.fps,
            n_gaps={arm: len(untracked_runs(s)) for arm, s in streams.endpoints.items()},
            classifier=args.classifier,
            threshold=args.threshold,
        )
    )
    print(classify_summary(results, primitives.kinds))
    if args.table:
        print(segment_table(results, frames))
    else:
        n_rows = sum(len(c.valid) + len(c.idle_runs) for c in results.values())
        print(f"{n_rows} rows of valid segments and idle runs: --table lists them")
        if frames.note():
            print(frames.note())
    return 0


def _frame_range(text: str | None, n_frames: int) -> tuple[int, int]:
    """``FIRST-LAST`` file rows (inclusive, as the classify table prints them), or all."""
    if text is None:
        return 0, n_frames - 1
    first, sep, last = text.partition("-")
    if not (sep and first.isdigit() and last.isdigit()):
        raise ParameterError(f"--frames: expected FIRST-LAST, e.g. 120-184, got {text!r}")
    a, b = int(first), int(last)
    if not a < b < n_frames:
        raise ParameterError(
            f"--frames: expected FIRST < LAST < {n_frames} (the recording's frames), got {text}"
        )
    return a, b


def cmd_match(args: argparse.Namespace) -> int:
    primitives = load_primitives(args.primitives)
    streams = read_streams(args, primitives)
    frames = FrameMap(streams)
    rows = _frame_range(args.frames, frames.n_rows)
    first, last = (int(f) for f in frames.to_frames(rows))
    found = {}
    for arm, stream in streams.endpoints.items():
        piece = stream[first : last + 1]
        untracked = np.flatnonzero(~np.isfinite(piece).all(axis=1))
        if untracked.size:
            raise ParameterError(
                f"{arm} hand: untracked at frame {frames.row(first + int(untracked[0]))}, a "
                f"gap the cleaning could not fill; cut around it with --frames: {streams.source}"
            )
        own = arm if args.arms == "same" else None
        found[arm] = match(piece, primitives, length=args.length, arm=own, mode=args.classifier)
    if args.json:
        doc = {
            "source": streams.source,
            "endpoint": streams.endpoint_joints,
            "frames": list(rows),
            "stream_frames": [first, last],
            "mode": args.classifier,
            "length": args.length,
            "streams": {
                arm: {
                    "name": m.name,
                    "kind": m.kind,
                    "index": m.index,
                    "distances": dict(zip(primitives.names, m.distances.tolist(), strict=True)),
                }
                for arm, m in found.items()
            },
        }
        write_atomic(args.json, strict_json(doc))
    print(f"{'arm':<7}{'frames':>12}  {'closest':<22}{'kind':<8}{'distance':>10}  next")
    for arm, m in found.items():
        order = [int(i) for i in np.argsort(m.distances, kind="stable")[:3]]
        rest = ", ".join(f"{primitives.names[i]} {m.distances[i]:.3g}" for i in order[1:])
        print(
            f"{arm:<7}{f'{rows[0]}-{rows[1]}':>12}  {m.name:<22}{m.kind:<8}"
            f"{m.distances[m.index]:>10.3g}  {rest}"
        )
    return 0


def _signals_json(motion: Any) -> str:
    doc = {}
    for arm, stream in motion.streams.items():
        if stream.trace is not None:
            doc[arm] = {
                "best": stream.trace.best.tolist(),
                "best_response": stream.trace.best_response.tolist(),
            }
    return json.dumps(finite_or_none(doc), allow_nan=False)


def _print_results(results: Any) -> None:
    print(f"classifier: {results.parameters.get('mode', 'paper')}")
    print(
        f"{'motion':<18}{'TP':>5}{'FP':>5}{'FN':>5}{'precision':>11}{'recall':>8}{'F1':>7}"
        f"{'RMS Eq.7 px':>13}{'robot RMS cm L/R':>18}"
    )
    for m in results.motions:
        v = Validity(0, 0, 0, 0)
        for stream in m.streams.values():
            v = v + stream.validity
        scaled = [s.reconstruction_rms.get("scaled", float("nan")) for s in m.streams.values()]
        # Both arms, as the report's table: the worse arm alone read as the motion's RMS.
        rms = {} if m.robot is None else m.robot.tracking_rms
        robot = "/".join(
            cell(100 * rms.get(arm, float("nan")), ".2f") for arm in ("left", "right")
        )
        print(
            f"{m.name:<18}{v.true_positives:>5}{v.false_positives:>5}{v.false_negatives:>5}"
            f"{cell(v.precision, '.2f'):>11}{cell(v.recall, '.2f'):>8}"
            f"{cell(v.f1, '.2f'):>7}{cell(sum(scaled) / len(scaled), '.1f'):>13}{robot:>18}"
        )


def cmd_demo(args: argparse.Namespace) -> int:
    from ..evaluation.experiment import paper_experiment, paper_motion
    from ..report import write_report

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    progress = Progress(quiet=args.quiet)
    results = paper_experiment(
        seed=args.seed,
        threshold=args.threshold,
        arms=args.arms,
        progress=progress.update,
        mode=args.classifier,
    )
    for motion in results.motions:
        folder = out / motion.name
        folder.mkdir(exist_ok=True)
        valid = {arm: stream.valid for arm, stream in motion.streams.items()}
        write_atomic(folder / "segments.csv", segment_csv(valid))
        write_atomic(folder / "signals.json", _signals_json(motion))
        # the input itself, so a user can edit it and feed it back to `primimit classify`
        performed = paper_motion(motion.name, args.seed)
        performed.save(folder / "motion.npz")
        performed.write_segment_table(folder / "truth.csv")
    report = write_report(results, out, progress=progress.update)
    progress.finish()
    _print_results(results)
    print(f"report: {report}")
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from ..evaluation.experiment import ExperimentResults
    from ..report import write_report

    results = ExperimentResults.load(args.results)
    progress = Progress(quiet=args.quiet)
    report = write_report(results, Path(args.out), progress=progress.update)
    progress.finish()
    print(f"report: {report}")
    return 0


def _common_options(p: argparse.ArgumentParser) -> None:
    """The classifier's options every classifying command takes."""
    rule = (
        f"validation fraction a (default {DEFAULT_THRESHOLD}): a segment is valid "
        "above a times the stream's heaviest segment (paper, Eq. 6), or when its "
        "confidence reaches a (decoder)"
    )
    p.add_argument("--threshold", type=float, default=DEFAULT_THRESHOLD, help=rule)
    arms_option(p)
    classifier_option(p)


def _add_demo(sub: Any) -> None:
    """``primimit demo``: the pipeline on the built-in synthetic motions."""
    demo = sub.add_parser("demo", help="run the pipeline on the built-in synthetic motions")
    demo.add_argument(
        "--out", default="primimit-demo", help="output folder (default: %(default)s)"
    )
    demo.add_argument("--seed", type=int, default=0, help="performer seed (default 0)")
    demo.add_argument("--quiet", action="store_true", help="no progress display")
    _common_options(demo)
    demo.set_defaults(run=cmd_demo, paths={"--out": "folder"})


def _add_report(sub: Any) -> None:
    """``primimit report``: the HTML report of a saved results.json or a batch."""
    rep = sub.add_parser("report", help="write the HTML report from a saved results.json")
    rep.add_argument(
        "results", help="results.json written by `primimit demo`, or a `primimit batch` folder"
    )
    rep.add_argument(
        "--out", default="primimit-report", help="output folder (default: %(default)s)"
    )
    rep.add_argument("--quiet", action="store_true", help="no progress display")
    rep.set_defaults(run=report_or_corpus(cmd_report), paths={"--out": "folder"})


def _add_imitate(sub: Any) -> None:
    """``primimit imitate``: classify, reconstruct and make the torso imitate a file."""
    im = sub.add_parser("imitate", help="classify, reconstruct and make the torso imitate a file")
    im.add_argument("trajectory", help="tracking or motion file (any format read_tracking reads)")
    input_options(im)
    im.add_argument(
        "--out", default="primimit-imitation", help="output folder (default: %(default)s)"
    )
    reconstruction_options(im)
    im.add_argument(
        "--depth-m",
        type=float,
        default=0.1,
        help="hand plane in front of the shoulders for 2D input, metres",
    )
    im.add_argument("--mirror", action="store_true", help="mirror imitation (left drives right)")
    im.add_argument(
        "--follow-elbows",
        action="store_true",
        help="point the robot's upper arms at the performer's elbows (default: paper's posture)",
    )
    im.add_argument(
        "--engine",
        choices=ENGINES,
        default="rapier",
        help="torso physics: Rapier's multibody (default) or the 20x faster articulated engine",
    )
    _common_options(im)
    im.set_defaults(run=cmd_imitate, paths={"--primitives": "input", "--out": "folder"})


def _add_evaluate(sub: Any) -> None:
    """``primimit evaluate``: score classification and reconstruction against truth."""
    ev = sub.add_parser("evaluate", help="score classification and reconstruction against truth")
    ev.add_argument("trajectory", help="tracking or motion file")
    ev.add_argument("--truth", help="segment table CSV (arm,start_frame,end_frame,name,kind)")
    input_options(ev)
    ev.add_argument("--json", help="write the figures as JSON here (not measured: null)")
    ev.add_argument(
        "--expect",
        metavar="KIND",
        help="a recording with time tags (MSRC-12 action points): the primitive kind each "
        "tagged instance should show, e.g. circle (docs/evaluation.md)",
    )
    _common_options(ev)
    ev.set_defaults(
        run=cmd_evaluate, paths={"--primitives": "input", "--truth": "input", "--json": "file"}
    )


def _add_classify(sub: Any) -> None:
    """``primimit classify``: classify the hand movement in a tracking file."""
    cls = sub.add_parser("classify", help="classify the hand movement in a tracking file")
    cls.add_argument("trajectory", help="tracking or motion file (any format read_tracking reads)")
    input_options(cls)
    cls.add_argument(
        "--json",
        help="write segments, the decoder's idle runs and the Q/L signals as JSON here",
    )
    cls.add_argument(
        "--csv", help="write the segment table as CSV here (segments only, no idle runs)"
    )
    cls.add_argument(
        "--table",
        action="store_true",
        help="print every valid segment and idle run (file rows), not only the summary",
    )
    _common_options(cls)
    cls.set_defaults(
        run=cmd_classify, paths={"--primitives": "input", "--json": "file", "--csv": "file"}
    )


def _add_match(sub: Any) -> None:
    """``primimit match``: label a pre-cut gesture by its closest description."""
    mt = sub.add_parser("match", help="label a pre-cut gesture by its closest description")
    mt.add_argument("trajectory", help="tracking or motion file (any format read_tracking reads)")
    mt.add_argument("--frames", help="the gesture's frames FIRST-LAST (default: all)")
    input_options(mt)
    mt.add_argument("--json", help="write each hand's closest description and distances here")
    mt.add_argument(
        "--length", type=int, default=32, help="common length in gradients (default 32)"
    )
    arms_option(mt)
    mt.add_argument(
        "--classifier",
        "--mode",
        dest="classifier",
        choices=MATCH_MODES,
        default="paper",
        help="Eq. 3 after resampling (default), banded DTW over the chance level "
        "(calibrated) or unbanded DTW (dtw); docs/modes.md; --mode is the same option",
    )
    mt.set_defaults(run=cmd_match, paths={"--primitives": "input", "--json": "file"})


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="primimit",
        description="Primitive-based movement classification and humanoid imitation.",
    )
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    parser.add_argument("--version", action="version", version=f"primimit {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for add in (_add_demo, _add_report, _add_imitate, _add_evaluate, _add_classify, _add_match):
        add(sub)
    add_live_parser(sub)
    add_learn(sub)
    add_batch_command(sub)
    for command in sub.choices.values():
        # after the command too; SUPPRESS: a command without it keeps the main parser's value
        command.add_argument(
            "--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks"
        )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``primimit`` console script; returns the exit status."""
    parser = _parser()
    args = parser.parse_args(argv)
    run: Callable[[argparse.Namespace], int] = args.run
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _warning_line(args, warnings.showwarning)
            check_paths(args)  # before the work: a bad --out must not cost a simulation
            try:
                return run(args)
            finally:
                Progress.finish_all()
    except PrimimitError as exc:
        if args.debug:
            raise
        message = in_command_terms(str(exc), args, type(exc))
        print(f"primimit {args.command}: error: {message}", file=sys.stderr)
        return 1
    except ImportError as exc:  # an optional extra (video, c3d, plot) is not installed
        if args.debug:
            raise
        print(f"primimit {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:
        # The reader of stdout left (`primimit classify x | head`): stop quietly, as a
        # command killed by SIGPIPE would, and keep Python from failing again at exit.
        _silence_stdout()
        return 141


def _warning_line(args: argparse.Namespace, show: Callable[..., None]) -> Callable[..., None]:
    """Print primimit's warnings as one line naming the command and its flags, like its errors.

    Python's own format names the library line that warned (``cli.py:414``) and quotes its
    source, which tells a user of the command nothing; other warnings keep that format.
    """

    def show_warning(
        message: Warning | str,
        category: type[Warning],
        filename: str,
        lineno: int,
        file: TextIO | None = None,
        line: str | None = None,
    ) -> None:
        if issubclass(category, PrimimitWarning):
            line = in_command_terms(str(message), args, category)
            Progress.print_line(f"primimit {args.command}: warning: {line}", file)
        else:
            show(message, category, filename, lineno, file, line)

    return show_warning


def _silence_stdout() -> None:
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError, _io.UnsupportedOperation):
        pass
