"""What a calibrated segment's windows lay: the copy of the description they matched.

The calibrated classifier does not match a description as it is stored: it matches its
moving part (ends slower than :data:`~primimit.calibration.TRIM` of its peak speed cut),
resampled to other durations, and a full circle also starting half-way round and running on
for more than one revolution (:func:`primimit.calibration.duration_bank`,
:mod:`primimit.turns`, :mod:`primimit.revolutions`). A segment records only which
description and the window's length, so laying the stored description from its own start
draws a circle matched half-way round in the opposite direction (on the circular roof the
reconstruction was then 42 px from the input, against 5 to 28 px for the other motions).

:func:`matched_copies` lays, for each window, the stored description between the frames
where the bank cuts its smoothed copy, resampled to the window's length; for a full
circle, the phase and the number of revolutions (one to :data:`MAX_REVOLUTIONS`) whose
gradients best correlate with the input's over the window (``docs/reconstruction.md``,
"Calibrated segments", has the measurements and the variants not kept).
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from ._typing import FloatArray
from .calibration import _moving_span, _one_revolution, smooth
from .encoding import encode
from .matching import resample_path
from .primitives import Primitive, PrimitiveSet

if TYPE_CHECKING:
    from ._reconstruction_kernels import _Plan

__all__ = ["MAX_REVOLUTIONS", "PHASE_STEPS", "matched_copies"]

MAX_REVOLUTIONS = 3
"""A closed description is laid once round up to this many times per window (the
calibrated mode's loops run on over the frames that keep turning)."""

PHASE_STEPS = 24
"""Starting points tried round a closed description's revolution (every 15 degrees)."""


def _trimmed(path: FloatArray) -> FloatArray:
    """The stored path cut where the bank cuts its smoothed copy (its moving part)."""
    return path[_moving_span(smooth(path))]


def _unit(steps: FloatArray) -> FloatArray:
    """Unit steps along the last axis, 2-D or 3-D; zero steps stay zero (as :func:`encode`)."""
    norm = np.sqrt(np.sum(steps**2, axis=-1, keepdims=True))
    out: FloatArray = np.divide(steps, norm, out=np.zeros_like(steps), where=norm > 0)
    return out


def _best_loop(one: FloatArray, target: FloatArray) -> FloatArray:
    """The revolution's phase and count whose unit gradients fit ``target`` best.

    Every candidate is the revolution's steps, repeated and rolled, added up into a path
    and resampled in time to ``len(target) + 1`` positions (as the bank resamples); all
    phases of one revolution count at once.
    """
    n = target.shape[0]
    m = one.shape[0]
    shifts = np.unique(np.round(np.arange(PHASE_STEPS) * m / PHASE_STEPS)).astype(np.int64)
    best, best_score = np.zeros_like(target), -np.inf
    for revolutions in range(1, MAX_REVOLUTIONS + 1):
        k = revolutions * m
        rolled = np.tile(one, (revolutions, 1))[(np.arange(k)[None, :] + shifts[:, None]) % k]
        paths = np.concatenate(
            [np.zeros((shifts.size, 1, one.shape[1])), np.cumsum(rolled, axis=1)], axis=1
        )
        # resample_path's linear interpolation in time, for every phase at once
        at = np.linspace(0.0, k, n + 1)
        low = np.minimum(at.astype(np.int64), k - 1)
        w = (at - low)[None, :, None]
        resampled = paths[:, low] * (1.0 - w) + paths[:, low + 1] * w
        gradients = _unit(np.diff(resampled, axis=1))
        scores = np.einsum("snd,nd->s", gradients, target)
        top = int(np.argmax(scores))
        if scores[top] > best_score:
            best, best_score = gradients[top], float(scores[top])
    return best


def matched_copies(
    primitives: PrimitiveSet, plan: _Plan, bridged: FloatArray
) -> tuple[PrimitiveSet, _Plan]:
    """The set extended by each window's matched copy, and the plan pointing at them.

    Parameters
    ----------
    primitives : PrimitiveSet
        The set classified against.
    plan : _Plan
        One row per laid window (``_chained_plan``).
    bridged : ndarray of float64, shape (n_frames, n_dims)
        The input with dropped frames bridged, whose smoothed gradients choose a closed
        description's phase and revolutions.
    """
    if not plan.segments:
        return primitives, plan
    smoothed = smooth(bridged)
    shapes: dict[int, tuple[FloatArray, FloatArray | None]] = {}
    open_copies: dict[tuple[int, int], FloatArray] = {}  # (description, length): its copy
    extra: list[FloatArray] = []
    for j, s in enumerate(plan.segments):
        if s.index not in shapes:
            moving = _trimmed(primitives[s.index].path())
            shapes[s.index] = (moving, _one_revolution(np.diff(moving, axis=0)))
        moving, one = shapes[s.index]
        a, n = int(plan.start[j]), int(plan.lengths[j])
        if one is None or n < 4:
            key = (s.index, n)
            if key not in open_copies:
                open_copies[key] = encode(resample_path(moving, n + 1))
            extra.append(open_copies[key])
        else:
            target = encode(smoothed[a : a + n + 1])
            extra.append(_best_loop(one, target))
    items = list(primitives) + [
        Primitive(f"__matched_{k}", "matched", "any", g) for k, g in enumerate(extra)
    ]
    source = np.arange(len(primitives), len(primitives) + len(extra), dtype=np.int64)
    return PrimitiveSet(tuple(items)), replace(plan, source=source)
