"""Whole-segment matching (the last paragraph of Sec. 5.3): label a pre-cut movement.

Both the segment and every description are resampled to a common length before the Eq. 3
distance is taken, so a gesture of any duration can be compared with descriptions of any
length.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._typing import ArrayLike, FloatArray
from ._validate import as_trajectory
from .encoding import encode, in_range
from .errors import ParameterError
from .primitives import ARMS, PrimitiveSet

__all__ = ["CALIBRATED_BAND", "MATCH_MODES", "Match", "dtw_distance", "match", "resample_path"]

MATCH_MODES = ("paper", "calibrated", "dtw")
"""``"paper"``: Eq. 3 after resampling both to ``length``; ``"calibrated"``: a DTW of the
resampled unit gradients within a band of :data:`CALIBRATED_BAND` of ``length`` (local time
warps only), divided by the chance level ``2 length``
(``primimit.calibration.chance_levels``); ``"dtw"``: unbanded DTW of the unit gradients, the
baseline."""

CALIBRATED_BAND = 1 / 16
"""Band half-width of the calibrated match, as a fraction of ``length`` (at least one
gradient). Chosen on the pre-cut MSRC-12 repetitions of persons p01 and p03 among 1/16, 1/8,
1/4 and no band (leave-one-out 1-NN 0.95, 0.90, 0.82, 0.82); persons p11 and p28, not used
for the choice, give 0.83, 0.82, 0.80, 0.78 (Eq. 3: 0.82). ``docs/modes.md`` has the
measurement. A wider band lets a gesture's unit gradients slide into an unrelated one's;
smoothing the paths first (tried) lowered the accuracy on both halves."""


def dtw_distance(a: FloatArray, b: FloatArray, *, band: int | None = None) -> float:
    """Squared-Euclidean DTW cost of two gradient sequences (band: max index offset).

    Examples
    --------
    >>> import numpy as np
    >>> e = np.tile([1.0, 0.0], (4, 1))
    >>> dtw_distance(e, np.tile([1.0, 0.0], (7, 1)))
    0.0
    """
    n, m = a.shape[0], b.shape[0]
    cost = ((a[:, None, :] - b[None, :, :]) ** 2).sum(axis=2)
    if band is not None:
        rows, cols = np.indices((n, m))
        cost[np.abs(rows * (m / n) - cols) > band] = np.inf
    acc = np.full((n + 1, m + 1), np.inf)
    acc[0, 0] = 0.0
    for i in range(1, n + 1):
        row = acc[i]
        prev = acc[i - 1]
        diag = np.minimum(prev[:-1], prev[1:])
        for j in range(1, m + 1):
            row[j] = cost[i - 1, j - 1] + min(diag[j - 1], row[j - 1])
    return float(acc[n, m])


@dataclass(frozen=True, slots=True)
class Match:
    """Distances of one segment to every description and the closest one.

    Attributes
    ----------
    distances : ndarray of shape (N,)
        Eq. 3 distance between the resampled segment and each resampled description (inf
        for descriptions excluded by ``arm``).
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
) -> Match:
    r"""Match a pre-cut movement against every description of a set.

    The segment's positions and each description's unravelled path are resampled to
    ``length + 1`` positions evenly spaced in time, re-encoded to unit gradients, and
    compared by the Eq. 3 distance

    .. math:: D = \sqrt{\sum_{j=1}^{length} \lVert E(j) - P(j) \rVert^2}

    Parameters
    ----------
    segment_trajectory : array_like of shape (n_frames, n_dims)
        The movement, at least two frames, finite.
    primitives : PrimitiveSet
        The descriptions.
    length : int, default 32
        The common length in gradients (>= 1).
    arm : {"left", "right", "any"}, optional
        Restrict to that arm's descriptions (and those of arm ``"any"``).
    mode : {"paper", "calibrated", "dtw"}, default "paper"
        See :data:`MATCH_MODES`; the distances of the other modes are DTW costs (divided
        by the chance level for ``"calibrated"``), not Eq. 3.

    Returns
    -------
    Match

    Examples
    --------
    >>> import numpy as np
    >>> from primimit import PrimitiveSet, match
    >>> ps = PrimitiveSet.geometric()
    >>> t = np.linspace(0, 1, 45)
    >>> m = match(np.column_stack([np.zeros(45), -100 * t]), ps)
    >>> m.name, m.kind
    ('line_up_20', 'line')
    """
    if not isinstance(primitives, PrimitiveSet):
        raise ParameterError(f"primitives: expected a PrimitiveSet, got {type(primitives)}")
    from . import _limits
    from ._validate import check_choice, check_count

    check_choice(mode, "mode", MATCH_MODES)
    length = check_count(length, "length", minimum=1)
    # The DTW modes fill, per description, a (length + 1)^2 table and a cost array of
    # n_dims + 1 times that, cell by cell in Python: bound both before resampling anything.
    tables = 1 if mode == "paper" else len(primitives)
    cells = (length + 1) * (1 if mode == "paper" else length + 1)
    if cells * (primitives.n_dims + 2) > _limits.VALUES or cells * tables > _limits.DTW_CELLS:
        raise ParameterError(
            _limits.too_large(
                f"length: a {mode} match of {length} gradients against {tables} descriptions",
                cells * tables,
                min(_limits.DTW_CELLS, _limits.VALUES // (primitives.n_dims + 2)),
                "cells",
            )
        )
    checked = as_trajectory(segment_trajectory, "segment_trajectory")
    if checked.shape[1] != primitives.n_dims:
        from .errors import ShapeError

        raise ShapeError(
            f"segment_trajectory: expected n_dims {primitives.n_dims} to match the primitive"
            f" set, got shape {checked.shape}"
        )
    checked, _ = in_range(checked)  # directions only: a power of two changes nothing
    competing = set(range(len(primitives)))
    if arm is not None:
        competing = set(primitives.indices_for_arm(arm) if arm in ARMS else [])
        if not competing:
            raise ParameterError(f"arm: expected an arm of the set's descriptions, got {arm!r}")
    distances = np.full(len(primitives), np.inf)
    if mode == "paper":
        target = encode(resample_path(checked, int(length) + 1))
        for i, p in enumerate(primitives):
            if i in competing:
                reference = encode(resample_path(p.path(), int(length) + 1))
                distances[i] = float(np.sqrt(np.sum((target - reference) ** 2)))
    else:
        calibrated = mode == "calibrated"
        band = max(1, int(length * CALIBRATED_BAND)) if calibrated else None
        target = encode(resample_path(checked, int(length) + 1))
        for i, p in enumerate(primitives):
            if i in competing:
                reference = encode(resample_path(p.path(), int(length) + 1))
                cost = dtw_distance(target, reference, band=band)
                distances[i] = cost / (2.0 * length) if calibrated else cost
    best = int(np.argmin(distances))
    chosen = primitives[best]
    return Match(distances, best, chosen.name, chosen.kind, chosen.arm, int(length))
