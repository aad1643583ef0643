"""Human variability and tracker artefacts: the parameters and the noise generators.

Two groups, each a frozen dataclass whose fields are the knobs, each knob with a default
and the reason for it (docs/synth.md has the longer story):

* :class:`Variability`, the performer: per-repetition amplitude, duration and position,
  slight path curvature, physiological tremor and body sway; optionally, round shapes
  drawn in a tilted plane and circles drawn at uneven speed. Lengths in metres.
* :class:`TrackerNoise`, the tracker: pixel jitter and slow drift, sampling-time jitter,
  dropped frames (NaN rows) and rare outlier glitches. Lengths in pixels *at the default
  320 x 240 camera*; they scale with the image height.

Every knob is switched off by setting it to zero (``circle_speed_ratio``: to one), and
``Variability.off()`` / ``TrackerNoise.off()`` switch a whole group off. Each effect draws
from its own random stream (spawned from the motion's seed), so switching one effect off
leaves the others' samples unchanged: ``training_motion(seed=0)`` and the same call without
dropouts differ only in the dropped frames.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._common import limits as _limits
from .._common.arrays import FloatArray
from .._common.validate import check_nonnegative, check_positive
from ..errors import ParameterError

__all__ = ["TrackerNoise", "Variability", "band_noise", "burst_mask"]


@dataclass(frozen=True, slots=True)
class Variability:
    """How much a human performer varies from the script (all switchable off with 0).

    Parameters
    ----------
    amplitude_cv : float
        Coefficient of variation of each action's size (reach length, radius), per
        repetition. Default 0.08.
    duration_cv : float
        Coefficient of variation of each action's duration. Default 0.10. Shared by both
        arms, so simultaneous scripts stay in step.
    position_sd_m : float
        Standard deviation of each action's target or centre, per coordinate. Default
        0.015 m.
    curvature_sd : float
        Standard deviation of the sideways bow of a reach, as a fraction of its length, and
        of the ellipticity of circles and arcs. Default 0.03.
    tremor_rms_m : float
        RMS of physiological tremor at the wrist. Default 0.0005 m (0.09 px at 320 x 240).
    tremor_band_hz : tuple of float
        Frequency band of the tremor. Default 8 to 12 Hz.
    sway_sd_m : float
        Standard deviation of the slow sway of the whole body. Default 0.008 m.
    sway_time_s : float
        Time scale of the sway. Default 2 s.
    circle_tilt_rad : float
        Tilt of the plane every circle, arc and figure eight is drawn in, away from the
        image plane, in radians, in [0, pi/2). The camera sees each shape compressed by
        ``cos(circle_tilt_rad)`` along a direction drawn uniformly per action (aspect 0.5
        at ``math.radians(60)``); lines are untouched and the ground truth is the same.
        Default 0 (drawn facing the camera). Issue 20's tilted-circle goal uses 60 degrees.
    circle_speed_ratio : float
        Fastest over slowest hand speed within each revolution of a circle, >= 1: the phase
        advances at ``1 + a cos(2 pi n s + phase)`` times its even rate, ``a`` giving this
        ratio and ``phase`` drawn uniformly per action; every revolution keeps its start
        frame and duration (the ground truth is unchanged). Multiplies the stroke's own
        timing profile; arcs and figure eights are not affected. Default 1 (even speed).
        Real arm circles reach about 10 (0.005 to 0.07 m per frame on motion capture).

    Examples
    --------
    >>> Variability().duration_cv, Variability.off().duration_cv
    (0.1, 0.0)
    """

    amplitude_cv: float = 0.08
    duration_cv: float = 0.10
    position_sd_m: float = 0.015
    curvature_sd: float = 0.03
    tremor_rms_m: float = 0.0005
    tremor_band_hz: tuple[float, float] = (8.0, 12.0)
    sway_sd_m: float = 0.008
    sway_time_s: float = 2.0
    circle_tilt_rad: float = 0.0
    circle_speed_ratio: float = 1.0

    def __post_init__(self) -> None:
        for name in ("amplitude_cv", "duration_cv"):
            value = check_nonnegative(getattr(self, name), name)
            if value > 0.3:
                raise ParameterError(f"{name}: expected a value <= 0.3, got {value!r}")
        for name in ("position_sd_m", "curvature_sd", "tremor_rms_m", "sway_sd_m", "sway_time_s"):
            # past _limits.NOISE, 1e308 overflowed the paths to infinity
            check_nonnegative(getattr(self, name), name, maximum=_limits.NOISE)
        low, high = self.tremor_band_hz
        if not 0.0 < low < high:
            raise ParameterError(
                f"tremor_band_hz: expected 0 < low < high, got {self.tremor_band_hz!r}"
            )
        if not self.sway_time_s > 0.0:
            raise ParameterError(f"sway_time_s: expected > 0, got {self.sway_time_s!r}")
        if not check_nonnegative(self.circle_tilt_rad, "circle_tilt_rad") < np.pi / 2.0:
            raise ParameterError(
                f"circle_tilt_rad: expected an angle in [0, pi/2) radians, "
                f"got {self.circle_tilt_rad!r}"
            )
        if not check_positive(self.circle_speed_ratio, "circle_speed_ratio") >= 1.0:
            raise ParameterError(
                f"circle_speed_ratio: expected a number >= 1, got {self.circle_speed_ratio!r}"
            )

    @classmethod
    def off(cls) -> Variability:
        """Return a performer that follows the script exactly (a plotter)."""
        return cls(
            amplitude_cv=0.0,
            duration_cv=0.0,
            position_sd_m=0.0,
            curvature_sd=0.0,
            tremor_rms_m=0.0,
            sway_sd_m=0.0,
        )


@dataclass(frozen=True, slots=True)
class TrackerNoise:
    """What the tracker adds (all switchable off with 0); pixels at 320 x 240.

    Parameters
    ----------
    jitter_px : float
        Standard deviation of white per-frame noise on each coordinate of each joint.
        Default 0.4 px, i.e. 0.8 px RMS frame-to-frame motion of a still joint.
    drift_px : float
        Standard deviation of slowly wandering error on each coordinate. Default 0.5 px.
    drift_time_s : float
        Time scale of the drift. Default 1 s.
    timing_jitter_s : float
        Standard deviation of each frame's sampling instant around its nominal time,
        clipped to +-0.4 frame. Default 0.002 s.
    dropout_rate : float
        Fraction of frames lost (every joint NaN). Default 0.01.
    dropout_mean_frames : float
        Mean length of a run of lost frames (geometric). Default 1.5.
    glitch_rate : float
        Per joint and frame, the probability that an outlier run starts. Default 0.001.
    glitch_px : float
        Typical size of an outlier jump (uniform between half and one and a half times
        this, in a random direction). Default 12 px.

    Examples
    --------
    >>> TrackerNoise().dropout_rate, TrackerNoise.off().dropout_rate
    (0.01, 0.0)
    """

    jitter_px: float = 0.4
    drift_px: float = 0.5
    drift_time_s: float = 1.0
    timing_jitter_s: float = 0.002
    dropout_rate: float = 0.01
    dropout_mean_frames: float = 1.5
    glitch_rate: float = 0.001
    glitch_px: float = 12.0

    def __post_init__(self) -> None:
        for name in ("jitter_px", "drift_px", "timing_jitter_s", "glitch_px", "drift_time_s"):
            check_nonnegative(getattr(self, name), name, maximum=_limits.NOISE)
        for name in ("dropout_rate", "glitch_rate"):
            value = check_nonnegative(getattr(self, name), name)
            if value > 0.5:
                raise ParameterError(f"{name}: expected a value <= 0.5, got {value!r}")
        for name in ("drift_time_s", "dropout_mean_frames"):
            value = check_nonnegative(getattr(self, name), name)
            if value < (1.0 if name == "dropout_mean_frames" else 1e-6):
                raise ParameterError(f"{name}: expected a larger value, got {value!r}")

    @classmethod
    def off(cls) -> TrackerNoise:
        """Return a perfect tracker."""
        return cls(
            jitter_px=0.0, drift_px=0.0, timing_jitter_s=0.0, dropout_rate=0.0, glitch_rate=0.0
        )

    @property
    def has_gaps(self) -> bool:
        """True if this tracker can drop frames or add glitches."""
        return self.dropout_rate > 0.0 or self.glitch_rate > 0.0


def band_noise(
    rng: np.random.Generator,
    n_frames: int,
    n_channels: int,
    fps: float,
    *,
    band_hz: tuple[float, float] | None = None,
    time_s: float | None = None,
) -> FloatArray:
    """Coloured Gaussian noise of unit standard deviation, shape ``(n_frames, n_channels)``.

    With ``band_hz`` the spectrum is flat inside the band and zero outside (tremor); with
    ``time_s`` it is that of a first-order low-pass process of that time constant (drift,
    sway). Shaping is done in the frequency domain, so it is fast for long motions. Each
    channel is rescaled to exactly unit standard deviation over the motion.
    """
    if n_frames < 2:
        return np.zeros((n_frames, n_channels))
    # Shape a power-of-two block (fast FFT at any length) and keep the first n_frames.
    size = 1 << (n_frames - 1).bit_length()
    white = rng.standard_normal((size, n_channels))
    spectrum = np.fft.rfft(white, axis=0)
    freq = np.fft.rfftfreq(size, d=1.0 / fps)
    if band_hz is not None:
        gain = ((freq >= band_hz[0]) & (freq <= band_hz[1])).astype(np.float64)
    else:
        tau = 1.0 if time_s is None else time_s
        gain = 1.0 / np.sqrt(1.0 + (2.0 * np.pi * freq * tau) ** 2)
        gain[0] = 0.0  # zero-mean over the motion: the mean would only shift the figure
    shaped = np.fft.irfft(spectrum * gain[:, None], n=size, axis=0)[:n_frames]
    sd = shaped.std(axis=0)
    return np.asarray(shaped / np.where(sd > 0.0, sd, 1.0), dtype=np.float64)


def burst_mask(
    rng: np.random.Generator, shape: tuple[int, ...], start_rate: float, mean_frames: float
) -> np.ndarray:
    """Boolean mask of runs along axis 0: starts with ``start_rate``, geometric lengths.

    Returns
    -------
    bool array of ``shape``
    """
    n = shape[0]
    starts = rng.random(shape) < start_rate
    lengths = rng.geometric(1.0 / mean_frames, size=shape)
    if n == 0 or not starts.any():
        return np.zeros(shape, dtype=bool)
    # Each start adds +1 at its frame and -1 just after its run; a cumulative sum counts
    # the runs covering each frame.
    delta = np.zeros((n + 1, *shape[1:]), dtype=np.int64)
    idx = np.nonzero(starts)
    ends = np.minimum(idx[0] + lengths[idx], n)
    np.add.at(delta, idx, 1)
    np.add.at(delta, (ends, *idx[1:]), -1)
    return np.asarray(np.cumsum(delta, axis=0)[:n] > 0)
