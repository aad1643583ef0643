"""``primimit live``: frames as JSON lines in, each final segment out as it happens.

The input format is in ``docs/live.md``: one JSON object per line, ``{"time_s": t,
"joints": {"left_shoulder": [x, y], "left_wrist": [x, y], ...}}`` (2-D or 3-D); a joint
that is missing or ``null`` is a tracker gap. A malformed line is a
:class:`TrackingFormatError` naming the line: by default a warning and the line is a gap
(``--on-error skip``), or the end of the command (``--on-error stop``). The hands are read
in the body frame (`primimit.io.LiveAttention`, ``--frame body``) or as they are
(``--frame input``); ``_live_run`` holds the steps a line goes through. Ctrl-C (or the end
of the input) flushes both hands' streams and prints what they still held.

With ``--robot FILE`` the torso follows (`primimit.LiveImitation`), ``--delay-s`` behind
the input, and each frame it plays is a JSON line of its joint angles in ``FILE``; the
performer's proportions are measured on ``--body``, a recording of the same performer and
camera (any file `primimit.read_tracking` reads).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from ..classification import DEFAULT_THRESHOLD, Decision, Stream, StreamConfig
from ..errors import ParameterError, TrackingFormatError
from ..io import Tracking
from ._live_input import SampleClock, parse_frame

__all__ = ["SampleClock", "add_live_parser", "cmd_live", "parse_frame", "replay"]


def add_live_parser(sub: Any) -> None:
    """Register ``primimit live`` on the CLI's subparsers."""
    live = sub.add_parser(
        "live", help="classify frames from standard input (JSON lines) as they arrive"
    )
    where = live.add_mutually_exclusive_group()
    where.add_argument("--input", help="read the JSON lines from this file (default: stdin)")
    where.add_argument(
        "--video",
        metavar="FILE",
        help="track a video file with MediaPipe Pose, played at its own rate (video extra)",
    )
    where.add_argument(
        "--camera",
        type=int,
        metavar="INDEX",
        help="track a camera with MediaPipe Pose (video extra), e.g. 0",
    )
    where.add_argument(
        "--replay",
        metavar="RECORDING",
        help="play a recording (any file `primimit classify` reads) frame by frame, as fast "
        "as possible (--pace: at its own rate)",
    )
    live.add_argument(
        "--pace", action="store_true", help="with --replay: play at the recording's own rate"
    )
    live.add_argument("--json", action="store_true", help="print each segment as a JSON line")
    live.add_argument(
        "--fps",
        type=float,
        help="frame rate (default: a video's own, else 30)",
    )
    live.add_argument(
        "--max-lag-s",
        type=float,
        default=StreamConfig().max_lag_s,
        help="longest a decision waits after a segment's last frame (default %(default)s s)",
    )
    live.add_argument(
        "--warmup-s",
        type=float,
        default=StreamConfig().warmup_s,
        help="how much of the stream the noise floor, the extent and the body frame are "
        "measured on when not given (default %(default)s s; docs/live.md)",
    )
    live.add_argument(
        "--extent",
        type=float,
        help="the workspace's size in the input's units (default: measured on the stream's "
        "warm-up)",
    )
    live.add_argument(
        "--glitch-threshold",
        type=float,
        help="repair glitches farther than this from their 7-frame median, as `clean` does "
        "(default: half the --body recording's shoulder width; none without --body)",
    )
    live.add_argument(
        "--max-gap-s",
        type=float,
        default=0.2,
        help="bridge a hand's tracker gaps up to this long, as `clean` does (default "
        "%(default)s s; frames wait for the hand to come back at most this long)",
    )
    live.add_argument(
        "--frame",
        choices=("auto", "body", "input"),
        default="auto",
        help="read the hands in the body frame (shoulder-centred, in shoulder widths, as "
        "`primimit classify` reads a recording; the lines need left_shoulder and "
        "right_shoulder), or as they are; auto (default): body if the first line names both "
        "shoulders",
    )
    live.add_argument("--left-joint", default="left_wrist", help="the left hand's joint name")
    live.add_argument("--right-joint", default="right_wrist", help="the right hand's joint name")
    live.add_argument(
        "--on-error",
        choices=("skip", "stop"),
        default="skip",
        help="a malformed line: warn and read it as a gap (default), or stop",
    )
    live.add_argument(
        "--threshold",
        type=float,
        default=DEFAULT_THRESHOLD,
        help=f"confidence a segment needs to be valid (default {DEFAULT_THRESHOLD})",
    )
    live.add_argument(
        "--robot",
        metavar="FILE",
        help="drive the torso too, writing each frame's joint angles here as JSON lines",
    )
    live.add_argument(
        "--body",
        metavar="RECORDING",
        help="with --robot: a recording of the performer to measure the arms on",
    )
    live.add_argument(
        "--delay-s",
        type=float,
        default=2.0,
        help="with --robot: how far behind the input the robot plays (default %(default)s s; "
        "docs/live.md)",
    )
    live.set_defaults(
        run=cmd_live,
        paths={"--input": "input", "--robot": "file", "--body": "input", "--replay": "input"},
    )


def replay(
    stream: Stream,
    trajectory: np.ndarray,
    *,
    chunk_frames: int = 1,
    fps: float | None = None,
) -> Iterator[tuple[int, list[Decision]]]:
    """Play a recorded ``(n_frames, n_dims)`` trajectory into ``stream``.

    As fast as possible, or at ``fps`` frames per second (its own rate: wall-clock
    sleeps between chunks); then flushes. Yields ``(frames pushed so far, decisions)``
    after each chunk.
    """
    start = time.perf_counter()
    n = len(trajectory)
    for a in range(0, n, max(1, chunk_frames)):
        b = min(n, a + max(1, chunk_frames))
        if fps is not None:
            wait = start + a / fps - time.perf_counter()
            if wait > 0:
                time.sleep(wait)
        yield b, stream.push_decisions(trajectory[a:b])
    yield n, stream.flush_decisions()


def _lines(source: TextIO) -> Iterable[str]:
    yield from source


_Frames = Iterator[tuple[float, dict[str, Any], float]]


def _video_lines(frames: _Frames, pace: bool, format: str = "video") -> Iterator[str]:
    """Tracked frames as the JSON lines `parse_frame` reads; paced at their own rate if asked.

    Each joint is there under its role name too (``left_wrist``, ``left_shoulder``, ...),
    the roles of ``format``'s joint names.
    """
    from ..io import resolve_joints

    roles: dict[str, str] | None = None
    started, first = time.perf_counter(), None
    for time_s, joints, _rate in frames:
        if roles is None:
            roles = resolve_joints(tuple(joints), format)
            first = time_s
        named = {**joints, **{role: joints[name] for role, name in roles.items()}}
        if pace and first is not None:
            wait = started + (time_s - first) - time.perf_counter()
            if wait > 0:
                time.sleep(wait)
        yield json.dumps({"time_s": time_s, "joints": named}) + "\n"


def _recording_frames(tracking: Tracking) -> _Frames:
    """A recording's frames as a tracker delivers them: time, joints (None untracked), rate."""
    for t in range(tracking.n_frames):
        joints = {
            name: None if not np.isfinite(row).all() else row.tolist()
            for name, row in zip(tracking.joint_names, tracking.positions[t], strict=True)
        }
        yield float(tracking.timestamps_s[t]), joints, tracking.fps


def _source(args: argparse.Namespace) -> tuple[Iterable[str], TextIO | None]:
    """The input's lines, and the file to close after (None for a video, camera or replay).

    For a video, a camera or a replayed recording, ``args.fps`` becomes its frame rate
    unless given.
    """
    if args.replay is not None:
        from ..io import read_tracking

        tracking = read_tracking(args.replay)
        if args.fps is None:
            args.fps = tracking.fps
        return _video_lines(_recording_frames(tracking), args.pace, tracking.format), None
    if args.video is None and args.camera is None:
        source = sys.stdin if args.input is None else Path(args.input).open(encoding="utf-8")  # noqa: SIM115
        return _lines(source), source
    from ..io import video_frames

    frames = video_frames(args.video if args.video is not None else args.camera)
    first = next(frames, None)
    if first is None:
        raise TrackingFormatError(f"expected at least one video frame, decoded none: {args.video}")
    if args.fps is None:
        args.fps = first[2]

    def all_frames() -> _Frames:
        yield first
        yield from frames

    return _video_lines(all_frames(), pace=args.video is not None), None


def cmd_live(args: argparse.Namespace) -> int:
    """Run ``primimit live``."""
    from ._live_run import Body, run

    if args.robot is not None and args.body is None:
        raise ParameterError("--robot: expected --body RECORDING to measure the performer on")
    if args.fps is None and args.video is None and args.camera is None and args.replay is None:
        args.fps = 30.0
    lines, source = _source(args)  # first: a video's frame rate is the stream's
    try:
        body = None if args.body is None else Body.read(args.body)
        if args.robot is None:
            return run(args, lines, body, None)
        # a stream, written line by line as the robot plays (like standard output)
        with Path(args.robot).open("w", encoding="utf-8") as angles:
            return run(args, lines, body, angles)
    finally:
        if source is not None and source is not sys.stdin:
            source.close()
