"""How a 3-D path turns: the calibrated mode's turn-based rules in three dimensions.

In 2-D a turn is signed: positive anticlockwise (``x`` towards ``y``), and the rules
(:mod:`primimit.turns`, :mod:`primimit.lobes`, :mod:`primimit.revolutions`, the bank's
rotated circle copies in :mod:`primimit.calibration`) compare the signs of neighbouring
windows: the same way round (a loop continued), the opposite way (a figure eight's other
lobe). In 3-D a turn has an axis. Here:

* a stretch's **turn vector** is the sum, over the three pairs of consecutive quarter
  chords, of the angle between the chords times the unit normal of their plane (``a x b``
  normalised), times 4/3 (the 2-D rule's extrapolation to the whole stretch). For a path in
  a plane with unit normal ``n`` it is exactly the 2-D signed turn times ``n``; its length
  is the net turn about its axis (turns about opposite axes cancel, as opposite signs do in
  2-D). A zero chord turns nothing (in 2-D its heading reads as 0, along ``+x``).
* a window's **signed turn** (:func:`oriented`) is the length of its turn vector with a
  sign that says whether its axis points the same way as the previous turning window's
  (``|turn| >= CONTINUE_TURN``; the axes within 90 degrees: a positive dot product). The
  signs chain along the stream from the first turning window, which turns positive. For a
  planar path the signs are the 2-D ones or all of them flipped, whichever way the plane
  is rotated (every rule reads only "same way" and "opposite way", so a global flip
  changes no outcome); for loops in different planes, neighbouring windows compare their
  own axes, and no reference normal is needed (one was measured: :func:`oriented`).
* two runs of windows (:func:`primimit.turns.turning_runs`) that are not neighbours are
  compared by their summed turn vectors: a run turns the other way about a loop's axis by
  the turn of its windows against that axis (:func:`turned_against`; a figure eight's
  other lobe near a revolution, :mod:`primimit.revolutions`), and two loops are opposite
  when each turns the other way about the other's axis (:mod:`primimit.lobes`). For a
  planar path these are the 2-D sums; a loop in a perpendicular plane turns neither way.
* a **bend** (from one step to the next, as a loop runs on frame by frame) is the angle
  about a loop's own axis (:func:`bends_about`): for a planar path and the plane's
  normal, the 2-D bend.

2-D paths never come here (their code paths stay as they were, bit for bit).
"""

from __future__ import annotations

import numpy as np

from ._typing import FloatArray, IntArray

__all__ = [
    "bends_about",
    "chord_turn_vectors",
    "decoded_vectors",
    "oriented",
    "run_vectors",
    "turn_vectors",
    "turned_against",
    "unit",
]


def chord_turn_vectors(chords: FloatArray) -> FloatArray:
    """Turn vectors of chord sequences ``(..., m, 3)``: summed angle times unit normal.

    Not scaled (the callers extrapolate). A pair with a zero chord, or two parallel
    chords, adds nothing; two opposite chords add pi about whatever normal rounding gives
    (in 2-D the sign of such a turn is as arbitrary).
    """
    a, b = chords[..., :-1, :], chords[..., 1:, :]
    cross = _cross(a, b)
    size = np.sqrt(_dot(cross, cross))
    angle = np.arctan2(size, _dot(a, b))
    unit = np.divide(cross, size[..., None], out=np.zeros_like(cross), where=size[..., None] > 0)
    out: FloatArray = np.einsum("...p,...pc->...c", angle, unit)
    return out


def _dot(a: FloatArray, b: FloatArray) -> FloatArray:
    """Dot products of 3-vectors along the last axis (broadcast; faster than a reduce)."""
    out: FloatArray = a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]
    return out


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """Cross products of 3-vectors along the last axis (same shapes)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def turn_vectors(path: FloatArray, starts: IntArray, lengths: IntArray) -> FloatArray:
    """Turn vector (:func:`chord_turn_vectors` of quarter chords, times 4/3) per window.

    Window ``k`` covers frames ``starts[k] ..= starts[k] + lengths[k]`` of a 3-D ``path``;
    the quarters are those of ``np.array_split`` (the first ``n % 4`` one step longer), as
    :func:`primimit.turns.window_turns` cuts them in 2-D. Windows of fewer than 4 steps: 0.
    """
    s = np.asarray(starts, dtype=np.int64)
    n = np.asarray(lengths, dtype=np.int64)
    if s.size == 0:
        return np.zeros((0, path.shape[1]))
    sizes = (n // 4)[:, None] + (np.arange(4)[None, :] < (n % 4)[:, None])
    bounds = s[:, None] + np.hstack([np.zeros((s.size, 1), dtype=np.int64), np.cumsum(sizes, 1)])
    chords = path[bounds[:, 1:]] - path[bounds[:, :-1]]
    out: FloatArray = chord_turn_vectors(chords) * (4.0 / 3.0)
    out[n < 4] = 0.0
    return out


def oriented(vectors: FloatArray, turning: float) -> FloatArray:
    """Signed turns of windows in order: lengths of ``vectors``, signs chained by axis.

    A window turning at least ``turning`` (radians) is an anchor; the first anchor is
    positive and each next anchor has its predecessor's sign when their axes have a
    positive dot product, the other sign otherwise. A window turning less takes its sign
    against the last anchor before it (the first after it, before the first anchor). With
    no anchor, the window turning most is the only one (positive).

    Measured against a reference normal (every sign by the dot product with the principal
    axis of all the windows' turn vectors), on ``benches/python/table_3d.py`` with the
    geometric 3-D set at 3 mm of noise: six loops in three planes side by side F1 0.789
    against 0.744, circles twice round 0.897 against 0.886 (before loops apart were
    compared about their axes: 0.682 against 0.713); MSRC-12 in 3-D the same.

    Examples
    --------
    >>> z = np.array([[0, 0, 1.0], [0, 0, 2.0], [0, 0, -1.5], [0, 0, 0.1]])
    >>> oriented(z, 0.5).tolist()  # the first positive; the third turns back, the last not
    [1.0, 2.0, -1.5, 0.1]
    """
    size: FloatArray = np.sqrt(_dot(vectors, vectors))
    if size.size == 0:
        return size
    anchor = size >= turning
    if not anchor.any():
        anchor = np.arange(size.size) == int(np.argmax(size))
    at = np.flatnonzero(anchor)
    flips = _dot(vectors[at[1:]], vectors[at[:-1]]) <= 0.0
    sign_at = np.where(np.concatenate([[0], np.cumsum(flips)]) % 2 == 0, 1.0, -1.0)
    # each window's anchor: the last at or before it, else the first
    which = np.maximum(np.searchsorted(at, np.arange(size.size), side="right") - 1, 0)
    along = _dot(vectors, vectors[at[which]])
    sign = sign_at[which] * np.where(anchor | (along >= 0.0), 1.0, -1.0)
    out: FloatArray = sign * size
    return out


def bends_about(before: FloatArray, after: FloatArray, axis: FloatArray) -> FloatArray:
    """Angle (radians) from each step ``before`` to ``after`` (3-D rows) about ``axis``.

    ``atan2((a x b) . axis, a . b)`` for a unit ``axis`` (rows, or one vector): for steps in
    a plane with normal ``axis`` it is the 2-D bend ``atan2(a x b, a . b)``; a bend out of
    that plane (about an axis in it) counts little. (The full angle between the steps signed
    by that component instead counts a small bend about another axis as a full one, of
    whatever sign rounding gives: ``table_3d.py`` the same, MSRC-12 in 3-D with the
    geometric 3-D set "wind it up" circle 12.3 against 12.4 % of frames, "bow" 1.5 against
    1.9 %.)
    """
    out: FloatArray = np.arctan2(_dot(_cross(before, after), axis), _dot(before, after))
    return out


def decoded_vectors(
    path: FloatArray, starts: IntArray, lengths: IntArray, owner: IntArray
) -> FloatArray:
    """:func:`turn_vectors` of the windows with ``owner >= 0``; 0 for idle windows."""
    out = np.zeros((np.asarray(starts).size, 3))
    decoded = np.asarray(owner) >= 0
    out[decoded] = turn_vectors(path, starts[decoded], lengths[decoded])
    return out


def run_vectors(vectors: FloatArray, head: IntArray, tail: IntArray) -> FloatArray:
    """Summed turn vectors of the windows ``head[r] ..= tail[r]`` of each run ``r``."""
    summed = np.cumsum(np.vstack([np.zeros((1, vectors.shape[1])), vectors]), axis=0)
    out: FloatArray = summed[tail + 1] - summed[head]
    return out


def unit(vectors: FloatArray) -> FloatArray:
    """Rows scaled to length 1 (zero rows stay 0)."""
    size = np.sqrt(_dot(vectors, vectors))[:, None]
    out: FloatArray = np.divide(vectors, size, out=np.zeros_like(vectors), where=size > 0)
    return out


def turned_against(
    vectors: FloatArray, axes: FloatArray, lo: IntArray, hi: IntArray
) -> FloatArray:
    """Per run ``r``: how far windows ``lo[r] .. hi[r] - 1`` turn against unit ``axes[r]``.

    The sum of ``max(-T . axis, 0)`` over their turn vectors ``T``: for a planar path the
    2-D sum of the turns of the other sign.
    """
    count = np.maximum(hi - lo, 0)
    run = np.repeat(np.arange(lo.size), count)
    at = (
        np.repeat(lo, count)
        + np.arange(int(count.sum()))
        - np.repeat(np.cumsum(count) - count, count)
    )
    against = np.maximum(-_dot(vectors[at], axes[run]), 0.0)
    out: FloatArray = np.asarray(np.bincount(run, against, minlength=lo.size), dtype=np.float64)
    return out
