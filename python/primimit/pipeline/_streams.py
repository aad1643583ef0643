"""Glue from inputs to end-point streams: the steps every command and the demo share.

Two entry points give ``{"left": (T, d), "right": (T, d)}`` streams ready for
:func:`primimit.classify` (finite, constant rate):

- :func:`motion_streams` for the synthetic performer: its wrists in image pixels (the
  frame its ground truth and the paper's distortion levels refer to), tracker dropouts
  filled by :func:`primimit.clean` (no trimming, so frame indices keep matching the truth).
- :func:`tracking_streams` for any file :func:`primimit.read_tracking` reads: cleaned, then
  :func:`primimit.attend` expresses the hands in the body frame. Gaps longer than the
  cleaning limit stay NaN (never bridged; the cleaning report lists them): classify such
  streams with ``nan="split"``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._common.arrays import FloatArray
from ..errors import ParameterError
from ..io import (
    ARM_ROLES,
    CleaningReport,
    Tracking,
    clean,
    motion_to_tracking,
    read_tracking,
    resolve_joints,
)
from ..io.attention import attend
from ..robot.retarget import PerformerProportions

__all__ = [
    "Streams",
    "basic_step",
    "motion_streams",
    "streams_from_file",
    "tracking_streams",
    "untracked_runs",
]


@dataclass(frozen=True, slots=True)
class Streams:
    """End-point streams of one recording and how they were obtained."""

    endpoints: dict[str, FloatArray]
    fps: float
    units: str
    source: str
    cleaning: CleaningReport | None = None
    truth: tuple[Any, ...] = field(default_factory=tuple)
    performer: PerformerProportions | None = None
    """The performer's shoulders and arm lengths in the streams' coordinates (for
    :func:`primimit.retarget`); None where they could not be measured."""
    performer_error: str = ""
    """Why ``performer`` is None, when it is (retargeting needs it; classifying does not)."""
    timestamps_s: FloatArray | None = None
    """A recording's: each stream frame's time on the recording's clock (after cleaning)."""
    annotations: tuple[Any, ...] = ()
    """A recording's time tags (`primimit.io.Annotation`, e.g. MSRC-12 action points), their
    ``frame`` on the streams' frames."""
    input_timestamps_s: FloatArray | None = None
    """A recording's: each of the file's own frames' times, before cleaning trimmed or
    resampled them; with ``timestamps_s`` it maps the file's frame numbers to the streams'."""
    endpoint_joints: dict[str, str] = field(default_factory=dict)
    """Per arm, the joint each stream follows, ``"hand"`` or ``"wrist"`` (they may differ:
    ``primimit.attend`` falls back to the wrist of an arm whose hand is never tracked)."""
    elbows: dict[str, FloatArray] = field(default_factory=dict)
    """Per arm, the performer's elbow in the streams' coordinates (NaN where untracked), for
    the robot's elbows to follow; empty where the recording has no elbows."""


def _finite_rows(streams: dict[str, FloatArray], source: str) -> None:
    for arm, stream in streams.items():
        bad = np.flatnonzero(~np.isfinite(stream).all(axis=1))
        if bad.size:
            raise ParameterError(
                f"{arm} end-point: gaps longer than the cleaning limit remain at frames"
                f" {bad[0]}..{bad[-1]} ({bad.size} frames); split the recording"
                f" (primimit.io.split_gaps) or raise max_gap_s: {source}"
            )


def motion_streams(motion: Any) -> Streams:
    """Wrist streams of a synthetic ``Motion`` in pixels, dropouts filled."""
    if isinstance(motion, Tracking) or not hasattr(motion, "figure"):
        raise ParameterError(
            f"motion: expected a synthetic Motion, got {type(motion).__name__}; a recording "
            "goes through tracking_streams(tracking) or streams_from_file(path), which clean "
            "it and attend to its hands"
        )
    tracking = motion_to_tracking(motion)
    cleaned, report = clean(tracking, trim=False, repair_glitches=True)
    names = list(cleaned.joint_names)
    endpoints = {
        arm: np.ascontiguousarray(cleaned.positions[:, names.index(f"{arm}_wrist")])
        for arm in ("left", "right")
    }
    _finite_rows(endpoints, str(getattr(motion, "name", "motion")))
    elbows = {
        arm: np.ascontiguousarray(cleaned.positions[:, names.index(f"{arm}_elbow")])
        for arm in ("left", "right")
    }
    return Streams(
        endpoints,
        float(cleaned.fps),
        "px",
        f"synth:{getattr(motion, 'name', 'motion')}",
        report,
        tuple(getattr(motion, "truth", ())),
        PerformerProportions.from_motion(motion),
        endpoint_joints={"left": "wrist", "right": "wrist"},
        elbows=elbows,
    )


def _clean_options(tracking: Tracking, joints: Mapping[str, str] | None) -> dict[str, Any]:
    """Cleaning options for a role -> joint mapping of names primimit does not know.

    The cleaning then checks the mapped arm joints and scales its glitch test by the mapped
    shoulders, as it does by itself for the names it knows.
    """
    if not joints:
        return {}
    roles = resolve_joints(tracking.joint_names, tracking.format, joints)
    arm = [roles[r] for r in ARM_ROLES if r in roles]
    options: dict[str, Any] = {"joints": list(dict.fromkeys(arm))} if arm else {}
    if "left_shoulder" in roles and "right_shoulder" in roles:
        span = tracking.joint(roles["left_shoulder"]) - tracking.joint(roles["right_shoulder"])
        width = np.linalg.norm(span, axis=1)
        width = width[np.isfinite(width) & (width > 0)]
        if width.size:  # clean's default: half the median shoulder width
            options["glitch_threshold"] = 0.5 * float(np.median(width))
    return options


def tracking_streams(tracking: Tracking, **attend_options: Any) -> Streams:
    """Clean a recording and attend to both hands (body frame; see :func:`primimit.attend`)."""
    cleaned, report = clean(tracking, **_clean_options(tracking, attend_options.get("joints")))
    attention = attend(cleaned, **attend_options)
    endpoints = {arm: np.ascontiguousarray(v) for arm, v in attention.endpoints.items()}
    performer, why = None, ""
    try:
        performer = PerformerProportions.from_attention(attention)
    except ParameterError as err:  # e.g. a hand never away from its shoulder
        why = str(err)
    return Streams(
        endpoints,
        float(attention.fps),
        str(attention.units),
        str(tracking.source),
        report,
        performer=performer,
        performer_error=why,
        timestamps_s=np.array(attention.timestamps_s, dtype=np.float64),
        annotations=tuple(attention.annotations),
        input_timestamps_s=np.array(tracking.timestamps_s, dtype=np.float64),
        endpoint_joints=dict(attention.endpoint_joints),
        elbows={arm: np.ascontiguousarray(v) for arm, v in attention.elbows.items()},
    )


def streams_from_file(
    path: str | os.PathLike[str],
    *,
    format: str | None = None,
    projection: str = "frontal",
    joints: Mapping[str, str] | None = None,
    **options: Any,
) -> Streams:
    """Read any supported file and return its end-point streams.

    Synthetic-performer motion files keep image pixels and their ground truth; every other
    format goes through :func:`tracking_streams`, with ``projection`` for 3D recordings
    (``"frontal"``: 2D as a front camera sees them; ``"3d"``: forward, left, up; see
    :func:`primimit.attend`) and ``joints`` (role -> joint name, for names primimit does
    not know). ``options`` go to the format's reader (``fps=``, ``frame_size=``,
    ``length_unit=``, ...; see :func:`primimit.read_tracking`).
    """
    from ..io import guess_format

    kind = format or guess_format(path)
    if kind == "synth":
        if options or joints:
            given = sorted(options) + (["joints"] if joints else [])
            raise ParameterError(
                f"options: a synthetic motion file takes none, got {given}: {path}"
            )
        from ..synth import Motion

        return motion_streams(Motion.load(path))
    return tracking_streams(
        read_tracking(path, format=kind, **options), projection=projection, joints=joints
    )


def basic_step(streams: Streams) -> float | str:
    """The basic reconstruction's step length for these streams.

    The paper's 1 px per frame on image pixels; on a recording's streams (shoulder widths)
    the input's median step, since one shoulder width per frame would leave any reach.
    """
    return 1.0 if streams.units == "px" else "median"


def untracked_runs(stream: np.ndarray) -> list[tuple[int, int]]:
    """The runs of frames ``(first, last)`` (inclusive) where ``stream`` is not finite."""
    bad = np.concatenate([[False], ~np.isfinite(stream).all(axis=1), [False]])
    edges = np.flatnonzero(np.diff(bad.astype(np.int8)))
    return [(int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2], strict=True)]
