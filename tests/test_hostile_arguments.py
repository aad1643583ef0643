"""Issue 22, item 9: out-of-range arguments give a primimit error, never a raw one.

``threads=2**64`` raised ``OverflowError``, ``ImpedanceGains(hand_stiffness=10**400)``
``OverflowError``, one ``Torso`` shared by 4 threads in ``actuate`` ``RuntimeError: Already
borrowed`` in 3 of them, and ``actuate(fps=1e300)`` ran 0 steps and reported a tracking RMS
of 0.0, perfect tracking, as did ``rms_after_s`` past the end.
"""

from __future__ import annotations

import math
import threading
from dataclasses import fields
from typing import Any

import numpy as np
import pytest

import primimit
from bounded import in_threads
from primimit import ImpedanceGains, ParameterError, PrimitiveSet, ShapeError, Torso, actuate

SET = PrimitiveSet.geometric(line_frames=(5,), circle_frames=(8,), arc_frames=(6,))


def _via(torso: Torso, n_frames: int) -> dict[str, Any]:
    t = np.linspace(0.0, 1.0, n_frames)[:, None]
    shoulders = torso.shoulder_positions()
    circle = 0.05 * np.hstack([0 * t, np.sin(6 * t), np.cos(6 * t)])
    return {arm: shoulders[arm] + [0.35, 0.0, -0.1] + circle for arm in ("left", "right")}


@pytest.mark.parametrize("threads", [2**64, 2**70, 1025, -1, 2.0, True])
def test_threads_out_of_range_are_refused(threads: Any) -> None:
    x = np.column_stack([np.arange(30.0), np.zeros(30)])
    with pytest.raises(ParameterError, match="threads: expected an integer in"):
        primimit.classify(x, SET, threads=threads, mode="paper")


GAINS = [
    f.name
    for f in fields(ImpedanceGains)
    if f.name not in ("damping_mode", "gravity_compensation")
]


@pytest.mark.parametrize(
    "value",
    [10**400, -(10**5000), -1.0, math.nan, math.inf, "1", None],
    ids=["10**400", "-10**5000", "-1", "nan", "inf", "str", "None"],
)
@pytest.mark.parametrize("name", GAINS)
def test_gains_out_of_range_are_refused(name: str, value: Any) -> None:
    with pytest.raises(ParameterError, match=f"gains.{name}: expected"):
        ImpedanceGains(**{name: value})


def test_zero_gains_are_kept() -> None:
    ImpedanceGains(hand_stiffness=0, hand_damping=0.0, joint_damping=0.0)


def test_a_torso_serves_one_rollout_at_a_time() -> None:
    torso = Torso()
    via = _via(torso, 61)  # 2 s at 30 fps: the rollouts overlap
    outcomes = in_threads(lambda: actuate(via, fps=30.0, torso=torso, record="none"), 4)
    refused = [o for o in outcomes if isinstance(o, ParameterError)]
    done = [o for o in outcomes if isinstance(o, primimit.actuation.Imitation)]
    assert len(refused) + len(done) == 4, outcomes
    assert done, outcomes
    assert all("one call at a time" in str(o) for o in refused)


def test_reading_a_torso_during_a_rollout_waits() -> None:
    torso = Torso()
    via = _via(torso, 61)
    names: list[tuple[str, ...]] = []
    worker = threading.Thread(target=lambda: actuate(via, fps=30.0, torso=torso, record="none"))
    worker.start()
    names.append(torso.joint_names)
    worker.join()
    assert len(names[0]) == 20


@pytest.mark.parametrize(
    ("options", "match"),
    [
        ({"fps": 1e300}, "less than one physics step"),
        ({"fps": 5e-324}, "steps exceed the limit"),
        ({"fps": 1e-300}, "steps exceed the limit"),
        ({"fps": 30.0, "dt_s": 1e-300}, "steps exceed the limit"),
        ({"fps": 30.0, "dt_s": 1e300}, "less than one physics step"),
        ({"fps": 30.0, "rms_after_s": 10**400}, "rms_after_s: expected a finite number"),
        ({"fps": 2**70}, "less than one physics step"),
    ],
)
def test_rollouts_of_no_step_or_too_many_are_refused(options: dict[str, Any], match: str) -> None:
    torso = Torso(engine="articulated")
    with pytest.raises(ParameterError, match=match):
        actuate(_via(torso, 3), torso=torso, **options)


def test_rms_after_the_end_is_not_defined() -> None:
    torso = Torso(engine="articulated")
    out = actuate(_via(torso, 31), fps=30.0, torso=torso, rms_after_s=100.0)
    assert all(math.isnan(v) for v in out.tracking_rms.values())
    inside = actuate(_via(torso, 31), fps=30.0, torso=torso, rms_after_s=0.5)
    assert all(0.0 < v < 0.05 for v in inside.tracking_rms.values())


def test_a_nan_target_is_named_as_such() -> None:
    torso = Torso(engine="articulated")
    with pytest.raises(ParameterError, match=r"targets\['left'\]: expected finite values"):
        torso.step({"left": [np.nan, 0.0, 0.0], "right": [0.3, -0.2, 0.4]})
    with pytest.raises(ShapeError, match=r"expected 3 values, got shape \(2,\)"):
        torso.step({"left": [0.0, 0.0], "right": [0.3, -0.2, 0.4]})
