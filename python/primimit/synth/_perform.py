"""Render scripts into a :class:`Motion`: timing, kinematics, camera, noise, ground truth.

The steps, in order: expand each arm's script into strokes (with per-repetition
variability); sample the strokes at the frame instants (nominal times plus sampling jitter);
add tremor to the wrists; solve the elbows; place the arms on the body, add body sway and
project to pixels; add tracker jitter, drift and glitches; drop frames. Every random effect
has its own stream spawned from ``seed`` (see :data:`STREAMS`).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import asdict
from typing import Any

import numpy as np

from .._common import limits as _limits
from .._common.arrays import FloatArray, IntArray
from .._common.validate import check_count, check_positive, check_seed
from ..errors import ParameterError
from ._actions import REST_POSE_M, Action, Point
from ._figure import ARMS, BODY, JOINT_NAMES, Body, Camera, arm_elbows, side_sign
from ._motion import Motion
from ._strokes import Stroke, expand_script
from ._timing import profile
from ._truth import TruthSegment
from ._variability import TrackerNoise, Variability, band_noise, burst_mask

__all__ = ["STREAMS", "perform"]

STREAMS = (
    "geometry_left",
    "geometry_right",
    "timing",
    "tremor",
    "sway",
    "frame_times",
    "jitter",
    "drift",
    "glitches",
    "dropouts",
    "tilt_left",
    "tilt_right",
    "circle_speed_left",
    "circle_speed_right",
)
"""The independent random streams, in the order they are spawned from the seed.

New streams go at the end: a stream's numbers depend only on its position, so appending
one leaves every earlier stream, and so every existing motion, unchanged.
"""

Script = Sequence[Action | dict[str, Any]]


def _check_nominal_frames(
    left: Script, right: Script | None, *, repeat: int, speed: float, fps: float
) -> None:
    """Refuse scripts whose nominal length passes the frame limit, before expanding them.

    ``repeat`` copies every action, and the strokes, then the frames, follow: 2**31 repeats
    asked for more memory than there is before the exact frame count below was reached.
    """
    for script in (left, left if right is None else right):
        actions = list(script)
        nominal_s = sum(float(getattr(a, "duration_s", 0.0)) for a in actions) * repeat / speed
        # A NaN or negative duration is left to expand_script, which names the action.
        if len(actions) * repeat > _limits.FRAMES or nominal_s * fps > _limits.FRAMES:
            raise ParameterError(
                _limits.too_large(
                    f"repeat: {repeat} repetitions of {len(actions)} actions at speed {speed!r}"
                    f" and {fps!r} fps",
                    int(min(max(nominal_s * fps, len(actions) * repeat), 2.0**62)),
                    _limits.FRAMES,
                    "frames",
                )
            )


def perform(
    left: Script,
    right: Script | None = None,
    *,
    seed: int | None = 0,
    speed: float = 1.0,
    repeat: int = 1,
    fps: float = 30.0,
    image_size: tuple[int, int] = (320, 240),
    variability: Variability | None = None,
    tracker: TrackerNoise | None = None,
    clean: bool = False,
    start_m: Point = REST_POSE_M,
    name: str = "motion",
    meta: Mapping[str, Any] | None = None,
) -> Motion:
    """Perform hand-path scripts with both arms and return the tracked motion.

    Parameters
    ----------
    left : sequence of actions or mappings
        The left arm's script (see :mod:`primimit.synth` for the actions), in the left
        shoulder's frame: metres, x outward, y up.
    right : sequence of actions or mappings, optional
        The right arm's script, in the right shoulder's frame. None mirrors ``left``: the
        same script, so a mirror-symmetric movement.
    seed : int or None
        Seed of every random effect; the same seed gives identical arrays.
    speed : float
        Tempo factor: 1.4 performs every action 1.4 times as fast, 0.7 slower.
    repeat : int
        Perform the scripts this many times in a row.
    fps : float
        Camera frame rate.
    image_size : tuple of int
        Camera width and height in pixels; the figure scales with the height.
    variability : Variability, optional
        The performer's variability; default ``Variability()``.
    tracker : TrackerNoise, optional
        The tracker's artefacts; default ``TrackerNoise()``.
    clean : bool
        Switch every variability and tracker effect off (a plotter), overriding both.
    start_m : tuple of float
        Where both hands start, in their shoulder frames; default the arms hanging down.
    name : str
        The motion's name.
    meta : mapping, optional
        Extra provenance stored in ``Motion.meta``.

    Returns
    -------
    Motion

    Raises
    ------
    ParameterError
        A bad option, or a bad script (the message names the arm, action and field).

    Examples
    --------
    >>> from primimit.synth import Circle, Hold, Reach, perform
    >>> script = [Hold(0.5), Reach((0.15, 0.5), duration_s=1.0, name="up"),
    ...           Circle((0.2, 0.05), 0.2, duration_s=2.0)]
    >>> motion = perform(script, seed=1)
    >>> [(s.name, s.kind) for s in motion.truth if s.arm == "left"]
    [('hold', 'rest'), ('up', 'line'), ('transition', 'transition'), ('circle', 'circle')]
    """
    speed = check_positive(speed, "speed")
    fps = check_positive(fps, "fps")
    check_count(repeat, "repeat", minimum=1)
    _check_nominal_frames(left, right, repeat=repeat, speed=speed, fps=fps)
    width, height = _image_size(image_size)
    if clean:
        variability, tracker = Variability.off(), TrackerNoise.off()
    variability = Variability() if variability is None else variability
    tracker = TrackerNoise() if tracker is None else tracker
    if not isinstance(variability, Variability):
        raise ParameterError(f"variability: expected a Variability, got {variability!r}")
    if not isinstance(tracker, TrackerNoise):
        raise ParameterError(f"tracker: expected a TrackerNoise, got {tracker!r}")
    body, camera = BODY, Camera(width, height)
    seed = check_seed(seed)
    streams = dict(zip(STREAMS, np.random.SeedSequence(seed).spawn(len(STREAMS)), strict=True))
    rng = {key: np.random.default_rng(s) for key, s in streams.items()}
    scripts = {
        "left": list(left) * repeat,
        "right": list(left if right is None else right) * repeat,
    }
    strokes = _strokes(scripts, start_m, body, variability, rng, streams["timing"], speed)
    total_s = max(sum(s.duration_s for s in strokes[arm]) for arm in ARMS)
    frames = np.floor(total_s * fps + 1e-9) + 1.0  # a float: speed=5e-324 made it infinite
    if not frames <= _limits.FRAMES:
        raise ParameterError(
            _limits.too_large("scripts: the motion", frames, _limits.FRAMES, "frames")
        )
    n_frames = int(frames)
    times = _frame_times(n_frames, fps, tracker.timing_jitter_s, rng["frame_times"])
    body_m, truth = _body_motion(strokes, times, variability, body, rng, fps)
    figure = camera.project(body_m)
    figure = _track(figure, tracker, fps, height / 240.0, rng)
    info: dict[str, Any] = {
        "generator": "primimit.synth",
        "motion": name,
        "seed": seed,
        "speed": speed,
        "repeat": repeat,
        "variability": asdict(variability),
        "tracker": asdict(tracker),
    }
    info.update(meta or {})
    info = json.loads(json.dumps(info))  # plain JSON types, so a saved copy compares equal
    return Motion(
        figure=figure,
        joint_names=JOINT_NAMES,
        fps=fps,
        truth=tuple(truth),
        name=name,
        image_size=(width, height),
        meta=info,
    )


def _strokes(
    scripts: dict[str, list[Action | dict[str, Any]]],
    start_m: Point,
    body: Body,
    variability: Variability,
    rng: dict[str, np.random.Generator],
    timing: np.random.SeedSequence,
    speed: float,
) -> dict[str, list[Stroke]]:
    """Each arm's script expanded into timed strokes, drawn from the arm's own streams."""
    strokes = {}
    for arm in ARMS:
        strokes[arm] = expand_script(
            scripts[arm],
            arm,
            start_m=start_m,
            body=body,
            variability=variability,
            geometry_rng=rng[f"geometry_{arm}"],
            # Both arms read the same timing stream: simultaneous scripts stay in step.
            timing_rng=np.random.default_rng(timing),
            tilt_rng=rng[f"tilt_{arm}"],
            circle_speed_rng=rng[f"circle_speed_{arm}"],
            speed=speed,
        )
    return strokes


def _body_motion(
    strokes: dict[str, list[Stroke]],
    times: FloatArray,
    variability: Variability,
    body: Body,
    rng: dict[str, np.random.Generator],
    fps: float,
) -> tuple[FloatArray, list[TruthSegment]]:
    """The body's joints in metres at ``times`` (hands, tremor, sway), and the true segments."""
    n_frames = len(times)
    wrists: dict[str, FloatArray] = {}
    truth: list[TruthSegment] = []
    for arm in ARMS:
        wrist, segments = _render_arm(strokes[arm], arm, times)
        wrists[arm] = wrist
        truth.extend(segments)
    if variability.tremor_rms_m > 0.0:
        tremor = band_noise(
            rng["tremor"], n_frames, 4, fps, band_hz=variability.tremor_band_hz
        ) * (variability.tremor_rms_m / np.sqrt(2.0))  # RMS of the 2-D displacement
        wrists["left"] = wrists["left"] + tremor[:, :2]
        wrists["right"] = wrists["right"] + tremor[:, 2:]
    body_m = _assemble(wrists, body)
    if variability.sway_sd_m > 0.0:
        sway = band_noise(rng["sway"], n_frames, 2, fps, time_s=variability.sway_time_s)
        body_m += sway[:, None, :] * variability.sway_sd_m
    truth.sort(key=lambda s: (s.start_frame, ARMS.index(s.arm)))
    return body_m, truth


def _image_size(image_size: tuple[int, int]) -> tuple[int, int]:
    ok = (
        isinstance(image_size, tuple | list)
        and len(image_size) == 2
        and all(isinstance(v, int) and not isinstance(v, bool) and v >= 16 for v in image_size)
    )
    if not ok:
        raise ParameterError(
            f"image_size: expected (width_px, height_px), integers >= 16, got {image_size!r}"
        )
    return int(image_size[0]), int(image_size[1])


def _frame_times(
    n_frames: int, fps: float, jitter_s: float, rng: np.random.Generator
) -> FloatArray:
    nominal = np.arange(n_frames, dtype=np.float64) / fps
    noise = rng.standard_normal(n_frames) * jitter_s
    # Clipped to +-0.4 frame so the samples stay in order; longer gaps are dropouts.
    return np.asarray(nominal + np.clip(noise, -0.4 / fps, 0.4 / fps), dtype=np.float64)


def _render_arm(
    strokes: Sequence[Stroke], arm: str, times: FloatArray
) -> tuple[FloatArray, list[TruthSegment]]:
    """Sample one arm's strokes at ``times``; return wrist positions and truth segments."""
    starts = np.concatenate([[0.0], np.cumsum([s.duration_s for s in strokes])])
    n = times.shape[0]
    wrist = np.empty((n, 2))
    key = np.empty(n, dtype=np.int64)
    # Frame k belongs to the stroke whose half-open interval [start, end) holds its time;
    # frames after this arm's last stroke hold the final pose (rest).
    owner = np.clip(np.searchsorted(starts, times, side="right") - 1, 0, len(strokes))
    bounds = np.searchsorted(owner, np.arange(len(strokes) + 2), side="left")
    labels: list[tuple[str, str]] = []
    last = np.zeros(2)
    for i, stroke in enumerate(strokes):
        lo, hi = int(bounds[i]), int(bounds[i + 1])
        base = len(labels)
        labels.extend(stroke.labels)
        if hi > lo:
            tau = (times[lo:hi] - starts[i]) / stroke.duration_s
            s = profile(stroke.profile, tau, ramp=stroke.ramp)
            wrist[lo:hi] = stroke.path(s)
            sub = np.searchsorted(np.asarray(stroke.breaks), s, side="right") - 1
            key[lo:hi] = base + np.clip(sub, 0, len(stroke.labels) - 1)
        last = stroke.path(np.ones(1))[0]
    lo = int(bounds[len(strokes)])
    if lo < n:
        wrist[lo:] = last
        key[lo:] = len(labels)
        labels.append(("hold", "rest"))
    return wrist, _segments(key, labels, arm)


def _segments(key: IntArray, labels: Sequence[tuple[str, str]], arm: str) -> list[TruthSegment]:
    cuts = np.flatnonzero(np.diff(key)) + 1
    first = np.concatenate([[0], cuts])
    last = np.concatenate([cuts - 1, [key.shape[0] - 1]])
    out: list[TruthSegment] = []
    for a, b in zip(first.tolist(), last.tolist(), strict=True):
        name, kind = labels[int(key[a])]
        prev = out[-1] if out else None
        if prev is not None and kind == "rest" and prev.kind == "rest" and prev.name == name:
            out[-1] = TruthSegment(arm, prev.start_frame, b, name, kind)
        else:
            out.append(TruthSegment(arm, a, b, name, kind))
    return out


def _assemble(wrists: Mapping[str, FloatArray], body: Body) -> FloatArray:
    """Body-frame joint positions ``(n_frames, n_joints, 2)`` in metres."""
    n = next(iter(wrists.values())).shape[0]
    out = np.empty((n, len(JOINT_NAMES), 2))
    for joint, point in body.fixed_joints_m().items():
        out[:, JOINT_NAMES.index(joint)] = point
    half = body.shoulder_half_width_m
    for arm in ARMS:
        wrist = wrists[arm]
        # A perturbed path may overshoot full extension; the arm stops there.
        dist = np.hypot(wrist[:, 0], wrist[:, 1])
        limit = 0.999 * body.arm_m
        wrist = wrist * np.minimum(1.0, limit / np.maximum(dist, 1e-12))[:, None]
        elbow = arm_elbows(wrist, body)
        sign = side_sign(arm)
        for joint, local in ((f"{arm}_elbow", elbow), (f"{arm}_wrist", wrist)):
            out[:, JOINT_NAMES.index(joint), 0] = sign * (half + local[:, 0])
            out[:, JOINT_NAMES.index(joint), 1] = local[:, 1]
    return out


def _track(
    figure: FloatArray,
    tracker: TrackerNoise,
    fps: float,
    scale: float,
    rng: Mapping[str, np.random.Generator],
) -> FloatArray:
    """Add the tracker's artefacts to pixel positions ``(n_frames, n_joints, 2)``."""
    n, n_joints, _ = figure.shape
    out = figure.copy()
    if tracker.jitter_px > 0.0:
        out += rng["jitter"].standard_normal(out.shape) * (tracker.jitter_px * scale)
    if tracker.drift_px > 0.0:
        drift = band_noise(rng["drift"], n, n_joints * 2, fps, time_s=tracker.drift_time_s)
        out += drift.reshape(n, n_joints, 2) * (tracker.drift_px * scale)
    if tracker.glitch_rate > 0.0:
        g = rng["glitches"]
        hit = burst_mask(g, (n, n_joints), tracker.glitch_rate, 1.5)
        angle = g.uniform(0.0, 2.0 * np.pi, (n, n_joints))
        size = g.uniform(0.5, 1.5, (n, n_joints)) * (tracker.glitch_px * scale)
        jump = np.stack([np.cos(angle), np.sin(angle)], axis=-1) * size[..., None]
        out += np.where(hit[..., None], jump, 0.0)
    if tracker.dropout_rate > 0.0:
        mean = tracker.dropout_mean_frames
        lost = burst_mask(rng["dropouts"], (n,), tracker.dropout_rate / mean, mean)
        out[lost] = np.nan
    return np.asarray(out, dtype=np.float64)
