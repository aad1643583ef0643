"""The calibrated mode in 3-D (``primimit._turning``): a planar motion embedded in 3-D by any
rotation, classified with its set embedded by the same rotation, gives the 2-D segments.

The turn-based rules (the bank's rotated circle copies, loops that run on, figure eights,
loops drawn in pieces) read 3-D turns as turn vectors, their signs chained by axis; for a
planar path these are the 2-D turns, or all of them negated, and no rule's outcome depends
on that global sign."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from primimit import (
    PrimitiveSet,
    Segment,
    _calibrated_decoding,
    _turning,
    calibration,
    classify,
    lobes,
    synth,
    turns,
)
from primimit import revolutions as revolutions_module
from primimit._typing import FloatArray
from primimit.evaluate import Validity, segment_validity
from primimit.pipeline import motion_streams
from primimit.primitives import SegmentRow
from primimit.revolutions import revolution_runs
from rule_switches import without_runs_run_on
from test_pipeline_3d import ARMS, START, _pieces, _progress

seeds = st.integers(0, 2**32 - 1)


def _rotation(seed: int) -> FloatArray:
    """A random proper rotation (QR of a Gaussian matrix, signs fixed)."""
    q, r = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    out: FloatArray = q
    return out


def _embed(x: FloatArray, rotation: FloatArray) -> FloatArray:
    out: FloatArray = np.column_stack([x, np.zeros(len(x))]) @ rotation.T
    return out


def _embed_set(ps: PrimitiveSet, rotation: FloatArray) -> PrimitiveSet:
    return PrimitiveSet.from_arrays(
        [_embed(g, rotation) for g in ps.gradients], names=ps.names, kinds=ps.kinds, arms=ps.arms
    )


def _circle(phase: float = 0.0, revolutions: int = 1, radius: float = 20.0) -> FloatArray:
    """A minimum-jerk circle (60 frames a revolution) from angle ``phase`` (in pi), 15
    frames of rest either end, 0.3 of noise: the geometric set's circle drawn elsewhere."""
    u = np.linspace(0.0, 1.0, 60 * revolutions + 1)
    a = 2.0 * np.pi * revolutions * (10 * u**3 - 15 * u**4 + 6 * u**5) + phase * np.pi
    c = np.column_stack([radius * np.sin(a), radius * (1.0 - np.cos(a))])
    x = np.vstack([np.repeat(c[:1], 15, axis=0), c, np.repeat(c[-1:], 15, axis=0)])
    out: FloatArray = x + np.random.default_rng(0).normal(0.0, 0.3, x.shape)
    return out


def _same(a: tuple[Segment, ...], b: tuple[Segment, ...]) -> None:
    assert [(s.start, s.end, s.index, s.name, s.kind, s.valid) for s in a] == [
        (s.start, s.end, s.index, s.name, s.kind, s.valid) for s in b
    ]
    assert [s.weight for s in a] == pytest.approx([s.weight for s in b], rel=1e-9)


def _wiggle(n: int = 200) -> FloatArray:
    """A path that loops both ways and goes straight in between."""
    t = np.linspace(0.0, 1.0, n)
    out: FloatArray = np.column_stack(
        [np.cos(9 * t) + 2 * t + 0.3 * np.sin(23 * t), np.sin(11 * t) * (1 + t)]
    )
    return out


@given(seeds)
def test_window_turns_of_a_planar_path_are_the_2d_ones_up_to_one_sign(seed: int) -> None:
    path = _wiggle()
    rng = np.random.default_rng(seed)
    starts = np.sort(rng.integers(0, 150, 12))
    lengths = rng.integers(2, 50, 12)
    flat = turns.window_turns(path, starts, lengths)
    turned = turns.window_turns(_embed(path, _rotation(seed)), starts, lengths)
    sign = np.sign(turned[np.argmax(np.abs(flat))] / flat[np.argmax(np.abs(flat))])
    assert turned == pytest.approx(sign * flat, abs=1e-9)
    steps = np.diff(path[20:90], axis=0)
    total, _ = calibration._turn(_embed(steps, _rotation(seed)))
    assert total == pytest.approx(abs(calibration._turn(steps)[0]), abs=1e-9)


def test_signs_chain_by_the_neighbouring_axes() -> None:
    z, y = np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0])
    # the first turning window is positive; a later one is too if its axis is within
    # 90 degrees of the last turning window's, whatever plane it turns in
    tilted = np.array([0.0, 0.7, 0.7])
    assert _turning.oriented(np.array([z, tilted, y, -y]), 0.5).tolist() == pytest.approx(
        [1.0, 0.98994949, 1.0, -1.0]
    )
    # windows turning too little take their sign against the last anchor before them
    assert _turning.oriented(np.array([0.1 * z, -z, 0.1 * z]), 0.5).tolist() == [-0.1, 1.0, -0.1]
    assert _turning.oriented(np.zeros((0, 3)), 0.5).size == 0
    # a bend out of the loop's plane counts little; in it, as in 2-D
    a, b = np.array([[1.0, 0.0, 0.0]]), np.array([[0.0, 1.0, 0.0]])
    assert _turning.bends_about(a, b, z).tolist() == pytest.approx([np.pi / 2])
    assert _turning.bends_about(a, b, -z).tolist() == pytest.approx([-np.pi / 2])
    assert _turning.bends_about(a, b, y).tolist() == pytest.approx([0.0])


@pytest.mark.parametrize(
    ("phase", "revolutions", "first", "last"), [(0.5, 1, 22, 70), (0.0, 2, 24, 126)]
)
def test_a_circle_in_3d_is_a_circle(phase: float, revolutions: int, first: int, last: int) -> None:
    # before the rules read 3-D turns: a line and an arc (one revolution started elsewhere),
    # three arcs (twice round); in 2-D one circle
    x = _circle(phase, revolutions)
    flat = classify(x, PrimitiveSet.geometric(), mode="calibrated")
    assert [(s.kind, s.first_frame, s.last_frame) for s in flat.valid] == [("circle", first, last)]
    c = classify(_embed(x, np.eye(3)), PrimitiveSet.geometric(n_dims=3), mode="calibrated")
    assert [(s.kind, s.first_frame, s.last_frame) for s in c.valid] == [("circle", first, last)]


def test_closed_copies_in_3d() -> None:
    ps = PrimitiveSet.geometric(n_dims=3)
    bank = calibration.duration_bank(ps, stride=calibration.STRIDE)
    kinds = np.array([ps[int(o)].kind if o >= 0 else "idle" for o in bank.owner])
    assert np.array_equal(lobes.closed_copies(bank), kinds == "circle")
    # a full circle also enters rotated to start half-way round (twice the copies), as in 2-D
    copies = np.bincount(bank.owner[bank.owner >= 0], minlength=len(ps))
    circles = np.array([k == "circle" for k in ps.kinds])
    assert set(copies[circles].tolist()) == {2 * len(calibration.DEFAULT_FACTORS)}
    assert set(copies[~circles].tolist()) == {len(calibration.DEFAULT_FACTORS)}


@given(seeds)
def test_lobes_and_revolutions_read_a_turned_plane_as_2d(seed: int) -> None:
    t = np.linspace(0.0, 2.0 * np.pi, 41)
    once = np.column_stack([np.cos(t), np.sin(t)])
    eight = np.vstack([once - [1.0, 0.0], np.column_stack([1.0 - np.cos(t), np.sin(t)])[1:]])
    rotation = _rotation(seed)
    s8, o8, n8 = np.array([0, 40]), np.array([1, 1]), np.array([40, 40])
    assert lobes.lobe_spans(_embed(eight, rotation), s8, o8, n8, 3) == [(0, 80)]
    s, o, n = np.array([0, 20]), np.array([5, 6]), np.array([20, 20])
    assert revolution_runs(_embed(once, rotation), s, o, n, 3) == [(0, 1)]
    s, _, n = turns.continue_loops(
        _embed(np.vstack([once, once[1:21]]), rotation),
        np.array([0]),
        np.array([3]),
        np.array([40]),
        3,
        floor=0.01,
    )
    assert (s.tolist(), n.tolist()) == ([0], [60])


STREAMS = [
    ("training", "left"),
    ("roof_circular", "left"),
    ("roof_circular", "right"),
    ("arm_waves", "right"),
]


@pytest.fixture(scope="module")
def performer() -> dict[tuple[str, str], FloatArray]:
    out = {}
    for name, arm in STREAMS:
        m = synth.default_training_motion() if name == "training" else synth.test_motion(name, 0)
        out[name, arm] = motion_streams(m).endpoints[arm]
    return out


@settings(max_examples=6)
@given(seeds, st.sampled_from([0.0, 1.0]))
def test_a_rotated_planar_stream_is_classified_as_in_2d(
    performer: dict[tuple[str, str], FloatArray], seed: int, min_step: float
) -> None:
    # min_step 0: each stream's own noise floor, whose white part is per coordinate and so
    # not rotation invariant (on these streams the rest part decides it)
    rotation = _rotation(seed)
    ps = PrimitiveSet.default()
    turned = _embed_set(ps, rotation)
    for (_, arm), x in performer.items():
        flat = classify(x, ps, arm=arm, mode="calibrated", min_step=min_step)
        c = classify(_embed(x, rotation), turned, arm=arm, mode="calibrated", min_step=min_step)
        _same(c.segments, flat.segments)
    for phase, revolutions in ((0.5, 1), (0.0, 2)):
        x = _circle(phase, revolutions)
        geometric = PrimitiveSet.geometric()
        flat = classify(x, geometric, mode="calibrated", min_step=min_step)
        c = classify(
            _embed(x, rotation),
            _embed_set(geometric, rotation),
            mode="calibrated",
            min_step=min_step,
        )
        _same(c.segments, flat.segments)


def _tilted(points: FloatArray, degrees: float) -> FloatArray:
    """2-D points in the plane whose normal is ``z`` turned by ``degrees`` about ``x``."""
    a = np.radians(degrees)
    out: FloatArray = np.column_stack(
        [points[:, 0], np.cos(a) * points[:, 1], np.sin(a) * points[:, 1]]
    )
    return out


def test_a_loop_in_another_plane_turns_neither_way() -> None:
    # a loop whose axis is 95 degrees from the next one's is not "the other way round":
    # it neither makes the next, a revolution in two halves, a figure eight's lobe, nor is
    # the pair of them a figure eight (by chained signs alone it was both)
    t = np.linspace(0.0, 2.0 * np.pi, 41)
    circle = np.column_stack([np.cos(t) - 1.0, np.sin(t)])
    other = _tilted(circle, 95.0) + np.array([-2.0, 0.0, 0.0])  # ends at (-2, 0, 0)
    line = np.column_stack([np.linspace(-2.0, 0.0, 11), np.zeros(11), np.zeros(11)])[1:]
    flat = np.column_stack([1.0 - np.cos(t), -np.sin(t), np.zeros(41)])[1:]  # from 0, about +z
    path = np.vstack([other, line, flat])
    starts, lengths = np.array([0, 50, 70]), np.array([40, 20, 20])
    owner = np.array([1, 5, 6])
    turned = turns.window_turns(path, starts, lengths)
    assert turned[0] * turned[1] < 0  # the chained signs: opposite
    assert revolution_runs(path, starts, owner, lengths, 3) == [(1, 2)]
    pair = np.vstack([other, flat])  # side by side, one after the other
    assert lobes.lobe_spans(pair, np.array([0, 40]), np.array([1, 1]), np.array([40, 40]), 3) == []
    # the same two loops in one plane (axes opposite): a figure eight, not a revolution
    eight = np.vstack([_tilted(circle, 180.0), flat])
    assert lobes.lobe_spans(eight, np.array([0, 40]), np.array([1, 1]), np.array([40, 40]), 3)


REST = 15
VARIANTS = ("as in the test", "circles twice round from half-way", "loops in three planes")
"""Of :func:`rested_motion` (``benches/python/table_3d.py`` measures them)."""


def _twice(piece: np.ndarray) -> np.ndarray:
    """A circle piece of the test drawn twice round (twice the frames) from half-way."""
    plane = [k for k in range(3) if np.ptp(piece[:, k]) > 0]
    radius = np.ptp(piece[:, plane[1]]) / 2.0
    frames = 2 * (len(piece) - 1)
    turn = np.arctan2(piece[1, plane[0]], radius - piece[1, plane[1]])  # the test's sense
    angle = np.pi + np.sign(turn) * 4.0 * np.pi * _progress(frames, "minimum_jerk")
    out = np.zeros((frames + 1, 3))
    out[:, plane[0]] = radius * np.sin(angle)
    out[:, plane[1]] = radius * (1.0 - np.cos(angle))
    return out


def rested_motion(
    variant: str = VARIANTS[0],
) -> tuple[dict[str, np.ndarray], dict[str, list[SegmentRow]]]:
    """The test's pieces with ``REST`` still frames around each; truth tables shifted.

    ``variant`` ``VARIANTS[1]``: each circle twice round, starting half-way (one truth
    segment), which the 2-D rules need (the rotated copies, loops that run on).
    ``VARIANTS[2]``: six circles (0.08 m, 60 frames each, minimum jerk), in the planes
    yz, xy, xz in turn, turning one way and the other in turn, one after the other
    without rests (loops of different planes side by side).
    """
    if variant == VARIANTS[2]:
        return _three_planes()
    paths, truth = {}, {}
    for arm in ARMS:
        points, rows, frame = [np.repeat(START[arm][None, :], REST + 1, axis=0)], [], REST
        for name, kind, piece in _pieces(arm, "minimum_jerk"):
            if kind == "circle" and variant == VARIANTS[1]:
                piece = _twice(piece)
            moved = points[-1][-1] + piece[1:] - piece[0]
            points += [moved, np.repeat(moved[-1:], REST, axis=0)]
            rows.append(SegmentRow(arm, frame, frame + len(piece) - 1, name, kind))
            frame += len(piece) - 1 + REST
        paths[arm], truth[arm] = np.vstack(points), rows
    return paths, truth


def _three_planes() -> tuple[dict[str, np.ndarray], dict[str, list[SegmentRow]]]:
    planes = ((1, 2), (0, 1), (0, 2)) * 2
    paths, truth = {}, {}
    for arm in ARMS:
        points, rows, frame = [np.repeat(START[arm][None, :], REST + 1, axis=0)], [], REST
        for k, (a, b) in enumerate(planes):
            angle = (-1.0) ** k * 2.0 * np.pi * _progress(60, "minimum_jerk")
            piece = np.zeros((61, 3))
            piece[:, a], piece[:, b] = 0.08 * np.sin(angle), 0.08 * (1.0 - np.cos(angle))
            points.append(points[-1][-1] + piece[1:])
            rows.append(
                SegmentRow(arm, frame, frame + 60, f"circle_{'xyz'[a]}{'xyz'[b]}", "circle")
            )
            frame += 60
        points.append(np.repeat(points[-1][-1:], REST, axis=0))
        paths[arm], truth[arm] = np.vstack(points), rows
    return paths, truth


def test_a_revolution_takes_a_circle_of_its_own_plane(monkeypatch: pytest.MonkeyPatch) -> None:
    # the geometric set's circles lie in three perpendicular planes; a loop drawn in
    # pieces takes the nearest closed copy about an axis near its own
    # (revolutions.PLANE_ANGLE); else 9 of the 20 circle segments of these 12 streams
    # take a circle of another plane
    paths, truth = rested_motion(VARIANTS[1])
    geometric = PrimitiveSet.geometric(n_dims=3)
    plane = {"circle_frontal": "yz", "circle_level": "xy"}

    def wrong() -> int:
        count = 0
        for seed in range(6):
            rng = np.random.default_rng(seed)
            for arm in ARMS:
                x = paths[arm] + rng.normal(0.0, 0.003 * (seed > 0), paths[arm].shape)
                c = classify(x, geometric, arm=arm, mode="calibrated")
                for s in c.valid:
                    for row in truth[arm]:
                        inside = s.first_frame >= row.start_frame and s.last_frame <= row.end_frame
                        if s.kind == row.kind == "circle" and inside:
                            count += not s.name.endswith(plane[row.name])
        return count

    assert wrong() == 0
    monkeypatch.setattr(revolutions_module, "PLANE_ANGLE", np.radians(89.9))
    assert wrong() > 0, "without it"


def _noisy_f1(variant: str, sigma: float) -> float:
    """Calibrated F1 of the geometric 3-D set on ``variant`` with ``sigma`` m of noise, both
    arms and noise seeds 0 to 2 pooled (as ``benches/python/table_3d.py``)."""
    paths, truth = rested_motion(variant)
    geometric = PrimitiveSet.geometric(n_dims=3)
    v = Validity(0, 0, 0, 0)
    for seed in range(3):
        rng = np.random.default_rng(seed)
        for arm in ARMS:
            x = paths[arm] + rng.normal(0.0, sigma, paths[arm].shape)
            c = classify(x, geometric, arm=arm, mode="calibrated")
            v = v + segment_validity(c.valid, truth[arm])
    return v.f1


def test_a_revolution_slowing_under_the_floor_is_one_circle(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # each circle twice round, 3 mm of noise: the wider smoothing this noise asks for (1.75
    # frames) leaves the ends of a loop slowing to rest under the floor, their directions
    # noise; read as turning back, they cost the second loop its revolution (three arcs)
    assert _noisy_f1(VARIANTS[1], 0.003) >= 0.9  # 0.923
    one_way = revolutions_module._one_way

    def floorless(
        path: FloatArray,
        first: np.ndarray,
        end: np.ndarray,
        sense: np.ndarray,
        axes: object,
        floor: float = 0.0,
    ) -> np.ndarray:
        return one_way(path, first, end, sense, axes, 0.0)  # type: ignore[arg-type]

    monkeypatch.setattr(revolutions_module, "_one_way", floorless)
    assert _noisy_f1(VARIANTS[1], 0.003) < 0.9, "with every step's direction read"  # 0.875


def test_loops_read_as_arcs_under_noise_are_circles(monkeypatch: pytest.MonkeyPatch) -> None:
    # six loops side by side in three planes, 6 mm of noise: each loop's slow ends fall
    # under the floor and the decoding explains what is left (290 degrees) by one arc of
    # the geometric set; `revolution_runs` reads such a window as a revolution, and one
    # turning less as one when the undecoded frames it runs on over complete the loop
    assert _noisy_f1(VARIANTS[2], 0.006) >= 0.9  # 0.919
    with monkeypatch.context() as patched:
        without_runs_run_on(patched)
        assert _noisy_f1(VARIANTS[2], 0.006) < 0.9, "without runs run on"  # 0.868
    runs = revolutions_module.revolution_runs

    def runs_only(*args: Any) -> list[tuple[int, int]]:
        return runs(*args[:8])  # without `unclosed`

    monkeypatch.setattr(_calibrated_decoding, "revolution_runs", runs_only)
    assert _noisy_f1(VARIANTS[2], 0.006) < 0.2, "without single windows"  # 0.162


def test_a_loop_read_as_a_line_an_arc_and_a_line_is_one_circle(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # the test's motion with 1 cm of noise: a circle's slow ends decode as short lines
    # turning 30 to 45 degrees either side of an arc; they continue its run
    # (turns.CONTINUE_TURN 30 degrees) and the run is one revolution
    assert _noisy_f1(VARIANTS[0], 0.01) >= 0.9  # 0.959
    monkeypatch.setattr(turns, "CONTINUE_TURN", np.radians(45.0))
    assert _noisy_f1(VARIANTS[0], 0.01) < 0.85, "at 45 degrees"  # 0.810
