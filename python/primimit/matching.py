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
from .encoding import encode
from .errors import ParameterError
from .primitives import ARMS, PrimitiveSet

__all__ = ["Match", "match", "resample_path"]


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
    if isinstance(length, bool) or not isinstance(length, int | np.integer) or length < 1:
        raise ParameterError(f"length: expected an integer >= 1, got {length!r}")
    checked = as_trajectory(segment_trajectory, "segment_trajectory")
    if checked.shape[1] != primitives.n_dims:
        from .errors import ShapeError

        raise ShapeError(
            f"segment_trajectory: expected n_dims {primitives.n_dims} to match the primitive"
            f" set, got shape {checked.shape}"
        )
    competing = set(range(len(primitives)))
    if arm is not None:
        competing = set(primitives.indices_for_arm(arm) if arm in ARMS else [])
        if not competing:
            raise ParameterError(f"arm: expected an arm of the set's descriptions, got {arm!r}")
    target = encode(resample_path(checked, int(length) + 1))
    distances = np.full(len(primitives), np.inf)
    for i, p in enumerate(primitives):
        if i in competing:
            reference = encode(resample_path(p.path(), int(length) + 1))
            distances[i] = float(np.sqrt(np.sum((target - reference) ** 2)))
    best = int(np.argmin(distances))
    chosen = primitives[best]
    return Match(distances, best, chosen.name, chosen.kind, chosen.arm, int(length))
