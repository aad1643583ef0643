"""Attention: end-points in the body frame, measurements, mappings, 2D and 3D."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import tracking_fixtures as FX

from primimit.attention import attend
from primimit.errors import ParameterError
from primimit.io import Tracking, clean, read_tracking
from primimit.retarget import PerformerProportions, RobotProportions, retarget


def _image(scale: float = 1.0, shift: tuple[float, float] = (0.0, 0.0)) -> Tracking:
    joints = FX.image_pose(60)
    names = (
        "left_shoulder",
        "right_shoulder",
        "left_elbow",
        "right_elbow",
        "left_wrist",
        "right_wrist",
        "neck",
        "left_hip",
        "right_hip",
    )
    positions = np.stack([joints[n] for n in names], axis=1) * scale + shift
    return Tracking(positions, np.arange(60) / 30.0, 30.0, names, "px", "t", "table")


def test_image_endpoints_in_shoulder_widths() -> None:
    att = attend(_image())
    assert att.frame == "image"
    assert att.axes is None
    assert att.endpoint == "wrist"
    assert att.scale == pytest.approx(80.0, abs=1.0)
    left = att.endpoints["left"]
    assert left.shape == (60, 2)
    # The performer's left hand circles on the image's right, above the shoulders (y < 0).
    assert np.median(left[:, 0]) > 0
    assert np.median(att.endpoints["right"][:, 0]) < 0
    assert np.median(left[:, 1]) < 0
    assert att.measurements.shoulders["left"][0] == pytest.approx(40.0, abs=1.0)
    assert att.normalized.shoulder_width == pytest.approx(1.0)


def test_size_and_distance_invariance() -> None:
    near, far = attend(_image()), attend(_image(0.5, (100.0, 50.0)))
    for arm in ("left", "right"):
        assert np.allclose(near.endpoints[arm], far.endpoints[arm], atol=0.03)
    assert far.measurements.arm_length["left"] == pytest.approx(
        0.5 * near.measurements.arm_length["left"], rel=0.05
    )


def test_normalize_choices() -> None:
    raw = attend(_image(), normalize=None)
    assert raw.units == "px"
    assert raw.scale == 1.0
    by_arm = attend(_image(), normalize="arm_length")
    assert by_arm.units == "arm_length"
    assert by_arm.scale == pytest.approx(np.mean(list(raw.measurements.arm_length.values())))
    arm = raw.measurements
    assert arm.arm_length["left"] == pytest.approx(arm.upper_arm["left"] + arm.forearm["left"])
    assert np.allclose(by_arm.endpoints_in_data_units()["left"], raw.endpoints["left"])


def test_mean_origin_ignores_shoulder_jitter() -> None:
    att = attend(_image(), origin="mean")
    assert np.ptp(att.shoulder_centre, axis=0).max() == 0.0


def test_kinect_3d_frontal_and_body_frames(tmp_path: Path) -> None:
    rec, _ = clean(read_tracking(FX.write_kinect(tmp_path)))
    frontal = attend(rec)
    assert frontal.frame == "frontal"
    assert frontal.endpoint == "hand"
    assert frontal.axes is not None
    forward, left, up = frontal.axes
    assert forward @ (0.0, 0.0, -1.0) > 0.99  # facing the sensor
    assert left @ (-1.0, 0.0, 0.0) > 0.99  # the person's left is -x in Kinect space
    assert up @ (0.0, 1.0, 0.0) > 0.99
    hand = frontal.endpoints["left"]
    assert hand.shape[1] == 2
    # The left hand circles around 0.3 m to the performer's left and 0.15 m below the
    # shoulder midpoint (y = 0.45 m in Kinect space; y down in the frontal frame).
    centre = np.mean(hand, axis=0) * frontal.scale
    assert centre == pytest.approx([0.3, 0.15], abs=0.02)
    body = attend(rec, projection="3d")
    assert body.frame == "body"
    assert body.endpoints["right"].shape[1] == 3
    assert np.median(body.endpoints["right"][:, 0]) * body.scale == pytest.approx(0.3, abs=0.03)
    assert body.measurements.shoulder_width == pytest.approx(0.34, abs=0.01)


def test_bvh_uses_the_wrist_and_arm_joints(tmp_path: Path) -> None:
    att = attend(read_tracking(FX.write_bvh(tmp_path / "r.bvh")))
    assert att.joints["left_shoulder"] == "LeftArm"
    assert att.joints["left_wrist"] == "LeftHand"
    assert att.measurements.upper_arm["left"] == pytest.approx(0.28, abs=1e-6)
    assert att.measurements.forearm["left"] == pytest.approx(0.25, abs=1e-6)


def test_joint_mapping_override_and_errors() -> None:
    rec = _image()
    hands = attend(rec, joints={"left_hand": "left_elbow", "right_hand": "right_elbow"})
    assert hands.endpoint == "hand"
    assert np.allclose(
        hands.endpoints_in_data_units()["left"] + hands.shoulder_centre, rec.joint("left_elbow")
    )
    with pytest.raises(ParameterError, match="joints"):
        attend(rec, joints={"left_hand": "missing"})
    with pytest.raises(ParameterError, match="endpoint"):
        attend(rec, endpoint="finger")
    legs = Tracking(
        np.zeros((3, 2, 2)), np.arange(3.0), 1.0, ("knee", "ankle"), "px", "t", "table"
    )
    with pytest.raises(ParameterError, match="shoulder"):
        attend(legs)


def test_synthetic_motion_is_accepted() -> None:
    synth = pytest.importorskip("primimit.synth")
    motion = synth.training_motion(seed=0)
    att = attend(motion, normalize=None)
    assert np.allclose(
        att.endpoints["left"] + att.shoulder_centre, motion.endpoints["left"], equal_nan=True
    )


def test_auto_passes_over_a_hand_that_is_never_tracked() -> None:
    base = _image()
    hands = base.positions[:, [4, 5]] + [[[3.0, 4.0]]]  # hands 5 px beyond the wrists
    hands[:, 0] = np.nan  # the left hand never tracked, as a Kinect HAND_LEFT can be
    positions = np.concatenate([base.positions, hands], axis=1)
    names = (*base.joint_names, "left_hand", "right_hand")
    tracking = Tracking(positions, base.timestamps_s, 30.0, names, "px", "t", "table")
    att = attend(tracking)
    assert att.joints["left_hand"] == "left_hand"
    assert np.isfinite(att.endpoints["left"]).all()
    np.testing.assert_allclose(att.endpoints["left"], attend(base).endpoints["left"])
    assert np.isfinite(list(att.measurements.arm_length.values())).all()
    with pytest.raises(ParameterError, match="endpoint: the left hand joint left_hand is never"):
        attend(tracking, endpoint="hand")


def _kinect_without_left_hand(folder: Path) -> Tracking:
    rec = read_tracking(FX.write_kinect(folder))
    positions = rec.positions.copy()
    positions[:, rec.index("HAND_LEFT")] = np.nan  # the tracker never delivered it
    return dataclasses.replace(rec, positions=positions)


def test_auto_endpoint_is_chosen_per_arm(tmp_path: Path) -> None:
    both = attend(read_tracking(FX.write_kinect(tmp_path)))
    assert both.endpoint == "hand"
    assert both.endpoint_joints == {"left": "hand", "right": "hand"}
    rec = _kinect_without_left_hand(tmp_path)
    att = attend(rec, projection="3d", normalize=None)
    # The left arm falls back to its wrist, the right keeps its hand: not one "endpoint".
    assert att.endpoint_joints == {"left": "wrist", "right": "hand"}
    assert att.endpoint == "mixed"
    assert att.axes is not None
    for arm, joint in (("left", "WRIST_LEFT"), ("right", "HAND_RIGHT")):
        expected = (rec.joint(joint) - att.shoulder_centre) @ att.axes.T
        assert np.allclose(att.endpoints[arm], expected, equal_nan=True)
    assert att.measurements.hand["left"] == 0.0
    assert att.measurements.hand["right"] > 0.0
    wrists = attend(rec, endpoint="wrist")
    assert (wrists.endpoint, wrists.endpoint_joints) == (
        "wrist",
        {"left": "wrist", "right": "wrist"},
    )
    with pytest.raises(ParameterError, match="HAND_LEFT is never tracked"):
        attend(rec, endpoint="hand")


def _stretching_kinect(n_frames: int = 300) -> Tracking:
    """A Kinect-like take whose right arm straightens a third of the time, and whose bones
    then measure 6 % longer than when bent, as a Kinect arm's do (not rigid)."""
    skeleton = FX.kinect_skeleton(n_frames)
    joint = FX.KINECT_JOINTS.index
    shoulder = skeleton[:, joint("SHOULDER_RIGHT")]
    straight = (np.arange(n_frames) // 50) % 3 == 2
    down = np.array([0.0, -1.0, 0.0])
    forward = np.array([0.0, 0.0, -1.0])
    upper = np.where(straight[:, None], 1.06 * 0.30 * down, 0.30 * down)
    fore = np.where(straight[:, None], 1.06 * 0.27 * down, 0.27 * forward)
    hand = np.where(straight[:, None], 1.06 * 0.08 * down, 0.08 * forward)
    skeleton[:, joint("ELBOW_RIGHT")] = shoulder + upper
    skeleton[:, joint("WRIST_RIGHT")] = shoulder + upper + fore
    skeleton[:, joint("HAND_RIGHT")] = shoulder + upper + fore + hand
    return Tracking(
        skeleton, np.arange(n_frames) / 30.0, 30.0, FX.KINECT_JOINTS, "m", "t", "kinect"
    )


def test_arm_length_covers_an_arm_whose_bones_stretch_when_straight() -> None:
    tracking = _stretching_kinect()
    att = attend(tracking, projection="3d", normalize=None)
    m = att.measurements
    chain = m.upper_arm["right"] + m.forearm["right"] + m.hand["right"]
    assert chain == pytest.approx(0.65, abs=0.01)  # the bent arm's median bones
    distance = np.linalg.norm(
        tracking.joint("HAND_RIGHT") - tracking.joint("SHOULDER_RIGHT"), axis=1
    )
    # the straight arm's 0.69 m, not the median bones' 0.65 m: at most 1 % of frames beyond
    assert m.arm_length["right"] == pytest.approx(np.percentile(distance, 99))
    assert m.arm_length["right"] == pytest.approx(1.06 * 0.65, abs=0.01)
    assert np.mean(distance > m.arm_length["right"]) <= 0.01
    # so the straightened arm stays within the robot's reach once retargeted (within the
    # 2 mm joint noise; on the median bones it went 3.5 cm beyond, a third of the frames)
    body = attend(tracking, projection="3d")
    robot = RobotProportions()
    via = retarget(body.endpoints, PerformerProportions.from_attention(body), robot)
    distance = np.linalg.norm(via["right"] - robot.shoulders["right"], axis=1)
    assert distance.max() < robot.reach_m + 0.005
