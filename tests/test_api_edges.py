"""A newcomer's edges of the API: the package namespace, and ``actuate`` without hidden state."""

from __future__ import annotations

from types import ModuleType

import numpy as np
import pytest

import primimit


def test_the_namespace_holds_the_package_names_only() -> None:
    # importlib.metadata's `version` and `PackageNotFoundError` were importable from primimit
    for leaked in ("version", "PackageNotFoundError", "_installed_version"):
        assert not hasattr(primimit, leaked), leaked
    # beyond __all__, only the package's own modules (imported as its parts are)
    extra = {name for name in vars(primimit) if not name.startswith("_")} - set(primimit.__all__)
    assert {name for name in extra if not isinstance(getattr(primimit, name), ModuleType)} == set()
    assert isinstance(primimit.__version__, str)


def _circle(torso: primimit.Torso) -> dict[str, np.ndarray]:
    t = np.linspace(0, 1, 31)[:, None]
    sh = torso.shoulder_positions()
    wave = 0.05 * np.hstack([0 * t, np.sin(6 * t), np.cos(6 * t)])
    return {arm: sh[arm] + [0.35, 0.0, -0.1] + wave for arm in ("left", "right")}


def test_actuate_starts_from_the_torsos_initial_state_unless_asked() -> None:
    # The second of two calls with one Torso started where the first stopped: joint angles
    # 0.004 rad apart for the same via-points.
    torso = primimit.Torso(engine="articulated")
    via = _circle(torso)
    first = primimit.actuate(via, fps=30.0, torso=torso)
    second = primimit.actuate(via, fps=30.0, torso=torso)
    assert first.started_from == second.started_from == "home"
    np.testing.assert_array_equal(second.joint_angles, first.joint_angles)
    resumed = primimit.actuate(via, fps=30.0, torso=torso, from_current=True)
    assert resumed.started_from == "current"
    assert np.abs(resumed.joint_angles - first.joint_angles).max() > 1e-4


@pytest.mark.parametrize("engine", ["rapier", "articulated"])
def test_a_fresh_torso_and_a_used_one_give_the_same_imitation(engine: str) -> None:
    used = primimit.Torso(engine=engine)
    via = _circle(used)
    primimit.actuate({arm: v[::-1] for arm, v in via.items()}, fps=30.0, torso=used)
    again = primimit.actuate(via, fps=30.0, torso=used)
    fresh = primimit.actuate(via, fps=30.0, torso=primimit.Torso(engine=engine))
    np.testing.assert_array_equal(again.joint_angles, fresh.joint_angles)
