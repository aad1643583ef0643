"""Exports of an imitation that a person can look at.

Joint angles as CSV and as BVH (for animation tools), and the torso's joint positions for
stick-figure plots.

BVH conventions: one BVH joint per revolute joint (a 3-DOF shoulder is three chained BVH
joints at one point, as in the simulation), one rotation channel each, degrees; lengths in
centimetres; axes as animation tools expect them, Y up: BVH X = robot y (left), BVH Y =
robot z (up), BVH Z = robot x (forward), a proper rotation of the robot frame.
"""

from __future__ import annotations

import io as _io
import os
from pathlib import Path
from typing import Any

import numpy as np

from ._fileio import write_atomic
from ._typing import FloatArray
from .actuation import Imitation, Torso

__all__ = ["joint_positions", "torso_bones", "write_bvh", "write_joint_csv"]

# robot axis index -> (BVH axis letter, BVH axis index)
_TO_BVH = {0: ("Z", 2), 1: ("X", 0), 2: ("Y", 1)}


def write_joint_csv(imitation: Imitation, path: str | os.PathLike[str]) -> Path:
    """Write ``time_s`` and the 20 joint angles (radians), one row per recorded step."""
    buffer = _io.StringIO()
    buffer.write(",".join(["time_s", *imitation.joint_names]) + "\n")
    table = np.column_stack([imitation.times, imitation.joint_angles])
    np.savetxt(buffer, table, delimiter=",", fmt="%.9g")
    return write_atomic(path, buffer.getvalue())


def _to_bvh(vector: Any) -> list[float]:
    v = [float(x) for x in vector]
    return [v[1], v[2], v[0]]


def _axis(axis: Any, name: str) -> tuple[str, float]:
    a = np.asarray(axis, dtype=float)
    k = int(np.argmax(np.abs(a)))
    if not np.isclose(abs(a[k]), 1.0):
        raise ValueError(f"joint {name}: BVH needs axis-aligned joints, got axis {a.tolist()}")
    letter, _ = _TO_BVH[k]
    return letter, float(np.sign(a[k]))


def write_bvh(
    imitation: Imitation, path: str | os.PathLike[str], *, torso: Torso | None = None
) -> Path:
    """Write the imitation as a BVH file: the torso's hierarchy and one frame per row.

    Parameters
    ----------
    imitation : Imitation
        The result of :func:`primimit.actuate`.
    path : path
        Output file (written atomically).
    torso : Torso, optional
        The robot that produced it (for its segment lengths); a default torso otherwise.
    """
    robot = torso if torso is not None else Torso()
    skeleton = robot._sim.skeleton()
    joints = skeleton["joints"]
    children: dict[int, list[int]] = {i: [] for i in range(-1, len(joints))}
    for i, j in enumerate(joints):
        children[int(j["parent"])].append(i)
    signs = []
    lines = [
        "HIERARCHY",
        "ROOT pelvis",
        "{",
        "\tOFFSET 0.0 0.0 0.0",
        "\tCHANNELS 3 Xposition Yposition Zposition",
    ]

    def emit(i: int, depth: int) -> None:
        j = joints[i]
        tab = "\t" * depth
        letter, sign = _axis(j["axis"], j["name"])
        signs.append(sign)
        offset = " ".join(f"{100 * x:.6f}" for x in _to_bvh(j["offset"]))
        lines.extend(
            [
                f"{tab}JOINT {j['name']}",
                f"{tab}{{",
                f"{tab}\tOFFSET {offset}",
                f"{tab}\tCHANNELS 1 {letter}rotation",
            ]
        )
        if children[i]:
            for c in children[i]:
                emit(c, depth + 1)
        else:
            side = "left" if j["name"].startswith("left") else "right"
            tip = skeleton.get(f"hand_point_{side}") if "wrist" in j["name"] else [0, 0, 0.2]
            end = " ".join(f"{100 * x:.6f}" for x in _to_bvh(tip))
            lines.extend(
                [f"{tab}\tEnd Site", f"{tab}\t{{", f"{tab}\t\tOFFSET {end}", f"{tab}\t}}"]
            )
        lines.append(f"{tab}}}")

    for root_child in children[-1]:
        emit(root_child, 1)
    lines.append("}")
    order = []

    def walk(i: int) -> None:
        order.append(i)
        for c in children[i]:
            walk(c)

    for root_child in children[-1]:
        walk(root_child)
    degrees = np.degrees(imitation.joint_angles[:, order]) * np.asarray(signs)
    # One BVH frame per via-point frame, 1 / fps apart. The recorded times fall on the
    # physics clock (1 ms): at 30 fps their steps are 0.033 or 0.034 s, and their median
    # (0.033) made the BVH play 1 % fast.
    frame_time = 1.0 / imitation.fps
    lines.extend(["MOTION", f"Frames: {len(imitation.times)}", f"Frame Time: {frame_time:.6f}"])
    buffer = _io.StringIO()
    buffer.write("\n".join(lines) + "\n")
    table = np.column_stack([np.zeros((len(degrees), 3)), degrees])
    np.savetxt(buffer, table, delimiter=" ", fmt="%.6f")
    return write_atomic(path, buffer.getvalue())


def _rotation(axis: FloatArray, angles: FloatArray) -> FloatArray:
    """Rodrigues: ``(n, 3, 3)`` rotations by ``angles`` about the unit ``axis``."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    s, c = np.sin(angles)[:, None, None], np.cos(angles)[:, None, None]
    rotations: FloatArray = np.eye(3) + s * k + (1 - c) * (k @ k)
    return rotations


def joint_positions(imitation: Imitation, *, torso: Torso | None = None) -> FloatArray:
    """Forward kinematics of every recorded row: ``(n, 21, 3)`` points in the robot frame.

    Point 0 is the waist origin, point ``i + 1`` the origin of joint ``i`` (in
    ``Torso.joint_names`` order); the hands' control points are appended as the last two.
    """
    robot = torso if torso is not None else Torso()
    skeleton = robot._sim.skeleton()
    joints = skeleton["joints"]
    n = len(imitation.times)
    rot = np.zeros((len(joints), n, 3, 3))
    pos = np.zeros((len(joints), n, 3))
    for i, j in enumerate(joints):
        parent = int(j["parent"])
        base_r = np.broadcast_to(np.eye(3), (n, 3, 3)) if parent < 0 else rot[parent]
        base_p = np.zeros((n, 3)) if parent < 0 else pos[parent]
        pos[i] = base_p + base_r @ np.asarray(j["offset"])
        rot[i] = base_r @ _rotation(np.asarray(j["axis"]), imitation.joint_angles[:, i])
    hands = []
    for side, last in (("left", 12), ("right", 19)):
        hands.append(pos[last] + rot[last] @ np.asarray(skeleton[f"hand_point_{side}"]))
    points: FloatArray = np.concatenate(
        [np.zeros((n, 1, 3)), pos.transpose(1, 0, 2), np.stack(hands, axis=1)], axis=1
    )
    return points


def torso_bones(torso: Torso | None = None) -> list[tuple[int, int]]:
    """Pairs of point indices of :func:`joint_positions` that are joined by a segment."""
    robot = torso if torso is not None else Torso()
    joints = robot._sim.skeleton()["joints"]
    names = [j["name"] for j in joints]
    neck = names.index("neck_yaw") + 1
    # the clavicles: draw each shoulder from the neck's base, not from the waist it hangs on
    bones = [
        (neck if j["name"].endswith("shoulder_abduction") else int(j["parent"]) + 1, i + 1)
        for i, j in enumerate(joints)
    ]
    n = len(joints)
    return [*bones, (13, n + 1), (20, n + 2)]  # wrist_deviation links to the hand points
