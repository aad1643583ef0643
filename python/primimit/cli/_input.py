"""How the file commands (classify, imitate, evaluate, match) read their input.

The options they share (the primitive set, the recording's format and projection, the
options its reader takes, the classifier) and the end-point streams they classify, with
errors in the command's terms: `in_command_terms` rewrites the library's messages, which
name Python parameters (``fps:``, ``pass length_unit=``), to name the command's flags.
"""

from __future__ import annotations

import argparse
import re
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from ..classification import DEFAULT_MODE, MODES, Classification, classify_body
from ..errors import ParameterError, PrimimitError
from ..io import LENGTH_UNITS, guess_format
from ..pipeline import (
    FrameMap,
    Streams,
    streams_from_file,
    untracked_runs,
)
from ..primitives import PrimitiveSet, SegmentRow
from ..reconstruction import ANCHORS, IMITATE_BLEND
from ._progress import Progress

__all__ = [
    "arms_option",
    "classifier_option",
    "classify_streams",
    "gap_note",
    "in_command_terms",
    "input_options",
    "load_primitives",
    "read_streams",
    "reader_options",
    "reconstruction_options",
    "truth_on_stream_frames",
]


def input_options(p: argparse.ArgumentParser) -> None:
    """The options of a command that reads a recording: set, format, projection, reader."""
    p.add_argument("--primitives", help="primitive-set JSON (default: the shipped set)")
    p.add_argument("--format", help="override the guessed file format")
    p.add_argument(
        "--projection",
        choices=("frontal", "3d"),
        help="3D recordings: the front plane as a camera sees it (2D) or forward, left, up "
        "(3D); default: 3d for a 3D primitive set, else frontal",
    )
    p.add_argument(
        "--fps",
        type=float,
        help="the recording's frame rate, where the file stores none or to override it "
        "(OpenPose JSON, MediaPipe, tables, video)",
    )
    p.add_argument(
        "--frame-size",
        metavar="WxH",
        help="image size in pixels, e.g. 1920x1080, for normalized MediaPipe coordinates "
        "or OpenPose JSON",
    )
    p.add_argument(
        "--joints",
        metavar="ROLE=NAME,...",
        help="which of the recording's joints play which role, for names primimit does not "
        "know, e.g. left_shoulder=LSJC,left_wrist=LWJC,right_shoulder=RSJC,right_wrist=RWJC "
        "(roles: primimit.io.ROLES)",
    )
    p.add_argument(
        "--length-unit",
        help=f"a BVH file's length unit ({', '.join(LENGTH_UNITS)} or metres per unit; "
        "default: guessed from the skeleton)",
    )
    p.add_argument(
        "--quiet", action="store_true", help="no progress bar (none is drawn off a terminal)"
    )


# The reader options the command line passes on, and the formats whose readers take them.
_READER_OPTIONS = {
    "fps": ("openpose", "mediapipe", "table", "video"),
    "frame_size": ("openpose", "mediapipe"),
    "length_unit": ("bvh",),
}


def _frame_size(text: str) -> tuple[int, int]:
    width, sep, height = text.lower().partition("x")
    if not (sep and width.strip().isdigit() and height.strip().isdigit()) or not (
        int(width) > 0 and int(height) > 0
    ):
        raise ParameterError(
            f"--frame-size: expected WIDTHxHEIGHT, two integers > 0, e.g. 1920x1080, got {text!r}"
        )
    return int(width), int(height)


def _length_unit(text: str) -> str | float:
    if text in LENGTH_UNITS:
        return text
    try:
        return float(text)
    except ValueError:
        raise ParameterError(
            f"--length-unit: expected one of {', '.join(LENGTH_UNITS)} or metres per unit, "
            f"got {text!r}"
        ) from None


def _joints(text: str) -> dict[str, str]:
    pairs = [item.partition("=") for item in text.split(",") if item.strip()]
    if not pairs or any(not (sep and role.strip() and name.strip()) for role, sep, name in pairs):
        raise ParameterError(
            f"--joints: expected ROLE=NAME pairs separated by commas, e.g. "
            f"left_wrist=LWJC,right_wrist=RWJC, got {text!r}"
        )
    return {role.strip(): name.strip() for role, _, name in pairs}


def reader_options(args: argparse.Namespace, kind: str) -> dict[str, object]:
    """The reader options given on the command line, checked against the file's format."""
    given: dict[str, object] = {}
    if args.fps is not None:
        given["fps"] = args.fps
    if args.frame_size is not None:
        given["frame_size"] = _frame_size(args.frame_size)
    if args.length_unit is not None:
        given["length_unit"] = _length_unit(args.length_unit)
    for name in given:
        if kind not in _READER_OPTIONS[name]:
            flag = "--" + name.replace("_", "-")
            raise ParameterError(
                f"{flag}: expected a recording of format {', '.join(_READER_OPTIONS[name])}, "
                f"got format {kind}, whose reader takes it from the file: {args.trajectory}"
            )
    return given


# The library's parameters that a command's flags set, by the flag's argparse dest; a
# parameter is named as a flag only in a command that has the flag.
_FLAG_OF_PARAMETER = {
    "fps": "fps",
    "frame_size": "frame_size",
    "length_unit": "length_unit",
    "format": "format",
    "joints": "joints",
    "threshold": "threshold",
    "depth_m": "depth_m",
    "length": "length",
    "seed": "seed",
    "projection": "projection",
    "blend": "blend",
    "mode": "classifier",
}
# Advice written for API users, said as the command line's.
_ADVICE = (
    (
        "read with require_hands=False and map them with attend(joints=...), or --joints on "
        "the command line",
        "map them with --joints ROLE=NAME,...",
    ),
    ("pass joints={role: name}", "pass --joints ROLE=NAME,..."),
    ("--frame-size: expected (width, height)", "--frame-size: expected WIDTHxHEIGHT"),
)


def in_command_terms(
    message: str, args: argparse.Namespace, error: type[Warning | Exception] = PrimimitError
) -> str:
    """A library error's or warning's message, naming the command's flags.

    ``pass fps=`` becomes ``pass --fps``; a message's leading ``fps:`` becomes ``--fps:``
    in a parameter error or a warning that says to pass it, not in a file's error (a file's
    own ``fps`` entry is no flag). Only the flags the command has are named.
    """
    flags = {
        name: "--" + dest.replace("_", "-")
        for name, dest in _FLAG_OF_PARAMETER.items()
        if dest in vars(args)
    }
    for name, flag in flags.items():
        message = re.sub(rf"\bpass {name}=(?= )", f"pass {flag}", message)
    head, sep, rest = message.partition(":")
    if sep and head in flags:
        asks = issubclass(error, ParameterError) or f"pass {flags[head]}" in message
        if asks:
            message = flags[head] + sep + rest
    for api, command in _ADVICE:
        message = message.replace(api, command)
    return message


def arms_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--arms",
        choices=("all", "same"),
        default="all",
        help="compare each hand with all descriptions (paper) or its own arm's",
    )


def reconstruction_options(p: argparse.ArgumentParser) -> None:
    """``imitate``'s reconstruction: the mode, and the scaled mode's junction blending."""
    p.add_argument(
        "--reconstruction",
        choices=("scaled", "basic"),
        default="scaled",
        help="reconstruction: Eq. 7 positioned and scaled (default) or basic (1 px per frame "
        "on a synthetic motion, the median input step on a recording)",
    )
    p.add_argument(
        "--blend",
        type=int,
        default=IMITATE_BLEND,
        metavar="FRAMES",
        help="scaled reconstruction: fade each segment's path in and out over this many "
        "frames, the input filling the rest, so the via-points do not jump where segments "
        "start and end (default %(default)s; 0: Eq. 7's plain average)",
    )
    p.add_argument(
        "--anchor",
        choices=ANCHORS,
        default="start",
        help="where a paper-mode segment's description is laid: at its start (default, "
        "DESIGN.md's reading of Eq. 7) or at its best-matching window, boxed over the laid "
        "frames (closer to the input on 89 of 96 MSRC-12 hands; decoder segments are laid "
        "along their alignment either way)",
    )


def classifier_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--classifier",
        "--mode",
        dest="classifier",
        choices=MODES,
        default=DEFAULT_MODE,
        help="the paper's Eq. 5/6 (default) or the decoder (docs/decoder.md; calibrated "
        "is another name of it); --mode is the same option under the API's name",
    )


def gap_note(streams: Streams, *, shown: int = 3) -> str:
    """One line naming the tracker gaps left in the streams (file rows), or "" if none.

    The cleaning bridges short gaps only (`primimit.clean`'s ``max_gap_s``); a longer one
    stays NaN and the classification runs on each side of it on its own (``nan="split"``),
    which the user should hear of rather than find in the table. At most ``shown`` gaps per
    arm are named, the rest counted.
    """
    frames = FrameMap(streams)
    parts = []
    for arm, stream in streams.endpoints.items():
        runs = untracked_runs(stream)
        if not runs:
            continue
        named = [
            f"rows {frames.row(a)}..{frames.row(b)} ({b - a + 1} frames)" for a, b in runs[:shown]
        ]
        more = f" and {len(runs) - shown} more" if len(runs) > shown else ""
        parts.append(f"{arm} hand {', '.join(named)}{more}")
    if not parts:
        return ""
    return (
        "note: tracker gaps longer than the cleaning bridges, left unclassified (each side "
        f"classified on its own): {'; '.join(parts)}: {streams.source}"
    )


def classify_streams(
    streams: Streams, primitives: PrimitiveSet, args: argparse.Namespace
) -> dict[str, Classification]:
    """Classify both hands; a stream with long tracker gaps is split there, and said so."""
    note = gap_note(streams)
    if note:
        Progress.print_line(f"primimit {args.command}: {note}")
    return classify_body(
        streams.endpoints,
        primitives,
        threshold=args.threshold,
        arms=args.arms,
        mode=args.classifier,
        nan="split",
    )


def load_primitives(path: str | None) -> PrimitiveSet:
    return PrimitiveSet.default() if path is None else PrimitiveSet.load(path)


def read_streams(args: argparse.Namespace, primitives: PrimitiveSet) -> Streams:
    """The recording's end-point streams, with a progress bar over a video's frames."""
    # a 3D recording is projected to the front plane unless the set itself is 3D
    projection = args.projection or ("3d" if primitives.n_dims == 3 else "frontal")
    kind = args.format or guess_format(args.trajectory)
    options = reader_options(args, kind)
    progress = Progress(quiet=args.quiet or kind != "video")
    if progress.enabled:
        options["progress"] = progress.update
    joints = None
    if args.joints is not None:
        # the reader's own hand check knows only the names primimit knows; attention then
        # checks the hands with the mapping
        joints = _joints(args.joints)
        if kind != "synth":  # a synthetic motion file takes no options: its error says so
            options["require_hands"] = False
    try:
        streams = streams_from_file(
            args.trajectory, format=kind, projection=projection, joints=joints, **options
        )
    finally:
        progress.finish()
    n_dims = next(iter(streams.endpoints.values())).shape[1]
    if n_dims != primitives.n_dims:
        # said in the command's terms: the library's message names its `trajectory`
        which = args.primitives or "the shipped set"
        need = "3d" if primitives.n_dims == 3 else "frontal"
        hint = f"--projection {need} or " if projection != need else ""
        raise ParameterError(
            f"--projection {projection}: expected {primitives.n_dims}D end-points to match "
            f"the {primitives.n_dims}D primitive set ({which}), got {n_dims}D; pass {hint}a "
            f"{n_dims}D set with --primitives: {streams.source}"
        )
    return streams


def _nearest(times: np.ndarray, t: float) -> int:
    i = int(np.clip(np.searchsorted(times, t), 1, max(len(times) - 1, 1)))
    return i - 1 if len(times) == 1 or t - times[i - 1] <= times[i] - t else i


def truth_on_stream_frames(
    rows: Sequence[SegmentRow], streams: Streams
) -> tuple[list[SegmentRow], str]:
    """Map a truth table's frames, the file's own, to the cleaned streams' frames by time.

    The cleaning trims untracked leading and trailing frames and may resample, so the
    streams' frame ``i`` is not the file's frame ``i``. Returns the rows on the streams'
    frames and a note saying so (empty when the frames are the file's).
    """
    before, after = streams.input_timestamps_s, streams.timestamps_s
    if before is None or after is None or after.size == 0 or np.array_equal(before, after):
        return list(rows), ""
    step = 1.0 / streams.fps
    mapped = []
    for row in rows:
        where = f"{row.arm} {row.name!r}, file frames {row.start_frame}..{row.end_frame}"
        if not 0 <= row.start_frame <= row.end_frame < len(before):
            raise ParameterError(
                f"--truth: expected 0 <= start_frame <= end_frame < {len(before)} (the "
                f"file's frames), got {where}"
            )
        first, last = before[row.start_frame], before[row.end_frame]
        if last < after[0] - step / 2 or first > after[-1] + step / 2:
            raise ParameterError(
                f"--truth: {where} lies outside the cleaned recording (the cleaning trimmed "
                f"the frames before {after[0]:.3f} s and after {after[-1]:.3f} s, where the "
                f"arms were not tracked): {streams.source}"
            )
        start, end = _nearest(after, float(first)), _nearest(after, float(last))
        mapped.append(replace(row, start_frame=start, end_frame=end))
    note = (
        f"note: --truth frames are the file's ({len(before)}); the cleaning kept "
        f"{len(after)} frames at {streams.fps:g} fps from {after[0] - before[0]:.3f} s in, "
        "so the truth was mapped to them by time"
    )
    return mapped, note
