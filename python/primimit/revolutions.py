"""Loops drawn in pieces: a run of windows turning one way through a revolution is a circle.

The decoding explains a loop drawn at an uneven speed, or with a straight stretch in it, by
a chain of a line and an arc or of several arcs, no window of which turns through a full
circle (``docs/modes.md``, "What wind it up draws": the p01 left hand draws each loop as a
line and an arc), so :mod:`primimit.turns` finds no loop to continue. In the paper's
taxonomy (lines, circles, arcs) a movement that goes once round is a circle. Here
(:func:`revolution_runs`), after decoding and after a figure eight's lobes were decoded
again (:mod:`primimit.lobes`):

1. a run of decoded windows (as :func:`primimit.turns.continue_loops` reads them: at most
   ``gap`` frames apart, each turning the same way by at least
   :data:`~primimit.turns.CONTINUE_TURN`) whose windows turn through at least
   :data:`REVOLUTION_TURN` in all, none of them a loop on its own
   (:data:`~primimit.turns.LOOP_TURN`: those runs are already continued), that turns one
   way frame by frame (:data:`~primimit.turns.RUN_ON_BACK`) and that may not be a figure
   eight's lobe (no windows turning the other way through
   :data:`~primimit.lobes.LOBE_TURN` just before or after it), is one revolution;
2. all its windows take one description: the set's closed description (a circle,
   :func:`primimit.lobes.closed_copies`) whose bank copy is nearest to the run's stretch
   of the stream, both resampled to the copy's gradients (the squared Eq. 3 distance over
   the copy's chance level); :func:`primimit.turns.continue_loops` then treats them as a
   loop (it runs on over undecoded frames that go on turning) and the merge joins them.

Everything is read from the stream's path and the copies' geometry, nothing from the
descriptions' names or kinds.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from ._typing import FloatArray, IntArray
from .calibration import Bank
from .encoding import encode
from .lobes import LOBE_REACH, LOBE_TURN, closed_copies, turning_runs
from .matching import resample_path
from .turns import LOOP_TURN, RUN_ON_BACK

__all__ = ["LOBE_SPAN", "REVOLUTION_TURN", "nearest_closed", "revolution_runs"]

REVOLUTION_TURN = np.radians(300.0)
"""A run of windows turning one way through at least this angle in all (the sum of its
windows' :func:`~primimit.turns.window_turns`) is one revolution; it is
:data:`primimit.calibration.FULL_TURN`, the turn that makes a description a full circle.
Of 270, 300, 330 and 360 degrees (every synthetic row of ``modes_table.py`` the same but
the training sweep at d = 25, 0.586 / 0.586 / 0.542 / 0.542): MSRC-12 "wind it up" circle
on p01+p03 18.7 / 17.8 / 13.3 / 10.3 % of frames (10.3 % without the rule: summed window
turns read a loop low), "throw" 6.0 / 3.9 / 3.9 / 2.9 % (2.9 % without), "had enough" 16.1
/ 15.5 / 15.5 / 15.5 %; 300 is the largest that keeps most of the loops."""

LOBE_SPAN = 1.0 + LOBE_REACH
"""A run is taken for a figure eight's lobe (and left alone) when the windows within this
many times its own length before it, or after it, turn the other way through
:data:`~primimit.lobes.LOBE_TURN` in all: the other lobe, up to
:data:`~primimit.lobes.LOBE_REACH` lobe lengths away, and its own length. With the pair
test of :func:`primimit.lobes.lobe_spans` instead (consecutive runs, side by side) the
training motion fell 0.857 -> 0.741 at d = 0 and 0.679 at 0.7x: at d = 0 the lobes that
the decoding explains by arcs lie 1.42 radii apart (below
:data:`~primimit.lobes.LOBE_SIDE`), at 0.7x the first lobe is two runs (a 4-frame gap
between its arcs). With no lobe test the training motion falls to 0.679 at d = 0 and
0.720 at d = 5."""


def revolution_runs(
    path: FloatArray,
    starts: IntArray,
    owner: IntArray,
    lengths: IntArray,
    gap: int,
    turns: FloatArray | None = None,
) -> list[tuple[int, int]]:
    """The runs of windows that are one revolution drawn in pieces (the module's step 1).

    Windows as in :func:`primimit.turns.continue_loops` (frames of ``path``, in order,
    disjoint; ``owner < 0`` is idle; ``turns``: their :func:`~primimit.turns.window_turns`
    if computed before). Returns ``(first, last)`` window indices, inclusive.

    Examples
    --------
    >>> t = np.linspace(0.0, 2.0 * np.pi, 41)
    >>> path = np.column_stack([np.cos(t), np.sin(t)])  # once round, in two halves
    >>> revolution_runs(path, np.array([0, 20]), np.array([5, 6]), np.array([20, 20]), 3)
    [(0, 1)]
    """
    s = np.asarray(starts, dtype=np.int64)
    n = np.asarray(lengths, dtype=np.int64)
    own = np.asarray(owner, dtype=np.int64)
    if path.ndim != 2 or path.shape[1] != 2 or s.size < 2:
        return []
    head, tail, total, turned = turning_runs(path, s, n, own, gap, turns)
    loops = np.add.reduceat(np.abs(turned) >= LOOP_TURN, head) if head.size else head
    runs = np.flatnonzero((np.abs(total) >= REVOLUTION_TURN) & (tail > head) & (loops == 0))
    head, tail, total = head[runs], tail[runs], total[runs]
    first, end = s[head], s[tail] + n[tail]
    # a figure eight's other lobe: windows turning the other way through LOBE_TURN in all,
    # within LOBE_SPAN times the run's length before or after it
    reach = LOBE_SPAN * (end - first)
    ways = np.zeros((2, s.size + 1))  # running sums of the left and the right turns
    np.cumsum(np.maximum(turned, 0.0), out=ways[0, 1:])
    np.cumsum(np.maximum(-turned, 0.0), out=ways[1, 1:])
    other = (total > 0).astype(np.int64)  # the opposite way's row, per run
    lo = np.searchsorted(s, first - reach)
    hi = np.searchsorted(s + n, end + reach, side="right")
    before = ways[other, head] - ways[other, lo]
    after = ways[other, hi] - ways[other, tail + 1]
    lobe = np.maximum(before, after) >= LOBE_TURN
    out: list[tuple[int, int]] = []
    for a, b, t in zip(head[~lobe].tolist(), tail[~lobe].tolist(), total[~lobe], strict=True):
        span = int(s[a]), int(s[b] + n[b])
        if _one_way(path[span[0] : span[1] + 1], float(np.sign(t))):
            out.append((a, b))
    return out


def nearest_closed(path: FloatArray, bank: Bank, allowed: npt.NDArray[np.bool_]) -> int:
    """The owner of the ``allowed`` closed copy of ``bank`` nearest to ``path`` (-1: none).

    ``path`` (the stream's positions, read at the bank's stride) is resampled to each
    copy's length and encoded; the distance is the squared Eq. 3 distance over the copy's
    chance level.
    """
    copies = np.flatnonzero(allowed & closed_copies(bank) & (bank.owner >= 0))
    if copies.size == 0 or path.shape[0] < 2:
        return -1
    ratio = np.full(copies.size, np.inf)
    for j, k in enumerate(copies):
        g = bank.gradients[k]
        if g.shape[1] == path.shape[1]:
            seen = encode(resample_path(path, g.shape[0] + 1))
            ratio[j] = float(np.sum((seen - g) ** 2)) / float(bank.chance[k])
    return int(bank.owner[copies[int(np.argmin(ratio))]])


def _one_way(path: FloatArray, sense: float) -> bool:
    """Whether the path never turns back against ``sense`` by ``RUN_ON_BACK``.

    Frame by frame, from the furthest it had turned ``sense``'s way (as a loop runs on,
    :func:`primimit.turns.continue_loops`; :data:`~primimit.turns.RUN_ON_BACK`). Without
    this test every synthetic row is the same, but MSRC-12 "throw" gets circles on 9.4 /
    5.5 % of the frames (p01+p03 / p11+p28; 3.9 / 2.5 % with it, 2.9 / 0.5 % without the
    rule), slow curving lines whose frames lie in no loop of the loop mask; "wind it up"
    17.8 / 31.5 % (17.8 / 30.1 % with it). A per-frame limit instead (no step turning back
    by more than ``RUN_ON_BACK``, the loop mask's rule): "throw" 7.2 / 4.5 %, the rest the
    same.
    """
    steps = np.diff(path, axis=0)
    cross = steps[:-1, 0] * steps[1:, 1] - steps[:-1, 1] * steps[1:, 0]
    turned = np.cumsum(sense * np.arctan2(cross, np.sum(steps[:-1] * steps[1:], axis=1)))
    return bool(turned.size == 0 or (np.maximum.accumulate(turned) - turned).max() < RUN_ON_BACK)
