"""match(): whole-segment labelling after resampling to a common length."""

from __future__ import annotations

import numpy as np
import pytest

from primimit import ParameterError, PrimitiveSet, ShapeError, match


@pytest.mark.parametrize("frames", [12, 45, 200])
def test_a_circle_of_any_duration_matches_a_circle(frames: int) -> None:
    ps = PrimitiveSet.geometric(timing="constant")
    angle = np.linspace(0, 2 * np.pi, frames)
    circle = np.column_stack([50 * np.sin(angle), -50 * np.cos(angle)])
    m = match(circle, ps)
    assert m.kind == "circle" and m.name.startswith("circle_cw")
    assert m.distances.shape == (len(ps),) and m.distances[m.index] == m.distances.min()


def test_a_description_matches_itself_exactly() -> None:
    ps = PrimitiveSet.geometric()
    m = match(ps["arc_left_ccw_180deg_30"].path(), ps, length=30)
    assert m.name == "arc_left_ccw_180deg_30" and m.distances[m.index] < 1e-9


def test_arm_restriction_and_errors() -> None:
    ps = PrimitiveSet.from_arrays(
        [np.tile([1.0, 0.0], (5, 1)), np.tile([0.0, 1.0], (5, 1))], arms=["left", "right"]
    )
    line = np.column_stack([np.arange(10.0), np.zeros(10)])
    m = match(line, ps, arm="right")
    assert m.index == 1 and np.isinf(m.distances[0])
    with pytest.raises(ParameterError, match="length"):
        match(line, ps, length=0)
    with pytest.raises(ShapeError, match="segment_trajectory"):
        match(np.zeros((5, 3)), ps)


def test_calibrated_match_tolerates_a_local_time_warp_only() -> None:
    # 16 steps right then 16 up, against the corner moved by 2 gradients (inside the band
    # of 32 / 16 = 2) and by 8 (outside it): Eq. 3 sees both, the calibrated DTW only the
    # second; the unbanded baseline sees neither.
    def corner(k: int) -> np.ndarray:
        steps = np.vstack([np.tile([1.0, 0.0], (k, 1)), np.tile([0.0, -1.0], (32 - k, 1))])
        return np.vstack([np.zeros((1, 2)), np.cumsum(steps, axis=0)])

    ps = PrimitiveSet.from_arrays([np.diff(corner(16), axis=0)], names=["corner"])
    near, far = corner(18), corner(24)
    assert match(near, ps).distances[0] > 1.0
    assert match(near, ps, mode="calibrated").distances[0] == pytest.approx(0.0, abs=1e-12)
    assert match(far, ps, mode="calibrated").distances[0] > 0.05
    assert match(far, ps, mode="dtw").distances[0] == pytest.approx(0.0, abs=1e-12)
