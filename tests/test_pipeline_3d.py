"""3D end to end: primitive sets, classifier, reconstruction and robot on 3D end-points.

The motion is a synthetic 3D hand path in metres, in the body frame ``(forward, left, up)``
with the origin at the shoulder centre (the frame of ``attend(..., projection="3d")`` and of
the robot): per arm, three lines and two circles in different planes and one line off the
axes, each with minimum-jerk timing, chained without pauses. Its segment table is the
ground truth. Two 3D sets classify it: ``PrimitiveSet.from_segments`` derived from the
motion itself (Eq. 4) and ``PrimitiveSet.geometric(n_dims=3)``. A skeleton built around the
hand paths, turned and moved into a camera's frame and written with
``primimit.io.write_table``, goes through ``read_tracking``, ``clean`` and
``attend(projection="3d")`` into the same pipeline.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from primimit import (
    Classification,
    PrimitiveSet,
    Torso,
    Tracking,
    actuate,
    attend,
    classify,
    classify_body,
    clean,
    read_tracking,
    reconstruct,
    reconstruct_segments,
    retarget,
)
from primimit._common.arrays import FloatArray
from primimit.evaluate import rms, segment_validity
from primimit.io import write_table
from primimit.primitives import SegmentRow
from primimit.retarget import PerformerProportions, RobotProportions

FPS = 30.0
ARMS = ("left", "right")
SHOULDERS = {"left": np.array([0.0, 0.18, 0.0]), "right": np.array([0.0, -0.18, 0.0])}
"""Shoulder positions in the body frame (forward, left, up), metres."""
UPPER_ARM_M, FOREARM_M = 0.30, 0.27
START = {"left": np.array([0.05, 0.22, -0.25]), "right": np.array([0.05, -0.22, -0.25])}
"""Where each hand starts, in the body frame."""
_AXIS = {"x": 0, "y": 1, "z": 2}

Piece = tuple[str, str, FloatArray]


def _progress(frames: int, timing: str) -> FloatArray:
    u = np.linspace(0.0, 1.0, frames + 1)
    return 10 * u**3 - 15 * u**4 + 6 * u**5 if timing == "minimum_jerk" else u


def _line(
    direction: tuple[float, float, float], length_m: float, frames: int, timing: str
) -> FloatArray:
    unit = np.asarray(direction, dtype=np.float64)
    return np.outer(_progress(frames, timing), unit / np.linalg.norm(unit)) * length_m


def _circle(plane: str, radius_m: float, frames: int, sense: float, timing: str) -> FloatArray:
    # PrimitiveSet.geometric's convention: in plane (a, b), (sin t, 1 - cos t) from t = 0
    angle = sense * 2 * np.pi * _progress(frames, timing)
    path = np.zeros((frames + 1, 3))
    path[:, _AXIS[plane[0]]] = radius_m * np.sin(angle)
    path[:, _AXIS[plane[1]]] = radius_m * (1 - np.cos(angle))
    return path


def _pieces(arm: str, timing: str) -> list[Piece]:
    side = 1.0 if arm == "left" else -1.0  # the right arm mirrors the left
    return [
        ("forward", "line", _line((1, 0, 0), 0.15, 20, timing)),
        ("circle_frontal", "circle", _circle("yz", 0.08, 60, side, timing)),
        ("up", "line", _line((0, 0, 1), 0.20, 40, timing)),
        ("down_forward", "line", _line((1, 0, -1), 0.15, 20, timing)),
        ("circle_level", "circle", _circle("xy", 0.08, 60, side, timing)),
        ("outwards", "line", _line((-0.3, side, 0), 0.16, 40, timing)),
    ]


def hand_motion(
    timing: str = "minimum_jerk",
) -> tuple[dict[str, FloatArray], dict[str, list[SegmentRow]]]:
    """Hand paths ``{arm: (241, 3)}`` in metres (body frame) and their segment tables."""
    paths, truth = {}, {}
    for arm in ARMS:
        points, rows, frame = [START[arm][None, :]], [], 0
        for name, kind, piece in _pieces(arm, timing):
            points.append(points[-1][-1] + piece[1:] - piece[0])
            rows.append(SegmentRow(arm, frame, frame + len(piece) - 1, name, kind))
            frame += len(piece) - 1
        paths[arm], truth[arm] = np.vstack(points), rows
    return paths, truth


def _elbow(shoulder: FloatArray, hand: FloatArray) -> FloatArray:
    """Two-link inverse kinematics: the elbow below the shoulder-hand line."""
    reach = hand - shoulder
    distance = np.linalg.norm(reach, axis=1, keepdims=True)
    along = reach / distance
    a = (UPPER_ARM_M**2 - FOREARM_M**2 + distance**2) / (2 * distance)
    down = np.array([0.0, 0.0, -1.0]) + along * along[:, 2:3]  # -z without its part along
    down /= np.linalg.norm(down, axis=1, keepdims=True)
    return np.asarray(shoulder + a * along + np.sqrt(UPPER_ARM_M**2 - a**2) * down)


def _camera_pose(yaw_rad: float) -> tuple[FloatArray, FloatArray]:
    """Body -> camera rotation (columns: forward, left, up) and the shoulder centre's place.

    The camera frame is right-handed with y up and z from the camera to the performer, who
    faces the camera turned by ``yaw_rad`` about the vertical.
    """
    facing = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]]).T
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    turn = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    rotation = turn @ facing
    assert np.isclose(np.linalg.det(rotation), 1.0)
    return rotation, np.array([0.3, 1.4, 2.5])


def skeleton(paths: dict[str, FloatArray], *, yaw_rad: float = 0.4) -> Tracking:
    """A camera-frame 3D skeleton whose wrists follow ``paths`` (body frame)."""
    rotation, place = _camera_pose(yaw_rad)
    n_frames = len(paths["left"])
    joints: dict[str, FloatArray] = {}
    for arm, prefix in (("left", "l"), ("right", "r")):
        shoulder = np.tile(SHOULDERS[arm], (n_frames, 1))
        joints[f"{prefix}_shoulder"] = shoulder
        joints[f"{prefix}_elbow"] = _elbow(shoulder, paths[arm])
        joints[f"{prefix}_wrist"] = paths[arm]
    joints["head"] = np.tile([0.0, 0.0, 0.25], (n_frames, 1))
    joints["pelvis"] = np.tile([0.0, 0.0, -0.5], (n_frames, 1))
    body = np.stack(list(joints.values()), axis=1)
    return Tracking(
        positions=body @ rotation.T + place,
        timestamps_s=np.arange(n_frames) / FPS,
        fps=FPS,
        joint_names=tuple(joints),
        units="m",
        source="synthetic 3D skeleton",
        format="table",
    )


@pytest.fixture(scope="module")
def motion() -> tuple[dict[str, FloatArray], dict[str, list[SegmentRow]]]:
    return hand_motion()


@pytest.fixture(scope="module")
def derived(motion: tuple[dict[str, FloatArray], dict[str, list[SegmentRow]]]) -> PrimitiveSet:
    paths, truth = motion
    return PrimitiveSet.from_segments(paths, [row for arm in ARMS for row in truth[arm]])


SETS: dict[str, Callable[[PrimitiveSet], PrimitiveSet]] = {
    "derived": lambda derived: derived,
    "geometric": lambda _: PrimitiveSet.geometric(n_dims=3),
}


def _matched_names(result: Classification, rows: list[SegmentRow]) -> list[str | None]:
    """For each truth row, the name of the valid segment overlapping it most (or None)."""
    names: list[str | None] = []
    for row in rows:
        overlaps = [
            (min(s.last_frame, row.end_frame) - max(s.first_frame, row.start_frame), s.name)
            for s in result.valid
        ]
        best = max(overlaps, default=(0, None))
        names.append(best[1] if best[0] > 0 else None)
    return names


# ---------------------------------------------------------------- primitive sets


def test_3d_sets(derived: PrimitiveSet) -> None:
    assert len(derived) == 12
    assert derived.kinds.count("circle") == 4
    assert {p.arm for p in derived} == {"left", "right"}
    assert all(p.gradients.shape[1] == 3 for p in derived)
    geometric = PrimitiveSet.geometric(n_dims=3)
    assert all(p.gradients.shape[1] == 3 for p in geometric)
    assert sorted(set(geometric.kinds)) == ["arc", "circle", "line"]


# ---------------------------------------------------------------- classifier


def test_paper_classifier_recovers_every_segment_of_the_clean_motion(
    motion: tuple[dict[str, FloatArray], dict[str, list[SegmentRow]]], derived: PrimitiveSet
) -> None:
    paths, truth = motion
    results = classify_body(paths, derived, arms="same")
    for arm in ARMS:
        validity = segment_validity(results[arm].valid, truth[arm])
        assert (validity.precision, validity.recall) == (1.0, 1.0), arm
        names = [s.name for s in results[arm].valid]
        assert names == [f"{arm}_{row.name}" for row in truth[arm]]


def test_paper_classifier_with_the_geometric_set_names_only_true_kinds(
    motion: tuple[dict[str, FloatArray], dict[str, list[SegmentRow]]],
) -> None:
    # Every valid segment has the kind of the motion it overlaps. Recall is lower (4 and 3
    # of 6): on noise-free input the exact matches respond 1 / eps (Eq. 5) and outweigh
    # the others in Eq. 6's validation, a property of the paper's rule, not of 3D.
    paths, truth = motion
    geometric = PrimitiveSet.geometric(n_dims=3)
    for arm in ARMS:
        validity = segment_validity(classify(paths[arm], geometric).valid, truth[arm])
        assert validity.precision == 1.0, arm
        assert validity.recall >= 0.5, arm


@pytest.mark.parametrize("noise_m", [0.0, 0.001])
@pytest.mark.parametrize("which", sorted(SETS))
def test_the_decoder_recovers_kinds_and_shapes(
    motion: tuple[dict[str, FloatArray], dict[str, list[SegmentRow]]],
    derived: PrimitiveSet,
    which: str,
    noise_m: float,
) -> None:
    paths, truth = motion
    primitives = SETS[which](derived)
    rng = np.random.default_rng(3)
    for arm in ARMS:
        stream = paths[arm] + rng.normal(0.0, noise_m, paths[arm].shape)
        result = classify(stream, primitives, arm=arm, arms="same", mode="decoder")
        validity = segment_validity(result.valid, truth[arm])
        assert (validity.precision, validity.recall) == (1.0, 1.0), (which, arm)
        # each segment's description points the way the motion went: compare the two net
        # displacements (lines) or the planes (circles, whose net displacement is nil)
        for row, segment in zip(truth[arm], result.valid, strict=True):
            piece = paths[arm][row.start_frame : row.end_frame + 1]
            laid = np.cumsum(primitives[segment.index].gradients, axis=0)
            if row.kind == "line":
                # the geometric set's lines are 45 degrees apart: its nearest to the
                # (-0.3, 1, 0) line is (0, 1, 0), 16.7 degrees off
                bound = 0.99 if which == "derived" else 0.95
                assert _direction(piece[-1] - piece[0]) @ _direction(laid[-1]) > bound
            else:  # the axis a circle does not move along is its plane's normal
                assert np.argmin(np.ptp(laid, axis=0)) == np.argmin(np.ptp(piece, axis=0))
        if which == "derived":
            assert _matched_names(result, truth[arm]) == [
                f"{arm}_{row.name}" for row in truth[arm]
            ]


def _direction(vector: FloatArray) -> FloatArray:
    return np.asarray(vector / np.linalg.norm(vector))


# ---------------------------------------------------------------- reconstruction


def test_scaled_reconstruction_is_exact_at_constant_speed() -> None:
    # Unit gradients carry no speed (Eq. 1), so Eq. 7 lays each description at one step
    # per frame: a motion at constant speed along each piece comes back whole.
    paths, truth = hand_motion(timing="constant")
    constant = PrimitiveSet.from_segments(paths, [row for arm in ARMS for row in truth[arm]])
    for arm in ARMS:
        result = classify(paths[arm], constant, arm=arm)
        out = reconstruct_segments(
            paths[arm], result, constant, mode="scaled", fps=FPS, anchor="best"
        )
        assert out.trajectory.shape == (241, 3)
        assert np.isfinite(out.trajectory).all()
        assert out.covered.all()
        assert rms(paths[arm], out.trajectory) < 1e-9, arm  # measured 3e-17 m
        # the decoder lays each description along its alignment, a position per path
        # sample: measured 7.1 and 5.6 mm, and a frame between two segments left uncovered
        decoded = classify(paths[arm], constant, arm=arm, mode="decoder")
        out = reconstruct_segments(paths[arm], decoded, constant, mode="scaled", fps=FPS)
        assert out.covered.mean() > 0.98 and rms(paths[arm], out.trajectory) < 0.01, arm


def test_scaled_reconstruction_of_the_minimum_jerk_motion(
    motion: tuple[dict[str, FloatArray], dict[str, list[SegmentRow]]], derived: PrimitiveSet
) -> None:
    # Minimum-jerk timing is lost with the speed (see above): the error is the gap
    # between constant and minimum-jerk progress along each piece. Measured 6.5 cm RMS per
    # arm with each description at its best window, against 10 cm for the motion's spread
    # about its mean; the default anchor="start" lays the paper-mode segments early (a
    # segment's run of window starts begins before the exact match) and gives 9.4 and 12.7.
    paths, _ = motion
    for arm in ARMS:
        result = classify(paths[arm], derived, arm=arm, arms="same")
        path = reconstruct(paths[arm], result, derived, mode="scaled", anchor="best")
        spread = rms(paths[arm], np.broadcast_to(paths[arm].mean(axis=0), paths[arm].shape))
        assert path.shape == (241, 3)
        assert np.isfinite(path).all()
        assert rms(paths[arm], path) < 0.7 * spread, arm
        # the first frame is the input's own (the offset I(s_0) of Eq. 7)
        assert np.allclose(path[0], paths[arm][0])


# ---------------------------------------------------------------- robot


def _performer() -> PerformerProportions:
    return PerformerProportions(
        {arm: SHOULDERS[arm] for arm in ARMS},
        {arm: UPPER_ARM_M + FOREARM_M for arm in ARMS},
    )


def test_retarget_maps_3d_without_projection(
    motion: tuple[dict[str, FloatArray], dict[str, list[SegmentRow]]],
) -> None:
    paths, _ = motion
    robot = RobotProportions.from_torso(Torso())
    via = retarget(paths, _performer(), robot, depth_m=5.0)  # depth_m is for 2D only
    ratio = robot.reach_m / (UPPER_ARM_M + FOREARM_M)  # the arm's length onto the robot's reach
    for arm in ARMS:
        assert via[arm].shape == (241, 3)
        expected = robot.shoulders[arm] + ratio * (paths[arm] - SHOULDERS[arm])
        np.testing.assert_allclose(via[arm], expected, atol=1e-12)


def test_robot_follows_the_3d_reconstruction(
    motion: tuple[dict[str, FloatArray], dict[str, list[SegmentRow]]], derived: PrimitiveSet
) -> None:
    paths, _ = motion
    results = classify_body(paths, derived, arms="same", mode="decoder")
    rebuilt = {arm: reconstruct(paths[arm], results[arm], derived, mode="scaled") for arm in ARMS}
    torso = Torso()
    via = retarget(rebuilt, _performer(), RobotProportions.from_torso(torso))
    imitation = actuate(via, fps=FPS, torso=torso)
    assert np.isfinite(imitation.joint_angles).all()
    assert np.isfinite(imitation.torques).all()
    for arm in ARMS:
        assert imitation.unreachable_frames[arm] == 0
        assert imitation.tracking_rms[arm] < 0.01, (arm, imitation.tracking_rms)  # 5 mm
        assert np.isfinite(imitation.hand_positions[arm]).all()


# ---------------------------------------------------------------- from a 3D recording


def test_attend_3d_on_a_written_table_feeds_the_pipeline(
    tmp_path: Path,
    motion: tuple[dict[str, FloatArray], dict[str, list[SegmentRow]]],
    derived: PrimitiveSet,
) -> None:
    paths, truth = motion
    rotation, _ = _camera_pose(0.4)
    table = write_table(skeleton(paths), tmp_path / "take.csv")
    cleaned, report = clean(read_tracking(table))
    assert cleaned.n_dims == 3
    assert report.untracked_frames == 0
    assert report.glitches == 0

    # the body frame is recovered from the turned skeleton: the camera-frame recording
    # comes back as the body-frame hand paths, relative to the shoulder centre
    raw = attend(cleaned, projection="3d", normalize=None)
    assert raw.frame == "body"
    assert raw.axes is not None
    np.testing.assert_allclose(raw.axes, rotation.T, atol=1e-9)
    for arm in ARMS:
        np.testing.assert_allclose(raw.endpoints[arm], paths[arm], atol=1e-9)
    assert raw.measurements.arm_length["left"] == pytest.approx(UPPER_ARM_M + FOREARM_M)

    # normalized by shoulder width (gradients ignore scale): the same classification
    attention = attend(cleaned, projection="3d")
    assert attention.units == "shoulder_width"
    results = classify_body(attention, derived, arms="same")
    for arm in ARMS:
        assert attention.endpoints[arm].shape == (241, 3)
        assert [s.name for s in results[arm].valid] == [f"{arm}_{r.name}" for r in truth[arm]]

    rebuilt = {
        arm: reconstruct(attention.endpoints[arm], results[arm], derived, mode="scaled")
        for arm in ARMS
    }
    torso = Torso()
    via = retarget(rebuilt, attention, RobotProportions.from_torso(torso))
    imitation = actuate(via, fps=attention.fps, torso=torso)
    for arm in ARMS:
        assert np.isfinite(via[arm]).all()
        assert imitation.unreachable_frames[arm] == 0
        assert imitation.tracking_rms[arm] < 0.01, (arm, imitation.tracking_rms)  # 6.7 mm


def test_frontal_projection_of_the_same_recording_is_2d(
    tmp_path: Path, motion: tuple[dict[str, FloatArray], dict[str, list[SegmentRow]]]
) -> None:
    paths, _ = motion
    cleaned, _ = clean(read_tracking(write_table(skeleton(paths), tmp_path / "take.npz")))
    frontal = attend(cleaned, normalize=None)  # projection="frontal" is the default
    for arm in ARMS:
        # (left, -up): what a camera in front of the performer sees, y down
        expected = np.column_stack([paths[arm][:, 1], -paths[arm][:, 2]])
        np.testing.assert_allclose(frontal.endpoints[arm], expected, atol=1e-6)


def test_the_command_line_reads_a_3d_recording_with_a_3d_set(
    tmp_path: Path,
    motion: tuple[dict[str, FloatArray], dict[str, list[SegmentRow]]],
    derived: PrimitiveSet,
    capsys: pytest.CaptureFixture[str],
) -> None:
    import json

    from primimit.cli import main

    paths, truth = motion
    table = str(write_table(skeleton(paths), tmp_path / "take.csv"))
    primitives = str(derived.save(tmp_path / "set3d.json"))
    out = tmp_path / "segments.json"
    # a 3D set: the recording is read in 3D without being told
    args = ["classify", table, "--primitives", primitives, "--arms", "same", "--json", str(out)]
    assert main(args) == 0
    streams = json.loads(out.read_text())["streams"]
    for arm in ARMS:
        names = [s["name"] for s in streams[arm]["valid"]]
        assert names == [f"{arm}_{r.name}" for r in truth[arm]]
    assert main(["match", table, "--primitives", primitives, "--frames", "0-40"]) == 0
    robot = tmp_path / "robot"
    assert main(["imitate", table, "--primitives", primitives, "--out", str(robot)]) == 0
    summary = json.loads((robot / "imitation.json").read_text())
    assert max(summary["tracking_rms_m"].values()) < 0.02
    # asked for the front plane, the 3D set does not fit, and the error says so in the
    # command's terms (it named the library's `trajectory` and its shape)
    capsys.readouterr()
    assert main([*args[:-2], "--projection", "frontal"]) == 1
    err = capsys.readouterr().err
    assert "--projection frontal: expected 3D end-points to match the 3D primitive set" in err
    assert "pass --projection 3d or a 2D set with --primitives" in err
    # the other way round: the shipped 2D set and a 3D projection
    assert main(["classify", table, "--projection", "3d"]) == 1
    err = capsys.readouterr().err
    assert "--projection 3d: expected 2D end-points" in err and "(the shipped set)" in err
