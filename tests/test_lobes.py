"""The calibrated mode's figure eights (``primimit.lobes``): two loops side by side turning
opposite ways are lobes (explained without the closed circle copies); a circle drawn twice
round, or retraced the other way round the same centre, stays a circle."""

from __future__ import annotations

import numpy as np
import pytest

from primimit import PrimitiveSet, calibration, classify, lobes
from primimit._calibrated_decoding import _windows, _windows_apart
from primimit._typing import FloatArray


def _lobe(centre_x: float, sense: float, start: float, radius: float = 60.0) -> FloatArray:
    """One turn round a circle (40 frames, uneven speed), from angle ``start``."""
    t = np.linspace(0.0, 2.0 * np.pi, 41)
    a = start + sense * (t + 0.25 * np.sin(t))
    return np.column_stack([centre_x + radius * np.cos(a), 240 + radius * np.sin(a)])


def _two_loops(second: str) -> FloatArray:
    """A loop round (260, 240) from (320, 240), a 4-frame pause there, then ``second``."""
    first = _lobe(260.0, 1.0, 0.0)
    then = {
        "eight": _lobe(380.0, -1.0, np.pi),  # the other side, the other way round
        "twice": _lobe(260.0, 1.0, 0.0),  # the same circle again
        "retraced": _lobe(260.0, -1.0, 0.0),  # the same circle the other way round
    }[second]
    rest = [np.repeat(p[None], k, axis=0) for p, k in ((first[0], 15), (then[-1], 15))]
    return np.vstack([rest[0], first, np.repeat(first[-1:], 4, axis=0), then[1:], rest[1]])


def _kinds(path: FloatArray) -> list[str]:
    c = classify(path, PrimitiveSet.default(), mode="calibrated")
    return [s.kind for s in c.valid if s.kind != "idle"]


def test_a_figure_eight_is_arcs_not_circles() -> None:
    # without the rule: arc 10-34, arc 36-64 and a circle 64-106 (the second lobe)
    kinds = _kinds(_two_loops("eight"))
    assert "circle" not in kinds
    assert kinds.count("arc") >= 3


@pytest.mark.parametrize("second", ["twice", "retraced"])
def test_circles_on_one_centre_stay_circles(second: str) -> None:
    assert "circle" in _kinds(_two_loops(second))


def test_lobe_spans_need_opposite_loops_side_by_side() -> None:
    eight, twice, retraced = (_two_loops(k) for k in ("eight", "twice", "retraced"))
    starts, lengths = np.array([15, 59]), np.array([40, 40])
    owner = np.array([1, 1])
    # the span reaches out to the neighbouring decoded windows (or the path's ends)
    assert lobes.lobe_spans(eight, starts, owner, lengths, 3) == [(0, eight.shape[0] - 1)]
    around = np.array([0, 15, 59, 104]), np.array([2, 1, 1, 2]), np.array([8, 40, 40, 8])
    assert lobes.lobe_spans(eight, around[0], around[1], around[2], 3) == [(8, 104)]
    assert lobes.lobe_spans(twice, starts, owner, lengths, 3) == []  # one way round
    assert lobes.lobe_spans(retraced, starts, owner, lengths, 3) == []  # one centre
    idle = np.array([1, -1])  # an idle window is no loop
    assert lobes.lobe_spans(eight, starts, idle, lengths, 3) == []
    # the second loop long after the first (more than LOBE_REACH loops later)
    far = np.vstack([eight[:59], np.repeat(eight[59:60], 70, axis=0), eight[59:]])
    assert lobes.lobe_spans(far, np.array([15, 129]), owner, lengths, 3) == []


def test_closed_copies_are_the_circles_of_the_set() -> None:
    ps = PrimitiveSet.default()
    bank = calibration.duration_bank(ps, stride=calibration.STRIDE)
    closed = lobes.closed_copies(bank)
    kinds = np.array([ps[int(o)].kind if o >= 0 else "idle" for o in bank.owner])
    assert np.array_equal(closed, kinds == "circle")
    assert lobes.closed_copies(bank) is closed  # cached per bank


def test_spans_decoded_in_one_call_as_each_alone() -> None:
    bank = calibration.duration_bank(PrimitiveSet.default(), stride=calibration.STRIDE)
    rng = np.random.default_rng(3)
    t = np.arange(400.0)
    path = np.column_stack([40 * np.cos(t / 7), 30 * np.sin(t / 5)]) + rng.normal(0, 2, (400, 2))
    costs = rng.uniform(0.5, 1.0, 400)
    allowed = ~lobes.closed_copies(bank)
    opts = {"kernel": "fast", "threads": 1}
    spans = [(10, 80), (81, 200), (250, 399)]
    together = _windows_apart(path, spans, bank, allowed, costs, 0.0, opts)
    alone = [
        _windows(path[a : b + 1], bank, allowed, costs[a : b + 1], 0.0, opts) for a, b in spans
    ]
    assert together[0].size > 10
    assert together[0].tolist() == [
        int(s) + a for (a, _), w in zip(spans, alone, strict=True) for s in w[0]
    ]
    assert together[1].tolist() == [int(k) for w in alone for k in w[1]]
    np.testing.assert_allclose(together[2], np.concatenate([w[2] for w in alone]), rtol=1e-9)


def test_a_lobe_drawn_as_two_arcs_with_a_pause_is_one_loop(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # The training motion performed with seed 2: the left arm's second lobe decodes as two
    # arcs 4 frames apart (157 and 149 degrees), one loop only if runs may span the pause;
    # with the merge gap of 3 the first lobe stays a circle.
    import primimit
    from primimit import _calibrated_decoding

    motion = primimit.synth.training_motion(2)
    x = primimit.pipeline.motion_streams(motion).endpoints["left"]
    eight = [t for t in motion.truth if t.arm == "left" and t.kind == "arc"]
    first, last = eight[0].start_frame, eight[-1].end_frame

    def kinds() -> set[str]:
        c = classify(x, PrimitiveSet.default(), arm="left", mode="calibrated")
        return {s.kind for s in c.valid if s.last_frame > first and s.first_frame < last}

    assert lobes.LOBE_GAP > 3 and kinds() == {"arc"}
    monkeypatch.setattr(_calibrated_decoding, "LOBE_GAP", 3)
    assert "circle" in kinds()
