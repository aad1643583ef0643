"""Whole-segment matching (the last paragraph of Sec. 5.3): label a pre-cut movement.

Both the segment and every description are resampled to a common length before the Eq. 3
distance (or a DTW cost) is taken, so a gesture of any duration can be compared with
descriptions of any length. The DTW modes run in Rust (``primimit._core.match_distances``),
every description at once, in parallel; :func:`match_many` labels many segments in one call.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .. import _core
from .._common.arrays import ArrayLike, FloatArray
from .._common.validate import as_trajectory, check_choice
from ..errors import ParameterError, ShapeError
from ..primitives import ARMS, PrimitiveSet
from ..primitives.encoding import encode, in_range
from ._bank import bank as native_bank

__all__ = ["CALIBRATED_BAND", "MATCH_MODES", "Match", "match", "match_many", "resample_path"]

MATCH_MODES = ("paper", "calibrated", "dtw")
"""``"paper"``: Eq. 3 after resampling both to ``length``; ``"calibrated"``: a DTW of the
resampled unit gradients within a band of :data:`CALIBRATED_BAND` of ``length`` (local time
warps only), divided by the chance level ``2 length`` (two random unit gradients are 2
apart in squared distance on average); ``"dtw"``: unbanded DTW of the unit gradients, the
baseline."""


CALIBRATED_BAND = 1 / 16
"""Band half-width of the calibrated match, as a fraction of ``length`` (at least one
gradient): how far in time one gesture's unit gradients may slide against a description's.
A wider band lets a gesture slide into an unrelated one; ``docs/matching.md`` says how the
value was chosen."""


@dataclass(frozen=True, slots=True)
class Match:
    """Distances of one segment to every description and the closest one.

    Attributes
    ----------
    distances : ndarray of shape (N,)
        Eq. 3 distance (or the mode's DTW cost) between the resampled segment and each
        resampled description (inf for descriptions excluded by ``arm``).
    index : int
        The closest description.
    name, kind, arm : str
        Its labels.
    length : int
        The common length, in gradients.
    """

    distances: FloatArray
    index: int
    name: str
    kind: str
    arm: str
    length: int


def resample_path(path: FloatArray, n_positions: int) -> FloatArray:
    """Resample a ``(T, d)`` path to ``n_positions`` positions evenly spaced in time."""
    old = np.linspace(0.0, 1.0, path.shape[0])
    new = np.linspace(0.0, 1.0, n_positions)
    return np.column_stack([np.interp(new, old, path[:, k]) for k in range(path.shape[1])])


def match(
    segment_trajectory: ArrayLike,
    primitives: PrimitiveSet,
    *,
    length: int = 32,
    arm: str | None = None,
    mode: str = "paper",
    threads: int = 0,
) -> Match:
    r"""Match a pre-cut movement against every description of a set.

    The segment's positions and each description's unravelled path are resampled to
    ``length + 1`` positions evenly spaced in time, re-encoded to unit gradients, and
    compared by the Eq. 3 distance

    .. math:: D = \sqrt{\sum_{j=1}^{length} \lVert E(j) - P(j) \rVert^2}

    or, in the DTW modes, by the cost of the best warping path :math:`\pi` (steps (1, 0),
    (0, 1), (1, 1); ``"calibrated"`` keeps :math:`|i - j| \le` ``max(1, length //
    16)`` and divides by the chance level ``2 length``)

    .. math:: C = \min_\pi \sum_{(i, j) \in \pi} \lVert E(i) - P(j) \rVert^2

    Parameters
    ----------
    segment_trajectory : array_like of shape (n_frames, n_dims)
        The movement, at least two frames, finite.
    primitives : PrimitiveSet
        The descriptions.
    length : int, default 32
        The common length in gradients, 1 to ``primimit._core.MATCH_MAX_LENGTH`` (4096).
    arm : {"left", "right", "any"}, optional
        Restrict to that arm's descriptions (and those of arm ``"any"``).
    mode : {"paper", "calibrated", "dtw"}, default "paper"
        See :data:`MATCH_MODES`; the distances of the other modes are DTW costs (divided
        by the chance level for ``"calibrated"``), not Eq. 3.
    threads : int, default 0
        Threads of the DTW modes, 0 for every core; the distances do not depend on it.

    Returns
    -------
    Match

    Raises
    ------
    ShapeError
        ``segment_trajectory`` not ``(n_frames, n_dims)`` of the set's ``n_dims``, or fewer
        than two frames.
    ParameterError
        Non-finite positions, ``length`` outside 1 to 4096, an unknown ``mode``, an ``arm``
        no description has, or a negative ``threads``.

    References
    ----------
    Sakoe, H. and Chiba, S. (1978), "Dynamic programming algorithm optimization for
    spoken word recognition", IEEE Trans. ASSP 26(1), 43-49 (the band).

    Examples
    --------
    >>> import numpy as np
    >>> from primimit import PrimitiveSet, match
    >>> ps = PrimitiveSet.geometric()
    >>> t = np.linspace(0, 1, 45)
    >>> m = match(np.column_stack([np.zeros(45), -100 * t]), ps)
    >>> m.name, m.kind
    ('line_up_20', 'line')
    >>> match(np.column_stack([np.zeros(45), -100 * t]), ps, mode="dtw").name
    'line_up_20'
    """
    competing = _check_options(primitives, length, arm, mode, threads)
    checked = _as_segment(segment_trajectory, "segment_trajectory", primitives)
    distances = _distances([checked], primitives, int(length), competing, mode, int(threads))
    return _labelled(distances[0], primitives, int(length))


def match_many(
    segments: Sequence[ArrayLike],
    primitives: PrimitiveSet,
    *,
    length: int = 32,
    arm: str | None = None,
    mode: str = "paper",
    threads: int = 0,
) -> list[Match]:
    """Match many pre-cut movements at once: ``[match(s, primitives, ...) for s in segments]``.

    One call resamples each description once per tile of segments rather than once per
    segment, and spreads all segment x description pairs over the threads.

    Parameters
    ----------
    segments : sequence of array_like of shape (n_frames_k, n_dims)
        The movements, each at least two frames, finite; durations may differ.
    primitives : PrimitiveSet
        The descriptions.
    length, arm, mode, threads
        As :func:`match`.

    Returns
    -------
    list of Match
        One per segment, in order; equal to :func:`match` of each.

    Raises
    ------
    ShapeError, ParameterError
        As :func:`match`, naming ``segments[k]`` for the ``k``-th segment.

    Examples
    --------
    >>> import numpy as np
    >>> from primimit import PrimitiveSet
    >>> from primimit.matching import match_many
    >>> ps = PrimitiveSet.geometric()
    >>> t = np.linspace(0, 1, 45)
    >>> up, right = np.column_stack([0 * t, -100 * t]), np.column_stack([100 * t, 0 * t])
    >>> [m.kind for m in match_many([up, right], ps, mode="dtw")]
    ['line', 'line']
    """
    competing = _check_options(primitives, length, arm, mode, threads)
    if isinstance(segments, np.ndarray | str | bytes) or not isinstance(segments, Sequence):
        raise ParameterError(
            f"segments: expected a sequence of trajectories, got {type(segments)}"
        )
    checked = [_as_segment(s, f"segments[{k}]", primitives) for k, s in enumerate(segments)]
    distances = _distances(checked, primitives, int(length), competing, mode, int(threads))
    return [_labelled(row, primitives, int(length)) for row in distances]


def _check_options(
    primitives: PrimitiveSet, length: int, arm: str | None, mode: str, threads: int
) -> list[int]:
    """Check the options shared by :func:`match` and :func:`match_many`; the competitors."""
    if not isinstance(primitives, PrimitiveSet):
        raise ParameterError(f"primitives: expected a PrimitiveSet, got {type(primitives)}")
    # before anything is resampled: the limit bounds every allocation per sequence
    limit = _core.MATCH_MAX_LENGTH
    if (
        isinstance(length, bool)
        or not isinstance(length, int | np.integer)
        or not 1 <= length <= limit
    ):
        raise ParameterError(f"length: expected an integer from 1 to {limit}, got {length!r}")
    check_choice(mode, "mode", MATCH_MODES)
    if isinstance(threads, bool) or not isinstance(threads, int | np.integer) or threads < 0:
        raise ParameterError(f"threads: expected an integer >= 0, got {threads!r}")
    if arm is None:
        return list(range(len(primitives)))
    competing = primitives.indices_for_arm(arm) if arm in ARMS else []
    if not competing:
        raise ParameterError(f"arm: expected an arm of the set's descriptions, got {arm!r}")
    return competing


def _as_segment(value: ArrayLike, name: str, primitives: PrimitiveSet) -> FloatArray:
    """A checked segment of the set's dimension."""
    checked = as_trajectory(value, name)
    if checked.shape[1] != primitives.n_dims:
        raise ShapeError(
            f"{name}: expected n_dims {primitives.n_dims} to match the primitive set, got"
            f" shape {checked.shape}"
        )
    return checked


def _distances(
    segments: list[FloatArray],
    primitives: PrimitiveSet,
    length: int,
    competing: list[int],
    mode: str,
    threads: int,
) -> FloatArray:
    """``(S, N)`` distances of the mode, inf for the descriptions not competing."""
    everyone = len(competing) == len(primitives)
    if not segments:
        return np.full((0, len(primitives)), np.inf)
    if mode == "paper":
        distances = np.full((len(segments), len(primitives)), np.inf)
        references = [encode(resample_path(primitives[i].path(), length + 1)) for i in competing]
        for row, segment in zip(distances, segments, strict=True):
            target = encode(resample_path(in_range(segment)[0], length + 1))
            row[competing] = [np.sqrt(np.sum((target - r) ** 2)) for r in references]
        return distances
    calibrated = mode == "calibrated"
    band = max(1, int(length * CALIBRATED_BAND)) if calibrated else None
    # (the native side scales each sequence into range itself, as in_range does)
    costs = _core.match_distances(
        segments, native_bank(primitives, competing), length, band, threads
    )
    if calibrated:
        costs /= 2.0 * length
    if everyone:
        return costs
    distances = np.full((len(segments), len(primitives)), np.inf)
    distances[:, competing] = costs
    return distances


def _labelled(distances: FloatArray, primitives: PrimitiveSet, length: int) -> Match:
    best = int(np.argmin(distances))
    chosen = primitives[best]
    return Match(distances, best, chosen.name, chosen.kind, chosen.arm, length)
