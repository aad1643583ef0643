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
    "run_on",
    "run_on_spans",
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


def run_on(
    path: FloatArray,
    frames: IntArray,
    limits: IntArray,
    sense: FloatArray,
    floor: float,
    axes: FloatArray | None = None,
) -> IntArray:
    """The frame each walk runs on to from ``frames[k]`` towards ``limits[k]`` (either way).

    Step 2's rule, for many walks at once: a walk goes on while the steps exceed ``floor``
    and it keeps turning by ``sense[k]``; it stops where it has turned back by
    :data:`RUN_ON_BACK` from the furthest it had turned (over one frame or several), at
    its limit, and where the path ends (a frame needs a step on and one behind). On a 3-D
    path the bends are about ``axes[k]``, each loop's unit turn vector
    (:func:`primimit._turning.bends_about`; ``sense`` is then not read: the axis points the
    way the loop turns). ``tests/oracle.py`` has it frame by frame.
    """
    f0 = np.asarray(frames, dtype=np.int64)
    limit = np.asarray(limits, dtype=np.int64)
    last = path.shape[0] - 1
    way = np.where(limit > f0, 1, -1)
    stop = np.where(way > 0, np.minimum(limit, last), np.maximum(limit, 0))
    count = np.where((f0 >= 1) & (f0 < last), np.maximum((stop - f0) * way, 0), 0)
    out = np.where(count > 0, stop, f0)
    live = np.flatnonzero(count > 0)
    if live.size == 0:
        return out
    walk = np.repeat(live, count[live])
    begin = np.cumsum(count[live]) - count[live]
    k = np.arange(walk.size) - np.repeat(begin, count[live])  # frames walked so far
    at = f0[walk] + way[walk] * k
    ahead = path[at + way[walk]] - path[at]
    behind = (path[at] - path[at - way[walk]]) * way[walk][:, None]
    ahead_way = ahead * way[walk][:, None]
    if axes is None:
        moving = np.hypot(ahead[:, 0], ahead[:, 1]) > floor
        cross = behind[:, 0] * ahead_way[:, 1] - behind[:, 1] * ahead_way[:, 0]
        dot = behind[:, 0] * ahead_way[:, 0] + behind[:, 1] * ahead_way[:, 1]
        turned = np.asarray(sense, dtype=np.float64)[walk] * way[walk] * np.arctan2(cross, dot)
    else:
        moving = np.sqrt(np.sum(ahead * ahead, axis=1)) > floor
        turned = way[walk] * bends_about(behind, ahead_way, np.asarray(axes)[walk])
    # each walk's running turn and the furthest it got (at least 0), walks kept apart by
    # lifting each above all before it
    lift = 2.0 * float(np.abs(turned).sum()) + 1.0
    running = np.cumsum(turned)
    running -= np.repeat(running[begin] - turned[begin], count[live])
    furthest = np.maximum.accumulate(running + lift * walk) - lift * walk
    stops = ~moving | (running <= np.maximum(furthest, 0.0) - RUN_ON_BACK)
    first = np.minimum.reduceat(np.where(stops, k, np.iinfo(np.int64).max), begin)
    broke = first < count[live]
    out[live[broke]] = f0[live[broke]] + way[live[broke]] * first[broke]
    return out


def run_on_spans(
    path: FloatArray,
    windows: tuple[IntArray, IntArray],
    runs: tuple[IntArray, IntArray],
    gap: int,
    way: tuple[FloatArray, float],
    axes: FloatArray | None = None,
    ends: tuple[bool, bool] = (True, True),
) -> tuple[IntArray, IntArray]:
    """The frames runs of windows span once run on over the undecoded frames around them.

    ``windows`` are starts and lengths (frames of ``path``, in order, disjoint), ``runs``
    each run's first and last window, ``way`` the runs' senses and the noise floor, ``axes``
    their 3-D unit axes. Each run's end runs on and its start runs back (:func:`run_on`),
    only on the sides ``ends`` (``(back, on)``) asks, each stopping more than ``gap``
    frames short of the neighbouring window (idle ones too) or at the path's ends; the
    limits are read from ``windows`` as given. Returns ``(begin, end)``: run ``r`` then
    covers frames ``begin[r] ..= end[r]``.
    """
    s, n = windows
    first, last = (np.asarray(r, dtype=np.int64) for r in runs)
    sense, floor = way
    begin, end = s[first].copy(), s[last] + n[last]
    back, on = ends
    if on:
        after = s[np.minimum(last + 1, s.size - 1)] - gap - 1
        limit = np.where(last + 1 < s.size, after, path.shape[0] - 1)
        go = np.flatnonzero(limit > end)
        end[go] = run_on(
            path, end[go], limit[go], sense[go], floor, None if axes is None else axes[go]
        )
    if back:
        before = s[np.maximum(first - 1, 0)] + n[np.maximum(first - 1, 0)] + gap + 1
        limit = np.where(first > 0, before, 0)
        go = np.flatnonzero(limit < begin)
        begin[go] = run_on(
            path, begin[go], limit[go], sense[go], floor, None if axes is None else axes[go]
        )
    return begin, end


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
    ends = np.flatnonzero(looped)
    axes = None
    if path.shape[1] == 3:  # each loop's own axis (the way it turns)
        axes = np.zeros((s.size, 3))
        if ends.size:
            looping = turn_vectors(path, s[ends], n[ends]) if vectors is None else vectors[ends]
            axes[ends] = unit(looping)
    # each run's last window runs on, then its first runs back (up to the ends run on)
    last = ends[(ends + 1 == s.size) | (run[np.minimum(ends + 1, s.size - 1)] != run[ends])]
    _, end = run_on_spans(
        path, (s, n), (last, last), gap, (sense[last], floor), _rows(axes, last), (False, True)
    )
    n[last] = end - s[last]
    first = ends[(ends == 0) | (run[np.maximum(ends - 1, 0)] != run[ends])]
    begin, _ = run_on_spans(
        path, (s, n), (first, first), gap, (sense[first], floor), _rows(axes, first), (True, False)
    )
    n[first] += s[first] - begin
    s[first] = begin
    return s, out, n


def _rows(axes: FloatArray | None, rows: IntArray) -> FloatArray | None:
    """``axes[rows]``, or ``None`` for none (2-D)."""
    return None if axes is None else axes[rows]
