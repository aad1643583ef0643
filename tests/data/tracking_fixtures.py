"""Generator of small tracking files in every format primimit reads, for the tests.

Tests call these functions to write fixtures into ``tmp_path``; nothing is committed but
this script. Run it directly to write a sample of each into a folder::

    python tests/data/tracking_fixtures.py /tmp/fixtures

Every generator is deterministic (seeded) and returns the path it wrote. The motions are
simple and known: the hands circle around points in front of the shoulders, so tests can
check positions, not just shapes.
"""

from __future__ import annotations

import json
import sys
import warnings
from pathlib import Path

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

KINECT_JOINTS = (
    "HIP_CENTER", "SPINE", "SHOULDER_CENTER", "HEAD", "SHOULDER_LEFT", "ELBOW_LEFT",
    "WRIST_LEFT", "HAND_LEFT", "SHOULDER_RIGHT", "ELBOW_RIGHT", "WRIST_RIGHT", "HAND_RIGHT",
    "HIP_LEFT", "KNEE_LEFT", "ANKLE_LEFT", "FOOT_LEFT", "HIP_RIGHT", "KNEE_RIGHT",
    "ANKLE_RIGHT", "FOOT_RIGHT",
)  # fmt: skip

MEDIAPIPE = (
    "NOSE", "LEFT_EYE_INNER", "LEFT_EYE", "LEFT_EYE_OUTER", "RIGHT_EYE_INNER", "RIGHT_EYE",
    "RIGHT_EYE_OUTER", "LEFT_EAR", "RIGHT_EAR", "MOUTH_LEFT", "MOUTH_RIGHT", "LEFT_SHOULDER",
    "RIGHT_SHOULDER", "LEFT_ELBOW", "RIGHT_ELBOW", "LEFT_WRIST", "RIGHT_WRIST", "LEFT_PINKY",
    "RIGHT_PINKY", "LEFT_INDEX", "RIGHT_INDEX", "LEFT_THUMB", "RIGHT_THUMB", "LEFT_HIP",
    "RIGHT_HIP", "LEFT_KNEE", "RIGHT_KNEE", "LEFT_ANKLE", "RIGHT_ANKLE", "LEFT_HEEL",
    "RIGHT_HEEL", "LEFT_FOOT_INDEX", "RIGHT_FOOT_INDEX",
)  # fmt: skip

BODY_25 = (
    "Nose", "Neck", "RShoulder", "RElbow", "RWrist", "LShoulder", "LElbow", "LWrist",
    "MidHip", "RHip", "RKnee", "RAnkle", "LHip", "LKnee", "LAnkle", "REye", "LEye", "REar",
    "LEar", "LBigToe", "LSmallToe", "LHeel", "RBigToe", "RSmallToe", "RHeel",
)  # fmt: skip


def kinect_skeleton(n_frames: int, seed: int = 0) -> FloatArray:
    """A (n_frames, 20, 3) skeleton in Kinect space (metres, person 2.5 m from the sensor).

    The person's right is +x, up is +y, and the person faces the sensor (-z). The hands
    circle with radius 0.15 m at 1 Hz in the frontal plane, 0.3 m in front of the body.
    """
    rng = np.random.default_rng(seed)
    t = np.arange(n_frames) / 30.0
    base = {
        "HIP_CENTER": (0.0, 0.0, 2.5), "SPINE": (0.0, 0.25, 2.5),
        "SHOULDER_CENTER": (0.0, 0.5, 2.5), "HEAD": (0.0, 0.7, 2.5),
        "SHOULDER_LEFT": (-0.17, 0.45, 2.5), "SHOULDER_RIGHT": (0.17, 0.45, 2.5),
        "HIP_LEFT": (-0.1, -0.05, 2.5), "HIP_RIGHT": (0.1, -0.05, 2.5),
        "KNEE_LEFT": (-0.1, -0.5, 2.5), "KNEE_RIGHT": (0.1, -0.5, 2.5),
        "ANKLE_LEFT": (-0.1, -0.9, 2.5), "ANKLE_RIGHT": (0.1, -0.9, 2.5),
        "FOOT_LEFT": (-0.1, -0.95, 2.4), "FOOT_RIGHT": (0.1, -0.95, 2.4),
    }  # fmt: skip
    skeleton = np.zeros((n_frames, 20, 3))
    for name, xyz in base.items():
        skeleton[:, KINECT_JOINTS.index(name)] = xyz
    phase = 2 * np.pi * t
    for side, sign in (("LEFT", -1.0), ("RIGHT", 1.0)):
        centre = np.array([sign * 0.3, 0.3, 2.2])
        hand = centre + 0.15 * np.stack([sign * np.cos(phase), np.sin(phase), 0 * t], axis=1)
        shoulder = skeleton[:, KINECT_JOINTS.index(f"SHOULDER_{side}")]
        elbow = shoulder + 0.55 * (hand - shoulder) + np.array([sign * 0.05, -0.1, 0.0])
        wrist = hand - 0.08 * (hand - elbow) / np.linalg.norm(hand - elbow, axis=1)[:, None]
        skeleton[:, KINECT_JOINTS.index(f"ELBOW_{side}")] = elbow
        skeleton[:, KINECT_JOINTS.index(f"WRIST_{side}")] = wrist
        skeleton[:, KINECT_JOINTS.index(f"HAND_{side}")] = hand
    return skeleton + rng.normal(0.0, 0.002, skeleton.shape)


def kinect_text(
    n_frames: int = 120,
    *,
    seed: int = 0,
    untracked: tuple[int, ...] = (0, 1, 2),
    dropped_joint: tuple[int, int] | None = (50, 7),
    glitch: tuple[int, int] | None = (70, 11),
) -> str:
    """A Kinect stream as text: irregular microsecond timestamps, untracked rows, a glitch.

    ``untracked`` rows are all zeros; ``dropped_joint`` = (frame, joint) is set to (0, 0, 0);
    ``glitch`` = (frame, joint) jumps 0.8 m for one frame.
    """
    rng = np.random.default_rng(seed)
    skeleton = kinect_skeleton(n_frames, seed)
    if glitch is not None and glitch[0] < n_frames:
        skeleton[glitch[0], glitch[1]] += (0.0, -0.8, 0.0)
    steps = rng.choice([28_000, 33_000, 34_000, 40_000], size=n_frames, p=[0.2, 0.5, 0.25, 0.05])
    stamps = 1_442_201_121 + np.cumsum(steps)
    rows = []
    for i in range(n_frames):
        values = np.concatenate([skeleton[i], np.ones((20, 1))], axis=1)
        if i in untracked:
            values[:] = 0.0
        if dropped_joint is not None and i == dropped_joint[0]:
            values[dropped_joint[1], :3] = 0.0
        cells = [str(int(stamps[i]))] + [f"{v:.6g}" for v in values.reshape(-1)]
        rows.append(" ".join(cells))
    return "\n".join(rows) + "\n"


def write_kinect(
    folder: Path, name: str = "P9_9_5_p99", n_frames: int = 120, *, tags: bool = True
) -> Path:
    """Write a Kinect stream and (optionally) its tagstream with three action points."""
    path = folder / f"{name}.csv"
    text = kinect_text(n_frames)
    path.write_text(text)
    if tags:
        first_us = int(text.split(" ", 1)[0])
        lines = ["XQPCTick;Tag"]
        for offset_s in (0.5, 1.5, 2.5):
            micros = first_us + int(offset_s * 1e6)
            lines.append(f"{micros * 49875 // 1000};G5  Wind it up")
        (folder / f"{name}.tagstream").write_text("\n".join(lines) + "\n")
    return path


def image_pose(n_frames: int, seed: int = 0) -> dict[str, FloatArray]:
    """Upper-body image joints (pixels, 640 x 480, y down), person facing the camera.

    The performer's left appears on the image's right. Hands circle, radius 40 px, 1 Hz.
    """
    rng = np.random.default_rng(seed)
    t = np.arange(n_frames) / 30.0
    phase = 2 * np.pi * t
    ones = np.ones((n_frames, 1))
    joints = {
        "nose": ones * (320.0, 120.0),
        "neck": ones * (320.0, 180.0),
        "left_shoulder": ones * (360.0, 180.0),
        "right_shoulder": ones * (280.0, 180.0),
        "left_hip": ones * (345.0, 330.0),
        "right_hip": ones * (295.0, 330.0),
    }
    for side, sign in (("left", 1.0), ("right", -1.0)):
        hand = np.stack([320 + sign * 110 + 40 * np.cos(phase), 150 + 40 * np.sin(phase)], axis=1)
        joints[f"{side}_wrist"] = hand
        joints[f"{side}_elbow"] = (joints[f"{side}_shoulder"] + hand) / 2 + (sign * 15.0, 25.0)
    return {k: v + rng.normal(0.0, 0.5, v.shape) for k, v in joints.items()}


COCO_18 = (
    "Nose", "Neck", "RShoulder", "RElbow", "RWrist", "LShoulder", "LElbow", "LWrist", "RHip",
    "RKnee", "RAnkle", "LHip", "LKnee", "LAnkle", "REye", "LEye", "REar", "LEar",
)  # fmt: skip

_OPENPOSE_MAP = {
    "Nose": "nose", "Neck": "neck", "RShoulder": "right_shoulder", "RElbow": "right_elbow",
    "RWrist": "right_wrist", "LShoulder": "left_shoulder", "LElbow": "left_elbow",
    "LWrist": "left_wrist", "RHip": "right_hip", "LHip": "left_hip",
}  # fmt: skip


def openpose_frames(
    n_frames: int = 60, *, model: str = "BODY_25", bystander: bool = True
) -> list[dict[str, object]]:
    """OpenPose frame objects; a smaller bystander stands at the image's left edge."""
    joints = image_pose(n_frames)
    names = BODY_25 if model == "BODY_25" else COCO_18
    frames: list[dict[str, object]] = []
    for i in range(n_frames):
        keypoints: list[float] = []
        for name in names:
            if name in _OPENPOSE_MAP:
                x, y = joints[_OPENPOSE_MAP[name]][i]
                keypoints += [round(float(x), 3), round(float(y), 3), 0.9]
            elif name == "MidHip":
                keypoints += [320.0, 330.0, 0.8]
            else:
                keypoints += [0.0, 0.0, 0.0]
        people = [{"person_id": [-1], "pose_keypoints_2d": keypoints}]
        if bystander:
            other = [v * 0.3 if k % 3 != 2 else v for k, v in enumerate(keypoints)]
            people.insert(0, {"person_id": [-1], "pose_keypoints_2d": other})
        if i == 10:
            people = []
        frames.append({"version": 1.3, "people": people})
    return frames


def write_openpose_folder(folder: Path, n_frames: int = 60) -> Path:
    """A folder of per-frame OpenPose files, as ``--write_json`` writes them."""
    folder.mkdir(parents=True, exist_ok=True)
    for i, frame in enumerate(openpose_frames(n_frames)):
        (folder / f"clip_{i:012d}_keypoints.json").write_text(json.dumps(frame))
    return folder


def write_openpose_file(path: Path, n_frames: int = 60, *, model: str = "BODY_25") -> Path:
    """One JSON file holding a list of OpenPose frames."""
    path.write_text(
        json.dumps(
            {
                "fps": 30,
                "width": 640,
                "height": 480,
                "frames": openpose_frames(n_frames, model=model),
            }
        )
    )
    return path


def _mediapipe_array(n_frames: int) -> FloatArray:
    """(n_frames, 33, 4) normalized landmarks x, y, z, visibility for a 640 x 480 frame."""
    joints = image_pose(n_frames)
    marks = np.zeros((n_frames, 33, 4))
    marks[:, :, :2] = (320.0 / 640, 240.0 / 480)
    marks[:, :, 3] = 0.2
    for name, path in joints.items():
        if name.upper() not in MEDIAPIPE:
            continue
        index = MEDIAPIPE.index(name.upper())
        marks[:, index, 0] = path[:, 0] / 640.0
        marks[:, index, 1] = path[:, 1] / 480.0
        marks[:, index, 3] = 0.95
    if n_frames > 5:
        marks[5] = np.nan
    return marks


def write_mediapipe_csv(path: Path, n_frames: int = 60, *, layout: str = "wide") -> Path:
    """MediaPipe landmarks as CSV, ``wide`` (one row per frame) or ``long``."""
    marks = _mediapipe_array(n_frames)
    lines = ["# width: 640", "# height: 480"]
    if layout == "wide":
        header = ["frame", "timestamp_ms"] + [
            f"{n}_{c}" for n in MEDIAPIPE for c in ("x", "y", "z", "visibility")
        ]
        lines.append(",".join(header))
        for i in range(n_frames):
            cells = [str(i), f"{i * 1000 / 30:.3f}"]
            cells += ["" if np.isnan(v) else f"{v:.6f}" for v in marks[i].reshape(-1)]
            lines.append(",".join(cells))
    else:
        lines.append("frame,timestamp_ms,landmark,x,y,z,visibility")
        for i in range(n_frames):
            if np.isnan(marks[i]).all():
                continue
            for j in range(33):
                x, y, z, v = marks[i, j]
                lines.append(f"{i},{i * 1000 / 30:.3f},{j},{x:.6f},{y:.6f},{z:.6f},{v:.3f}")
    path.write_text("\n".join(lines) + "\n")
    return path


def write_mediapipe_json(path: Path, n_frames: int = 60) -> Path:
    """MediaPipe landmarks as JSON, ``{"fps", "width", "height", "frames"}``."""
    marks = _mediapipe_array(n_frames)
    frames: list[dict[str, object]] = []
    for i in range(n_frames):
        if np.isnan(marks[i]).all():
            frames.append({"timestamp_ms": i * 1000 / 30, "landmarks": None})
            continue
        frames.append(
            {
                "timestamp_ms": i * 1000 / 30,
                "landmarks": [
                    {
                        "x": float(m[0]),
                        "y": float(m[1]),
                        "z": float(m[2]),
                        "visibility": float(m[3]),
                    }
                    for m in marks[i]
                ],
            }
        )
    path.write_text(json.dumps({"fps": 30, "width": 640, "height": 480, "frames": frames}))
    return path


# A humanoid BVH rig in the Mixamo/CMU style (clavicle "LeftShoulder", upper arm "LeftArm"),
# 5 fingers x 3 joints per hand, centimetres, y up, facing +z, mixed rotation orders.
def _bvh_rig() -> list[tuple[str, str, tuple[float, float, float], str]]:
    """(name, parent, offset, rotation order) for each joint, parents first."""
    rig = [
        ("Hips", "", (0.0, 0.0, 0.0), "ZXY"),
        ("Spine", "Hips", (0.0, 10.0, 0.0), "ZXY"),
        ("Spine1", "Spine", (0.0, 15.0, 0.0), "XYZ"),
        ("Neck", "Spine1", (0.0, 20.0, 0.0), "ZXY"),
        ("Head", "Neck", (0.0, 10.0, 0.0), "ZXY"),
    ]
    for side, sign in (("Left", 1.0), ("Right", -1.0)):
        rig += [
            (f"{side}Shoulder", "Spine1", (sign * 5.0, 17.0, 0.0), "ZYX"),
            (f"{side}Arm", f"{side}Shoulder", (sign * 12.0, 0.0, 0.0), "ZXY"),
            (f"{side}ForeArm", f"{side}Arm", (sign * 28.0, 0.0, 0.0), "YXZ"),
            (f"{side}Hand", f"{side}ForeArm", (sign * 25.0, 0.0, 0.0), "ZXY"),
        ]
        for finger, spread in (
            ("Thumb", 2.0),
            ("Index", 1.0),
            ("Middle", 0.0),
            ("Ring", -1.0),
            ("Pinky", -2.0),
        ):
            parent = f"{side}Hand"
            for k in range(1, 4):
                name = f"{side}Hand{finger}{k}"
                rig.append((name, parent, (sign * 3.0, 0.0, spread if k == 1 else 0.0), "ZXY"))
                parent = name
        rig += [
            (f"{side}UpLeg", "Hips", (sign * 9.0, -5.0, 0.0), "ZXY"),
            (f"{side}Leg", f"{side}UpLeg", (0.0, -42.0, 0.0), "ZXY"),
            (f"{side}Foot", f"{side}Leg", (0.0, -40.0, 0.0), "ZXY"),
            (f"{side}ToeBase", f"{side}Foot", (0.0, -5.0, 12.0), "ZXY"),
        ]
    return rig


def bvh_text(n_frames: int = 40, *, channel_order: str | None = None) -> str:
    """A BVH file of the rig above; the upper arms swing up and down (Z rotation).

    The upper arms are also turned 25 degrees about x and the forearms 20 degrees about y,
    so that the rotation order matters.

    ``channel_order`` overrides every joint's rotation order, e.g. ``"XYZ"``.
    """
    rig = _bvh_rig()
    children: dict[str, list[int]] = {}
    for i, (_, parent, _, _) in enumerate(rig):
        children.setdefault(parent, []).append(i)
    lines = ["HIERARCHY"]
    columns: list[tuple[str, str]] = []

    def emit(index: int, depth: int) -> None:
        name, parent, offset, order = rig[index]
        order = channel_order or order
        pad = "  " * depth
        lines.append(f"{pad}{'ROOT' if not parent else 'JOINT'} {name}")
        lines.append(f"{pad}{{")
        lines.append(f"{pad}  OFFSET {offset[0]:.4f} {offset[1]:.4f} {offset[2]:.4f}")
        rotations = [f"{axis}rotation" for axis in order]
        channels = ["Xposition", "Yposition", "Zposition", *rotations] if not parent else rotations
        lines.append(f"{pad}  CHANNELS {len(channels)} {' '.join(channels)}")
        columns.extend((name, c) for c in channels)
        kids = children.get(name, [])
        for child in kids:
            emit(child, depth + 1)
        if not kids:
            lines.append(f"{pad}  End Site")
            lines.append(f"{pad}  {{")
            lines.append(f"{pad}    OFFSET 0.0000 2.0000 0.0000")
            lines.append(f"{pad}  }}")
        lines.append(f"{pad}}}")

    emit(0, 0)
    lines += ["MOTION", f"Frames: {n_frames}", "Frame Time: 0.0333333"]
    for i in range(n_frames):
        swing = 60.0 * np.sin(2 * np.pi * i / 30.0)
        values = []
        for name, channel in columns:
            value = 0.0
            if name == "Hips" and channel == "Yposition":
                value = 95.0
            if name in ("LeftArm", "RightArm") and channel == "Zrotation":
                value = swing if name == "LeftArm" else -swing
            if name in ("LeftArm", "RightArm") and channel == "Xrotation":
                value = 25.0
            if name in ("LeftForeArm", "RightForeArm") and channel == "Yrotation":
                value = 20.0
            values.append(f"{value:.4f}")
        lines.append(" ".join(values))
    return "\n".join(lines) + "\n"


def write_bvh(path: Path, n_frames: int = 40, *, channel_order: str | None = None) -> Path:
    """Write `bvh_text` to ``path``."""
    path.write_text(bvh_text(n_frames, channel_order=channel_order))
    return path


def write_c3d(path: Path, n_frames: int = 50, *, rename: dict[str, str] | None = None) -> Path:
    """A C3D file of Plug-in Gait upper-body markers in millimetres (needs ``c3d``).

    ``rename`` gives markers a lab's own names, e.g. ``{"LWRA": "WristL"}``.
    """
    import c3d  # type: ignore[import-untyped, unused-ignore]

    labels = ["LSHO", "RSHO", "LELB", "RELB", "LWRA", "RWRA", "LFIN", "RFIN", "C7", "LASI", "RASI"]
    t = np.arange(n_frames) / 100.0
    writer = c3d.Writer(point_rate=100.0, point_units="mm  ")
    frames = []
    for i in range(n_frames):
        wave = 100.0 * np.sin(2 * np.pi * t[i])
        xyz = {
            "LSHO": (200, 0, 1400), "RSHO": (-200, 0, 1400), "LELB": (450, 0, 1400),
            "RELB": (-450, 0, 1400), "LWRA": (700, 0, 1400 + wave), "RWRA": (-700, 0, 1400 - wave),
            "LFIN": (780, 0, 1400 + wave), "RFIN": (-780, 0, 1400 - wave), "C7": (0, -50, 1450),
            "LASI": (120, 50, 950), "RASI": (-120, 50, 950),
        }  # fmt: skip
        points = np.zeros((len(labels), 5), dtype=np.float32)
        for k, label in enumerate(labels):
            points[k, :3] = xyz[label]
        if i == 7:
            points[4, 3] = -1.0  # LWRA not seen in frame 7
            points[4, :3] = 0.0
        frames.append((points, np.zeros((0, 0), dtype=np.float32)))
    writer.add_frames(frames)
    writer.set_point_labels([(rename or {}).get(label, label) for label in labels])
    with path.open("wb") as handle, warnings.catch_warnings():
        warnings.simplefilter("ignore")  # c3d warns that the file has no analog channels
        writer.write(handle)
    return path


def main(argv: list[str]) -> int:
    """Write one sample of each fixture into the folder given on the command line."""
    folder = Path(argv[1] if len(argv) > 1 else "tracking-fixtures")
    folder.mkdir(parents=True, exist_ok=True)
    write_kinect(folder)
    write_openpose_folder(folder / "openpose")
    write_openpose_file(folder / "openpose.json")
    write_mediapipe_csv(folder / "mediapipe_wide.csv")
    write_mediapipe_csv(folder / "mediapipe_long.csv", layout="long")
    write_mediapipe_json(folder / "mediapipe.json")
    write_bvh(folder / "rig.bvh")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv))
