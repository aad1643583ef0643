"""Figure eights: two loops side by side turning opposite ways are lobes, not circles.

A one-revolution circle copy of the duration bank fits a lobe of a figure eight as well as
it fits a circle: a lobe drawn round is a closed loop (``docs/modes.md``, the rotated copy
of a full circle). What tells them apart is the neighbour. A figure eight is two loops
that turn opposite ways, one after the other, side by side: each lobe starts and ends at
the crossing, and the lobes' centres lie on either side of it. A circle followed by a
circle the other way round the same centre (a circle retraced) is not one, and neither
is a circle followed, after the hand has moved on, by another loop elsewhere.

:func:`lobe_spans` finds such pairs among the decoded windows (runs of windows turning one
way, :func:`primimit.turns.window_turns`, as :func:`primimit.turns.continue_loops` reads
them); the calibrated decoding explains each pair's span again without the bank's closed
copies (:func:`closed_copies`), so the lobes are explained by what the set has for parts of
a circle. Everything is read from the stream's path and the copies' geometry, nothing
from the descriptions' names or kinds. In 3-D (:mod:`primimit._turning`) two loops are
opposite when each turns the other way through :data:`LOBE_TURN` about the other's axis
(summed turn vectors), so loops in perpendicular planes are never lobes; centres and radii
are 3-D.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from ._turning import run_vectors, unit
from ._typing import FloatArray, IntArray
from .calibration import FULL_TURN, Bank, _turn
from .turns import decoded_turns, turning_runs

__all__ = ["LOBE_GAP", "LOBE_REACH", "LOBE_SIDE", "LOBE_TURN", "closed_copies", "lobe_spans"]

LOBE_TURN = np.radians(240.0)
"""A run of windows turning one way through at least this angle in all (the sum of its
windows' :func:`~primimit.turns.window_turns`) is a loop that may be a lobe. Of 300, 270
(:data:`primimit.turns.LOOP_TURN`), 240, 210 and 180 degrees: the training motion at
d = 5 0.819 / 0.857 / 0.857 / 0.857 / 0.857, 1.4x 0.800 / 0.857 / 0.857 / 0.857 / 0.857,
d = 9 0.658 / 0.730 / 0.798 / 0.798 / 0.798, d = 15 0.614 / 0.623 / 0.623 / 0.638 /
0.638 (every other synthetic row unchanged); 240, two thirds of a revolution, is the
largest that has the d = 9 figure (under noise a lobe's turn reads low)."""

LOBE_GAP = 5
"""Frames between two decoded windows that still belong to one loop here (the calibrated
decoding passes it as :func:`lobe_spans`' ``gap``; ``validation.MERGE_GAP``, 3, elsewhere).
At stride 2 windows start and end on even frames, so 3 lets one decimated step pass and 5
two: a lobe drawn as two arcs with a pause of 4 frames between them (the training motion
performed with seed 2: arcs of 157 and 149 degrees, 552 -> 556) is then one loop of 306
degrees and pairs with the other lobe. Over the performances of seeds 0 to 4
(``benches/python/seeds_table.py`` and the training motion at d = 5): training
performance 2 at d = 0 0.786 -> 0.842, performance 4 at d = 5 0.814 -> 0.845, every other
figure and ``modes_table.py`` as with 3; 7 and 11 give the same as 5."""

LOBE_REACH = 1.5
"""Two loops are one after the other when the second starts within this many of the
shorter loop's lengths after the first ends (only idle or undecoded frames between: the
pause at a figure eight's crossing). On the synthetic performer the training motion's
lobe pairs start 0.21 to 1.18 loop lengths apart; 1.0 gives the training motion at d = 9
0.717 against 0.798 at 1.5, and no bound gives every row of ``modes_table.py`` as 1.5
does. It is kept so that loops drawn far apart in time (a rest between) never pair."""

LOBE_SIDE = 1.5
"""Two loops lie side by side when their centres are at least this many times their mean
radius apart (centre: mean of the path's points under the loop; radius: their RMS distance
from it). Two circles touching at one point are 2 radii apart, a circle retraced 0. Over
the table's synthetic conditions (runs of 270 degrees), consecutive opposite loops are:
the training motion's figure-eight lobes, 1.42 to 2.50 (1.58 to 2.50 where a closed copy
explains one of them); its circle followed, after a transition, by the first lobe, 0.43 to
1.36; circular roof's circles drawn back and forth, 0.12 to 0.41; on MSRC-12 ("had
enough", runs of 240 degrees) 0.27 to 1.16. Training motion F1 at d = 5 / 1.4x: 0.833 /
0.821 at 1.0, 0.857 / 0.857 at 1.5 (1.2 the same at :data:`LOBE_TURN` 270), 0.807 /
0.741 at 1.8; at 0.3 (almost no side test) circular roof 0.909 / 0.900 / 0.933 -> 0.583 /
0.610 / 0.860 at d = 0 / d = 5 / 1.4x and the training motion at d = 0 0.857 -> 0.772."""


def closed_copies(bank: Bank) -> npt.NDArray[np.bool_]:
    """Which of the bank's copies belong to a closed description.

    A description is closed when one of its copies turns through a full circle
    (:data:`~primimit.calibration.FULL_TURN`, by :func:`~primimit.calibration._turn`);
    then all its copies are, the rotated ones included (cut to one revolution, some of them
    turn less than that by their unit gradients: 271 to 336 degrees in the default set).
    """
    hit = _CLOSED.get(id(bank))
    if hit is not None and hit[0] is bank:
        return hit[1]
    full = np.zeros(len(bank.gradients), dtype=bool)
    for k, g in enumerate(bank.gradients):
        if bank.owner[k] >= 0 and g.ndim == 2 and g.shape[1] in (2, 3) and g.shape[0] >= 4:
            full[k] = abs(_turn(np.asarray(g, dtype=np.float64))[0]) >= FULL_TURN
    out = np.isin(bank.owner, bank.owner[full])
    if len(_CLOSED) >= 16:
        _CLOSED.pop(next(iter(_CLOSED)))
    _CLOSED[id(bank)] = (bank, out)  # the bank is kept, so its id is never reused
    return out


_CLOSED: dict[int, tuple[Bank, npt.NDArray[np.bool_]]] = {}


def _centres(path: FloatArray, a: IntArray, b: IntArray) -> tuple[FloatArray, FloatArray]:
    """Mean points of the stretches ``path[a ..= b]`` and their points' RMS distances."""
    # prefix sums of the coordinates and squared norms (from the first point), per column
    d = path.shape[1]
    x = [path[:, j] - path[0, j] for j in range(d)]
    square = x[0] * x[0] + x[1] * x[1]
    if d == 3:
        square = square + x[2] * x[2]
    sums = np.zeros((d + 1, path.shape[0] + 1))
    for row, column in zip(sums, (*x, square), strict=True):
        np.cumsum(column, out=row[1:])
    sums = sums.T
    count = (b - a + 1).astype(np.float64)[:, None]
    stretch = (sums[b + 1] - sums[a]) / count
    mean = stretch[:, :d]
    spread = stretch[:, d] - np.sum(mean * mean, axis=1)
    return mean + path[0], np.sqrt(np.maximum(spread, 0.0))


def lobe_spans(
    path: FloatArray, starts: IntArray, owner: IntArray, lengths: IntArray, gap: int
) -> list[tuple[int, int]]:
    """Frame spans ``(first, end)`` of the decoded figure eights, joined where they touch.

    Windows as in :func:`primimit.turns.continue_loops` (in order, disjoint; ``owner < 0``
    is idle). A loop is a run turning through at least :data:`LOBE_TURN` in all; two
    consecutive runs that are both loops, turning opposite ways, one after the other
    (:data:`LOBE_REACH`) and side by side (:data:`LOBE_SIDE`) are a figure eight's lobes.
    The span runs from the end of the last decoded window before the first lobe (or the
    path's start) to the start of the first after the second (or the path's end): the idle
    and undecoded frames around the lobes are explained again with them. (From the first
    lobe's first window to the second's last instead: the training motion at d = 5 / 1.4x
    0.843 / 0.836 against 0.857 / 0.857; a lobe's first arc had started in idle frames.)

    Examples
    --------
    >>> t = np.linspace(0.0, 2.0 * np.pi, 41)[:-1]
    >>> left = np.column_stack([np.cos(t) - 1.0, np.sin(t)])  # round one way from (0, 0)
    >>> right = np.column_stack([1.0 - np.cos(t), np.sin(t)])  # and the other way
    >>> path = np.vstack([left, right, [[0.0, 0.0]]])
    >>> lobe_spans(path, np.array([0, 40]), np.array([1, 1]), np.array([40, 40]), 3)
    [(0, 80)]
    """
    s = np.asarray(starts, dtype=np.int64)
    n = np.asarray(lengths, dtype=np.int64)
    own = np.asarray(owner, dtype=np.int64)
    if path.ndim != 2 or path.shape[1] not in (2, 3) or s.size < 2:
        return []
    turns, vectors = decoded_turns(path, s, n, own)
    head, tail, total, _ = turning_runs(path, s, n, own, gap, turns)
    loop = np.abs(total) >= LOBE_TURN
    if vectors is not None:  # 3-D: each turns the other way about the other's axis
        whole = run_vectors(vectors, head, tail)
        axes = unit(whole)
        a, b = (-np.sum(whole[1:] * axes[:-1], axis=1), -np.sum(whole[:-1] * axes[1:], axis=1))
        opposite = (a >= LOBE_TURN) & (b >= LOBE_TURN)
    else:
        opposite = total[:-1] * total[1:] < 0
    r = np.flatnonzero(loop[:-1] & loop[1:] & opposite)
    first, end = s[head[r]], s[tail[r]] + n[tail[r]]
    start, last = s[head[r + 1]], s[tail[r + 1]] + n[tail[r + 1]]
    near = start - end <= LOBE_REACH * np.minimum(end - first, last - start)
    r, first, end, start, last = r[near], first[near], end[near], start[near], last[near]
    if r.size == 0:
        return []
    centre, radius = _centres(path, np.concatenate([first, start]), np.concatenate([end, last]))
    (ca, cb), (ra, rb) = np.split(centre, 2), np.split(radius, 2)
    apart = np.hypot(*(ca - cb).T) if path.shape[1] == 2 else np.linalg.norm(ca - cb, axis=1)
    r = r[apart >= LOBE_SIDE * 0.5 * (ra + rb)]
    # out over the idle and undecoded frames to the neighbouring windows
    before = np.where(r > 0, s[tail[r - 1]] + n[tail[r - 1]], 0)
    after = np.where(r + 2 < head.size, s[head[np.minimum(r + 2, head.size - 1)]], len(path) - 1)
    spans: list[tuple[int, int]] = []
    for lo, hi in zip(before.tolist(), after.tolist(), strict=True):
        if spans and lo <= spans[-1][1]:
            spans[-1] = (spans[-1][0], hi)
        else:
            spans.append((lo, hi))
    return spans
