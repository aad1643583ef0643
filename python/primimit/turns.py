"""Circles that run on: the calibrated mode's merge of a loop with what continues it.

The decoding explains a loop drawn more than once round, or at an uneven speed, by one
circle window of about one revolution, with arcs or nothing before and after it
(``docs/modes.md``, "What wind it up draws"). The paper's Section 7 merges segments that
belong together. Here (:func:`continue_loops`), after decoding:

1. a window whose stretch of the stream turns through a full circle (:data:`LOOP_TURN`)
   takes over the neighbouring windows, at most ``gap`` frames apart, that go on turning
   the same way (each at least :data:`CONTINUE_TURN`): they become one segment of the
   loop's description, weights summed (:func:`primimit.validation.merge_windows`);
2. the first and last window of such a run extend over the undecoded frames before and
   after it while the stream moves (above the noise floor) and keeps turning that way
   (opposite turns under :data:`RUN_ON_BACK` per frame), stopping more than ``gap``
   frames short of any other window so that no two segments join that did not before.

Everything is read from the stream's path (the robust turn of
:func:`primimit.calibration._turn`), nothing from the descriptions' names or kinds. On a
3-D path the turns are turn vectors (:mod:`primimit._turning`): a window turns by the length
of its vector, "the same way" as its neighbour when their axes lie within 90 degrees, and
a loop runs on while the path keeps turning about the loop's own axis; a planar path in any
orientation is read as in 2-D.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from ._turning import bends_about, decoded_vectors, oriented, turn_vectors, unit
from ._typing import FloatArray, IntArray

__all__ = [
    "CONTINUE_TURN",
    "LOOP_TURN",
    "RUN_ON_BACK",
    "continue_loops",
    "decoded_turns",
    "turning_runs",
    "window_turns",
]

LOOP_TURN = np.radians(270.0)
"""A decoded window whose stretch of the stream turns through at least this angle is a
loop. The one-revolution circle windows on MSRC-12 "wind it up" (p01, right hand) turn 282
to 365 degrees by :func:`primimit.calibration._turn` (one, over a hook, 114). Of 240, 270
and 300 (:data:`CONTINUE_TURN` 45, both steps): "wind it up" circle on p01+p03 10.5 / 10.5
/ 9.6 % of frames (8.3 % with neither step), the training motion at d = 5 0.720 / 0.728 /
0.724 (0.724 with neither), the other synthetic rows within 0.005 of each other."""

CONTINUE_TURN = np.radians(30.0)
"""A neighbour continues a loop when its stretch turns the loop's way by at least this.
Of 20, 45 and 90 degrees (:data:`LOOP_TURN` 270, both steps): the synthetic rows and
p01+p03 are the same at 20 and 45 (10.5 % circle on "wind it up"), 90 gives 9.8 % there
and the training motion at d = 5 0.724 against 0.728; of that tie, 45 was the stricter.
Stop 10 measured it again with the rules of :mod:`primimit.revolutions`, in 3-D
(``benches/python/table_3d.py``): under noise a loop's slow ends decode as short lines
turning 30 to 45 degrees either side of an arc, so at 45 they broke the run and the loop
stayed a line, an arc and a line. The geometric set's test motion at 1 cm gives 0.810 /
0.857 / 0.959 / 0.959 at 45 / 40 / 35 / 30 degrees, its six three-plane loops at 3 mm 0.895
/ 0.946 / 1.000 / 1.000 and at 6 mm 0.775 / 0.775 / 0.821 / 0.868. At 30 the synthetic 2-D
rows are the same but the training sweep at d = 25 (0.66 -> 0.70), ``seeds_table.py`` is
the same, and MSRC-12 "wind it up" circle goes 26.1 -> 26.6 % of frames, "push right" line
82.4 -> 81.6 % of primitive frames (circle 0.8 -> 1.1 % of frames). 25 and 20 add circles
on MSRC-12 "throw" and "beat both" (+0.2 to +0.4 points), so 30 is kept."""

RUN_ON_BACK = 0.3
"""A loop runs on over undecoded frames until the stream has turned back against it by
this much (radians, from the furthest it had turned; per frame, it is the loop mask's
allowance in ``docs/modes.md``). Measured with a per-frame rule only (stop at one step
turning back by this much): 0.15 and 0.3 gave the same synthetic rows and p01+p03 figures;
the cumulative rule (kept: it also stops a slow turn into a figure eight's other lobe)
gives the same synthetic rows and 10.5 % circle on p01+p03 "wind it up" (9.4 % with step
1 alone, 8.3 % with neither). Requiring the steps to be faster than 0.2 or 0.35 of the
run's median speed as well (not only above the noise floor): 10.4 / 10.2 %, the synthetic
rows the same. Extending up to the next window (not stopping ``gap`` frames short) joined
consecutive revolutions of circular roof into one segment: F1 0.909 -> 0.857 at d = 0,
0.929 -> 0.800 at 0.7x."""


def window_turns(path: FloatArray, starts: IntArray, lengths: IntArray) -> FloatArray:
    """Robust total turn (radians, signed) of the path under each window.

    Window ``k`` covers frames ``starts[k] ..= starts[k] + lengths[k]`` of ``path``; the
    turn is :func:`primimit.calibration._turn` of its steps (quarter chords), for all
    windows at once. Windows of fewer than 4 steps turn 0. On a 3-D path a window's turn
    is the length of its turn vector, signed by whether its axis points the way of the
    previous turning window's (:func:`primimit._turning.oriented`, anchors turning at least
    :data:`CONTINUE_TURN`): the 2-D turns, or all of them negated, for a planar path.
    """
    s = np.asarray(starts, dtype=np.int64)
    n = np.asarray(lengths, dtype=np.int64)
    out = np.zeros(s.shape[0])
    if path.ndim == 2 and path.shape[1] == 3 and s.size:
        return oriented(turn_vectors(path, s, n), CONTINUE_TURN)
    if path.ndim != 2 or path.shape[1] != 2 or s.size == 0:
        return out
    # the quarters of np.array_split: the first n % 4 are one step longer
    sizes = (n // 4)[:, None] + (np.arange(4)[None, :] < (n % 4)[:, None])
    bounds = s[:, None] + np.hstack([np.zeros((s.size, 1), dtype=np.int64), np.cumsum(sizes, 1)])
    chords = path[bounds[:, 1:]] - path[bounds[:, :-1]]
    heading = np.arctan2(chords[..., 1], chords[..., 0])
    turned = np.angle(np.exp(1j * np.diff(heading, axis=1))).sum(axis=1) * 4.0 / 3.0
    return np.where(n >= 4, turned, 0.0)


def decoded_turns(
    path: FloatArray, starts: IntArray, lengths: IntArray, owner: IntArray
) -> tuple[FloatArray, FloatArray | None]:
    """The windows' turns, and in 3-D their turn vectors, computed once for the rules.

    :func:`window_turns` of the decoded windows (``owner >= 0``; 0 for idle ones), and on
    a 3-D path every window's turn vector (:func:`primimit._turning.decoded_vectors`;
    ``None`` in 2-D).
    """
    decoded = np.asarray(owner) >= 0
    turned = np.zeros(np.asarray(starts).size)
    if path.ndim == 2 and path.shape[1] == 3:
        vectors = decoded_vectors(path, starts, lengths, owner)
        if decoded.any():
            turned[decoded] = oriented(vectors[decoded], CONTINUE_TURN)
        return turned, vectors
    turned[decoded] = window_turns(path, starts[decoded], lengths[decoded])
    return turned, None


def turning_runs(
    path: FloatArray,
    s: IntArray,
    n: IntArray,
    own: IntArray,
    gap: int,
    turns: FloatArray | None = None,
) -> tuple[IntArray, IntArray, FloatArray, FloatArray]:
    """The decoded windows' runs, in order: first and last window, summed signed turn.

    The one rule by which :func:`continue_loops`, :mod:`primimit.lobes` and
    :mod:`primimit.revolutions` group windows (frames of ``path``, in order, disjoint;
    ``own < 0`` is idle): a run is windows at most ``gap`` frames apart, each turning the
    same way by at least :data:`CONTINUE_TURN`. A window turning less is a run of its own,
    and an idle window (the hand rests) ends a run and is in none. Last, every window's own
    turn (:func:`window_turns`; 0 for idle ones), or ``turns`` if given (the same, computed
    before; read for decoded windows).

    Examples
    --------
    >>> t = np.linspace(0.0, 2.0 * np.pi, 41)
    >>> path = np.column_stack([np.cos(t), np.sin(t)])  # once round, in two halves
    >>> head, tail, total, _ = turning_runs(
    ...     path, np.array([0, 20]), np.array([20, 20]), np.array([5, 6]), 3)
    >>> head.tolist(), tail.tolist(), round(float(np.degrees(total[0])))
    ([0], [1], 360)
    """
    every, _, joined = _joins(path, s, n, own, gap, turns)
    first = np.flatnonzero(~joined)
    last = np.append(first[1:], s.size) - 1
    total = np.add.reduceat(every, first) if first.size else every[:0]
    decoded = own[first] >= 0
    return first[decoded], last[decoded], total[decoded], every


def _joins(
    path: FloatArray, s: IntArray, n: IntArray, own: IntArray, gap: int, turns: FloatArray | None
) -> tuple[FloatArray, FloatArray, npt.NDArray[np.bool_]]:
    """Per window: its turn, its sense (0: turns too little, or idle), whether it joins."""
    turned = np.zeros(s.size)
    decoded = own >= 0  # idle windows neither turn nor join
    if turns is None:
        turned[decoded] = window_turns(path, s[decoded], n[decoded])
    else:
        turned[decoded] = turns[decoded]
    sense = np.where(np.abs(turned) >= CONTINUE_TURN, np.sign(turned), 0.0)
    joined = np.zeros(s.size, dtype=bool)  # window k continues window k - 1's run
    joined[1:] = (sense[1:] != 0) & (sense[1:] == sense[:-1]) & (s[1:] - (s[:-1] + n[:-1]) <= gap)
    return turned, sense, joined


def _bend(before: FloatArray, after: FloatArray) -> float:
    """Signed angle (radians) from one step to the next."""
    cross = before[0] * after[1] - before[1] * after[0]
    return float(np.arctan2(cross, before @ after))


def _run_on(
    path: FloatArray,
    frame: int,
    limit: int,
    sense: float,
    floor: float,
    axis: FloatArray | None = None,
) -> int:
    """The frame the path runs on to from ``frame`` towards ``limit`` (either way).

    It goes on while the steps exceed ``floor`` and it keeps turning by ``sense``: it stops
    where it has turned back by :data:`RUN_ON_BACK` from the furthest it had turned (over
    one frame or several), and at ``limit`` at most. On a 3-D path the bends are about
    ``axis``, the loop's unit turn vector (:func:`primimit._turning.bends_about`; ``sense``
    is then 1: the axis points the way the loop turns).
    """
    way = 1 if limit > frame else -1
    f, turned, furthest = frame, 0.0, 0.0
    while f != limit and 1 <= f < path.shape[0] - 1:
        # the step to take and the one taken before it, in the direction of travel
        step, previous = path[f + way] - path[f], path[f] - path[f - way]
        if axis is None:
            if np.hypot(*step) <= floor:
                break
            bend = _bend(previous * way, step * way)
        else:
            if np.sqrt(step @ step) <= floor:
                break
            bend = float(bends_about(previous * way, step * way, axis))
        turned += sense * way * bend
        furthest = max(furthest, turned)
        if turned <= furthest - RUN_ON_BACK:
            break
        f += way
    return f


def continue_loops(
    path: FloatArray,
    starts: IntArray,
    owner: IntArray,
    lengths: IntArray,
    gap: int,
    floor: float = np.inf,
    loops: npt.NDArray[np.bool_] | None = None,
    turns: FloatArray | None = None,
    vectors: FloatArray | None = None,
) -> tuple[IntArray, IntArray, IntArray]:
    """Starts, owners and lengths with every loop continued (the module's steps 1 and 2).

    A run is a maximal sequence of decoded windows (``owner >= 0``, in order, disjoint),
    each at most ``gap`` frames after the previous one, all turning the same way by at least
    :data:`CONTINUE_TURN` (``path`` is the stream the windows were decoded on). In a run
    holding loops (windows turning at least :data:`LOOP_TURN`) every other window takes the
    owner of its nearest loop (the earlier one on a tie); the loops keep their own, so two
    revolutions stay two segments unless one description explains both (then
    :func:`primimit.validation.merge_windows` joins them, as before). Then the run's first window
    starts earlier and its last ends later over frames no window explains, while the steps
    exceed ``floor`` (per frame; the default ``inf`` skips this) and the path keeps turning.
    ``loops`` marks further windows to count as loops (:mod:`primimit.revolutions`: a run
    of windows turning a full revolution in all, relabelled one circle); ``turns``, if
    given, are the windows' :func:`window_turns` computed before (read for decoded ones),
    ``vectors`` their 3-D turn vectors (:func:`decoded_turns`; a loop runs on about its own
    axis).

    Examples
    --------
    >>> t = np.linspace(0.0, 3.0 * np.pi, 61)
    >>> path = np.column_stack([np.cos(t), np.sin(t)])  # one and a half times round
    >>> starts, lengths = np.array([0, 40]), np.array([40, 16])
    >>> continue_loops(path, starts, np.array([3, 7]), lengths, 3, floor=0.01)
    (array([ 0, 40]), array([3, 3]), array([40, 20]))
    """
    s = np.asarray(starts, dtype=np.int64).copy()
    n = np.asarray(lengths, dtype=np.int64).copy()
    own = np.asarray(owner, dtype=np.int64)
    out: IntArray = own.copy()
    if s.size == 0:
        return s, out, n
    turned, sense, joined = _joins(path, s, n, own, gap, turns)
    run = np.cumsum(~joined)
    loop = (np.abs(turned) >= LOOP_TURN) & (sense != 0)
    if loops is not None:  # windows the caller has already made one loop
        loop = loop | (np.asarray(loops, dtype=bool) & (sense != 0))
    index = np.arange(s.size)
    before = np.maximum.accumulate(np.where(loop, index, -1))
    after = np.minimum.accumulate(np.where(loop, index, s.size)[::-1])[::-1]
    has_before = (before >= 0) & (run[np.maximum(before, 0)] == run)
    has_after = (after < s.size) & (run[np.minimum(after, s.size - 1)] == run)
    take_after = has_after & (~has_before | (after - index < index - before))
    nearest = np.where(take_after, after, before)
    moved = (has_before | has_after) & ~loop
    out[moved] = own[nearest[moved]]
    if not np.isfinite(floor):
        return s, out, n
    looped = has_before | has_after
    last = path.shape[0] - 1
    ends = np.flatnonzero(looped)
    axes: list[FloatArray | None] = [None] * s.size
    if path.shape[1] == 3 and ends.size:  # each loop's own axis (the way it turns)
        own_vectors = turn_vectors(path, s[ends], n[ends]) if vectors is None else vectors[ends]
        for k, v in zip(ends.tolist(), unit(own_vectors), strict=True):
            axes[k] = v
    for k in ends:
        turning = 1.0 if axes[k] is not None else sense[k]
        if k + 1 == s.size or run[k + 1] != run[k]:  # the run's last window
            limit = int(s[k + 1]) - gap - 1 if k + 1 < s.size else last
            end = int(s[k] + n[k])
            if limit > end:
                n[k] = _run_on(path, end, limit, turning, floor, axes[k]) - s[k]
        if k == 0 or run[k - 1] != run[k]:  # the run's first window
            limit = int(s[k - 1] + n[k - 1]) + gap + 1 if k > 0 else 0
            if limit < s[k]:
                begin = _run_on(path, int(s[k]), limit, turning, floor, axes[k])
                n[k] += s[k] - begin
                s[k] = begin
    return s, out, n
