r"""Evaluation against the events a recording carries, such as MSRC-12 action points.

Real recordings carry no primitive segments. An MSRC-12 take tags each repetition of its
gesture with one instant, the *action point*, near the peak or the end of the stroke. A
classification is measured against those instants:

Per instance (one event at frame :math:`f`), for each arm:

- **kind**: the kind of the valid segment covering :math:`f` (its position frames
  ``first_frame ..= last_frame`` contain :math:`f`); where several overlap (the paper's
  mode), the heaviest; ``"idle"`` inside a decoder idle run; ``"none"`` otherwise;
- **boundary distance**: :math:`\min |f - b|` over the first and last frames :math:`b` of
  every valid segment of the arm, in frames (and seconds); NaN when the arm has none.

Per recording, given the kind the gesture should show (``expect``, e.g. ``"circle"``):

- **share covered**: the fraction of instances covered, on that arm, by at least one valid
  segment of the expected kind; ``"either"`` counts an instance covered on either arm;
- **repetitions**: the runs of frames covered by valid segments of the expected kind (a
  frame covered by none ends a run), per arm, against the number of instances.

The measure reads only segments and frames; it never prints. `docs/evaluation.md` gives
the measure's results on the 48 shared MSRC-12 takes.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._common.validate import check_count, check_positive
from ..classification import Classification
from ..errors import ParameterError

__all__ = ["EventEvaluation", "InstanceResult", "evaluate_events"]


@dataclass(frozen=True, slots=True)
class InstanceResult:
    """One event (gesture instance) against the classification.

    Attributes
    ----------
    frame : int
        The event's frame on the classified streams.
    label : str
        The event's text (``"G5  Wind it up"``).
    kinds : dict of str to str
        Per arm, the covering valid segment's kind, ``"idle"`` or ``"none"``.
    boundary_frames : dict of str to float
        Per arm, frames to the nearest valid segment's first or last frame (NaN: none).
    expected : dict of str to bool
        Per arm, whether a valid segment of the expected kind covers the event (all False
        without an expected kind).
    """

    frame: int
    label: str
    kinds: dict[str, str]
    boundary_frames: dict[str, float]
    expected: dict[str, bool]


@dataclass(frozen=True, slots=True)
class EventEvaluation:
    """A classification measured against a recording's events.

    Attributes
    ----------
    instances : tuple of InstanceResult
        One per event, in time order.
    expect : str or None
        The kind the events should show.
    fps : float
        The streams' frame rate, for distances in seconds.
    share_covered : dict of str to float
        Per arm and ``"either"``, the share of instances covered by the expected kind (NaN
        without an expected kind or without instances).
    repetitions : dict of str to int
        Per arm, the runs of frames the expected kind covers (0 without one).
    """

    instances: tuple[InstanceResult, ...]
    expect: str | None
    fps: float
    share_covered: dict[str, float]
    repetitions: dict[str, int]

    @property
    def n_instances(self) -> int:
        """The number of events measured."""
        return len(self.instances)

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON data; frames are the streams' (the caller maps them to a file's)."""
        return {
            "expect": self.expect,
            "fps": self.fps,
            "n_instances": self.n_instances,
            "share_covered": self.share_covered,
            "repetitions": self.repetitions,
            "instances": [
                {
                    "frame": i.frame,
                    "label": i.label,
                    "kind": i.kinds,
                    "boundary_frames": i.boundary_frames,
                    "boundary_s": {a: d / self.fps for a, d in i.boundary_frames.items()},
                    "expected": i.expected,
                }
                for i in self.instances
            ],
        }


def _covering_kind(c: Classification, frame: int) -> str:
    covering = [s for s in c.valid if s.first_frame <= frame <= s.last_frame]
    if covering:
        return max(covering, key=lambda s: s.weight).kind
    if any(first <= frame <= last for first, last in c.idle_runs):
        return "idle"
    return "none"


def _boundary_distance(c: Classification, frame: int) -> float:
    bounds = [b for s in c.valid for b in (s.first_frame, s.last_frame)]
    return float(min(abs(frame - b) for b in bounds)) if bounds else float("nan")


def _expected_cover(c: Classification, expect: str | None) -> np.ndarray:
    """Per position frame, whether a valid segment of the expected kind covers it."""
    covered = np.zeros(c.n_frames, dtype=bool)
    for s in c.valid:
        if s.kind == expect:
            covered[s.first_frame : s.last_frame + 1] = True
    return covered


def evaluate_events(
    classifications: Mapping[str, Classification],
    frames: Sequence[int],
    *,
    fps: float,
    expect: str | None = None,
    labels: Sequence[str] | None = None,
) -> EventEvaluation:
    """Measure a classification against a recording's events (e.g. MSRC-12 action points).

    Parameters
    ----------
    classifications : mapping of str to Classification
        Per arm, the classification of that arm's stream (``primimit.classify_body``).
    frames : sequence of int
        The events' frames on the classified streams' frames.
    fps : float
        The streams' frame rate, frames per second.
    expect : str, optional
        The primitive kind the events should show (``"circle"``, ``"line"``, ``"arc"``).
    labels : sequence of str, optional
        The events' texts, one per frame (default empty).

    Returns
    -------
    EventEvaluation

    Raises
    ------
    ParameterError
        A frame outside the streams, labels of another length, or ``fps`` not positive.

    Examples
    --------
    >>> from primimit import PrimitiveSet, classify_body, synth
    >>> from primimit.pipeline import motion_streams
    >>> motion = synth.test_motion("roof_circular", seed=0)
    >>> found = classify_body(motion_streams(motion).endpoints, PrimitiveSet.default())
    >>> middles = [(t.start_frame + t.end_frame) // 2 for t in motion.truth if t.arm == "left"]
    >>> result = evaluate_events(found, middles, fps=motion.fps, expect="circle")
    >>> result.n_instances == len(middles), 0.0 <= result.share_covered["either"] <= 1.0
    (True, True)
    """
    rate = check_positive(fps, "fps")
    names = list(labels) if labels is not None else [""] * len(frames)
    if len(names) != len(frames):
        raise ParameterError(f"labels: expected one per frame ({len(frames)}), got {len(names)}")
    covers = {arm: _expected_cover(c, expect) for arm, c in classifications.items()}
    instances = []
    for frame, label in zip(frames, names, strict=True):
        f = check_count(frame, "frames")  # (int(inf) raised OverflowError)
        for arm, c in classifications.items():
            if not f < c.n_frames:
                raise ParameterError(
                    f"frames: expected frames in 0..{c.n_frames - 1} ({arm} stream), got {frame}"
                )
        instances.append(
            InstanceResult(
                frame=f,
                label=str(label),
                kinds={arm: _covering_kind(c, f) for arm, c in classifications.items()},
                boundary_frames={
                    arm: _boundary_distance(c, f) for arm, c in classifications.items()
                },
                expected={arm: bool(covers[arm][f]) for arm in classifications},
            )
        )
    share: dict[str, float] = {}
    for arm in [*classifications, "either"]:
        hits = [
            any(i.expected.values()) if arm == "either" else i.expected[arm] for i in instances
        ]
        share[arm] = float(np.mean(hits)) if hits and expect is not None else float("nan")
    repetitions = {
        arm: int(np.count_nonzero(np.diff(cover.astype(np.int8), prepend=0) == 1))
        for arm, cover in covers.items()
    }
    return EventEvaluation(tuple(instances), expect, rate, share, repetitions)
