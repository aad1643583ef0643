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
:func:`primimit.calibration._turn`), nothing from the descriptions' names or kinds.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from ._typing import FloatArray, IntArray

__all__ = [
    "CONTINUE_TURN",
    "LOOP_TURN",
    "RUN_ON_BACK",
    "continue_loops",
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

CONTINUE_TURN = np.radians(45.0)
"""A neighbour continues a loop when its stretch turns the loop's way by at least this.
Of 20, 45 and 90 degrees (:data:`LOOP_TURN` 270, both steps): the synthetic rows and
p01+p03 are the same at 20 and 45 (10.5 % circle on "wind it up"), 90 gives 9.8 % there
and the training motion at d = 5 0.724 against 0.728; of the tie, 45 is the stricter."""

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


def _run_on(path: FloatArray, frame: int, limit: int, sense: float, floor: float) -> int:
    """The frame the path runs on to from ``frame`` towards ``limit`` (either way).

    It goes on while the steps exceed ``floor`` and it keeps turning by ``sense``: it stops
    where it has turned back by :data:`RUN_ON_BACK` from the furthest it had turned (over
    one frame or several), and at ``limit`` at most.
    """
    way = 1 if limit > frame else -1
    f, turned, furthest = frame, 0.0, 0.0
    while f != limit and 1 <= f < path.shape[0] - 1:
        # the step to take and the one taken before it, in the direction of travel
        step, previous = path[f + way] - path[f], path[f] - path[f - way]
        if np.hypot(*step) <= floor:
            break
        turned += sense * way * _bend(previous * way, step * way)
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
    given, are the windows' :func:`window_turns` computed before (read for decoded ones).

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
    for k in np.flatnonzero(looped):
        if k + 1 == s.size or run[k + 1] != run[k]:  # the run's last window
            limit = int(s[k + 1]) - gap - 1 if k + 1 < s.size else last
            end = int(s[k] + n[k])
            if limit > end:
                n[k] = _run_on(path, end, limit, sense[k], floor) - s[k]
        if k == 0 or run[k - 1] != run[k]:  # the run's first window
            limit = int(s[k - 1] + n[k - 1]) + gap + 1 if k > 0 else 0
            if limit < s[k]:
                begin = _run_on(path, int(s[k]), limit, sense[k], floor)
                n[k] += s[k] - begin
                s[k] = begin
    return s, out, n
