"""Readers: each format on generated fixtures, positions checked against the generator."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest
import tracking_fixtures as FX

from primimit.errors import ParameterError, PrimimitWarning, TrackingFormatError
from primimit.io import (
    Tracking,
    guess_format,
    read_bvh,
    read_kinect,
    read_mediapipe,
    read_openpose,
    read_table,
    read_tracking,
    write_table,
)

# ---------------------------------------------------------------- Kinect


def test_kinect_reads_positions_timestamps_and_gaps(tmp_path: Path) -> None:
    path = FX.write_kinect(tmp_path)
    rec = read_kinect(path)
    assert rec.positions.shape == (120, 20, 3)
    assert rec.units == "m"
    assert rec.format == "kinect"
    assert rec.fps == 30.0
    assert np.isnan(rec.positions[:3]).all()  # untracked rows
    assert np.isnan(rec.positions[50, 7]).all()  # the dropped joint
    assert np.isfinite(rec.positions[50, 6]).all()
    expected = FX.kinect_skeleton(120)
    assert np.allclose(rec.positions[10], expected[10], atol=1e-5)
    assert np.all(np.diff(rec.timestamps_s) > 0)
    assert rec.timestamps_s[0] == pytest.approx(1442.201121 + 0.028, abs=0.013)


def test_kinect_tagstream_annotations(tmp_path: Path) -> None:
    rec = read_kinect(FX.write_kinect(tmp_path))
    assert [a.kind for a in rec.annotations] == ["action_point"] * 3
    assert rec.annotations[0].label == "G5  Wind it up"
    times = rec.timestamps_s[[a.frame for a in rec.annotations]] - rec.timestamps_s[0]
    assert np.allclose(times, [0.5, 1.5, 2.5], atol=0.03)


def test_kinect_tags_can_be_skipped_or_found_case_insensitively(tmp_path: Path) -> None:
    path = FX.write_kinect(tmp_path)
    assert read_kinect(path, tags=False).annotations == ()
    (tmp_path / "P9_9_5_p99.tagstream").rename(tmp_path / "p9_9_5_p99.tagstream")
    assert len(read_kinect(path).annotations) == 3


# ---------------------------------------------------------------- OpenPose


def test_openpose_folder_follows_the_main_person(tmp_path: Path) -> None:
    folder = FX.write_openpose_folder(tmp_path / "op")
    rec = read_openpose(folder, fps=30)
    assert rec.positions.shape == (60, 25, 2)
    assert rec.confidence is not None
    assert rec.confidence.shape == (60, 25)
    truth = FX.image_pose(60)
    wrist = rec.joint("LWrist")
    assert np.isnan(wrist[10]).all()  # nobody in frame 10
    keep = np.arange(60) != 10
    assert np.allclose(wrist[keep], truth["left_wrist"][keep], atol=0.01)
    assert np.isnan(rec.joint("LKnee")).all()  # zero-confidence keypoints are gaps


def test_openpose_single_file_and_coco(tmp_path: Path) -> None:
    body = read_openpose(FX.write_openpose_file(tmp_path / "a.json"))
    assert body.fps == 30
    assert body.frame_size == (640, 480)
    coco = read_openpose(FX.write_openpose_file(tmp_path / "b.json", model="COCO"))
    assert coco.n_joints == 18
    assert coco.joint_names[-1] == "LEar"
    assert np.allclose(coco.joint("RWrist"), body.joint("RWrist"), equal_nan=True)


def test_openpose_without_fps_warns(tmp_path: Path) -> None:
    folder = FX.write_openpose_folder(tmp_path / "op", n_frames=3)
    with pytest.warns(PrimimitWarning, match="fps"):
        rec = read_tracking(folder)
    assert rec.fps == 30.0


def test_openpose_follows_person_id(tmp_path: Path) -> None:
    a = {"person_id": [4], "pose_keypoints_2d": [10.0, 10.0, 0.9] * 25}
    b = {"person_id": [7], "pose_keypoints_2d": [300.0, 300.0, 0.9] * 25}
    frames = [{"people": [a, b]}, {"people": [b, a]}]
    path = tmp_path / "ids.json"
    path.write_text(json.dumps(frames))
    rec = read_openpose(path, fps=10, person=7)
    assert rec.joint("Nose").tolist() == [[300.0, 300.0], [300.0, 300.0]]


# ---------------------------------------------------------------- MediaPipe


@pytest.mark.parametrize("layout", ["wide", "long"])
def test_mediapipe_csv_to_pixels(tmp_path: Path, layout: str) -> None:
    rec = read_mediapipe(FX.write_mediapipe_csv(tmp_path / "p.csv", layout=layout))
    truth = FX.image_pose(60)
    frames = np.arange(60) if layout == "wide" else np.delete(np.arange(60), 5)
    assert rec.n_frames == len(frames)
    assert rec.frame_size == (640, 480)
    assert rec.units == "px"
    assert np.allclose(
        rec.joint("RIGHT_WRIST")[rec.n_frames - 1], truth["right_wrist"][59], atol=0.01
    )
    assert rec.confidence is not None
    assert rec.confidence[0, rec.index("RIGHT_WRIST")] == pytest.approx(0.95)
    assert rec.fps == 30.0


def test_mediapipe_json_and_missing_frame_size(tmp_path: Path) -> None:
    rec = read_mediapipe(FX.write_mediapipe_json(tmp_path / "p.json"))
    assert np.isnan(rec.positions[5]).all()
    assert rec.confidence is not None
    assert rec.confidence[5].max() == 0.0
    header = ",".join(f"{n}_{c}" for n in FX.MEDIAPIPE for c in "xy")
    bare = tmp_path / "bare.csv"
    bare.write_text(header + "\n" + ",".join(["0.5"] * 66) + "\n")
    with pytest.raises(ParameterError, match="frame_size"):
        read_mediapipe(bare)
    assert read_mediapipe(bare, frame_size=(100, 50)).joint("NOSE").tolist() == [[50.0, 25.0]]


def test_mediapipe_real_landmark_file() -> None:
    path = (
        Path(__file__).parents[1]
        / ".."
        / "shared"
        / "data"
        / "video"
        / "tfjs_pose_1.mediapipe-pose.npz"
    )
    if not path.exists():
        pytest.skip(f"shared video landmarks not found at {path}")
    rec = read_tracking(path)
    assert rec.format == "mediapipe"
    assert rec.positions.shape == (120, 33, 2)
    raw = np.load(path, allow_pickle=False)["landmarks"]
    assert np.allclose(rec.joint("LEFT_WRIST"), raw[:, 15, :2] * 576, atol=1e-3)


# ---------------------------------------------------------------- BVH


def test_bvh_many_joints_in_metres(tmp_path: Path) -> None:
    rec = read_bvh(FX.write_bvh(tmp_path / "rig.bvh"))
    assert rec.n_joints == 64
    assert rec.units == "m"
    assert rec.fps == 30.0
    # Frame 0: the upper arm turns 25 degrees about its own x axis (along the arm, so the
    # forearm stays on the line), the forearm 20 degrees about y (the hand swings back).
    c, s = np.cos(np.radians(20)), np.sin(np.radians(20))
    c25, s25 = np.cos(np.radians(25)), np.sin(np.radians(25))
    hand = rec.joint("LeftHand")[0]
    forearm = np.array([0.25 * c, 0.0, -0.25 * s])
    turned = np.array([forearm[0], -s25 * forearm[2], c25 * forearm[2]])
    expected = np.array([0.05 + 0.12 + 0.28, 0.95 + 0.10 + 0.15 + 0.17, 0.0]) + turned
    assert hand == pytest.approx(expected, abs=1e-6)
    assert "LeftHandPinky3_end" in rec.joint_names


def test_bvh_matches_an_independent_rotation_oracle(tmp_path: Path) -> None:
    spatial = pytest.importorskip("scipy.spatial.transform")
    text = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation
  JOINT LeftHand
  {
    OFFSET 1 2 3
    CHANNELS 3 Xrotation Zrotation Yrotation
    End Site
    {
      OFFSET 0 0 4
    }
  }
  JOINT RightHand
  {
    OFFSET -1 0 0
    CHANNELS 3 Zrotation Yrotation Xrotation
    End Site
    {
      OFFSET 0 5 0
    }
  }
}
MOTION
Frames: 1
Frame Time: 0.01
1 2 3 10 20 30 40 50 60 -70 80 -90
"""
    path = tmp_path / "orders.bvh"
    path.write_text(text)
    rec = read_bvh(path, length_unit="m")
    rotation = spatial.Rotation
    root = rotation.from_euler("YXZ", [10, 20, 30], degrees=True)
    left = root * rotation.from_euler("XZY", [40, 50, 60], degrees=True)
    expected_left_end = np.array([1, 2, 3]) + root.apply([1, 2, 3]) + left.apply([0, 0, 4])
    assert np.allclose(rec.joint("LeftHand_end")[0], expected_left_end)
    right = root * rotation.from_euler("ZYX", [-70, 80, -90], degrees=True)
    expected_right_end = np.array([1, 2, 3]) + root.apply([-1, 0, 0]) + right.apply([0, 5, 0])
    assert np.allclose(rec.joint("RightHand_end")[0], expected_right_end)


def test_bvh_rotation_order_matters(tmp_path: Path) -> None:
    a = read_bvh(FX.write_bvh(tmp_path / "a.bvh", channel_order="XYZ"))
    b = read_bvh(FX.write_bvh(tmp_path / "b.bvh", channel_order="ZYX"))
    assert not np.allclose(a.joint("LeftHand"), b.joint("LeftHand"))


def test_bvh_unit_guess_and_override(tmp_path: Path) -> None:
    path = FX.write_bvh(tmp_path / "rig.bvh")
    guessed = read_bvh(path)
    explicit = read_bvh(path, length_unit=0.01)
    assert np.allclose(guessed.positions, explicit.positions)
    with pytest.raises(ParameterError, match="length_unit"):
        read_bvh(path, length_unit="furlong")


# ---------------------------------------------------------------- C3D


def test_c3d_markers_in_metres(tmp_path: Path) -> None:
    pytest.importorskip("c3d")
    rec = read_tracking(FX.write_c3d(tmp_path / "m.c3d"))
    assert rec.format == "c3d"
    assert rec.fps == 100.0
    assert rec.units == "m"
    assert rec.joint("LSHO")[0].tolist() == pytest.approx([0.2, 0.0, 1.4])
    assert np.isnan(rec.joint("LWRA")[7]).all()


def test_c3d_missing_package_names_the_install_command(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.setitem(sys.modules, "c3d", None)  # makes "import c3d" fail
    path = tmp_path / "x.c3d"
    path.write_bytes(b"\x02\x50" + b"\x00" * 510)
    with pytest.raises(ImportError, match=r"pip install 'primimit\[c3d\]'"):
        read_tracking(path)


# ---------------------------------------------------------------- tables


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
def test_table_round_trip(tmp_path: Path, suffix: str) -> None:
    original = read_kinect(FX.write_kinect(tmp_path), tags=False)
    path = write_table(original, tmp_path / f"copy{suffix}")
    again = read_tracking(path)
    assert again.format == "table"
    assert again.units == "m"
    assert again.joint_names == original.joint_names
    assert np.allclose(again.positions, original.positions, equal_nan=True)
    assert np.allclose(again.timestamps_s, original.timestamps_s)
    assert not list(tmp_path.glob(".copy*"))  # no temporary left behind


def test_table_csv_of_mediapipe_landmarks_reads_back_as_a_table(tmp_path: Path) -> None:
    # The landmark names made the guess say "mediapipe", whose reader then asked for the
    # frame size of normalized coordinates: the package could not read its own file.
    original = read_mediapipe(FX.write_mediapipe_csv(tmp_path / "p.csv"))
    again = read_tracking(write_table(original, tmp_path / "copy.csv"))
    assert again.format == "table" and again.joint_names == original.joint_names
    assert np.allclose(again.positions, original.positions, equal_nan=True)
    assert again.confidence is not None and original.confidence is not None
    assert np.allclose(again.confidence, original.confidence)


def test_table_csv_units_and_confidence(tmp_path: Path) -> None:
    path = tmp_path / "t.csv"
    path.write_text(
        "# units: mm\n# fps: 50\nLeftHand_x,LeftHand_y,LeftHand_z,LeftHand_confidence,"
        "RightHand_x,RightHand_y,RightHand_z\n1000,0,0,0.5,-1000,0,0\n"
    )
    rec = read_table(path)
    assert rec.fps == 50.0
    assert rec.units == "m"
    assert rec.joint("LeftHand").tolist() == [[1.0, 0.0, 0.0]]
    assert rec.confidence is not None
    assert rec.confidence.tolist() == [[0.5, 1.0]]


# ---------------------------------------------------------------- dispatch


def test_guess_format_from_content(tmp_path: Path) -> None:
    kinect = FX.write_kinect(tmp_path)
    renamed = tmp_path / "stream.txt"
    renamed.write_bytes(kinect.read_bytes())
    bvh = FX.write_bvh(tmp_path / "motion.data")
    assert guess_format(kinect) == "kinect"
    assert guess_format(renamed) == "kinect"
    assert guess_format(bvh) == "bvh"
    assert guess_format(FX.write_openpose_file(tmp_path / "o.json")) == "openpose"
    assert guess_format(FX.write_mediapipe_json(tmp_path / "m.json")) == "mediapipe"
    assert guess_format(FX.write_mediapipe_csv(tmp_path / "m.csv")) == "mediapipe"
    (tmp_path / "clip.mp4").write_bytes(b"\x00\x00\x00\x18ftypmp42")
    assert guess_format(tmp_path / "clip.mp4") == "video"


def test_format_override(tmp_path: Path) -> None:
    path = FX.write_bvh(tmp_path / "rig.txt")
    assert read_tracking(path, format="bvh").format == "bvh"
    with pytest.raises(ParameterError, match="format"):
        read_tracking(path, format="fbx")


def test_synth_motion_files(tmp_path: Path) -> None:
    synth = pytest.importorskip("primimit.synth")
    motion = synth.training_motion(seed=0)
    for suffix in (".json", ".npz"):
        path = motion.save(tmp_path / f"m{suffix}")
        rec = read_tracking(path)
        assert rec.format == "synth"
        assert rec.units == "px"
        assert np.allclose(rec.joint("left_wrist"), motion.endpoints["left"], equal_nan=True)


def test_tracking_validates_its_fields() -> None:
    good = dict(
        positions=np.zeros((2, 1, 2)),
        timestamps_s=np.array([0.0, 1.0]),
        fps=1.0,
        joint_names=("a",),
        units="px",
        source="s",
        format="table",
    )
    Tracking(**good)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="units"):
        Tracking(**{**good, "units": "inch"})  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="increasing"):
        Tracking(**{**good, "timestamps_s": np.array([1.0, 0.0])})  # type: ignore[arg-type]
    with pytest.raises(TrackingFormatError.__mro__[2]):  # ShapeError / ValueError family
        Tracking(**{**good, "joint_names": ("a", "b")})  # type: ignore[arg-type]
