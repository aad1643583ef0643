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
   way frame by frame (:data:`~primimit.turns.RUN_ON_BACK`; steps at or below the noise
   floor, whose directions are noise, turn neither way) and that may not be a figure
   eight's lobe (no windows turning the other way through
   :data:`~primimit.lobes.LOBE_TURN` just before or after it), is one revolution; so is,
   under the same two tests, one window that turns a loop on its own but was decoded as a
   description with no closed copy (an arc: under noise a loop's slow ends fall under the
   floor, and what is left can fit an arc better than a circle); and so is a run (one
   window or several, none a loop) that turns a revolution only with the undecoded frames
   around it that it runs on over (as step 2 of :mod:`primimit.turns` would run a loop
   on), its whole stretch read at equal path length (a loop drawn at an uneven speed: the
   decoding explains its fast part by an arc and leaves its ends, which fit no window,
   undecoded), unless that stretch bends like a hairpin (:data:`HAIRPIN`); and so are two
   such runs one after the other, turning the same way, when the undecoded frames between
   them go on round (the first runs on over all of them: a loop read as a line and an
   arc a few frames apart);
2. all its windows take one description: the set's closed description (a circle,
   :func:`primimit.lobes.closed_copies`) whose bank copy is nearest to the run's stretch
   of the stream, both resampled to the copy's gradients (the squared Eq. 3 distance over
   the copy's chance level); :func:`primimit.turns.continue_loops` then treats them as a
   loop (it runs on over undecoded frames that go on turning) and the merge joins them.

Everything is read from the stream's path and the copies' geometry, nothing from the
descriptions' names or kinds. In 3-D (:mod:`primimit._turning`) the other lobe's turn is
measured against the run's own axis (its windows' summed turn vectors), the one-way test
bends about that axis, and the circle is taken among the closed copies turning about an
axis near it (:data:`PLANE_ANGLE`).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from ._turning import (
    bends_about,
    chord_turn_vectors,
    decoded_vectors,
    run_vectors,
    turn_vectors,
    turned_against,
    unit,
)
from ._typing import FloatArray, IntArray
from ._validate import check_nonnegative
from .calibration import Bank
from .errors import ShapeError
from .lobes import LOBE_REACH, LOBE_TURN, closed_copies
from .turns import CONTINUE_TURN, LOOP_TURN, RUN_ON_BACK, run_on, run_on_spans, turning_runs

__all__ = [
    "COMPARED",
    "HAIRPIN",
    "LOBE_SPAN",
    "PLANE_ANGLE",
    "REVOLUTION_TURN",
    "nearest_closed",
    "revolution_runs",
]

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
    vectors: FloatArray | None = None,
    floor: float = 0.0,
    unclosed: npt.NDArray[np.bool_] | None = None,
) -> list[tuple[int, int]]:
    """The runs of windows that are one revolution drawn in pieces (the module's step 1).

    Windows as in :func:`primimit.turns.continue_loops` (frames of ``path``, in order,
    disjoint; ``owner < 0`` is idle; ``turns``: their :func:`~primimit.turns.window_turns`
    if computed before, ``vectors`` their 3-D turn vectors, as
    :func:`~primimit.turns.decoded_turns` gives both; ``floor``: the noise floor per
    frame, as :func:`~primimit.turns.continue_loops` takes it). ``unclosed`` marks the
    windows whose description has no closed copy (:func:`primimit.lobes.closed_copies`);
    such a window that turns a loop (:data:`~primimit.turns.LOOP_TURN`) on its own is a
    run of its own here, held to the same lobe and one-way tests (under noise a loop can be
    explained by one arc: its slow ends under the floor, the rest turning 290 degrees).
    A run turning less, with no loop in it, is run on over the undecoded frames before and
    after it (:func:`primimit.turns.run_on_spans`, with ``floor``) and is a revolution when
    that stretch turns through :data:`REVOLUTION_TURN` at equal path length (the same two
    tests then read the whole stretch); two such runs one after the other, the same way
    round, are read as one when the first runs on over every undecoded frame between them.
    Returns ``(first, last)`` window indices, inclusive.

    Examples
    --------
    >>> t = np.linspace(0.0, 2.0 * np.pi, 41)
    >>> path = np.column_stack([np.cos(t), np.sin(t)])  # once round, in two halves
    >>> revolution_runs(path, np.array([0, 20]), np.array([5, 6]), np.array([20, 20]), 3)
    [(0, 1)]
    """
    floor = check_nonnegative(floor, "floor")
    s = np.asarray(starts, dtype=np.int64)
    n = np.asarray(lengths, dtype=np.int64)
    own = np.asarray(owner, dtype=np.int64)
    if path.ndim != 2 or path.shape[1] not in (2, 3) or s.size < 2:
        return []
    if unclosed is not None and np.shape(unclosed) != s.shape:
        raise ShapeError(
            f"unclosed: expected one flag per window {s.shape}, got {np.shape(unclosed)}"
        )
    if path.shape[1] != 3:
        vectors = None
    elif vectors is None:
        vectors = decoded_vectors(path, s, n, own)
    head, tail, total, turned = turning_runs(path, s, n, own, gap, turns)
    loops = np.add.reduceat(np.abs(turned) >= LOOP_TURN, head) if head.size else head
    whole = (np.abs(total) >= REVOLUTION_TURN) & (tail > head) & (loops == 0)
    first, end = s[head], s[tail] + n[tail]
    # a run that turns a revolution only with the undecoded frames it runs on over
    rest = np.flatnonzero(~whole & (loops == 0) & (np.abs(total) >= CONTINUE_TURN))
    travelled = _travelled(path) if rest.size else np.zeros(0)
    first[rest], end[rest], grown = _run_on_turns(
        (path, travelled),
        (s, n),
        (head[rest], tail[rest]),
        np.sign(total[rest]),
        (gap, floor),
        vectors,
    )
    whole[rest[grown]] = True
    # two such runs, one after the other, whose gap the first runs on over: one stretch
    for r0, r1, begin, stop in _bridged(
        (path, travelled), (s, n), (head, tail, total), rest[~grown], (gap, floor), vectors
    ):
        tail[r0], total[r0], first[r0], end[r0] = tail[r1], total[r0] + total[r1], begin, stop
        whole[r0], whole[r1] = True, False
    head, tail, total, first, end = (a[whole] for a in (head, tail, total, first, end))
    if unclosed is not None:  # a loop on its own, decoded as an open description
        single = np.flatnonzero((np.abs(turned) >= LOOP_TURN) & np.asarray(unclosed, dtype=bool))
        order = np.argsort(np.r_[head, single], kind="stable")
        head, tail = np.r_[head, single][order], np.r_[tail, single][order]
        total = np.r_[total, turned[single]][order]
        first = np.r_[first, s[single]][order]
        end = np.r_[end, s[single] + n[single]][order]
    # a figure eight's other lobe: windows turning the other way through LOBE_TURN in all,
    # within LOBE_SPAN times the run's length before or after it
    reach = LOBE_SPAN * (end - first)
    lo = np.searchsorted(s, first - reach)
    hi = np.searchsorted(s + n, end + reach, side="right")
    axes = None
    if vectors is not None:  # 3-D: about each run's own axis (its windows' turn vectors summed)
        axes = unit(run_vectors(vectors, head, tail))
        before = turned_against(vectors, axes, lo, head)
        after = turned_against(vectors, axes, tail + 1, hi)
    else:
        ways = np.zeros((2, s.size + 1))  # running sums of the left and the right turns
        np.cumsum(np.maximum(turned, 0.0), out=ways[0, 1:])
        np.cumsum(np.maximum(-turned, 0.0), out=ways[1, 1:])
        other = (total > 0).astype(np.int64)  # the opposite way's row, per run
        before = ways[other, head] - ways[other, lo]
        after = ways[other, hi] - ways[other, tail + 1]
    lobe = np.maximum(before, after) >= LOBE_TURN
    head, tail, total = head[~lobe], tail[~lobe], total[~lobe]
    if axes is not None:
        axes = axes[~lobe]
    way = _one_way(path, first[~lobe], end[~lobe], np.sign(total), axes, floor)
    return list(zip(head[way].tolist(), tail[way].tolist(), strict=True))


HAIRPIN = np.radians(135.0)
"""A stretch whose quarters (at equal path length, :func:`_path_turns`) bend by more than
this from one to the next is a stroke and its return, not a loop: the rule of runs that
turn a revolution only with the frames they run on over (:func:`revolution_runs`) leaves
it alone. On MSRC-12 (default set, frontal projection) the stretches that rule reads as
turning 300 degrees or more bend at most 97 to 135 degrees between quarters on "wind it
up" (6 stretches), 113 and 161 on "bow" (p28's right hand: a stroke down and back up, then
across, 161 / 52 / 26), 121 to 178 on "beat both". Without this test "bow", "beat both"
and "change weapon" gain 0.4 to 0.8 points of circle more (2.4 / 4.7 / 4.9 % of frames,
against 1.6 / 4.3 / 4.5 % before the rule; none of the added frames in a loop of the loop
mask of ``docs/modes.md``). Of 120 / 135 / 145 / 150 degrees: 120 loses a "wind it up"
loop (28.8 -> 28.4 % circle); 145 and 150 read every 2-D row as 135 does, and 145 adds
a 3-D hairpin on "bow" (``benches/python/table_3d.py``: 1.5 -> 1.7 % circle)."""


def _run_on_turns(
    stream: tuple[FloatArray, FloatArray],
    windows: tuple[IntArray, IntArray],
    runs: tuple[IntArray, IntArray],
    sense: FloatArray,
    limits: tuple[int, float],
    vectors: FloatArray | None,
) -> tuple[IntArray, IntArray, npt.NDArray[np.bool_]]:
    """Per run: the frames it spans run on, and whether it then turns a revolution.

    ``stream`` is the path and its :func:`_travelled` distances, ``windows`` the starts and
    lengths, ``runs`` the runs' first and last windows, ``sense`` their ways (2-D),
    ``limits`` the gap and the noise floor, ``vectors`` the windows' turn vectors (3-D,
    else ``None``). Each run runs on over the undecoded frames around it as
    :func:`primimit.turns.continue_loops` would run a loop on
    (:func:`~primimit.turns.run_on_spans`); it turns a revolution when that stretch, read
    at equal path length (:func:`_path_turns`), turns its way by at least
    :data:`REVOLUTION_TURN`.
    """
    path, _ = stream
    gap, floor = limits
    head, tail = runs
    axes = None if vectors is None else unit(run_vectors(vectors, head, tail))
    first, end = run_on_spans(path, windows, runs, gap, (sense, floor), axes)
    turned = _path_turns(stream, (first, end), sense, axes)
    return first, end, turned >= REVOLUTION_TURN


def _bridged(
    stream: tuple[FloatArray, FloatArray],
    windows: tuple[IntArray, IntArray],
    runs: tuple[IntArray, IntArray, FloatArray],
    left: IntArray,
    limits: tuple[int, float],
    vectors: FloatArray | None,
) -> list[tuple[int, int, int, int]]:
    """Pairs of runs that are one revolution with the undecoded frames between them.

    ``left`` are the runs (indices into ``runs``: first windows, last windows, summed
    turns) that turn a revolution neither on their own nor run on. Two of them one after
    the other, turning the same way, with more than ``gap`` undecoded frames between them
    that the first runs on over all the way to the second (:func:`primimit.turns.run_on`:
    moving above ``floor`` and turning on), are read as one run (:func:`_run_on_turns` over
    both; a loop the decoding explained by a line and an arc, the frames between them
    fitting no window). ``stream``, ``limits`` and ``vectors`` as :func:`_run_on_turns`
    takes them. Returns ``(first run, second run, begin, end)`` of each pair that turns a
    revolution, in order, no run in two.
    """
    path, _ = stream
    gap, floor = limits
    s, n = windows
    head, tail, total = runs
    r0, r1 = left[:-1], left[1:]
    space = s[head[r1]] - (s[tail[r0]] + n[tail[r0]])
    pair = (r1 == r0 + 1) & (np.sign(total[r0]) == np.sign(total[r1])) & (space > gap)
    r0, r1 = r0[pair], r1[pair]
    if r0.size == 0:
        return []
    axes = None if vectors is None else unit(run_vectors(vectors, head[r0], tail[r0]))
    meet = s[head[r1]]
    crossed = run_on(path, s[tail[r0]] + n[tail[r0]], meet, np.sign(total[r0]), floor, axes)
    r0, r1 = r0[crossed >= meet], r1[crossed >= meet]
    first, end, turned = _run_on_turns(
        stream, windows, (head[r0], tail[r1]), np.sign(total[r0]), limits, vectors
    )
    out: list[tuple[int, int, int, int]] = []
    for k in np.flatnonzero(turned).tolist():
        if not out or out[-1][1] != r0[k]:  # a run joins one pair at most
            out.append((int(r0[k]), int(r1[k]), int(first[k]), int(end[k])))
    return out


def _travelled(path: FloatArray) -> FloatArray:
    """The distance travelled along ``path`` to each of its points (0 at the first)."""
    steps = np.diff(path, axis=0)
    out: FloatArray = np.r_[0.0, np.cumsum(np.sqrt(np.sum(steps * steps, axis=1)))]
    return out


def _path_turns(
    stream: tuple[FloatArray, FloatArray],
    stretches: tuple[IntArray, IntArray],
    sense: FloatArray,
    axes: FloatArray | None,
) -> FloatArray:
    """Each stretch's turn by four chords at equal path length, signed: ``sense``'s way.

    As :func:`primimit.turns.window_turns` (three bends between quarter chords, times 4/3),
    but the quarters are of the path's length, not of its frames, so that a slow wander
    (noise, at a stroke's end) weighs as little as it travels. In 3-D it is the turn
    vector's length, negative when it points away from the stretch's unit ``axes`` row
    (``sense`` is not read). A stretch of fewer than 5 points or of no length, or one
    bending more than :data:`HAIRPIN` between two quarters, turns 0. ``stream`` is the path
    and its :func:`_travelled` distances, ``stretches`` the first and last frames.
    """
    path, travelled = stream
    first, end = stretches
    out = np.zeros(first.size)
    some = np.flatnonzero(end - first >= 4)
    if some.size == 0:
        return out
    a, b = first[some], end[some]
    # the points at 0, 1/4, 1/2, 3/4 and all of each stretch's length, between frames
    at = travelled[a, None] + (travelled[b] - travelled[a])[:, None] * np.arange(5) / 4.0
    i = np.clip(np.searchsorted(travelled, at, side="right") - 1, a[:, None], b[:, None] - 1)
    span = travelled[i + 1] - travelled[i]
    f = np.divide(at - travelled[i], span, out=np.zeros_like(at), where=span > 0)
    points = path[i] + np.clip(f, 0.0, 1.0)[..., None] * (path[i + 1] - path[i])
    chords = np.diff(points, axis=1)
    if axes is None:
        heading = np.arctan2(chords[..., 1], chords[..., 0])
        bends = np.angle(np.exp(1j * np.diff(heading, axis=1)))
        turned = sense[some] * bends.sum(axis=1) * 4.0 / 3.0
        sharp = np.abs(bends).max(axis=1)
    else:
        cross = np.cross(chords[:, :-1], chords[:, 1:])
        dots = np.sum(chords[:, :-1] * chords[:, 1:], axis=2)
        sharp = np.arctan2(np.sqrt(np.sum(cross * cross, axis=2)), dots).max(axis=1)
        vector = chord_turn_vectors(chords) * 4.0 / 3.0
        size = np.sqrt(np.sum(vector * vector, axis=1))
        turned = np.where(np.sum(vector * axes[some], axis=1) > 0, size, -size)
    long = travelled[b] > travelled[a]
    out[some] = np.where(long & (sharp <= HAIRPIN), turned, 0.0)
    return out


def nearest_closed(
    path: FloatArray, spans: IntArray, bank: Bank, allowed: npt.NDArray[np.bool_]
) -> IntArray:
    """Per span, the owner of the ``allowed`` closed copy of ``bank`` nearest to it (-1: none).

    ``path`` is the stream read at the bank's stride, ``spans`` ``(k, 2)`` positions
    ``[a, b]`` of it (inclusive). Each span's stretch and each copy's path (its gradients
    summed) are resampled evenly in time to :data:`COMPARED` gradients (linearly, as
    :func:`primimit.matching.resample_path`) and encoded as unit gradients; the nearest
    copy has the least squared Eq. 3 distance (``||u - g||^2 = ||u||^2 + ||g||^2 - 2 u.g``,
    the dot products of all spans with all copies one matrix product).
    """
    spans = np.asarray(spans, dtype=np.int64).reshape(-1, 2)
    out = np.full(spans.shape[0], -1, dtype=np.int64)
    copies = np.flatnonzero(allowed & closed_copies(bank) & (bank.owner >= 0))
    copies = copies[[bank.gradients[k].shape[1] == path.shape[1] for k in copies]]
    if copies.size == 0 or spans.shape[0] == 0 or path.shape[0] < 2:
        return out
    shapes = np.vstack(
        [
            _resampled(
                np.cumsum(_from_zero(bank.gradients[k]), axis=0), [[0, len(bank.gradients[k])]]
            )
            for k in copies
        ]
    )
    seen = _resampled(path, spans)
    dot = seen.reshape(seen.shape[0], -1) @ shapes.reshape(shapes.shape[0], -1).T
    own = np.sum(seen * seen, axis=(1, 2))[:, None] + np.sum(shapes * shapes, axis=(1, 2))
    distance = own - 2.0 * dot
    if path.shape[1] == 3:
        distance = np.where(_in_plane(path, spans, bank, copies), distance, np.inf)
    out[:] = bank.owner[copies[np.argmin(distance, axis=1)]]
    return out


PLANE_ANGLE = np.radians(45.0)
"""In 3-D, :func:`nearest_closed` takes only the closed copies whose turn axis lies within
this angle of the span's (either way round: the plane, not the sense, which the 2-D rule
does not read either), where there are any. A closed copy drawn in another plane can be
nearer by the Eq. 3 distance than the span's own plane's circle started at another phase:
on ``benches/python/table_3d.py``'s circles drawn twice round from half-way (the
geometric 3-D set, whose circles lie in three perpendicular planes), circle segments on a
truth circle had their own plane's description 20 of 27 times without this test. 45
degrees is half way between two of those planes; a planar set in a planar stream is never
restricted (its copies' axes are the span's, or opposite)."""


def _in_plane(
    path: FloatArray, spans: IntArray, bank: Bank, copies: IntArray
) -> npt.NDArray[np.bool_]:
    """Whether each copy turns about an axis near each span's, ``(spans, copies)``.

    Near: within :data:`PLANE_ANGLE`, either way round; every copy where none is.
    """
    seen = unit(turn_vectors(path, spans[:, 0], spans[:, 1] - spans[:, 0]))
    axes = unit(
        np.vstack(
            [
                turn_vectors(
                    np.cumsum(_from_zero(bank.gradients[k]), axis=0),
                    np.zeros(1, dtype=np.int64),
                    np.array([len(bank.gradients[k])]),
                )
                for k in copies
            ]
        )
    )
    near: npt.NDArray[np.bool_] = np.abs(seen @ axes.T) >= np.cos(PLANE_ANGLE)
    near[~near.any(axis=1)] = True
    return near


COMPARED = 16
""":func:`nearest_closed` compares spans and copies resampled to this many gradients, about
the middle of the default set's closed copies (5 to 32 gradients at stride 2, median 14).
Comparing each copy at its own length instead (the span resampled to each) chose the same
description for 165 of the 169 circle segments on MSRC-12 (the same kinds everywhere),
but a stream of nothing but such loops (the test's uneven ellipse with its rests, tiled
to 10^6 frames) ran at 7.5e5 frames/s against 1.32e6 (1.87e6 without the rule)."""


def _from_zero(gradients: FloatArray) -> FloatArray:
    """The gradients with a zero step before them (their summed path starts at 0)."""
    return np.vstack([np.zeros((1, gradients.shape[1])), gradients])


def _resampled(path: FloatArray, spans: IntArray | list[list[int]]) -> FloatArray:
    """Unit gradients of each ``path[a ..= b]`` resampled to :data:`COMPARED` gradients."""
    ends = np.asarray(spans, dtype=np.float64).reshape(-1, 2)
    a, b = ends[:, :1], ends[:, 1:]
    at = a + (b - a) * np.linspace(0.0, 1.0, COMPARED + 1)[None, :]
    i = np.minimum(at.astype(np.int64), path.shape[0] - 2)
    f = (at - i)[..., None]
    steps = np.diff(path[i] * (1.0 - f) + path[i + 1] * f, axis=1)
    norm = np.sqrt(np.sum(steps * steps, axis=2, keepdims=True))
    unit: FloatArray = np.divide(steps, norm, out=np.zeros_like(steps), where=norm > 0)
    return unit


def _one_way(
    path: FloatArray,
    first: IntArray,
    end: IntArray,
    sense: FloatArray,
    axes: FloatArray | None = None,
    floor: float = 0.0,
) -> npt.NDArray[np.bool_]:
    """Whether each stretch ``path[first ..= end]`` never turns back by ``RUN_ON_BACK``.

    Frame by frame, from the furthest it had turned ``sense``'s way (as a loop runs on,
    :func:`primimit.turns.continue_loops`; :data:`~primimit.turns.RUN_ON_BACK`); on a 3-D
    path about each stretch's unit ``axes`` (pointing the way it turns; ``sense`` is then
    not read), :func:`primimit._turning.bends_about`. Without
    this test every synthetic row is the same, but MSRC-12 "throw" gets circles on 9.4 /
    5.5 % of the frames (p01+p03 / p11+p28; 3.9 / 2.5 % with it, 2.9 / 0.5 % without the
    rule), slow curving lines whose frames lie in no loop of the loop mask; "wind it up"
    17.8 / 31.5 % (17.8 / 30.1 % with it). A per-frame limit instead (no step turning back
    by more than ``RUN_ON_BACK``, the loop mask's rule): "throw" 7.2 / 4.5 %, the rest the
    same.

    A bend counts only between two steps longer than ``floor`` (per frame): a loop
    slowing to rest has steps whose directions are noise (``continue_loops`` stops running
    on at them too). Without that, the geometric 3-D set's circles twice round
    (``benches/python/table_3d.py``) at 3 / 6 mm of noise gave 0.875 / 0.861 once the
    smoothing widened with the noise (the second loop's last frames, under the floor,
    turned back 0.37 rad), against 0.923 / 0.909 with it; no synthetic 2-D row moves, and
    MSRC-12 "wind it up" circle goes 24.4 -> 25.2 % of frames (p11+p28 29.9 -> 31.3 %).
    """
    out = np.ones(first.size, dtype=bool)  # under 3 points: no bend to turn back
    some = np.flatnonzero(end - first >= 2)
    if some.size == 0:
        return out
    first, end, sense = first[some], end[some], sense[some]
    if axes is not None:
        axes, sense = axes[some], np.ones(some.size)
    size = end - first + 1  # points per stretch
    # all stretches end to end; a bend is the angle from one step to the next, both inside
    # one stretch (others, at the joins, count 0 and stay in the stretch before)
    begin = np.cumsum(size) - size
    stretch = np.repeat(np.arange(first.size), size)
    points = path[first[stretch] + np.arange(int(size.sum())) - begin[stretch]]
    steps = np.diff(points, axis=0)
    if axes is None:
        cross = steps[:-1, 0] * steps[1:, 1] - steps[:-1, 1] * steps[1:, 0]
        bend = np.arctan2(cross, np.sum(steps[:-1] * steps[1:], axis=1))
    else:
        bend = bends_about(steps[:-1], steps[1:], axes[stretch[:-2]])
    # a step at or below the noise floor has no direction to turn from (as `turns.run_on`)
    moving = np.sqrt(np.sum(steps * steps, axis=1)) > floor
    inside = (stretch[:-2] == stretch[2:]) & moving[:-1] & moving[1:]
    turned = np.where(inside, sense[stretch[:-2]] * bend, 0.0)
    # running turn and its running maximum per stretch: each stretch lifted above all before
    lift = 2.0 * float(np.abs(turned).sum()) + 1.0
    turned = np.cumsum(turned) + lift * stretch[:-2]
    back = np.maximum.accumulate(turned) - turned
    out[some] = np.maximum.reduceat(back, begin) < RUN_ON_BACK
    return out
