"""The native module's own checks: each core error variant maps to the same exception class
the Python layer raises for the same mistake."""

from __future__ import annotations

import numpy as np
import pytest

from primimit import ParameterError, PrimitiveSet, ShapeError, _core, classify

LINE = np.tile([1.0, 0.0], (4, 1))
PATH = np.column_stack([np.arange(20.0), np.zeros(20)])
BANK = _core.PrimitiveBank([LINE])


@pytest.mark.parametrize(
    ("call", "error", "pattern"),
    [
        (lambda: _core.encode(np.zeros((1, 2)), 0.0), ShapeError, "trajectory"),
        (
            lambda: _core.encode(np.array([[0.0, 0.0], [np.nan, 0.0]]), 0.0),
            ParameterError,
            "frame 1",
        ),
        (lambda: _core.encode(PATH, -1.0), ParameterError, "min_step"),
        (lambda: _core.PrimitiveBank([]), ShapeError, "primitives"),
        (lambda: _core.PrimitiveBank([np.zeros((0, 2))]), ShapeError, "primitives"),
        (
            lambda: _core.best_response(
                PATH, _core.PrimitiveBank([np.zeros((3, 3))]), 0.0, "fast", 0
            ),
            ShapeError,
            "n_dims 3",
        ),
        (lambda: _core.PrimitiveBank([np.full((3, 2), np.nan)]), ParameterError, "primitives"),
        (lambda: _core.PrimitiveBank([LINE]).with_scales(np.ones(2)), ShapeError, "scales"),
        (lambda: _core.PrimitiveBank([LINE]).with_scales(-np.ones(1)), ParameterError, "scales"),
        (lambda: _core.best_response(PATH, BANK, 0.0, "gpu", 0), ParameterError, "kernel"),
        (lambda: _core.best_response(PATH, BANK, 0.0, "fast", 5000), ParameterError, "threads"),
        (lambda: _core.segment(np.zeros(3, np.int64), np.zeros(2), 0.5), ShapeError, "response"),
        (
            lambda: _core.segment(np.zeros(2, np.int64), np.zeros(2), 0.0),
            ParameterError,
            "threshold",
        ),
    ],
)
def test_core_errors_map_to_python_classes(
    call: object, error: type[Exception], pattern: str
) -> None:
    with pytest.raises(error, match=pattern):
        call()  # type: ignore[operator]


def test_both_layers_raise_the_same_class() -> None:
    ps = PrimitiveSet.from_arrays([LINE])
    bad = np.array([[0.0, 0.0], [np.nan, 0.0], [1.0, 1.0]])
    with pytest.raises(ParameterError) as python_side:
        classify(bad, ps)
    with pytest.raises(ParameterError) as rust_side:
        _core.best_response(bad, BANK, 0.0, "fast", 0)
    assert "frame 1" in str(python_side.value) and "frame 1" in str(rust_side.value)


def test_wrong_dtype_is_a_type_error_not_a_panic() -> None:
    with pytest.raises(TypeError):
        _core.encode(np.zeros((3, 2), dtype=np.int64), 0.0)


@pytest.mark.parametrize(
    ("call", "pattern"),
    [
        (lambda: _core.Gains(hand_stiffness=-1.0), "hand_stiffness"),
        (lambda: _core.Gains(neck_damping=float("nan")), "neck_damping"),
        (lambda: _core.Gains(torque_limit_scale=0.0), "torque_limit_scale"),
        (lambda: _core.Gains(damping_mode="critical"), "damping_mode"),
        (lambda: _core.RolloutOptions(fps=0.0, dt_s=0.001), "fps"),
        (lambda: _core.RolloutOptions(fps=30.0, dt_s=0.02), "dt_s"),
        (lambda: _core.RolloutOptions(fps=30.0, dt_s=0.001, record="all"), "record"),
        (lambda: _core.RolloutOptions(fps=30.0, dt_s=0.001, record="every", every=0), "every"),
        (
            lambda: _core.RolloutOptions(fps=30.0, dt_s=0.001, rms_after_s=float("inf")),
            "rms_after_s",
        ),
    ],
)
def test_rollout_options_are_checked_when_built(call: object, pattern: str) -> None:
    with pytest.raises(ParameterError, match=pattern):
        call()  # type: ignore[operator]


def test_gains_default_to_the_measured_values_and_read_back() -> None:
    default, changed = _core.Gains(), _core.Gains(hand_stiffness=500.0, damping_mode="absolute")
    assert default.damping_mode == "track_velocity" and default.gravity_compensation
    assert changed.hand_stiffness == 500.0 and changed.damping_mode == "absolute"
    assert changed.hand_damping == default.hand_damping > 0.0
    options = _core.RolloutOptions(fps=30.0, dt_s=0.002, record="none")
    assert (options.fps, options.dt_s, options.record) == (30.0, 0.002, "none")
    with pytest.raises(TypeError):
        _core.RolloutOptions(30.0, 0.002)  # type: ignore[call-arg]
