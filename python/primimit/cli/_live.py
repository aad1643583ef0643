"""``primimit live``: frames as JSON lines in, each final segment out as it happens.

The input format is in ``docs/live.md``: one JSON object per line, ``{"time_s": t,
"joints": {"left_wrist": [x, y], "right_wrist": [x, y], ...}}``; a hand that is missing
or ``null`` is a tracker gap. A malformed line is a :class:`TrackingFormatError` naming
the line: by default a warning and the line is a gap (``--on-error skip``), or the end of
the command (``--on-error stop``). Ctrl-C (or the end of the input) flushes both hands'
streams and prints what they still held.

With ``--robot FILE`` the torso follows (`primimit.LiveImitation`), ``--delay-s`` behind
the input, and each frame it plays is a JSON line of its joint angles in ``FILE``; the
performer's proportions are measured on ``--body``, a recording of the same performer in
the same coordinates (any file `primimit.read_tracking` reads).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
import warnings
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from ..classification import DEFAULT_THRESHOLD, Decision, Stream, StreamConfig
from ..errors import ParameterError, PrimimitWarning, TrackingFormatError
from ..io import GapBridge, GlitchFilter, Tracking
from ..io.attention import BodyMeasurements
from ..primitives import PrimitiveSet
from ..robot.live import LiveImitation, Played

__all__ = ["FrameClock", "add_live_parser", "cmd_live", "parse_frame", "replay"]

_ARMS = ("left", "right")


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
        "--extent",
        type=float,
        help="the workspace's size in the input's units (default: measured on the warm-up)",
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
        run=cmd_live, paths={"--input": "input", "--robot": "file", "--body": "input"}
    )


def parse_frame(
    line: str, number: int, joints: tuple[str, str], n_dims: int
) -> tuple[np.ndarray, float | None]:
    """The ``(2, n_dims)`` hands of one JSON line (NaN rows for missing hands), and its time.

    The time is the line's ``time_s`` in seconds, or None where the line has none.

    Raises
    ------
    TrackingFormatError
        For a line that is not such an object, naming the line.
    """
    try:
        doc = json.loads(line)
    except ValueError as exc:
        raise TrackingFormatError(f"line {number}: expected a JSON object, got {exc}") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("joints"), dict):
        raise TrackingFormatError(
            f'line {number}: expected an object with "joints", got {line.strip()[:60]!r}'
        )
    out = np.full((2, n_dims), np.nan)
    for k, name in enumerate(joints):
        value = doc["joints"].get(name)
        if value is None:
            continue
        if (
            not isinstance(value, list)
            or len(value) != n_dims
            or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
        ):
            raise TrackingFormatError(
                f"line {number}: expected {name} as {n_dims} numbers, got {value!r}"[:120]
            )
        row = np.asarray(value, dtype=np.float64)
        if not np.all(np.isfinite(row)):
            raise TrackingFormatError(f"line {number}: expected finite {name}, got {value!r}")
        out[k] = row
    time_s = doc.get("time_s")
    if time_s is None:
        return out, None
    if (
        not isinstance(time_s, int | float)
        or isinstance(time_s, bool)
        or not math.isfinite(time_s)
    ):
        raise TrackingFormatError(
            f"line {number}: expected time_s in seconds, got {time_s!r}"[:120]
        )
    return out, float(time_s)


class FrameClock:
    """The stream's frames from the lines' times, on a clock of ``fps`` frames per second.

    A line at ``time_s`` is frame ``round((time_s - t0) * fps)``. The frames a tracker
    dropped (a jump in time) become gaps, NaN rows, as in the batch's cleaning; a line with
    no ``time_s`` is the next frame. A line at a frame already taken (a tracker faster than
    ``--fps``) is skipped, and one more than ``max_gap_s`` after the last, or before it, is
    a `TrackingFormatError` naming the line.
    """

    def __init__(self, fps: float, max_gap_s: float = 3600.0) -> None:
        self._fps, self._max_gap = fps, int(max_gap_s * fps)
        self._t0: float | None = None
        self._next = 0  # the next frame the stream takes

    def frames(self, time_s: float | None, number: int) -> int:
        """How many frames this line advances the stream by: 0 (skip it), 1, or 1 + gaps."""
        if time_s is None:
            self._next += 1
            return 1
        if self._t0 is None:
            self._t0 = time_s - self._next / self._fps
        frame = round((time_s - self._t0) * self._fps)
        if frame < self._next - 1:
            raise TrackingFormatError(
                f"line {number}: expected time_s after the previous frame's, got {time_s!r}"
            )
        if frame < self._next:
            return 0
        if frame - self._next > self._max_gap:
            raise TrackingFormatError(
                f"line {number}: time_s {time_s!r} is {(frame - self._next) / self._fps:.0f} s "
                "after the previous frame (at most an hour's gap)"
            )
        advance = frame - self._next + 1
        self._next = frame + 1
        return advance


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


def _video_lines(frames: _Frames, pace: bool) -> Iterator[str]:
    """A video's frames as the JSON lines `parse_frame` reads; a file paced at its own rate.

    Each joint is there under its role name too (``left_wrist``, ``left_shoulder``, ...).
    """
    from ..io import resolve_joints

    roles: dict[str, str] | None = None
    started = time.perf_counter()
    for time_s, joints, _rate in frames:
        if roles is None:
            roles = resolve_joints(tuple(joints), "video")
        named = {**joints, **{role: joints[name] for role, name in roles.items()}}
        if pace:
            wait = started + time_s - time.perf_counter()
            if wait > 0:
                time.sleep(wait)
        yield json.dumps({"time_s": time_s, "joints": named}) + "\n"


def _show(decision: Decision, fps: float, *, as_json: bool, out: TextIO) -> None:
    s = decision.segment
    if as_json:
        doc = {**s.to_dict(), "decided_frame": decision.decided_frame}
        doc["latency_s"] = (decision.decided_frame - s.last_frame) / fps
        out.write(json.dumps(doc) + "\n")
    else:
        out.write(
            f"{s.arm:5}  {s.first_frame / fps:8.2f}-{s.last_frame / fps:8.2f} s  "
            f"{s.name} ({s.kind})  confidence {s.confidence or 0.0:.2f}  "
            f"decided +{(decision.decided_frame - s.last_frame) / fps:.2f} s"
            f"{'' if s.valid else '  (not valid)'}\n"
        )
    out.flush()


def _measured_body(args: argparse.Namespace) -> tuple[Tracking, BodyMeasurements] | None:
    """The ``--body`` recording and ``attend``'s measurements of it (None without it)."""
    if args.body is None:
        return None
    from ..io import read_tracking
    from ..io.attention import attend

    body = read_tracking(args.body)
    return body, attend(body, normalize=None).measurements


def _glitch_threshold(
    args: argparse.Namespace, measured: tuple[Tracking, BodyMeasurements] | None
) -> float | None:
    """``--glitch-threshold``, or half the ``--body`` recording's shoulder width, or None."""
    if args.glitch_threshold is not None:
        return float(args.glitch_threshold)
    return None if measured is None else 0.5 * measured[1].shoulder_width


def _robot(
    args: argparse.Namespace, measured: tuple[Tracking, BodyMeasurements] | None
) -> LiveImitation | None:
    """The live robot ``--robot`` asks for, its performer measured on ``--body``."""
    if args.robot is None or measured is None:
        return None
    from ..io import resolve_joints
    from ..robot.retarget import PerformerProportions

    body, measurements = measured
    roles = resolve_joints(body.joint_names, body.format)
    missing = [r for r in ("left_shoulder", "right_shoulder") if r not in roles]
    if missing:
        raise ParameterError(f"--body: expected shoulders, got no {missing[0]}: {args.body}")
    # the shoulders where the live frames have them (the recording's coordinates, median
    # over its frames), the arm lengths as attend measures them
    shoulders = {arm: np.nanmedian(body.joint(roles[f"{arm}_shoulder"]), axis=0) for arm in _ARMS}
    performer = PerformerProportions(shoulders, dict(measurements.arm_length), measurements.units)
    return LiveImitation(performer, fps=args.fps, delay_s=args.delay_s)


def _write_played(played: Played | None, fps: float, out: TextIO) -> None:
    if played is None:
        return
    im = played.imitation
    for k, row in enumerate(im.joint_angles):
        frame = played.first_frame + k
        angles = dict(zip(im.joint_names, (round(float(v), 6) for v in row), strict=True))
        out.write(json.dumps({"frame": frame, "time_s": frame / fps, "joint_angles": angles}))
        out.write("\n")
    out.flush()


def _source(args: argparse.Namespace) -> tuple[Iterable[str], TextIO | None]:
    """The input's lines, and the file to close after (None for a video or a camera).

    For a video or a camera, ``args.fps`` becomes its frame rate unless given.
    """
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
    if args.robot is not None and args.body is None:
        raise ParameterError("--robot: expected --body RECORDING to measure the performer on")
    if args.fps is None and args.video is None and args.camera is None:
        args.fps = 30.0
    lines, source = _source(args)  # first: a video's frame rate is the stream's
    try:
        measured = _measured_body(args)  # read once, for the robot and the glitch threshold
        robot = _robot(args, measured)
        threshold = _glitch_threshold(args, measured)
        if robot is None:
            return _run_live(args, lines, threshold, None, None)
        # a stream, written line by line as the robot plays (like standard output)
        with Path(args.robot).open("w", encoding="utf-8") as angles:
            return _run_live(args, lines, threshold, robot, angles)
    finally:
        if source is not None and source is not sys.stdin:
            source.close()


def _run_live(
    args: argparse.Namespace,
    lines: Iterable[str],
    threshold: float | None,
    robot: LiveImitation | None,
    angles: TextIO | None,
) -> int:
    """Read the frames, print the decisions, drive the robot if there is one."""
    primitives = PrimitiveSet.default()
    n_dims = int(primitives.gradients[0].shape[1])
    config = StreamConfig(max_lag_s=args.max_lag_s)
    streams = [
        Stream(
            primitives,
            config=config,
            fps=args.fps,
            arm=arm,
            threshold=args.threshold,
            extent=args.extent,
        )
        for arm in _ARMS
    ]
    joints = (args.left_joint, args.right_joint)
    clock = FrameClock(args.fps)
    bridge = GapBridge(args.fps, args.max_gap_s, n_streams=len(_ARMS))
    glitches = None if threshold is None else GlitchFilter(threshold, n_streams=len(_ARMS))
    out = sys.stdout

    def show(decisions: list[Decision], hands: np.ndarray) -> None:
        """Print the decisions; the robot takes the frames ``hands`` (2, n, n_dims) too."""
        for d in decisions:
            _show(d, args.fps, as_json=args.json, out=out)
        if robot is not None and angles is not None:
            rows = {arm: hands[k] for k, arm in enumerate(_ARMS)}
            _write_played(robot.push(rows, decisions), args.fps, angles)

    def push(frames: np.ndarray) -> None:
        """The bridged ``(n, 2, n_dims)`` frames into both streams and the robot."""
        rows = frames.transpose(1, 0, 2)
        pairs = zip(streams, rows, strict=True)
        show([d for stream, part in pairs for d in stream.push_decisions(part)], rows)

    try:
        for number, line in enumerate(lines, start=1):
            if not line.strip():
                continue
            try:
                hands, time_s = parse_frame(line, number, joints, n_dims)
                advance = clock.frames(time_s, number)
            except TrackingFormatError as exc:
                if args.on_error == "stop":
                    raise
                warnings.warn(f"{exc}; read as a gap", PrimimitWarning, stacklevel=1)
                hands, advance = np.full((2, n_dims), math.nan), clock.frames(None, number)
            if not advance:
                continue
            # the frames a jump in time skipped are gaps, then this line's frame
            frames = np.full((advance, 2, n_dims), math.nan)
            frames[-1] = hands
            push(bridge.push(frames if glitches is None else glitches.push(frames)))
    except KeyboardInterrupt:
        pass  # flush below: Ctrl-C ends the stream, not the segments it held
    finally:
        if glitches is not None:
            push(bridge.push(glitches.flush()))
        push(bridge.flush())
        flushed = [d for stream in streams for d in stream.flush_decisions()]
        show(flushed, np.zeros((2, 0, n_dims)))
        if robot is not None and angles is not None:
            _write_played(robot.flush(), args.fps, angles)
    return 0
