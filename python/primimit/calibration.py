"""The ``"calibrated"`` classification mode: chance levels, noise floor, a duration bank.

The paper's Eq. 5 multiplies each response by the description's length, so on motion that
matches nothing the longest description wins (for unrelated unit gradients
``E ||a - b||^2 = 2``: the chance response of a length-``l`` description is
``sqrt(l / 2)``). The calibrated mode replaces the frame-by-frame argmax with a segmental
decoding of calibrated gains (``primimit._core.decode``, ``rust/response/decode.rs``):

- **Chance level.** ``mu_i = l_i + sum_j ||P_i(j)||^2`` is the expectation of the squared
  Eq. 3 distance between description ``i`` and random unit gradients (analytic: for a unit
  ``a`` uniform in direction, ``E ||a - p||^2 = 1 + ||p||^2``). It depends only on the
  set, so it is computed, never stored.
- **Gain.** A window of description ``i`` at gradient ``s`` gains
  ``l_i (1 - dist^2 / (kappa mu_i)) - penalty``: positive only where the window fits
  better than ``kappa`` times chance (the absolute "nothing here" level), with a cost per
  segment so one circle beats a chain of arcs that fit slightly better. The stream is
  explained by the non-overlapping windows of largest total gain (a dynamic programme);
  unexplained frames have ``Q = -1``.
- **Idle and noise floor.** The stream is smoothed lightly (:data:`SMOOTH_FRAMES`, wider
  where its white jitter is large against its movement:
  :func:`primimit.floor.smoothing_width`) and
  steps shorter than :func:`noise_floor` become zero gradients ("no motion"). The floor
  is the larger of two estimates: white jitter ``sigma`` (:func:`jitter`: median absolute
  deviation of fourth differences over ``sqrt(70)``, which a smooth movement barely
  touches) times :data:`STEP_SIGMAS` smoothed-jitter steps; and a rest floor, for trackers
  whose noise is a slow wander rather than white (Kinect: smoothing does not shrink it,
  high differences do not see it): :data:`REST_RUN_FACTOR` times the median of the steps
  that stay below :data:`REST_FACTOR` times the lowest tenth of the smoothed steps
  (:func:`rest_step`) for :data:`REST_RUN` frames or more, so that the turning points of
  fast strokes do not pass for rest. Kinect's noise also changes with posture, so the
  floor is estimated per stretch of the stream as well
  (:func:`primimit.floor.local_floor`) and raised where a stretch is clearly noisier than
  the whole. An idle description (zero
  gradients, :data:`IDLE_LENGTH`) competes like any other, so a resting hand is explained
  as idle (``Q = -1``, or the set's own ``"idle"`` description if it has one), never as a
  random primitive.
- **Time warp.** Each description's path is smoothed, cut to its moving part
  (:data:`TRIM`) and resampled to the durations :data:`DEFAULT_FACTORS` times its own (a
  bank of 7 copies); a copy that wins is reported as its original description. Lines of
  the test motions last 9 to 15 frames against 24 to 34 in the training motion (5 to 8 at
  twice the speed), hence the short end of the bank. A description that turns through a
  full circle enters the bank starting at :data:`PHASES` points of its path (a circle has
  no start).
- **Stride.** The decoding reads every :data:`STRIDE`-th smoothed frame against copies
  with as many fewer gradients.
- **Cheaper strokes between stops.** A window's ``penalty`` is scaled by the larger
  :func:`~primimit.boundaries.boundary_costs` factor of its two ends (its module says
  how; re-exported here): down to half where the movement stops between two fast
  stretches, so short fast strokes can pay for themselves.

``docs/modes.md`` has the measurements these defaults come from (tuned on the synthetic
performer only) and the comparison with the paper's mode.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ._turning import chord_turn_vectors
from ._typing import FloatArray, IntArray
from .boundaries import BOUNDARY_FLOOR, BOUNDARY_MOTION, BOUNDARY_WINDOW, boundary_costs
from .encoding import encode
from .matching import resample_path
from .primitives import PrimitiveSet

__all__ = [
    "BOUNDARY_FLOOR",
    "BOUNDARY_MOTION",
    "BOUNDARY_WINDOW",
    "DEFAULT_FACTORS",
    "IDLE_LENGTH",
    "JITTER_ORDER",
    "KAPPA",
    "PENALTY",
    "PHASES",
    "REST_CAP",
    "REST_FACTOR",
    "REST_QUANTILE",
    "REST_RUN",
    "REST_RUN_FACTOR",
    "SMOOTH_FRAMES",
    "STEADY",
    "STEP_SIGMAS",
    "STRIDE",
    "TRIM",
    "Bank",
    "boundary_costs",
    "chance_levels",
    "duration_bank",
    "jitter",
    "noise_floor",
    "rest_run_steps",
    "rest_step",
    "smooth",
]

STRIDE = 2
"""The decoding reads every ``STRIDE``-th frame of the smoothed stream (the Gaussian of
:data:`SMOOTH_FRAMES` is the anti-aliasing filter), against descriptions resampled to
``1 / STRIDE`` as many gradients: ``STRIDE**2`` times less kernel work, half the dynamic
programme. Measured at T = 10^6, N = 24: 7.9e5 frames/s at stride 1, 1.5e6 at 2 (the
synthetic performer's pooled F1 moves by -0.03 to +0.05, ``docs/modes.md``)."""

DEFAULT_FACTORS = (0.2, 0.3, 0.4, 0.55, 0.75, 1.0, 1.3)
"""Durations of the bank's copies of each description, as fractions of its own length.

0.2 is for motion faster than the issue's 1.4x (a line at 2x lasts 5 to 8 frames). Over
the performer's seeds 0 to 4, the six test motions pooled per seed went from 0.838 -
0.885 to 0.891 - 0.921 at 1.7x and from 0.751 - 0.788 to 0.836 - 0.871 at 2x when it was
added; the rest: ``docs/modes.md``, "Faster than 1.4x"."""

SMOOTH_FRAMES = 1.5
"""Standard deviation (frames) of the Gaussian that smooths stream and description paths
(the least: :func:`primimit.floor.smoothing_width` widens it for noisy streams)."""

JITTER_ORDER = 4
""":func:`jitter` reads differences of this order. A curved movement's second differences
are its acceleration, which grows with the square of its speed: on the synthetic
performer's circular roof at 2x, second differences read 1.5 px of jitter where fourth
differences read 0.5 (0.54 and 0.43 at 1x). The rest floor is capped at :data:`REST_CAP`
white floors, and with the inflated one the right arm's reached its median step, zeroing
two thirds of its steps (13 % with fourth differences). Fourth differences moved the six
test motions' F1 at 2x, pooled over performer seeds 0 to 4, from 0.859 to 0.867 and no
synthetic F1 at the issue's speeds (``docs/modes.md``)."""

STEP_SIGMAS = 3.0
"""A step shorter than this many standard deviations of pure-jitter steps is still."""

REST_QUANTILE = 0.1
"""Fraction of a stream's smoothed steps taken to be rest (:func:`rest_step`)."""

REST_FACTOR = 5.5
"""The noise floor is at least this many times :func:`rest_step`.

For rest noise whose smoothed steps have a Rayleigh distribution, the 99th percentile is 6.6
times the 10th; a stream that rests for more than a tenth of its frames has a larger 10th
percentile than its rest alone, so the factor is lower. 5.5 is the largest of 4, 5, 5.5,
6.6 and 9 that leaves the synthetic performer's F1 (test motions at d = 0 and 5, 0.7x and
1.4x) within 0.01 of the white-jitter floor alone; on MSRC-12 persons p01 and p03 it makes
the hands of "duck", "bow" and "kick" 72 to 81 % unexplained, against 40 to 56 %
(``docs/modes.md``)."""

REST_CAP = 20.0
"""The rest floor is tracker noise only where there is noise: it exceeds the white-jitter
floor by at most this factor (on the 96 MSRC-12 hand streams the ratio is 1.4 to 14, median
4; a noiseless stream whose slow pieces would pass for rest has a white floor of 0)."""

REST_RUN = 8
"""Frames: the steps below the :data:`REST_FACTOR` bound count as rest only in runs at least
this long (the :data:`IDLE_LENGTH` of a rest), and the rest floor is :data:`REST_RUN_FACTOR`
times their median, kept between the white floor and that bound; with no such run, the
white floor. A stream that rests for less than a tenth of its frames (a fast
back-and-forth) has the turning points of its strokes in its lowest tenth of steps, which
put the bound at up to 5 times the white floor there (synthetic performer, "raising the
roof" at 1.4x); the turning points last 1 to 3 steps, a rest longer. Measured with
``python benches/python/seeds_table.py`` (performer seeds 0 to 4): 6, 8, 10 and 12 frames
give F1 within 0.004 of each other but at 1.4x (lowest of the seeds 0.885, 0.903, 0.903,
0.913; 0.825 without runs), and MSRC-12 the same shares within 2 points
(``docs/modes.md``)."""

REST_RUN_FACTOR = 3.5
"""The rest floor is this many times the median step of the rest runs (:data:`REST_RUN`).

Of 2.5, 3, 3.5 and 4, the smallest that leaves MSRC-12 persons p01 and p03 as they were
(duck / bow / kick 81 / 70 / 81 % idle or none; 3 gives 80 / 69 / 81 %); for Rayleigh rest
steps it is the 99.98th percentile, Kinect's wander has longer tails."""

IDLE_LENGTH = 8
"""Length (gradients) of the implicit idle description."""

KAPPA = 0.3
"""A window is worth explaining when ``dist^2 < KAPPA * mu`` (its chance level)."""

PENALTY = 6.0
"""Gain cost per decoded window (in gradients of perfect fit), scaled by the larger
:func:`~primimit.boundaries.boundary_costs` factor of the window's ends."""


def chance_levels(gradients: list[FloatArray]) -> FloatArray:
    """Expected squared Eq. 3 distance of each description to random unit gradients.

    Parameters
    ----------
    gradients : list of array of shape (l_i, n_dims)
        The descriptions.

    Returns
    -------
    ndarray of shape (N,)
        ``mu_i = l_i + sum ||P_i||^2`` (``2 l_i`` for unit gradients, ``l_i`` for idle).

    Examples
    --------
    >>> import numpy as np
    >>> chance_levels([np.tile([1.0, 0.0], (4, 1)), np.zeros((3, 2))])
    array([8., 3.])
    """
    return np.array([g.shape[0] + float(np.sum(g * g)) for g in gradients])


def _kernel(sigma: float) -> FloatArray:
    radius = int(np.ceil(3.0 * sigma))
    k = np.exp(-0.5 * (np.arange(-radius, radius + 1) / sigma) ** 2)
    return np.asarray(k / k.sum(), dtype=np.float64)


def smooth(trajectory: FloatArray, sigma_frames: float = SMOOTH_FRAMES) -> FloatArray:
    """Gaussian smoothing along time, edges held (``sigma_frames <= 0`` returns a copy).

    Examples
    --------
    >>> import numpy as np
    >>> smooth(np.column_stack([np.arange(5.0), np.zeros(5)]), 1.0)[2]
    array([2., 0.])
    """
    x = np.asarray(trajectory, dtype=np.float64)
    if sigma_frames <= 0 or x.shape[0] < 2:
        return np.array(x, dtype=np.float64)
    k = _kernel(sigma_frames)
    r = (k.size - 1) // 2
    padded = np.pad(x, ((r, r), (0, 0)), mode="edge")
    out: FloatArray = np.column_stack(
        [np.convolve(padded[:, j], k, mode="valid") for j in range(x.shape[1])]
    )
    return out


def jitter(trajectory: FloatArray) -> float:
    """Robust per-coordinate jitter ``sigma`` of a stream, in its units.

    For white noise of standard deviation ``sigma`` the :data:`JITTER_ORDER`-th difference
    has standard deviation ``sqrt(C(2k, k)) sigma`` (``k`` the order: ``sqrt(70)`` at 4);
    a smooth movement's high differences are small, so the median absolute deviation (times
    1.4826) of those differences, over that factor, estimates ``sigma`` (mean over
    coordinates).

    Examples
    --------
    >>> import numpy as np
    >>> noise = np.random.default_rng(0).normal(0, 2.0, (4000, 2))
    >>> round(jitter(noise + np.arange(4000.0)[:, None]), 1)
    2.0
    """
    x = np.asarray(trajectory, dtype=np.float64)
    if x.shape[0] <= JITTER_ORDER:
        return 0.0
    # one contiguous row per coordinate: the medians' partitions run over contiguous
    # memory (about 40 % faster at 10^6 frames than along the strided axis 0)
    dk = np.diff(x, JITTER_ORDER, axis=0).T.copy()
    dk -= np.median(dk, axis=1)[:, None]
    np.abs(dk, out=dk)
    mad = np.median(dk, axis=1, overwrite_input=True) * 1.4826
    return float(np.mean(mad) / np.sqrt(math.comb(2 * JITTER_ORDER, JITTER_ORDER)))


STEADY = 0.6
"""A stream whose lowest tenth of steps is longer than this fraction of its median step
never rests (it moves at a steady speed): :func:`rest_step` is 0 for it. For rest noise
alone (Rayleigh-distributed steps) the ratio is 0.39."""


def rest_step(smoothed: FloatArray, quantile: float = REST_QUANTILE) -> float:
    """The ``quantile`` of a (smoothed) stream's step lengths: its rest steps' scale.

    Every recording of a person rests some of the time (between repetitions, at the start
    and the end), and resting steps are the shortest ones, so the lowest tenth of the steps
    measures the tracker's noise as it shows in the steps, whatever its spectrum. A stream
    whose short steps are nearly as long as its median (:data:`STEADY`) does not rest: 0.

    Examples
    --------
    >>> import numpy as np
    >>> rest_step(np.column_stack([np.r_[np.zeros(20), np.arange(80.0)], np.zeros(100)]))
    0.0
    >>> rest_step(np.column_stack([np.arange(100.0), np.zeros(100)]))  # steady: no rest
    0.0
    """
    x = np.asarray(smoothed, dtype=np.float64)
    if x.shape[0] < 2:
        return 0.0
    steps = np.sqrt(np.sum(np.diff(x, axis=0) ** 2, axis=1))
    low, median = np.quantile(steps, [quantile, 0.5])
    return 0.0 if low > STEADY * median else float(low)


def noise_floor(
    trajectory: FloatArray,
    *,
    sigma_frames: float = SMOOTH_FRAMES,
    sigmas: float = STEP_SIGMAS,
    rest_factor: float = REST_FACTOR,
    smoothed: FloatArray | None = None,
    stride: int = 1,
) -> float:
    """``min_step`` for the smoothed stream: the larger of a white and a rest estimate.

    White jitter ``sigma`` smoothed by kernel ``k`` moves each coordinate by a step of
    standard deviation ``sigma sqrt(sum (k_j - k_{j-1})^2)``; the white floor is ``sigmas``
    times that. The rest floor is bounded by ``rest_factor`` times :func:`rest_step` of the
    smoothed stream (pass it as ``smoothed`` if it is at hand), at most :data:`REST_CAP`
    times the white floor; within that bound it is :data:`REST_RUN_FACTOR` times the median
    of the steps below the bound that come in runs of :data:`REST_RUN` frames or more (a
    rest, not the turning point of a stroke). The floor is the larger of the two. With
    ``stride`` > 1 both are for steps of ``stride`` frames (every ``stride``-th smoothed
    frame).

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> wander = np.cumsum(rng.normal(0, 0.1, (3000, 2)), axis=0)  # not white
    >>> round(noise_floor(wander) / noise_floor(wander, rest_factor=0.0), 1)
    3.6
    """
    white = _white_floor(jitter(trajectory), sigma_frames, sigmas, stride)
    if rest_factor <= 0:
        return white
    if smoothed is None:
        smoothed = smooth(trajectory, sigma_frames)
    x = np.asarray(smoothed, dtype=np.float64)[::stride]
    if x.shape[0] < 2:
        return white
    steps = np.sqrt(np.sum(np.diff(x, axis=0) ** 2, axis=1))
    return float(_rest_floors(steps[None, :], white, rest_factor, rest_run_steps(stride))[0])


def rest_run_steps(stride: int) -> int:
    """:data:`REST_RUN` in steps of ``stride`` frames (at least 1)."""
    return max(1, -(-REST_RUN // max(int(stride), 1)))


def _rest_floors(steps: FloatArray, white: float, rest_factor: float, run: int) -> FloatArray:
    """The floor of :func:`noise_floor` for each row of step lengths.

    The bound is ``rest_factor`` times the row's :func:`rest_step`, kept between ``white``
    and :data:`REST_CAP` times ``white``; the floor is :data:`REST_RUN_FACTOR` times the
    median of the row's steps below the bound in runs of at least ``run`` steps, kept
    between ``white`` and the bound, or ``white`` without such a run.
    """
    low, median = np.quantile(steps, [REST_QUANTILE, 0.5], axis=1)
    rest = np.where(low > STEADY * median, 0.0, low)
    bound = np.maximum(white, np.minimum(rest_factor * rest, REST_CAP * white))
    out: FloatArray = np.full(bound.shape, float(white))
    rows = np.flatnonzero(bound > white)
    if rows.size == 0:
        return out
    still = _in_runs(steps[rows] < bound[rows, None], run)
    rested = still.any(axis=1)
    rests = rows[rested]
    if rests.size:
        kept = np.where(still[rested], steps[rests], np.nan)
        typical = np.nanmedian(kept, axis=1)
        out[rests] = np.clip(REST_RUN_FACTOR * typical, white, bound[rests])
    return out


def _in_runs(mask: npt.NDArray[np.bool_], run: int) -> npt.NDArray[np.bool_]:
    """Which entries of ``mask`` lie in a run of at least ``run`` consecutive True.

    Along the last axis: each row of a 2-D ``mask`` has its own runs.
    """
    rows = np.atleast_2d(mask)
    # a False after each row keeps runs from reaching into the next one
    flat = np.pad(rows, ((0, 0), (0, 1))).ravel()
    edges = np.flatnonzero(np.diff(np.r_[0, flat.astype(np.int8), 0]))
    starts, ends = edges[::2], edges[1::2]
    long = ends - starts >= run
    cover = np.zeros(flat.size + 1, dtype=np.int64)
    cover[starts[long]] += 1  # runs are disjoint: no index repeats
    cover[ends[long]] -= 1
    inside = (np.cumsum(cover[:-1]) > 0).reshape(rows.shape[0], -1)[:, :-1]
    out: npt.NDArray[np.bool_] = inside.reshape(np.shape(mask))
    return out


def _white_floor(noise: float, sigma_frames: float, sigmas: float, stride: int) -> float:
    """``sigmas`` standard deviations of a smoothed white-jitter step of ``stride`` frames.

    ``noise`` is the jitter's standard deviation (:func:`jitter`).
    """
    sigma = noise
    if sigma_frames > 0:
        pad = np.zeros(stride)
        k = np.r_[pad, _kernel(sigma_frames), pad]
        sigma *= float(np.sqrt(np.sum((k[stride:] - k[:-stride]) ** 2)))
    else:
        sigma *= float(np.sqrt(2.0))
    return sigmas * sigma


@dataclass(frozen=True, slots=True, eq=False)
class Bank:
    """Resampled copies of a set's descriptions plus the idle description.

    Attributes
    ----------
    gradients : list of ndarray
        The copies' unit gradients.
    owner : ndarray of int64
        Index in the original set of each copy; -1 for the implicit idle.
    lengths : ndarray of int64
        Each copy's length.
    chance : ndarray of float64
        Each copy's chance level (:func:`chance_levels`).
    """

    gradients: list[FloatArray]
    owner: IntArray
    lengths: IntArray
    chance: FloatArray


def duration_bank(
    primitives: PrimitiveSet,
    factors: tuple[float, ...] = DEFAULT_FACTORS,
    *,
    sigma_frames: float = SMOOTH_FRAMES,
    idle_length: int = IDLE_LENGTH,
    stride: int = 1,
) -> Bank:
    """Each description smoothed and resampled to ``factors`` times its duration.

    Descriptions of kind ``"idle"`` are kept as they are; when the set has none, one idle
    description of ``idle_length`` zero gradients is added with owner -1. With ``stride``
    > 1 the copies have ``1 / stride`` as many gradients (for a stream read every
    ``stride``-th frame), at least 2, and the idle description ``idle_length / stride``.

    Examples
    --------
    >>> ps = PrimitiveSet.geometric()
    >>> b = duration_bank(ps)  # its 2 full circles enter at 2 phases each
    >>> len(b.gradients) == 7 * (len(ps) + 2) + 1, int(b.owner[-1])
    (True, -1)
    """
    key = (
        id(primitives),
        tuple(float(f) for f in factors),
        float(sigma_frames),
        int(idle_length),
        int(stride),
    )
    hit = _CACHE.get(key)
    if hit is not None and hit[0] is primitives:
        return hit[1]
    bank = _bank(primitives, key[1], key[2], key[3], key[4])
    if len(_CACHE) >= 16:
        _CACHE.pop(next(iter(_CACHE)))
    _CACHE[key] = (primitives, bank)  # the set is kept, so its id is never reused
    return bank


_CACHE: dict[tuple[int, tuple[float, ...], float, int, int], tuple[PrimitiveSet, Bank]] = {}


TRIM = 0.35
"""Description ends slower than this fraction of the description's peak speed are cut.

The default set's descriptions start and end at rest, where tracker jitter decides their
gradients' directions (its circles turn 250 to 470 degrees instead of 360); a performance
that goes on without rest (circling, one line into the next) has no such ends. Of 0, 0.2,
0.35 and 0.5 on the synthetic performer (stride 2), 0.35 gave pooled F1 0.87 / 0.86 / 0.85 /
0.82 at d = 0 / d = 5 / 0.7x / 1.4x, against 0.85 / 0.84 / 0.85 / 0.82 untrimmed."""


def _moving_span(path: FloatArray, fraction: float | None = None) -> slice:
    """Positions from the first to the last step of >= ``fraction`` of peak speed (or all)."""
    frac = TRIM if fraction is None else fraction
    speed = np.sqrt(np.sum(np.diff(path, axis=0) ** 2, axis=1))
    if speed.size == 0 or not speed.max() > 0:
        return slice(None)
    fast = np.flatnonzero(speed >= frac * speed.max())
    return slice(int(fast[0]), int(fast[-1]) + 2)


def _moving_part(path: FloatArray, fraction: float | None = None) -> FloatArray:
    """The path from the first to the last step of at least ``fraction`` of the peak speed."""
    return path[_moving_span(path, fraction)]


PHASES = 2
"""A description that turns through a full circle has no start: it enters the bank
starting at this many evenly spaced points of its path. Measured on the synthetic
performer: circular roof F1 0.52 -> 0.79 at d = 0 and 0.52 -> 0.79 at d = 5 (seeds 0-2)
with 2 or 4 phases; the training motion at d = 5 / 7 / 9 keeps 0.86 / 0.86 / 0.80 with 1
phase, 0.86 / 0.79 / 0.68 with 2 and 0.81 / 0.76 / 0.66 with 4 (a rotated small circle
fits a lobe of the figure eight), so 2. The default set's bank grows from 145 to 169
copies. The rotated copies are cut to one revolution first (by :func:`_turn`; the default
set's circles turn 410 to 440 degrees), so a rotated copy closes and chains round after
round: circular roof F1 0.79 / 0.79 / 0.60 / 0.78 -> 0.91 / 0.87 / 0.81 / 0.93 at d = 0 /
d = 5 / 0.7x / 1.4x, but the training motion at d = 5 0.86 -> 0.72 (closed circles also fit
the figure eight's lobes; ``docs/modes.md``; :mod:`primimit.lobes` now decodes two
opposite lobes side by side again without the closed copies: 0.86)."""

FULL_TURN = np.radians(300.0)
"""A description whose direction turns through at least this angle (:func:`_turn`) is a
full circle. Constant-rate re-timing of curved descriptions (heading turning evenly, for
circles performed at an even speed) was tried as well: it raised circles on "wind it up"
(8 to 15 % of frames, p01 and p03) and pooled F1 at 0.7x (0.87 to 0.90) but cost the
training motion 0.12 to 0.24 and painted circles on "duck" and "push right"; not kept."""


def _turn(steps: FloatArray) -> tuple[float, float]:
    """Robust total turn of a path's steps (2-D: signed), and its starting heading (radians).

    The steps are cut into quarters; each quarter's chord averages out jittery ends, and the
    three turns between consecutive chords cover three quarters of the path. 3-D steps turn
    by the length of their turn vector (:mod:`primimit._turning`; never negative), heading 0.
    """
    quarters = [q.sum(axis=0) for q in np.array_split(steps, 4)]
    if steps.shape[1] == 3:
        vector = chord_turn_vectors(np.asarray(quarters)) * (4.0 / 3.0)
        return float(np.sqrt(vector @ vector)), 0.0
    heading = np.arctan2([q[1] for q in quarters], [q[0] for q in quarters])
    turns = np.angle(np.exp(1j * np.diff(heading)))
    total = float(np.sum(turns) * 4.0 / 3.0)
    return total, float(heading[0] - total / 8.0)


def _one_revolution(steps: FloatArray) -> FloatArray | None:
    """The first revolution of 2-D/3-D steps turning >= :data:`FULL_TURN`, else None."""
    if steps.shape[0] < 4 or steps.shape[1] not in (2, 3):
        return None
    total = abs(_turn(steps)[0])
    if total < FULL_TURN:
        return None
    one: FloatArray = steps[: max(4, round(steps.shape[0] * min(1.0, 2.0 * np.pi / total)))]
    return one


def _phases(path: FloatArray) -> list[FloatArray]:
    """The path, and for a full circle its rotations to start at other points.

    A rotation shifts the steps cyclically and adds them up again from the first point (the
    descriptions are unit gradients: a circle performed at varying speed does not close).
    2-D and 3-D descriptions alike (a 3-D one turns by the length of its turn vector).
    """
    steps = np.diff(path, axis=0)
    if PHASES <= 1 or steps.shape[0] < PHASES:
        return [path]
    # one revolution (by the robust total turn), so a rotation is a closed circle again
    one = _one_revolution(steps)
    if one is None:
        return [path]
    out = [path]
    for k in range(1, PHASES):
        rolled = np.roll(one, -round(k * one.shape[0] / PHASES), axis=0)
        out.append(np.vstack([path[:1], path[0] + np.cumsum(rolled, axis=0)]))
    return out


def _bank(
    primitives: PrimitiveSet, factors: tuple[float, ...], sigma: float, idle: int, stride: int
) -> Bank:
    gradients: list[FloatArray] = []
    owner: list[int] = []
    for i, p in enumerate(primitives):
        if p.kind == "idle":
            n = max(1, round(p.length / stride))
            kept = p.gradients if stride == 1 else encode(resample_path(p.path(), n + 1))
            gradients.append(np.asarray(kept))
            owner.append(i)
            continue
        moving = _moving_part(smooth(p.path(), sigma))
        for path in _phases(moving):
            for f in factors:
                n = max(2, round((path.shape[0] - 1) * f / stride))
                gradients.append(encode(resample_path(path, n + 1)))
                owner.append(i)
    if "idle" not in primitives.kinds:
        gradients.append(np.zeros((max(1, round(idle / stride)), primitives.n_dims)))
        owner.append(-1)
    return Bank(
        gradients,
        np.asarray(owner, dtype=np.int64),
        np.asarray([g.shape[0] for g in gradients], dtype=np.int64),
        chance_levels(gradients),
    )
