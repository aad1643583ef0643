r"""Primitive sets learned from unlabelled recordings (after Fod, Matarić and Jenkins 2002).

:func:`learn` makes a `PrimitiveSet` from recordings nobody segmented by hand:

1. **Segments.** Every hand stream is cut at its movement boundaries: rests (runs of steps
   below the decoder's noise floor) and deep speed minima (``_learn_segments``).
2. **Costs.** Every pair of segments is aligned, each resampled along its path length,
   by the banded DTW of their unit gradients over the chance level (``_core.match_distances``,
   in Rust, every pair in parallel):

   .. math:: C(a, b) = \frac{1}{2 L} \min_\pi \sum_{(i, j) \in \pi} \lVert E_a(i) - E_b(j) \rVert^2

3. **Clusters.** k-medoids under :math:`C`; when ``n_primitives`` is not given, the
   fewest clusters whose medoids explain ``explained_share`` of the segments at a cost
   below ``match_level``: a description length, the fewest descriptions that describe
   the recordings to the decoder's tolerance.
4. **Descriptions.** Each cluster's medoid, resampled evenly along its path to its own
   number of frames, named by its geometry (``_learn_names``: line / arc / circle by its
   total turning, its direction by its mean heading).

The result is a set like any other: saved, loaded, classified with (``mode="paper"`` or
``"decoder"``) and reconstructed with, in 2-D or 3-D. ``docs/learn.md`` says how each
default of :class:`LearnConfig` was chosen.

References
----------
A. Fod, M. J. Matarić and O. C. Jenkins. "Automated derivation of primitives for movement
classification." Autonomous Robots 12(1), 2002.
H.-S. Park and C.-H. Jun. "A simple and fast algorithm for K-medoids clustering." Expert
Systems with Applications 36(2), 2009.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._common.arrays import FloatArray, IntArray
from .._common.validate import as_trajectory, check_count, check_seed
from ..errors import LearningError, ParameterError, ShapeError
from ..primitives import ARMS, Primitive, PrimitiveSet
from ..primitives.encoding import encode
from ._clusters import along_path, choose_k, k_medoids, pairwise_costs
from ._config import LearnConfig
from ._names import describe, unique
from ._segments import Cut, cut_stream, robust_extent

__all__ = ["LearnConfig", "Learning", "learn", "learn_clusters"]

Progress = Callable[[str, int, int], None]


@dataclass(frozen=True, slots=True, eq=False)
class Learning:
    """A learned set and how it was found.

    Attributes
    ----------
    primitives : PrimitiveSet
        The descriptions, one per cluster, in the order their medoids occur.
    segments : tuple of Cut
        Every movement segment: ``recording`` (index), ``arm``, ``first_frame``,
        ``last_frame`` (position frames, inclusive) and its smoothed ``positions``.
    labels : ndarray of int64, shape (n_segments,)
        Each segment's description (index into ``primitives``).
    medoids : ndarray of int64, shape (n_primitives,)
        Each description's medoid (index into ``segments``).
    costs : ndarray of shape (n_segments,)
        Each segment's cost to its medoid (per gradient, over the chance level).
    tried : tuple of (int, float)
        Per number of primitives tried, the share of segments it explains (one entry
        when ``n_primitives`` was given).
    """

    primitives: PrimitiveSet
    segments: tuple[Cut, ...]
    labels: IntArray
    medoids: IntArray
    costs: FloatArray
    tried: tuple[tuple[int, float], ...] = field(default=())


def _streams(recording: Any) -> dict[str, Any]:
    """One recording's hand streams, by arm.

    A Motion or Streams (``.endpoints``), a mapping of arm to trajectory, or one
    trajectory (arm ``"any"``).
    """
    endpoints = getattr(recording, "endpoints", recording)
    if isinstance(endpoints, Mapping):
        return {str(arm): x for arm, x in endpoints.items()}
    return {"any": endpoints}


def _checked(recordings: Sequence[Any]) -> list[dict[str, FloatArray]]:
    if isinstance(recordings, np.ndarray | str | bytes | Mapping) or not isinstance(
        recordings, Sequence
    ):
        raise ParameterError(
            f"recordings: expected a sequence of recordings (trajectories, arm -> trajectory "
            f"mappings or motions), got {type(recordings).__name__}"
        )
    if not recordings:
        raise LearningError("recordings: expected at least one recording, got none")
    out: list[dict[str, FloatArray]] = []
    dims: int | None = None
    for k, recording in enumerate(recordings):
        streams = {}
        for arm, x in _streams(recording).items():
            stream = as_trajectory(x, f"recordings[{k}][{arm!r}]", allow_nan=True)
            if dims is None:
                dims = stream.shape[1]
            elif stream.shape[1] != dims:
                raise ShapeError(
                    f"recordings[{k}][{arm!r}]: expected n_dims {dims} like the first stream,"
                    f" got shape {stream.shape}"
                )
            streams[arm] = stream
        if not streams:
            raise ParameterError(f"recordings[{k}]: expected at least one hand stream, got none")
        out.append(streams)
    return out


def _segments(
    recordings: list[dict[str, FloatArray]], config: LearnConfig, progress: Progress | None
) -> list[Cut]:
    cuts: list[Cut] = []
    moved = False
    for k, streams in enumerate(recordings):
        extent = max(robust_extent(x) for x in streams.values())
        for arm, x in streams.items():
            found, any_motion = cut_stream(x, k, arm, extent, config)
            cuts.extend(found)
            moved = moved or any_motion
        if progress is not None:
            progress("segmenting", k + 1, len(recordings))
    if not moved:
        raise LearningError(
            f"recordings: no hand moves beyond its tracker noise (no stretch above the "
            f"noise floor spans {config.min_noise:g} noise standard deviations): a still "
            "recording has no movement to learn primitives from"
        )
    return cuts


def _description(cut: Cut) -> FloatArray:
    """A medoid's gradients: its path resampled evenly along its length, one per frame."""
    return encode(along_path(cut.positions, cut.positions.shape[0]))


def _arm(cuts: list[Cut], members: IntArray) -> str:
    arms = {cuts[int(i)].arm for i in members}
    arm = arms.pop() if len(arms) == 1 else "any"
    return arm if arm in ARMS else "any"


def learn_clusters(
    recordings: Sequence[Any],
    *,
    n_primitives: int | None = None,
    seed: int = 0,
    config: LearnConfig | None = None,
    threads: int = 0,
    progress: Progress | None = None,
) -> Learning:
    """Learn a primitive set and return it with its segments and clusters.

    As :func:`learn`, which returns ``learn_clusters(...).primitives``.
    """
    config = LearnConfig() if config is None else config
    if not isinstance(config, LearnConfig):
        raise ParameterError(f"config: expected a LearnConfig, got {type(config).__name__}")
    seed_value = check_seed(seed)
    seed = 0 if seed_value is None else seed_value
    threads = check_count(threads, "threads", maximum=1024)
    if n_primitives is not None:
        check_count(n_primitives, "n_primitives", minimum=1, maximum=10**4)
    streams = _checked(recordings)
    cuts = _segments(streams, config, progress)
    need = max(2, n_primitives or 0)
    if len(cuts) < need:
        raise LearningError(
            f"recordings: expected at least {need} movement segments to learn "
            f"{n_primitives or 'a number of'} primitives from, found {len(cuts)} (a segment "
            f"is a movement between rests or speed minima of at least {config.min_frames} "
            f"frames spanning {config.min_extent:g} of the recording's extent)"
        )
    costs = pairwise_costs([c.positions for c in cuts], config, threads, progress)
    if n_primitives is None:
        medoids, labels, tried = choose_k(costs, config, seed, progress)
    else:
        medoids, labels = k_medoids(
            costs, n_primitives, seed=seed, n_init=config.n_init, max_iter=config.max_iter
        )
        own = costs[np.arange(len(cuts)), medoids[labels]]
        tried = [(n_primitives, float(np.mean(own < config.match_level)))]
    # descriptions in the order their medoids occur in the recordings
    order = sorted(
        range(medoids.shape[0]),
        key=lambda c: (cuts[medoids[c]].recording, cuts[medoids[c]].first_frame),
    )
    renumber = np.empty(medoids.shape[0], dtype=np.int64)
    renumber[order] = np.arange(medoids.shape[0])
    medoids, labels = medoids[order], renumber[labels]
    gradients = [_description(cuts[int(m)]) for m in medoids]
    shapes = [encode(along_path(cuts[int(m)].positions, config.length + 1)) for m in medoids]
    kinds, names = zip(*(describe(g, config) for g in shapes), strict=True)
    arms = [_arm(cuts, np.flatnonzero(labels == c)) for c in range(medoids.shape[0])]
    primitives = PrimitiveSet(
        tuple(
            Primitive(name, kind, arm, g)
            for name, kind, arm, g in zip(unique(list(names)), kinds, arms, gradients, strict=True)
        ),
        provenance={
            "source": "learned",
            "recordings": len(streams),
            "segments": len(cuts),
            "seed": seed,
            "criterion": "given" if n_primitives is not None else "fewest explaining",
            "match_level": config.match_level,
            "explained_share": config.explained_share,
        },
    )
    return Learning(
        primitives,
        tuple(cuts),
        labels,
        medoids,
        costs[np.arange(len(cuts)), medoids[labels]],
        tuple(tried),
    )


def learn(
    recordings: Sequence[Any],
    *,
    n_primitives: int | None = None,
    seed: int = 0,
    config: LearnConfig | None = None,
    threads: int = 0,
    progress: Progress | None = None,
) -> PrimitiveSet:
    """Learn a primitive set from unlabelled recordings.

    Parameters
    ----------
    recordings : sequence
        Each a synthetic ``Motion`` or ``Streams`` (its ``.endpoints``), a mapping of arm
        (``"left"``, ``"right"``) to an ``(n_frames, n_dims)`` trajectory, or one
        trajectory (arm ``"any"``); NaN rows (tracker gaps) split a stream. All of one
        ``n_dims``, 2 or 3.
    n_primitives : int, optional
        The number of descriptions; by default the fewest that explain
        ``config.explained_share`` of the segments (module docstring).
    seed : int, default 0
        Seed of the k-medoids starts; the same inputs and seed give the same set.
    config : LearnConfig, optional
        The tunables (default ``LearnConfig()``).
    threads : int, default 0
        Threads of the alignments, 0 for every core; the result does not depend on it.
    progress : callable, optional
        ``progress(message, done, total)``, called between native calls.

    Returns
    -------
    PrimitiveSet

    Raises
    ------
    LearningError
        No recording, a still recording (no step above the noise floor), or fewer movement
        segments than ``max(2, n_primitives)``.
    ShapeError, ParameterError
        A stream not ``(n_frames, 2 or 3)`` or of another ``n_dims`` than the first, an
        infinite value, or an option out of its range.

    Examples
    --------
    >>> import numpy as np
    >>> from primimit.learning import learn
    >>> t = np.linspace(0, 1, 30)
    >>> s = 10 * t**3 - 15 * t**4 + 6 * t**5  # minimum jerk
    >>> still = np.zeros((10, 2))
    >>> right = np.column_stack([100 * s, 0 * s])
    >>> up = np.column_stack([0 * s, -100 * s])
    >>> x = np.concatenate([still, right, still + [100, 0], up + [100, 0], still + [100, -100]])
    >>> x = x + np.random.default_rng(0).normal(0, 0.3, x.shape)
    >>> ps = learn([x, x[::-1]], n_primitives=4)
    >>> sorted(ps.names)
    ['line_down', 'line_left', 'line_right', 'line_up']
    """
    return learn_clusters(
        recordings,
        n_primitives=n_primitives,
        seed=seed,
        config=config,
        threads=threads,
        progress=progress,
    ).primitives
