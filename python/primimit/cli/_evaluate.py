"""``primimit evaluate``: a classification scored against a file's truth or its time tags.

With a segment table (``--truth``, or a synthetic motion's own truth) the paper's
procedures run (`primimit.experiment.evaluate_motion`); with a recording that carries time
tags instead (MSRC-12 action points) the classification is measured against them
(`primimit.event_evaluation`). Frames printed are the file's rows (`FrameMap`).
"""

from __future__ import annotations

import argparse
from functools import partial
from pathlib import Path

from .._common.fileio import write_atomic
from ..errors import ParameterError
from ..io import guess_format
from ..pipeline import FrameMap, Streams, basic_step
from ..primitives import PrimitiveSet, read_segment_rows
from ._input import (
    classify_streams,
    load_primitives,
    read_streams,
    truth_on_stream_frames,
)
from ._output import cell, strict_json

__all__ = ["LABELLED_FORMATS", "cmd_evaluate"]

LABELLED_FORMATS = ("synth", "kinect", "table")
"""The formats whose files may carry ground truth or time tags; any other needs ``--truth``."""


def cmd_evaluate(args: argparse.Namespace) -> int:
    """Score against ``--truth``, the motion's own truth, or the recording's time tags."""
    # everything but the recording first: a video's pose estimation takes seconds
    rows = list(read_segment_rows(Path(args.truth))) if args.truth else None
    kind = args.format or guess_format(args.trajectory)
    if rows is None and kind not in LABELLED_FORMATS:
        raise ParameterError(
            f"--truth: expected a segment table, got none (a file of format {kind} carries "
            f"no ground truth): {args.trajectory}"
        )
    if rows is not None and args.expect is not None:
        raise ParameterError(
            "--expect: expected a recording's time tags to measure, got --truth, whose rows "
            "name their own kinds"
        )
    primitives = load_primitives(args.primitives)
    if args.expect is not None and args.expect not in primitives.kinds:
        kinds = ", ".join(dict.fromkeys(primitives.kinds))
        raise ParameterError(
            f"--expect: expected a kind of the primitive set ({kinds}), got {args.expect!r}"
        )
    streams = read_streams(args, primitives)
    truth, note = list(streams.truth), ""
    if rows is not None:
        truth, note = truth_on_stream_frames(rows, streams)
    if not truth and rows is None and streams.annotations:
        return _against_events(args, streams, primitives)
    if not truth:
        raise ParameterError(
            "--truth: expected a segment table (the file has neither ground truth nor time tags)"
        )
    if args.expect is not None:
        raise ParameterError(
            "--expect: expected a recording's time tags to measure, got a motion file with "
            "ground truth segments"
        )
    return _against_truth(args, streams, primitives, truth, note)


def _against_truth(
    args: argparse.Namespace,
    streams: Streams,
    primitives: PrimitiveSet,
    truth: list[object],
    note: str,
) -> int:
    from ..evaluation.experiment import evaluate_motion
    from ..reconstruction import reconstruct_segments

    result = evaluate_motion(
        streams,
        primitives,
        truth=truth,
        reconstructor=partial(reconstruct_segments, step_length=basic_step(streams)),
        threshold=args.threshold,
        arms=args.arms,
        name=Path(args.trajectory).stem,
        fps=streams.fps,
        mode=args.classifier,
    )
    rms_head = f"RMS Eq.7 {streams.units}"
    width = len(rms_head) + 2
    print(
        f"{'arm':<7}{'TP':>5}{'FP':>5}{'FN':>5}{'precision':>11}{'recall':>8}{'F1':>7}"
        f"{rms_head:>{width}}{'filled frames':>15}"
    )
    for arm, s in result.streams.items():
        v = s.validity
        rms = s.reconstruction_rms.get("scaled", float("nan"))
        print(
            f"{arm:<7}{v.true_positives:>5}{v.false_positives:>5}{v.false_negatives:>5}"
            f"{cell(v.precision, '.2f'):>11}{cell(v.recall, '.2f'):>8}"
            f"{cell(v.f1, '.2f'):>7}{cell(rms, '.2f'):>{width}}{s.n_filled:>15}"
        )
    if note:
        print(note)
    filled = sum(s.n_filled for s in result.streams.values())
    if filled:
        # Gaps longer than the cleaning's limit stay NaN in classify/imitate; the evaluation
        # bridges them so that frame indices stay those of the truth, and says so.
        print(
            f"note: {filled} frames in tracker gaps were interpolated linearly for this "
            "evaluation ('filled'); classify and imitate keep such gaps"
        )
    if args.json:
        doc = {
            arm: {
                "validity": s.validity.to_dict(),
                "reconstruction_rms": s.reconstruction_rms,
                "segment_rms": s.segment_rms,
                "n_filled": s.n_filled,
                "endpoint": streams.endpoint_joints.get(arm),
            }
            for arm, s in result.streams.items()
        }
        write_atomic(args.json, strict_json(doc))
    return 0


def _against_events(args: argparse.Namespace, streams: Streams, primitives: PrimitiveSet) -> int:
    from ..evaluation.events import evaluate_events

    found = classify_streams(streams, primitives, args)
    tags = streams.annotations
    result = evaluate_events(
        found,
        [a.frame for a in tags],
        fps=streams.fps,
        expect=args.expect,
        labels=[a.label for a in tags],
    )
    frames = FrameMap(streams)
    rows = [frames.row_of_time(a.time_s) if not frames.identity else a.frame for a in tags]
    arms = list(found)
    labels = sorted({a.label for a in tags})
    print(
        f"classifier: {args.classifier}; {len(tags)} time tags ({', '.join(labels)}); "
        f"{streams.fps:g} fps"
    )
    head = "".join(f"{arm + ' kind':>12}{arm + ' to edge s':>16}" for arm in arms)
    print(f"{'instance':>8}{'frame':>8}{'time s':>11}{head}")
    for number, (instance, row, tag) in enumerate(
        zip(result.instances, rows, tags, strict=True), 1
    ):
        cells = "".join(
            f"{instance.kinds[arm]:>12}"
            f"{cell(instance.boundary_frames[arm] / streams.fps, '.2f'):>16}"
            for arm in arms
        )
        print(f"{number:>8}{row:>8}{tag.time_s:>11.3f}{cells}")
    if args.expect is not None:
        shares = ", ".join(f"{arm} {cell(v, '.2f')}" for arm, v in result.share_covered.items())
        runs = ", ".join(f"{arm} {result.repetitions[arm]}" for arm in arms)
        print(f"share of instances inside a valid {args.expect} segment: {shares}")
        print(
            f"repetitions found (runs of {args.expect} segments): {runs}; instances tagged: "
            f"{result.n_instances}"
        )
    else:
        print("pass --expect KIND (e.g. circle) for the share covered and the repetitions")
    if frames.note():
        print(frames.note())
    if args.json:
        doc = result.to_dict()
        for entry, row, tag in zip(doc["instances"], rows, tags, strict=True):
            entry["stream_frame"] = entry.pop("frame")
            entry["frame"], entry["time_s"] = row, tag.time_s
        doc["source"], doc["classifier"] = streams.source, args.classifier
        write_atomic(args.json, strict_json(doc))
    return 0
