"""Elbow targets: ``actuate(..., elbows=)``, the elbows ``attend`` and the streams carry, and
``primimit imitate --follow-elbows``."""

from __future__ import annotations

import dataclasses
import json
import warnings
from pathlib import Path

import numpy as np
import pytest
import tracking_fixtures as FX

from primimit import ParameterError, ShapeError, Torso, actuate, synth
from primimit.actuation import Imitation
from primimit.attention import attend
from primimit.cli import main
from primimit.export import joint_positions, upper_arm_error
from primimit.io import read_tracking
from primimit.pipeline import motion_streams
from primimit.retarget import RobotProportions, retarget

ARMS = ("left", "right")


def _circle(torso: Torso, n: int = 60) -> dict[str, np.ndarray]:
    t = np.arange(n) / 30.0
    ring = 0.12 * np.column_stack([0 * t, np.cos(np.pi * t), np.sin(np.pi * t)])
    sh = torso.shoulder_positions()
    return {arm: sh[arm] + [0.3, 0.0, -0.2] + ring for arm in ARMS}


def _rows(imitation: Imitation, first: int, last: int) -> Imitation:
    """The imitation's recorded frames ``first`` to ``last - 1``."""
    return dataclasses.replace(
        imitation,
        times=imitation.times[first:last],
        joint_angles=imitation.joint_angles[first:last],
        hand_positions={a: v[first:last] for a, v in imitation.hand_positions.items()},
    )


@pytest.mark.parametrize("engine", ["rapier", "articulated"])
def test_elbow_targets_bring_the_upper_arm_down_and_the_hand_still_tracks(engine: str) -> None:
    torso = Torso(engine=engine)
    via = _circle(torso)
    sh = torso.shoulder_positions()
    hanging = {arm: np.tile(sh[arm] + [0.05, 0.0, -0.25], (60, 1)) for arm in ARMS}
    paper = actuate(via, fps=30.0, torso=torso)
    follow = actuate(via, fps=30.0, torso=torso, elbows=hanging)
    for arm in ARMS:
        before = upper_arm_error(paper, hanging, torso=torso)[arm]
        after = upper_arm_error(follow, hanging, torso=torso)[arm]
        assert after < 25 < before - 20, (arm, before, after)
        assert follow.tracking_rms[arm] < 0.01
    # a gap holds the last target's direction: the upper arm stays down through it
    gapped = {arm: hanging[arm].copy() for arm in ARMS}
    for arm in ARMS:
        gapped[arm][20:40] = np.nan
    held = actuate(via, fps=30.0, torso=Torso(engine=engine), elbows=gapped)
    for arm in ARMS:
        inside = upper_arm_error(
            _rows(held, 22, 40), {a: v[22:40] for a, v in hanging.items()}, torso=torso
        )[arm]
        assert inside < 25, (arm, inside)
    # before the first target, the paper's posture (all NaN: the paper's run, bit for bit)
    none = {arm: np.full((60, 3), np.nan) for arm in ARMS}
    again = actuate(via, fps=30.0, torso=Torso(engine=engine), elbows=none)
    np.testing.assert_array_equal(again.joint_angles, paper.joint_angles)


@pytest.mark.parametrize(
    ("elbows", "error", "pattern"),
    [
        ({"left": np.zeros((60, 3))}, ParameterError, "elbows: expected a mapping"),
        ({"left": np.zeros((60, 2)), "right": np.zeros((60, 2))}, ShapeError, r"elbows\['left'\]"),
        (
            {"left": np.zeros((59, 3)), "right": np.zeros((59, 3))},
            ShapeError,
            "like the via-points",
        ),
        (
            {"left": np.zeros((60, 3)), "right": np.full((60, 3), np.inf)},
            ParameterError,
            r"elbows\['right'\]: .* inf at frame 0",
        ),
    ],
)
def test_bad_elbow_targets(
    elbows: dict[str, np.ndarray], error: type[Exception], pattern: str
) -> None:
    torso = Torso(engine="articulated")
    with pytest.raises(error, match=pattern):
        actuate(_circle(torso), fps=30.0, torso=torso, elbows=elbows)


def test_attend_and_the_streams_carry_the_elbows(tmp_path: Path) -> None:
    rec = read_tracking(FX.write_kinect(tmp_path))
    att = attend(rec, projection="3d", normalize=None)
    skeleton = FX.kinect_skeleton(120)
    for arm, side in (("left", "LEFT"), ("right", "RIGHT")):
        elbow = att.elbows[arm]
        assert elbow.shape == att.endpoints[arm].shape
        # the elbow-to-hand vector is the recording's, turned into the body frame
        ok = np.isfinite(elbow).all(axis=1) & np.isfinite(att.endpoints[arm]).all(axis=1)
        got = np.linalg.norm(att.endpoints[arm][ok] - elbow[ok], axis=1)
        hand, el = FX.KINECT_JOINTS.index(f"HAND_{side}"), FX.KINECT_JOINTS.index(f"ELBOW_{side}")
        want = np.linalg.norm(skeleton[:, hand] - skeleton[:, el], axis=1)
        assert np.median(got) == pytest.approx(np.median(want), rel=0.02)
    streams = motion_streams(synth.test_motion("egyptian", seed=0))
    assert set(streams.elbows) == set(ARMS)
    assert streams.elbows["left"].shape == streams.endpoints["left"].shape


def test_retargeted_synthetic_elbows_make_the_robot_take_the_performers_pose() -> None:
    motion = synth.test_motion("roof_circular", seed=0)
    streams = motion_streams(motion)
    torso = Torso(engine="articulated")
    robot = RobotProportions.from_torso(torso)
    assert streams.performer is not None
    via = retarget(streams.endpoints, streams.performer, robot)
    elbows = retarget(streams.elbows, streams.performer, robot)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        paper = actuate(via, fps=streams.fps, torso=torso)
        follow = actuate(via, fps=streams.fps, torso=torso, elbows=elbows)
    for arm in ARMS:
        before = upper_arm_error(paper, elbows, torso=torso)[arm]
        after = upper_arm_error(follow, elbows, torso=torso)[arm]
        assert after < before - 5, (arm, before, after)
        assert follow.tracking_rms[arm] < 0.015


@pytest.mark.filterwarnings("ignore:.*out of reach:primimit.errors.PrimimitWarning")
def test_imitate_follow_elbows(tmp_path: Path) -> None:
    path = synth.test_motion("egyptian", seed=2).save(tmp_path / "m.npz")
    out = tmp_path / "robot"
    args = ["imitate", str(path), "--out", str(out), "--engine", "articulated"]
    assert main([*args, "--follow-elbows"]) == 0
    summary = json.loads((out / "imitation.json").read_text())
    assert summary["follow_elbows"] is True
    assert max(summary["tracking_rms_m"].values()) < 0.05
    assert main(args) == 0
    paper = json.loads((out / "imitation.json").read_text())
    assert paper["follow_elbows"] is False
    # both runs say how far the upper arms pointed from the performer's
    following, held = summary["upper_arm_error_deg"], paper["upper_arm_error_deg"]
    assert following["left"] < held["left"] - 10, (following, held)


def test_imitate_follow_elbows_refuses_a_recording_without_elbows(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    motion = synth.test_motion("egyptian", seed=0)
    keep = [i for i, name in enumerate(motion.joint_names) if not name.endswith("_elbow")]
    table = tmp_path / "no_elbows.npz"
    names = np.array([motion.joint_names[i] for i in keep])
    np.savez(table, positions=motion.figure[:, keep], joint_names=names, units="px", fps=30.0)
    args = ["imitate", str(table), "--out", str(tmp_path / "robot"), "--engine", "articulated"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert main([*args, "--follow-elbows"]) == 1
        assert "--follow-elbows: the recording has no elbows" in capsys.readouterr().err
        assert main(args) == 0
    assert (
        json.loads((tmp_path / "robot" / "imitation.json").read_text())["upper_arm_error_deg"]
        is None
    )


def test_upper_arm_error_against_known_poses() -> None:
    torso = Torso(engine="articulated")
    run = actuate(_circle(torso, 5), fps=30.0, torso=torso)
    angles = np.zeros_like(run.joint_angles)
    angles[:, torso.joint_names.index("left_shoulder_abduction")] = np.pi / 2  # out to the side
    posed = dataclasses.replace(run, joint_angles=angles)
    points = joint_positions(posed, torso=torso)
    shoulder = {
        arm: points[:, torso.joint_names.index(f"{arm}_shoulder_abduction") + 1] for arm in ARMS
    }
    side = {"left": [0.0, 0.3, 0.0], "right": [0.0, 0.0, -0.3]}  # the poses themselves
    err = upper_arm_error(posed, {a: shoulder[a] + side[a] for a in ARMS}, torso=torso)
    assert err == pytest.approx({"left": 0.0, "right": 0.0}, abs=1e-6)
    across = {"left": [0.0, 0.0, -0.3], "right": [0.3, 0.0, 0.0]}  # a right angle off each
    err = upper_arm_error(posed, {a: shoulder[a] + across[a] for a in ARMS}, torso=torso)
    assert err == pytest.approx({"left": 90.0, "right": 90.0}, abs=1e-6)
    nan = {a: np.full((5, 3), np.nan) for a in ARMS}
    assert all(np.isnan(v) for v in upper_arm_error(posed, nan, torso=torso).values())
    with pytest.raises(ShapeError, match=r"elbows\['left'\]"):
        upper_arm_error(posed, {a: np.zeros((4, 3)) for a in ARMS}, torso=torso)
