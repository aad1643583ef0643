"""The torso imitating a live stream: each hand's final segments, reconstructed, played late.

`LiveImitation` takes the frames as they arrive and the decisions a `primimit.Stream` makes
on them, and drives a `Torso` over the frames that are ``delay_s`` old. A frame's via-point
is what ``primimit imitate`` would give it: inside a valid final segment, the segment's
description laid along its alignment and placed and scaled by Eq. 7 (offset at the
segment's first frame, per-axis scale from bounding box to bounding box), faded in and out
over ``blend`` frames with the tracked hand making up the rest; elsewhere the tracked hand.
A frame whose segment is still open when it is played gets the tracked hand, and a segment
decided after its first frames were played fades in from them over ``blend`` frames: the
delay is what the robot trades for following reconstructions instead of the tracker
(docs/live.md measures it against the batch imitation).
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np

from .._common.arrays import ArrayLike, FloatArray
from .._common.validate import as_trajectory, check_count, check_nonnegative, check_positive
from ..classification import Decision
from ..errors import ParameterError, PrimimitWarning, ShapeError
from ..reconstruction import IMITATE_BLEND, blend_weights, eq7_scale
from .actuation import Imitation, ImpedanceGains, Torso, actuate
from .retarget import PerformerProportions, RobotProportions, retarget

__all__ = ["LiveImitation", "Played"]

_ARMS = ("left", "right")


@dataclass(frozen=True, slots=True)
class Played:
    """The torso's motion over the frames one `LiveImitation.push` released.

    Attributes
    ----------
    first_frame : int
        The stream frame of the imitation's first row (frames count from 0 at the first
        push).
    imitation : Imitation
        The torso's motion over those frames, one row per frame.
    reconstructed : dict of str to ndarray of bool
        Per arm, which of the frames were played from a final segment's reconstruction
        (False: the tracked hand, because no valid segment covered the frame or its segment
        was still open).
    """

    first_frame: int
    imitation: Imitation
    reconstructed: dict[str, np.ndarray]


class LiveImitation:
    """The torso following both hands of a live stream, ``delay_s`` behind it.

    Parameters
    ----------
    performer : PerformerProportions
        The performer's shoulders and arm lengths, in the stream's units (fixed shoulders:
        a live stream has no per-frame body measurement ahead of time).
    fps : float
        The stream's frame rate.
    delay_s : float
        How far behind the stream the robot plays, seconds: a frame is played once this
        much newer input has arrived. Set it to the stream's ``max_lag_s`` or more, so that
        a segment is final before its last frames are played.
    torso : Torso, optional
        The robot (default: a new default torso); it starts from its current state.
    robot : RobotProportions, optional
        The robot's proportions for retargeting (default: the torso's own).
    blend : int
        Frames over which a segment's reconstruction fades in and out (``primimit
        imitate``'s default, `primimit.reconstruction.IMITATE_BLEND`); 0 switches.
    depth_m, mirror
        As in `primimit.retarget`.
    gains : ImpedanceGains, optional
        The controller's gains (default: `ImpedanceGains()`).
    dt_s : float
        The physics step, seconds.
    history_s : float
        How far back a segment's frames are kept for its Eq. 7 bounding box, seconds; a
        segment longer than this is scaled on its last ``history_s``.

    Examples
    --------
    A stream and the robot, fed frame by frame (``hands`` the new rows of both hands)::

        streams = {arm: primimit.Stream(ps, fps=30.0, arm=arm) for arm in ("left", "right")}
        robot = LiveImitation(performer, fps=30.0, delay_s=1.0)
        for hands in frames:
            decisions = [d for arm in streams for d in streams[arm].push_decisions(hands[arm])]
            played = robot.push(hands, decisions)
    """

    def __init__(
        self,
        performer: PerformerProportions,
        *,
        fps: float,
        delay_s: float,
        torso: Torso | None = None,
        robot: RobotProportions | None = None,
        blend: int = IMITATE_BLEND,
        depth_m: float = 0.1,
        mirror: bool = False,
        gains: ImpedanceGains | None = None,
        dt_s: float = 0.001,
        history_s: float = 60.0,
    ) -> None:
        if not isinstance(performer, PerformerProportions):
            raise ParameterError(
                f"performer: expected PerformerProportions, got {type(performer).__name__}"
            )
        if any(np.ndim(s) != 1 for s in performer.shoulders.values()):
            raise ParameterError(
                "performer: expected fixed shoulders (one position per arm), got per-frame ones"
            )
        self._fps = check_positive(fps, "fps")
        self._delay = int(np.ceil(check_nonnegative(delay_s, "delay_s") * self._fps - 1e-9))
        self._blend = check_count(blend, "blend", minimum=0)
        self._torso = torso if torso is not None else Torso()
        self._robot = robot if robot is not None else RobotProportions.from_torso(self._torso)
        self._performer = performer
        self._depth_m, self._mirror = depth_m, mirror
        # checked once here: the same call then maps every released chunk
        retarget(
            {"left": np.zeros((1, performer.n_dims))},
            performer,
            self._robot,
            depth_m=depth_m,
            mirror=mirror,
        )
        self._gains, self._dt = gains, check_positive(dt_s, "dt_s")
        self._history = int(np.ceil(check_nonnegative(history_s, "history_s") * self._fps))
        self._n_dims = performer.n_dims
        # kept rows, from stream frame `_start`: the tracked hands, their via-points, and
        # which via-points a final segment made
        self._start = 0
        self._tracked = {arm: np.zeros((0, self._n_dims)) for arm in _ARMS}
        self._via = {arm: np.zeros((0, self._n_dims)) for arm in _ARMS}
        self._from_segment = {arm: np.zeros(0, dtype=bool) for arm in _ARMS}
        self._played = 0  # the next stream frame to play
        # the workspace actuate saturates targets at: the torso's reach about its shoulders
        self._workspace = (self._torso.shoulder_positions(), self._torso.reach)
        self._unreachable = dict.fromkeys(_ARMS, 0)

    @property
    def received(self) -> int:
        """Frames pushed so far."""
        return self._start + self._tracked["left"].shape[0]

    @property
    def played(self) -> int:
        """Frames played so far."""
        return self._played

    @property
    def unreachable_frames(self) -> dict[str, int]:
        """Per robot arm, the frames played so far whose target was out of reach.

        Such a target is moved onto the workspace boundary, as `actuate` moves it; the first
        one is a `PrimimitWarning`, the others are counted here (one warning per push of a
        live stream would drown the output).
        """
        return dict(self._unreachable)

    def push(
        self, hands: Mapping[str, ArrayLike], decisions: Iterable[Decision] = ()
    ) -> Played | None:
        """Take both hands' next frames and the decisions made with them; play what is due.

        Parameters
        ----------
        hands : mapping of {"left", "right"} to array_like of shape (n, n_dims)
            The new frames of each hand (the same ``n`` for both; NaN rows are tracker gaps).
        decisions : iterable of Decision
            The segments that became final with these frames, from either hand's `Stream`
            (`Decision.arm` says which hand; a stream given no ``arm`` drives nothing).

        Returns
        -------
        Played or None
            The torso's motion over the frames now ``delay_s`` old, or None if none is.
        """
        rows = self._rows(hands)
        for arm in _ARMS:
            self._tracked[arm] = np.concatenate([self._tracked[arm], rows[arm]])
            self._via[arm] = np.concatenate([self._via[arm], rows[arm]])
            self._from_segment[arm] = np.concatenate(
                [self._from_segment[arm], np.zeros(rows[arm].shape[0], dtype=bool)]
            )
        for decision in decisions:
            self._lay(decision)
        return self._play(self.received - self._delay)

    def flush(self) -> Played | None:
        """Play every frame not yet played (the end of the stream)."""
        return self._play(self.received)

    def _rows(self, hands: Mapping[str, ArrayLike]) -> dict[str, FloatArray]:
        if not isinstance(hands, Mapping) or set(hands) != set(_ARMS):
            raise ParameterError('hands: expected a mapping with keys "left" and "right"')
        rows = {
            arm: as_trajectory(hands[arm], f"hands[{arm!r}]", min_frames=0, allow_nan=True)
            for arm in _ARMS
        }
        shapes = {arm: r.shape for arm, r in rows.items()}
        if len({s[0] for s in shapes.values()}) != 1 or any(
            s[1] != self._n_dims for s in shapes.values()
        ):
            raise ShapeError(
                f"hands: expected as many rows of {self._n_dims} coordinates for both hands, "
                f"got shapes {shapes}"
            )
        return rows

    def _lay(self, decision: Decision) -> None:
        """Write a final segment's reconstruction over its frames not yet played."""
        if not isinstance(decision, Decision):
            raise ParameterError(f"decisions: expected Decision, got {type(decision).__name__}")
        segment, arm = decision.segment, decision.arm
        if not segment.valid or arm not in _ARMS:
            return
        first, last = segment.first_frame, segment.last_frame
        if last >= self.received:
            raise ParameterError(
                f"decisions: a segment ends at frame {last}, past the {self.received} frames "
                "pushed"
            )
        lo = max(first, self._start)  # frames older than the kept rows are gone
        tracked = self._tracked[arm][lo - self._start : last + 1 - self._start]
        path = decision.positions - decision.positions[0]
        finite = np.asarray(np.isfinite(tracked).all(axis=1))
        if not finite.any():
            return
        # Eq. 7's offset: the hand at the segment's first frame (the first tracked one kept)
        anchor = int(np.argmax(finite))
        path = path - path[lo - first + anchor]
        offset = tracked[anchor]
        seen = np.nanmax(tracked, axis=0) - np.nanmin(tracked, axis=0)
        scale = eq7_scale(path, seen)
        n = last - first + 1
        weight = blend_weights(n, self._blend)
        laid = offset + scale * path
        start = max(lo, self._played)  # what is played is played
        if start > last:
            return
        part = slice(start - first, n)
        rows = slice(start - self._start, last + 1 - self._start)
        w = weight[part]
        if start > first and self._blend:
            # the segment's first frames were played from the tracker: fade in from there,
            # so the targets do not jump where the played frames end
            w = np.minimum(w, np.arange(1, w.size + 1) / (self._blend + 1.0))
        w = w[:, None]
        via = w * laid[part] + (1.0 - w) * self._tracked[arm][rows]
        self._via[arm][rows] = via
        self._from_segment[arm][rows] = True

    def _play(self, until: int) -> Played | None:
        until = min(until, self.received)
        if until <= self._played:
            return None
        # The frames to play, with one before and two after where there are: the targets'
        # spline into and out of them is then the one a whole rollout would follow.
        lo = max(self._start, self._played - 1)
        hi = min(self.received, until + 2)
        rows = slice(lo - self._start, hi - self._start)
        via = {arm: self._via[arm][rows].copy() for arm in _ARMS}
        for arm in _ARMS:  # a dropped frame stays dropped, as in imitate
            via[arm][~np.isfinite(self._tracked[arm][rows]).all(axis=1)] = np.nan
        targets = retarget(
            via, self._performer, self._robot, depth_m=self._depth_m, mirror=self._mirror
        )
        self._count_unreachable(targets, self._played - lo, until - self._played)
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", ".*out of reach", PrimimitWarning)
            imitation = actuate(
                targets,
                fps=self._fps,
                torso=self._torso,
                gains=self._gains,
                dt_s=self._dt,
                from_current=self._played > 0,
                start_frame=self._played - lo,
                frames=until - self._played,
            )
        played_rows = slice(self._played - self._start, until - self._start)
        played = Played(
            self._played,
            imitation,
            {arm: self._from_segment[arm][played_rows].copy() for arm in _ARMS},
        )
        self._played = until
        self._forget()
        return played

    def _count_unreachable(self, targets: dict[str, FloatArray], first: int, n: int) -> None:
        shoulders, reach = self._workspace
        before = sum(self._unreachable.values())
        for arm, path in targets.items():
            distance = np.linalg.norm(path[first : first + n] - shoulders[arm], axis=1)
            self._unreachable[arm] += int(np.sum(distance > reach))
        if before == 0 and sum(self._unreachable.values()) > 0:
            warnings.warn(
                "via-points out of the torso's reach are moved onto its workspace boundary; "
                "LiveImitation.unreachable_frames counts them",
                PrimimitWarning,
                stacklevel=4,
            )

    def _forget(self) -> None:
        """Drop the rows played more than ``history_s`` ago: memory stays bounded."""
        drop = self._played - self._history - self._start
        if drop <= 0:
            return
        for arm in _ARMS:
            self._tracked[arm] = self._tracked[arm][drop:]
            self._via[arm] = self._via[arm][drop:]
            self._from_segment[arm] = self._from_segment[arm][drop:]
        self._start += drop
