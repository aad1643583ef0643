"""Circles that run on: the calibrated mode's merge of a loop with the windows continuing it.

The decoding explains a loop drawn more than once round, or at an uneven speed, by one
circle window of about one revolution and arcs before or after it (``docs/modes.md``, "What
wind it up draws"). The paper's Section 7 merges segments that belong together; here a
window whose stretch of the stream turns through a full circle (:data:`LOOP_TURN`) takes
over the neighbouring windows, at most ``gap`` frames apart, that go on turning the same
way (each at least :data:`CONTINUE_TURN`): they become one segment of the loop's
description, weights summed (``primimit.classification._merge``). Everything is read from
the stream's path (the robust turn of :func:`primimit.calibration._turn`), nothing from
the descriptions' names or kinds.
"""

from __future__ import annotations

import numpy as np

from ._typing import FloatArray, IntArray

__all__ = ["CONTINUE_TURN", "LOOP_TURN", "continue_loops", "window_turns"]

LOOP_TURN = np.radians(270.0)
"""A decoded window whose stretch of the stream turns through at least this angle is a
loop. The one-revolution circle windows on MSRC-12 "wind it up" turn 280 to 370 degrees
by :func:`primimit.calibration._turn` (p01). Of 240, 270 and 300 (with
:data:`CONTINUE_TURN` 45): wind it up circle on p01+p03 9.4 / 9.4 / 9.0 % of frames
(8.3 % without the merge), the training motion at d = 5 0.720 / 0.728 / 0.724 (0.724),
the other synthetic rows alike within 0.005 (``docs/modes.md``)."""

CONTINUE_TURN = np.radians(45.0)
"""A neighbour continues a loop when its stretch turns the loop's way by at least this.
Of 20, 45 and 90 degrees (:data:`LOOP_TURN` 270): the synthetic rows and p01+p03 "wind it
up" are the same at 20 and 45 (9.4 % circle), 90 gives 9.0 % there; of the tie, 45 is the
stricter."""


def window_turns(path: FloatArray, starts: IntArray, lengths: IntArray) -> FloatArray:
    """Robust total turn (radians, signed) of the path under each window.

    Window ``k`` covers frames ``starts[k] ..= starts[k] + lengths[k]`` of ``path``; the
    turn is :func:`primimit.calibration._turn` of its steps (quarter chords), for all
    windows at once. Paths that are not 2-D, and windows of fewer than 4 steps, turn 0.
    """
    s = np.asarray(starts, dtype=np.int64)
    n = np.asarray(lengths, dtype=np.int64)
    out = np.zeros(s.shape[0])
    if path.ndim != 2 or path.shape[1] != 2 or s.size == 0:
        return out
    # the quarters of np.array_split: the first n % 4 are one step longer
    sizes = (n // 4)[:, None] + (np.arange(4)[None, :] < (n % 4)[:, None])
    bounds = s[:, None] + np.hstack([np.zeros((s.size, 1), dtype=np.int64), np.cumsum(sizes, 1)])
    chords = path[bounds[:, 1:]] - path[bounds[:, :-1]]
    heading = np.arctan2(chords[..., 1], chords[..., 0])
    turned = np.angle(np.exp(1j * np.diff(heading, axis=1))).sum(axis=1) * 4.0 / 3.0
    return np.where(n >= 4, turned, 0.0)


def continue_loops(
    path: FloatArray, starts: IntArray, owner: IntArray, lengths: IntArray, gap: int
) -> IntArray:
    """Owners with every loop's continuing neighbours given the loop's description.

    A run is a maximal sequence of decoded windows (``owner >= 0``, in order, disjoint),
    each at most ``gap`` frames after the previous one, all turning the same way by at least
    :data:`CONTINUE_TURN` (``path`` is the stream the windows were decoded on). In a run
    holding loops (windows turning at least :data:`LOOP_TURN`) every other window takes the
    owner of its nearest loop (the earlier one on a tie); the loops keep their own, so two
    revolutions stay two segments unless one description explains both (then
    ``primimit.classification._merge`` joins them, as before).

    Examples
    --------
    >>> t = np.linspace(0.0, 3.0 * np.pi, 61)
    >>> path = np.column_stack([np.cos(t), np.sin(t)])  # one and a half times round
    >>> starts, lengths = np.array([0, 40]), np.array([40, 20])
    >>> continue_loops(path, starts, np.array([3, 7]), lengths, 3)
    array([3, 3])
    """
    s = np.asarray(starts, dtype=np.int64)
    n = np.asarray(lengths, dtype=np.int64)
    own = np.asarray(owner, dtype=np.int64)
    out: IntArray = own.copy()
    if s.size == 0:
        return out
    turned = np.zeros(s.size)
    decoded = own >= 0  # idle windows neither turn nor join
    turned[decoded] = window_turns(path, s[decoded], n[decoded])
    sense = np.where(np.abs(turned) >= CONTINUE_TURN, np.sign(turned), 0.0)
    joined = np.zeros(s.size, dtype=bool)  # window k continues window k - 1's run
    joined[1:] = (sense[1:] != 0) & (sense[1:] == sense[:-1]) & (s[1:] - (s[:-1] + n[:-1]) <= gap)
    run = np.cumsum(~joined)
    loop = (np.abs(turned) >= LOOP_TURN) & (sense != 0)
    index = np.arange(s.size)
    before = np.maximum.accumulate(np.where(loop, index, -1))
    after = np.minimum.accumulate(np.where(loop, index, s.size)[::-1])[::-1]
    has_before = (before >= 0) & (run[np.maximum(before, 0)] == run)
    has_after = (after < s.size) & (run[np.minimum(after, s.size - 1)] == run)
    take_after = has_after & (~has_before | (after - index < index - before))
    nearest = np.where(take_after, after, before)
    moved = (has_before | has_after) & ~loop
    out[moved] = own[nearest[moved]]
    return out
