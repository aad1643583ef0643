"""The torso through the public API: actuate(), Torso, and the CSV/BVH exports."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import primimit
from primimit import ImpedanceGains, ParameterError, PrimimitWarning, ShapeError, Torso, actuate
from primimit.export import joint_positions, write_bvh, write_joint_csv
from primimit.retarget import PerformerProportions, RobotProportions, retarget


def _circle(torso: Torso, seconds: float = 3.0, fps: float = 30.0) -> dict[str, np.ndarray]:
    t = np.arange(int(seconds * fps)) / fps
    shoulders = torso.shoulder_positions()
    ring = 0.15 * np.column_stack([0 * t, np.cos(np.pi * t), np.sin(np.pi * t)])
    return {arm: shoulders[arm] + [0.4, 0.0, -0.15] + ring for arm in ("left", "right")}


def test_torso_describes_itself() -> None:
    torso = Torso()
    assert len(torso.joint_names) == 20
    assert torso.joint_names[0] == "waist_yaw"
    assert torso.joint_limits.shape == (20, 2)
    assert (torso.torque_limits > 0).all()
    sh = torso.shoulder_positions()
    assert sh["left"][1] > 0 > sh["right"][1]  # robot frame: y left
    assert 0.5 < torso.arm_length < 0.75


def test_circle_is_tracked_within_half_a_centimetre() -> None:
    torso = Torso()
    out = actuate(_circle(torso), fps=30.0, torso=torso, rms_after_s=1.0)
    assert out.joint_angles.shape == (90, 20)
    assert out.hand_positions["left"].shape == (90, 3)
    assert max(out.tracking_rms.values()) < 0.005
    assert out.unreachable_frames == {"left": 0, "right": 0}
    assert out.max_saturation_m == {"left": 0.0, "right": 0.0}
    assert np.abs(out.torques).max() <= torso.torque_limits.max() + 1e-9


def test_articulated_engine_follows_rapier() -> None:
    rapier, fast = Torso(), Torso(engine="articulated")
    assert (rapier.engine, fast.engine) == ("rapier", "articulated")
    assert "engine='articulated'" in repr(fast)
    via = _circle(rapier)
    a = actuate(via, fps=30.0, torso=rapier, rms_after_s=1.0)
    b = actuate(via, fps=30.0, torso=fast, rms_after_s=1.0)
    for arm in ("left", "right"):
        apart = np.linalg.norm(a.hand_positions[arm] - b.hand_positions[arm], axis=1)
        assert apart.max() < 2e-4, arm  # 0.2 mm; measured 0.04 mm on the 10 s bench task
        assert b.tracking_rms[arm] == pytest.approx(a.tracking_rms[arm], rel=0.05)
    np.testing.assert_allclose(b.joint_angles, a.joint_angles, atol=1e-3)
    with pytest.raises(ParameterError, match="engine"):
        Torso(engine="mujoco")


@pytest.mark.parametrize("engine", ["rapier", "articulated"])
def test_same_via_points_give_bit_identical_trajectories(engine: str) -> None:
    via = _circle(Torso(), seconds=1.0)
    a = actuate(via, fps=30.0, torso=Torso(engine=engine))
    b = actuate(via, fps=30.0, torso=Torso(engine=engine))
    np.testing.assert_array_equal(a.joint_angles, b.joint_angles)
    np.testing.assert_array_equal(a.torques, b.torques)


def test_gaps_jumps_and_unreachable_points_stay_finite() -> None:
    torso = Torso()
    via = _circle(torso)
    via["left"][20:30] = np.nan  # a tracker gap: the last target is held
    via["right"][40:] += [0.0, 0.0, 1.0]  # a metre's jump, out of reach
    with pytest.warns(PrimimitWarning, match="out of reach"):
        out = actuate(via, fps=30.0, torso=torso)
    assert out.gap_frames["left"] == 10
    assert out.unreachable_frames["right"] > 0
    for array in (out.joint_angles, out.torques, *out.hand_positions.values()):
        assert np.isfinite(array).all()


def test_how_far_out_of_reach_is_measured() -> None:
    torso = Torso(engine="articulated")
    via = _circle(torso, seconds=1.0)
    shoulder = torso.shoulder_positions()["right"]
    via["right"][10] = shoulder + np.array([0.0, 0.0, -(torso.reach + 0.3)])  # 30 cm below
    with pytest.warns(PrimimitWarning, match=r"by at most 0\.0 / 30\.0 cm"):
        out = actuate(via, fps=30.0, torso=torso)
    assert out.unreachable_frames == {"left": 0, "right": 1}
    assert out.max_saturation_m["left"] == 0.0
    assert out.max_saturation_m["right"] == pytest.approx(0.3, abs=1e-12)


@pytest.mark.parametrize("n_dims", [2, 3])
def test_a_performers_straight_arm_is_within_the_robots_reach(n_dims: int) -> None:
    # A hanging or outstretched arm is at the performer's full arm length. Before the
    # performer's reach mapped onto the robot's workspace (0.95 arm lengths), it mapped onto
    # the robot's whole arm length, out of reach: 40 % of the MSRC-12 hands' frames.
    torso = Torso(engine="articulated")
    angle = np.linspace(0.0, np.pi, 31)
    if n_dims == 2:  # image pixels, y down: from hanging to out sideways to straight up
        shoulders = {"left": np.array([200.0, 100.0]), "right": np.array([120.0, 100.0])}
        sweep = np.column_stack([np.sin(angle), np.cos(angle)])
        side = {"left": 1.0, "right": -1.0}
    else:  # body frame metres (forward, left, up): from hanging to straight ahead to up
        shoulders = {"left": np.array([0.0, 0.2, 0.0]), "right": np.array([0.0, -0.2, 0.0])}
        sweep = np.column_stack([np.sin(angle), 0 * angle, -np.cos(angle)])
        side = {"left": 1.0, "right": 1.0}
    length = 90.0 if n_dims == 2 else 0.62
    performer = PerformerProportions(
        shoulders, {"left": length, "right": length}, "px" if n_dims == 2 else "m"
    )
    hands = {
        arm: shoulders[arm] + length * sweep * ([side[arm], 1.0] if n_dims == 2 else 1.0)
        for arm in ("left", "right")
    }
    out = actuate(
        retarget(hands, performer, RobotProportions.from_torso(torso)), fps=30.0, torso=torso
    )
    assert out.unreachable_frames == {"left": 0, "right": 0}


def test_gains_and_the_papers_spring_damper() -> None:
    torso = Torso()
    via = _circle(torso)
    tracking = actuate(via, fps=30.0, torso=torso, rms_after_s=1.0).tracking_rms["left"]
    paper = ImpedanceGains(damping_mode="absolute")
    lagging = actuate(via, fps=30.0, torso=torso, gains=paper, rms_after_s=1.0)
    assert lagging.tracking_rms["left"] > tracking  # -B v lags a moving target
    with pytest.raises(ParameterError, match="damping_mode"):
        ImpedanceGains(damping_mode="magic")


@pytest.mark.parametrize(
    ("via", "error", "pattern"),
    [
        ({"left": np.zeros((5, 3))}, ParameterError, "left' and 'right"),
        ({"left": np.zeros((5, 2)), "right": np.zeros((5, 2))}, ShapeError, "n_frames, 3"),
        ({"left": np.zeros((5, 3)), "right": np.zeros((4, 3))}, ShapeError, "like 'left'"),
        ({"left": np.full((5, 3), np.inf), "right": np.zeros((5, 3))}, ParameterError, "inf"),
    ],
)
def test_bad_via_points(via: dict[str, np.ndarray], error: type[Exception], pattern: str) -> None:
    with pytest.raises(error, match=pattern):
        actuate(via, fps=30.0)


def test_bad_options() -> None:
    via = _circle(Torso(), seconds=0.2)
    with pytest.raises(ParameterError, match="fps"):
        actuate(via, fps=0.0)
    with pytest.raises(ParameterError, match="dt_s"):
        actuate(via, fps=30.0, dt_s=-1.0)
    with pytest.raises(ParameterError, match="stature_m"):
        Torso(stature_m=9.0)


@pytest.mark.parametrize("engine", ["rapier", "articulated"])
def test_step_by_step_control_moves_the_hand_to_the_target(engine: str) -> None:
    torso = Torso(engine=engine)
    start = torso.state()["hand_left"]
    target = {"left": start + np.array([0.1, 0.0, 0.1]), "right": torso.state()["hand_right"]}
    for _ in range(1500):
        state = torso.step(target)
    assert np.linalg.norm(state["hand_left"] - target["left"]) < 0.01
    assert state["time_s"] == pytest.approx(1.5)


def test_exports_reparse(tmp_path: Path) -> None:
    torso = Torso()
    out = actuate(_circle(torso, seconds=1.0), fps=30.0, torso=torso)
    csv = write_joint_csv(out, tmp_path / "joints.csv").read_text().splitlines()
    assert csv[0].split(",") == ["time_s", *torso.joint_names]
    assert len(csv) == 1 + len(out.times)
    bvh = write_bvh(out, tmp_path / "torso.bvh", torso=torso)
    text = bvh.read_text()
    assert text.count("CHANNELS 1 ") == 20
    assert f"Frames: {len(out.times)}" in text
    assert "Frame Time: 0.033333\n" in text  # 30 fps; the median recorded step was 0.033
    parsed = primimit.io.read_bvh(bvh, require_hands=False, length_unit="cm")
    assert parsed.positions.shape[0] == len(out.times)
    assert parsed.timestamps_s[-1] == pytest.approx(out.times[-1] - out.times[0], abs=1e-3)
    hand = parsed.positions[:, list(parsed.joint_names).index("left_wrist_deviation_end")]
    points = joint_positions(out, torso=torso)
    # BVH axes (X, Y, Z) = robot (y, z, x)
    np.testing.assert_allclose(hand[:, [2, 0, 1]], points[:, -2], atol=1e-6)
    np.testing.assert_allclose(points[:, -2], out.hand_positions["left"], atol=1e-9)


def test_the_torsos_bvh_reads_back_as_a_recording(tmp_path: Path) -> None:
    # `primimit imitate` writes torso.bvh; reading it back (to classify the robot's own
    # motion) used to fail (no hand joint among the torso's names) and, with the hand named,
    # read its 82 cm of upper body as inches.
    torso = Torso(engine="articulated")
    out = actuate(_circle(torso, seconds=1.0), fps=30.0, torso=torso)
    rec = primimit.read_tracking(write_bvh(out, tmp_path / "torso.bvh", torso=torso))
    att = primimit.attend(rec, projection="3d", normalize=None)
    assert att.measurements.arm_length["left"] == pytest.approx(torso.arm_length, abs=1e-6)
    # body frame (forward, left, up) from the shoulder centre = robot frame from there
    centre = (torso.shoulder_positions()["left"] + torso.shoulder_positions()["right"]) / 2
    for arm in ("left", "right"):
        np.testing.assert_allclose(att.endpoints[arm], out.hand_positions[arm] - centre, atol=5e-3)
