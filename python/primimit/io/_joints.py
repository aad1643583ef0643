"""Which joint of a recording plays which body role (shoulder, elbow, wrist, hand, ...).

Each format names joints its own way. `resolve_joints` maps a recording's names to the roles
attention needs, from an exact table for formats with a fixed skeleton (Kinect, OpenPose,
MediaPipe) and from name patterns for the rest (BVH, C3D, plain tables, the synthetic
performer); a user mapping overrides either.

BVH rigs name the clavicle ``LeftShoulder`` and the upper arm ``LeftArm``: the shoulder
*joint* is then ``LeftArm``, the elbow ``LeftForeArm`` and the wrist ``LeftHand``. The
patterns below prefer that reading whenever a forearm joint exists.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence

from ..errors import ParameterError

__all__ = ["DEFAULT_JOINTS", "ROLES", "resolve_joints"]

ROLES = (
    "left_shoulder",
    "right_shoulder",
    "left_elbow",
    "right_elbow",
    "left_wrist",
    "right_wrist",
    "left_hand",
    "right_hand",
    "neck",
    "head",
    "hip_centre",
    "left_hip",
    "right_hip",
)
"""The body roles a joint can play; attention uses the shoulders, elbows, wrists and hands."""

_KINECT = {
    "left_shoulder": "SHOULDER_LEFT",
    "right_shoulder": "SHOULDER_RIGHT",
    "left_elbow": "ELBOW_LEFT",
    "right_elbow": "ELBOW_RIGHT",
    "left_wrist": "WRIST_LEFT",
    "right_wrist": "WRIST_RIGHT",
    "left_hand": "HAND_LEFT",
    "right_hand": "HAND_RIGHT",
    "neck": "SHOULDER_CENTER",
    "head": "HEAD",
    "hip_centre": "HIP_CENTER",
    "left_hip": "HIP_LEFT",
    "right_hip": "HIP_RIGHT",
}
_OPENPOSE = {
    "left_shoulder": "LShoulder",
    "right_shoulder": "RShoulder",
    "left_elbow": "LElbow",
    "right_elbow": "RElbow",
    "left_wrist": "LWrist",
    "right_wrist": "RWrist",
    "neck": "Neck",
    "head": "Nose",
    "hip_centre": "MidHip",
    "left_hip": "LHip",
    "right_hip": "RHip",
}
_MEDIAPIPE = {
    "left_shoulder": "LEFT_SHOULDER",
    "right_shoulder": "RIGHT_SHOULDER",
    "left_elbow": "LEFT_ELBOW",
    "right_elbow": "RIGHT_ELBOW",
    "left_wrist": "LEFT_WRIST",
    "right_wrist": "RIGHT_WRIST",
    "head": "NOSE",
    "left_hip": "LEFT_HIP",
    "right_hip": "RIGHT_HIP",
}

# The simulated torso's own BVH (`primimit.export.write_bvh`, e.g. `primimit imitate`'s
# torso.bvh): a 3-DOF joint is three BVH joints at one point, named after the robot's
# degrees of freedom; the wrist chain's end site is the hand point the controller tracks.
_TORSO = {
    "left_shoulder": "left_shoulder_abduction",
    "right_shoulder": "right_shoulder_abduction",
    "left_elbow": "left_elbow_flexion",
    "right_elbow": "right_elbow_flexion",
    "left_wrist": "left_wrist_pronation",
    "right_wrist": "right_wrist_pronation",
    "left_hand": "left_wrist_deviation_end",
    "right_hand": "right_wrist_deviation_end",
    "neck": "neck_yaw",
    "head": "neck_roll_end",
    "hip_centre": "pelvis",
}

DEFAULT_JOINTS: Mapping[str, Mapping[str, str]] = {
    "kinect": _KINECT,
    "openpose": _OPENPOSE,
    "mediapipe": _MEDIAPIPE,
    "video": _MEDIAPIPE,
}
"""Exact role -> joint-name tables for the formats with a fixed skeleton.

MediaPipe's hand landmarks (index, pinky, thumb) are less stable than its wrist, so the
MediaPipe table maps no ``*_hand`` role and attention falls back to the wrist.
"""

# Name patterns, tried in order on names lower-cased with everything but letters and digits
# removed (and any "namespace:" prefix, as in Mixamo's "mixamorig:LeftArm", dropped).
# "{s}" is a side word: left/l or right/r, before or after the part.
_PATTERNS: Mapping[str, tuple[str, ...]] = {
    "shoulder": ("upperarm", "humerus", "arm", "shoulder", "sho"),
    "elbow": ("elbow", "forearm", "lowerarm", "radius", "elb"),
    "wrist": ("wrist", "wra"),
    "hand": ("hand", "fin", "handtip"),
    "hip": ("hip", "upleg", "thigh", "femur", "asi"),
}
_CENTRE_PATTERNS: Mapping[str, tuple[str, ...]] = {
    "neck": ("shouldercenter", "shouldercentre", "spineshoulder", "neck", "thorax", "c7", "clav"),
    "head": ("head", "nose", "headtop"),
    "hip_centre": ("hipcenter", "hipcentre", "midhip", "spinebase", "hips", "pelvis", "root"),
}
_SIDES = {"left": ("left", "l"), "right": ("right", "r")}


def _normalize(name: str) -> str:
    return re.sub(r"[^a-z0-9]", "", name.rsplit(":", 1)[-1].lower())


def _find(normalized: Mapping[str, str], side: str, parts: Sequence[str]) -> str | None:
    for part in parts:
        for word in _SIDES[side]:
            for key in (word + part, part + word):
                if key in normalized:
                    return normalized[key]
    return None


def _guess(joint_names: Sequence[str]) -> dict[str, str]:
    normalized: dict[str, str] = {}
    for name in joint_names:
        normalized.setdefault(_normalize(name), name)
    roles: dict[str, str] = {}
    for side in ("left", "right"):
        # A BVH-style arm (LeftArm / LeftForeArm / LeftHand) puts the wrist at "hand".
        bvh_arm = _find(normalized, side, ("forearm", "lowerarm", "radius")) is not None
        shoulder_parts = _PATTERNS["shoulder"] if bvh_arm else ("shoulder", "sho")
        found = {
            "shoulder": _find(normalized, side, shoulder_parts),
            "elbow": _find(normalized, side, _PATTERNS["elbow"]),
            "wrist": _find(normalized, side, _PATTERNS["wrist"]),
            "hand": _find(normalized, side, _PATTERNS["hand"]),
            "hip": _find(normalized, side, _PATTERNS["hip"]),
        }
        if bvh_arm and found["wrist"] is None and found["hand"] is not None:
            found["wrist"] = found["hand"]
            found["hand"] = None
        for part, joint in found.items():
            if joint is not None:
                roles[f"{side}_{part}"] = joint
    for role, parts in _CENTRE_PATTERNS.items():
        for part in parts:
            if part in normalized:
                roles[role] = normalized[part]
                break
    return roles


def resolve_joints(
    joint_names: Sequence[str],
    format: str,
    overrides: Mapping[str, str] | None = None,
) -> dict[str, str]:
    """Map body roles to the joint names of a recording.

    Parameters
    ----------
    joint_names : sequence of str
        The recording's joint names.
    format : str
        The recording's format (``Tracking.format``); formats in `DEFAULT_JOINTS` use their
        exact table, others are matched by name patterns (``LeftArm``, ``l_wrist``,
        ``WRIST_LEFT``, ``LSHO``, ...).
    overrides : mapping of str to str, optional
        Role -> joint name entries that replace the defaults (see `ROLES`).

    Returns
    -------
    dict of str to str
        Role -> joint name, only for roles found in ``joint_names``.

    Raises
    ------
    ParameterError
        An override names an unknown role or a joint the recording does not have.

    Examples
    --------
    >>> resolve_joints(["LeftArm", "LeftForeArm", "LeftHand"], "bvh")
    {'left_shoulder': 'LeftArm', 'left_elbow': 'LeftForeArm', 'left_wrist': 'LeftHand'}
    >>> resolve_joints(["LWrist", "RWrist"], "openpose", {"left_hand": "LWrist"})
    {'left_wrist': 'LWrist', 'right_wrist': 'RWrist', 'left_hand': 'LWrist'}
    """
    names = set(joint_names)
    table = DEFAULT_JOINTS.get(format)
    if table is None and {_TORSO["left_shoulder"], _TORSO["right_wrist"]} <= names:
        table = _TORSO  # the torso's names match no pattern (its wrist is "*_pronation")
    if table is not None:
        roles = {role: name for role, name in table.items() if name in names}
    else:
        roles = _guess(joint_names)
    for role, name in (overrides or {}).items():
        if role not in ROLES:
            raise ParameterError(f"joints: expected roles among {list(ROLES)}, got {role!r}")
        if name not in names:
            raise ParameterError(
                f"joints: expected joint names among {sorted(names)}, got {name!r} for {role}"
            )
        roles[role] = name
    return roles
