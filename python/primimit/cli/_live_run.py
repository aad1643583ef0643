"""One run of ``primimit live``: lines to frames, cleaned, attended, classified, played.

Each line's joints go through the steps the batch takes on a recording, frame by frame:
the sample's time (`SampleClock`), glitch repair (`GlitchFilter`, on the samples as they
come) and `clean`'s constant-rate grid with its gap bridging (`Resampler`) on every joint
read, the body frame (`LiveAttention`) in the ``body`` frame, then one
`Stream` per hand, and the robot (`LiveImitation`) if there is one.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from collections.abc import Iterable
from dataclasses import dataclass
from typing import TextIO

import numpy as np

from ..classification import Decision, Stream, StreamConfig
from ..errors import ParameterError, PrimimitWarning, TrackingFormatError
from ..io import GlitchFilter, LiveAttention, Resampler, Tracking
from ..io.attention import Attention, BodyFrame, attend
from ..primitives import PrimitiveSet
from ..robot.live import LiveImitation, Played
from ..robot.retarget import PerformerProportions
from ._live_input import SampleClock, joints_object, parse_frame

__all__ = ["Body", "LiveRun"]

_ARMS = ("left", "right")
_SHOULDERS = ("left_shoulder", "right_shoulder")
_UP = ("hip_centre", "left_hip", "right_hip", "head")


@dataclass(frozen=True)
class Body:
    """The ``--body`` recording, read and attended once, and what the run takes from it."""

    tracking: Tracking
    attention: Attention
    """`attend`'s: its measurements are in the recording's units, its end-points and
    ``normalized`` in the body frame."""

    @classmethod
    def read(cls, path: str) -> Body:
        """Read and attend the recording (its errors name the file)."""
        from ..io import read_tracking

        tracking = read_tracking(path)
        return cls(tracking, attend(tracking))

    def glitch_threshold(self) -> float:
        """`clean`'s default: half the median shoulder width, in the recording's units."""
        return 0.5 * self.attention.measurements.shoulder_width

    def body_frame(self) -> tuple[BodyFrame, PerformerProportions]:
        """The body frame `attend` puts this performer in, and the proportions in it."""
        assert self.attention.body_frame is not None
        return self.attention.body_frame, PerformerProportions.from_attention(self.attention)

    def input_performer(self) -> PerformerProportions:
        """The proportions in the recording's own coordinates (the input frame)."""
        roles = self.attention.joints  # attend found both shoulders among them
        # the shoulders where the live frames have them (the recording's coordinates,
        # median over its frames), the arm lengths as attend measures them
        shoulders = {
            arm: np.nanmedian(self.tracking.joint(roles[f"{arm}_shoulder"]), axis=0)
            for arm in _ARMS
        }
        m = self.attention.measurements
        return PerformerProportions(shoulders, dict(m.arm_length), m.units)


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


class LiveRun:
    """The run's state: set up at its first line, fed line by line, flushed at the end."""

    def __init__(
        self,
        args: argparse.Namespace,
        body: Body | None,
        show: _Show,
        angles: TextIO | None,
    ) -> None:
        self.args, self.body, self.show, self.angles = args, body, show, angles
        self.primitives = PrimitiveSet.default()
        self.clock = SampleClock(args.fps)
        self.joints: tuple[str, ...] = ()  # the joints read from each line, in order
        self.n_dims: int | None = None
        self.waiting: list[float] = []  # times of the samples before the first position
        self.pending: list[float] = []  # times of the samples the glitch filter holds
        self.attention: LiveAttention | None = None
        self.performer: PerformerProportions | None = None
        self.streams: list[Stream] = []
        self.robot: LiveImitation | None = None
        self.cleaners: tuple[GlitchFilter | None, Resampler] | None = None

    def start(self, line: str, number: int) -> None:
        """Choose the frame (``--frame auto``: body if this line names both shoulders)."""
        args = self.args
        hands = (args.left_joint, args.right_joint)
        frame = args.frame
        if frame == "auto":
            try:
                named = joints_object(line, number)["joints"]
            except TrackingFormatError:
                named = {}
            frame = "body" if all(k in named for k in _SHOULDERS) else "input"
        if frame == "body":
            known = None
            if self.body is not None:
                known, self.performer = self.body.body_frame()
            self.attention = LiveAttention(known, fps=args.fps, warmup_s=args.warmup_s)
            self.joints = (*_SHOULDERS, *hands, *(() if known is not None else _UP))
        else:
            self.joints = hands
            if self.body is not None:
                self.performer = self.body.input_performer()
        threshold = args.glitch_threshold
        if threshold is None and self.body is not None:
            threshold = self.body.glitch_threshold()
        n = len(self.joints)
        glitches = None if threshold is None else GlitchFilter(threshold, n_streams=n)
        self.cleaners = (glitches, Resampler(args.fps, args.max_gap_s, n_streams=n))

    def line(self, line: str, number: int) -> None:
        """Read one line (a malformed one is skipped, or the end with ``--on-error stop``)."""
        if self.cleaners is None:
            self.start(line, number)
        try:
            joints, time_s = parse_frame(line, number, self.joints, self.n_dims)
            t = self.clock.time(time_s, number)
        except TrackingFormatError as exc:
            if self.args.on_error == "stop":
                raise
            warnings.warn(f"{exc}; skipped", PrimimitWarning, stacklevel=1)
            return
        if t is None:
            return
        if self.n_dims is None:
            if not np.isfinite(joints).any():
                # no position yet to tell 2-D from 3-D: pushed once that is known
                self.waiting.append(t)
                return
            self.n_dims = joints.shape[1]
            self._unwait()
        self._cleaned([t], joints[None])

    def finish(self) -> None:
        """Flush every step in order: the cleaning, the body frame, the streams, the robot."""
        if self.cleaners is None:
            return
        if self.n_dims is None:  # never a position: all gaps, 2-D
            self.n_dims = 2
            self._unwait()
        glitches, resampler = self.cleaners
        if glitches is not None:
            rows = glitches.flush()
            self._attended(resampler.push(self.pending[: len(rows)], rows))
        self._attended(resampler.flush())
        if self.attention is not None:
            self._hands(self.attention.flush())
        n_dims = int(self.primitives.gradients[0].shape[1])
        flushed = [d for stream in self.streams for d in stream.flush_decisions()]
        self._play(flushed, np.zeros((2, 0, n_dims)))
        if self.robot is not None and self.angles is not None:
            _write_played(self.robot.flush(), self.args.fps, self.angles)

    def _unwait(self) -> None:
        """The samples before the first position, as untracked samples of the known size."""
        if self.waiting:
            n_dims = self.n_dims or 2
            self._cleaned(
                self.waiting, np.full((len(self.waiting), len(self.joints), n_dims), np.nan)
            )
            self.waiting = []

    def _cleaned(self, times: list[float], samples: np.ndarray) -> None:
        """Samples through the glitch filter and onto the grid, then on."""
        assert self.cleaners is not None
        glitches, resampler = self.cleaners
        if glitches is None:
            self._attended(resampler.push(times, samples))
            return
        self.pending += times
        rows = glitches.push(samples)
        out, self.pending = self.pending[: len(rows)], self.pending[len(rows) :]
        self._attended(resampler.push(out, rows))

    def _attended(self, frames: np.ndarray) -> None:
        """``(n, joints, d)`` cleaned frames to ``(n, 2, d')`` hands, in the chosen frame."""
        if self.attention is None:
            self._hands(frames)
            return
        named = {role: frames[:, k] for k, role in enumerate(self._roles())}
        self._hands(self.attention.push(named))

    def _roles(self) -> tuple[str, ...]:
        """The joints' roles for `LiveAttention` (the hands under the wrist's)."""
        return (*_SHOULDERS, "left_wrist", "right_wrist", *self.joints[4:])

    def _hands(self, hands: np.ndarray) -> None:
        """The ``(n, 2, d)`` hands into both streams and the robot."""
        if not len(hands):
            return
        if not self.streams:
            self._open(hands.shape[2])
        rows = hands.transpose(1, 0, 2)
        pairs = zip(self.streams, rows, strict=True)
        self._play([d for stream, part in pairs for d in stream.push_decisions(part)], rows)

    def _open(self, n_dims: int) -> None:
        """The streams and the robot, once the hands' frame (and so the extent's unit) is known."""
        args = self.args
        if n_dims != self.primitives.gradients[0].shape[1]:
            raise ParameterError(
                f"--frame: the hands are {n_dims}-D in this frame, the primitive set "
                f"{self.primitives.gradients[0].shape[1]}-D (3-D input needs the body frame)"
            )
        scale = 1.0
        if self.attention is not None and self.attention.body_frame is not None:
            scale = self.attention.body_frame.scale
        extent = None if args.extent is None else args.extent / scale
        config = StreamConfig(max_lag_s=args.max_lag_s, warmup_s=args.warmup_s)
        self.streams = [
            Stream(
                self.primitives,
                config=config,
                fps=args.fps,
                arm=arm,
                threshold=args.threshold,
                extent=extent,
            )
            for arm in _ARMS
        ]
        if self.angles is not None and self.performer is not None:
            self.robot = LiveImitation(self.performer, fps=args.fps, delay_s=args.delay_s)

    def _play(self, decisions: list[Decision], hands: np.ndarray) -> None:
        """Show the decisions; the robot takes the frames ``hands`` (2, n, d) too."""
        for d in decisions:
            self.show(d)
        if self.robot is not None and self.angles is not None:
            rows = {arm: hands[k] for k, arm in enumerate(_ARMS)}
            _write_played(self.robot.push(rows, decisions), self.args.fps, self.angles)


class _Show:
    """Prints each decision (one line, or a JSON line)."""

    def __init__(self, fps: float, as_json: bool, out: TextIO = sys.stdout) -> None:
        self.fps, self.as_json, self.out = fps, as_json, out

    def __call__(self, decision: Decision) -> None:
        s, fps = decision.segment, self.fps
        if self.as_json:
            # as `primimit batch`'s tables: the hand, and the description's own arm
            doc = {**s.to_dict(), "arm": decision.arm, "primitive_arm": s.arm}
            doc["decided_frame"] = decision.decided_frame
            doc["latency_s"] = (decision.decided_frame - s.last_frame) / fps
            self.out.write(json.dumps(doc) + "\n")
        else:
            self.out.write(
                f"{decision.arm:5}  {s.first_frame / fps:8.2f}-{s.last_frame / fps:8.2f} s  "
                f"{s.name} ({s.kind})  confidence {s.confidence or 0.0:.2f}  "
                f"decided +{(decision.decided_frame - s.last_frame) / fps:.2f} s"
                f"{'' if s.valid else '  (not valid)'}\n"
            )
        self.out.flush()


def run(
    args: argparse.Namespace, lines: Iterable[str], body: Body | None, angles: TextIO | None
) -> int:
    """Read every line (Ctrl-C ends the input), then flush: ``primimit live``'s loop."""
    live = LiveRun(args, body, _Show(args.fps, args.json), angles)
    try:
        for number, line in enumerate(lines, start=1):
            if line.strip():
                live.line(line, number)
    except KeyboardInterrupt:
        pass  # flush below: Ctrl-C ends the stream, not the segments it held
    finally:
        live.finish()
    return 0
