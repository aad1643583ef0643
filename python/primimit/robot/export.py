"""Exports of an imitation that a person can look at.

Joint angles as CSV and as BVH (for animation tools), the torso's joint positions for
stick-figure plots, and how far its upper arms pointed from the performer's.

BVH conventions: one BVH joint per revolute joint (a 3-DOF shoulder is three chained BVH
joints at one point, as in the simulation), one rotation channel each, degrees; lengths in
centimetres; axes as animation tools expect them, Y up: BVH X = robot y (left), BVH Y =
robot z (up), BVH Z = robot x (forward), a proper rotation of the robot frame.
"""

from __future__ import annotations

import io as _io
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .._common.arrays import ArrayLike, FloatArray
from .._common.fileio import write_atomic
from .._common.validate import as_float_array
from ..errors import ShapeError
from .actuation import Imitation, Torso

__all__ = ["joint_positions", "torso_bones", "upper_arm_error", "write_bvh", "write_joint_csv"]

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
    with robot._claim() as sim:  # a read: waits for a rollout in another thread
        skeleton = sim.skeleton()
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
    with robot._claim() as sim:  # a read: waits for a rollout in another thread
        skeleton = sim.skeleton()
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


def upper_arm_error(
    imitation: Imitation, elbows: Mapping[str, ArrayLike], *, torso: Torso | None = None
) -> dict[str, float]:
    """How far each robot upper arm pointed from the performer's, degrees.

    Per arm, the median over the recorded rows of the angle between the robot's upper arm
    (its shoulder joint to its elbow joint, :func:`joint_positions`) and the direction from
    that shoulder to the performer's elbow in the robot frame (``elbows``, one row per
    via-point frame, e.g. through :func:`primimit.retarget`; NaN rows are skipped). The
    robot's proportions are not the performer's, so with the hands on their targets 0 is
    rarely reachable; the figure compares postures (the paper's against
    ``actuate(..., elbows=)``).

    Parameters
    ----------
    imitation : Imitation
        A result of :func:`primimit.actuate` recorded per frame.
    elbows : mapping with keys "left" and "right" of array_like of shape (n_frames, 3)
        The performer's elbows in the robot frame, at least as many rows as recorded.
    torso : Torso, optional
        The robot that produced it; a default torso otherwise.

    Returns
    -------
    dict of str to float
        ``{"left": degrees, "right": degrees}``; NaN for an arm with no finite row.

    Raises
    ------
    ShapeError
        An arm's elbows are not ``(n, 3)`` with at least the recorded rows.
    """
    robot = torso if torso is not None else Torso()
    points = joint_positions(imitation, torso=robot)
    n = points.shape[0]
    names = list(robot.joint_names)
    out = {}
    for arm in ("left", "right"):
        target = as_float_array(elbows[arm], f"elbows[{arm!r}]")
        if target.ndim != 2 or target.shape[1] != 3 or target.shape[0] < n:
            raise ShapeError(f"elbows[{arm!r}]: expected shape (n >= {n}, 3), got {target.shape}")
        shoulder = points[:, names.index(f"{arm}_shoulder_abduction") + 1]
        upper = points[:, names.index(f"{arm}_elbow_flexion") + 1] - shoulder
        wanted = target[:n] - shoulder
        cos = np.sum(upper * wanted, axis=1) / (
            np.linalg.norm(upper, axis=1) * np.linalg.norm(wanted, axis=1)
        )
        angles = np.degrees(np.arccos(np.clip(cos[np.isfinite(cos)], -1.0, 1.0)))
        out[arm] = float(np.median(angles)) if angles.size else float("nan")
    return out


def torso_bones(torso: Torso | None = None) -> list[tuple[int, int]]:
    """Pairs of point indices of :func:`joint_positions` that are joined by a segment."""
    robot = torso if torso is not None else Torso()
    with robot._claim() as sim:
        joints = sim.skeleton()["joints"]
    names = [j["name"] for j in joints]
    neck = names.index("neck_yaw") + 1
    # the clavicles: draw each shoulder from the neck's base, not from the waist it hangs on
    bones = [
        (neck if j["name"].endswith("shoulder_abduction") else int(j["parent"]) + 1, i + 1)
        for i, j in enumerate(joints)
    ]
    n = len(joints)
    return [*bones, (13, n + 1), (20, n + 2)]  # wrist_deviation links to the hand points
