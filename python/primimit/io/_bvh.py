"""BVH motion capture: the hierarchy is parsed and forward kinematics gives joint positions.

A BVH file has a ``HIERARCHY`` (a tree of joints, each with an ``OFFSET`` from its parent and
a list of ``CHANNELS``) and a ``MOTION`` section (``Frames:``, ``Frame Time:``, then one line
of channel values per frame). Forward kinematics, per joint ``j`` with parent ``p``::

    R_j = R_p @ R_local(j),     x_j = x_p + R_p @ (offset_j + t_local(j))

where ``t_local`` holds the joint's position channels (zero if it has none) and
``R_local`` is the product of its rotation channels *in the order they are listed*: for
``CHANNELS 3 Zrotation Xrotation Yrotation``, ``R_local = Rz(z) @ Rx(x) @ Ry(y)``, angles
in degrees in the file and radians here. Any order of the six channel kinds is accepted.
``End Site`` blocks become joints named ``<parent>_end``.

Positions come out in metres (``length_unit`` converts the file's unit; by default it is
guessed from the skeleton's arms, or its height) in the file's own axes, which for BVH are
right-handed with y up. Attention builds a body frame from the joints, so the axes need no
convention.
"""

from __future__ import annotations

import os
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._common import limits as _limits
from .._common.arrays import FloatArray
from .._common.validate import check_positive
from ..errors import ParameterError, PrimimitWarning
from ._common import check_values, estimate_fps, fail, finish, read_lines
from ._joints import resolve_joints
from ._model import Tracking

__all__ = ["LENGTH_UNITS", "read_bvh"]

LENGTH_UNITS = {"m": 1.0, "dm": 0.1, "cm": 0.01, "mm": 0.001, "in": 0.0254, "ft": 0.3048}
"""Length units a BVH file may be in, in metres per unit."""

_CHANNELS = ("xposition", "yposition", "zposition", "xrotation", "yrotation", "zrotation")


@dataclass
class _Joint:
    name: str
    parent: int
    offset: FloatArray
    channels: list[str] = field(default_factory=list)
    first_channel: int = 0


class _Tokens:
    """Whitespace tokens of the hierarchy, each with its line number."""

    def __init__(self, lines: list[str], path: Path) -> None:
        self.items: list[tuple[str, int]] = []
        for number, line in enumerate(lines, start=1):
            self.items.extend((token, number) for token in line.split())
        self.position = 0
        self.path = path

    def line(self) -> int:
        if self.position < len(self.items):
            return self.items[self.position][1]
        return self.items[-1][1] if self.items else 1

    def next(self, what: str) -> str:
        if self.position >= len(self.items):
            raise fail(
                f"unexpected end of file, expected {what}", self.path, f"line {self.line()}"
            )
        token = self.items[self.position][0]
        self.position += 1
        return token

    def expect(self, word: str) -> None:
        line = self.line()
        token = self.next(repr(word))
        if token.upper() != word.upper():
            raise fail(f"expected {word!r}, got {token[:30]!r}", self.path, f"line {line}")

    def number(self, what: str) -> float:
        line = self.line()
        token = self.next(what)
        try:
            value = float(token)
        except ValueError:
            raise fail(f"expected {what}, got {token[:30]!r}", self.path, f"line {line}") from None
        if not np.isfinite(value):
            raise fail(f"expected a finite {what}, got {token[:30]!r}", self.path, f"line {line}")
        return value


def _parse_joint(
    tokens: _Tokens, joints: list[_Joint], name: str, parent: int, depth: int, n_channels: int
) -> int:
    """Parse one ``{ ... }`` joint block; return the running channel count."""
    path = tokens.path
    if depth > _limits.DEPTH or len(joints) >= _limits.JOINTS:
        raise fail(
            f"hierarchy too deep or too large: expected at most {_limits.JOINTS} joints nested "
            f"at most {_limits.DEPTH} deep",
            path,
            f"line {tokens.line()}",
        )
    tokens.expect("{")
    tokens.expect("OFFSET")
    offset = np.array([tokens.number("an OFFSET value") for _ in range(3)])
    index = len(joints)
    joint = _Joint(name, parent, offset, first_channel=n_channels)
    joints.append(joint)
    while True:
        line = tokens.line()
        word = tokens.next("CHANNELS, JOINT, End Site or '}'")
        upper = word.upper()
        if upper == "}":
            return n_channels
        if upper == "CHANNELS":
            count_text = tokens.next("the channel count")
            if not count_text.isdigit() or int(count_text) > 6:
                raise fail(
                    f"expected a channel count 0-6, got {count_text[:20]!r}", path, f"line {line}"
                )
            for _ in range(int(count_text)):
                channel_line = tokens.line()
                channel = tokens.next("a channel name")
                if channel.lower() not in _CHANNELS:
                    raise fail(
                        f"unknown channel {channel[:30]!r}, expected one of "
                        "Xposition Yposition Zposition Xrotation Yrotation Zrotation",
                        path,
                        f"line {channel_line}",
                    )
                if channel.lower() in joint.channels:
                    raise fail(f"channel {channel!r} repeated", path, f"line {channel_line}")
                joint.channels.append(channel.lower())
            n_channels += len(joint.channels)
        elif upper == "JOINT":
            child = tokens.next("a joint name")
            n_channels = _parse_joint(tokens, joints, child, index, depth + 1, n_channels)
        elif upper == "END":
            tokens.expect("Site")
            tokens.expect("{")
            tokens.expect("OFFSET")
            end_offset = np.array([tokens.number("an OFFSET value") for _ in range(3)])
            tokens.expect("}")
            joints.append(_Joint(f"{name}_end", index, end_offset, first_channel=n_channels))
        else:
            raise fail(
                f"expected CHANNELS, JOINT, End Site or '}}', got {word[:30]!r}",
                path,
                f"line {line}",
            )


def _hierarchy(lines: list[str], path: Path) -> list[_Joint]:
    # A joint's block takes a line or a few of some tens of characters; bounding the text
    # bounds the token list built from it (a token per two characters at worst).
    size = sum(len(line) for line in lines)
    if size > 1000 * _limits.JOINTS:
        raise fail(
            _limits.too_large("HIERARCHY too large", size, 1000 * _limits.JOINTS, "characters"),
            path,
            "the HIERARCHY",
        )
    tokens = _Tokens(lines, path)
    tokens.expect("HIERARCHY")
    joints: list[_Joint] = []
    n_channels = 0
    while tokens.position < len(tokens.items):
        line = tokens.line()
        word = tokens.next("ROOT")
        if word.upper() != "ROOT":
            raise fail(f"expected ROOT, got {word[:30]!r}", path, f"line {line}")
        name = tokens.next("the root's name")
        n_channels = _parse_joint(tokens, joints, name, -1, 0, n_channels)
    if not joints:
        raise fail("expected a ROOT joint in the HIERARCHY", path, "line 1")
    names = [j.name for j in joints]
    if len(set(names)) != len(names):
        repeated = next(n for n in names if names.count(n) > 1)
        raise fail(f"joint name {repeated!r} used twice", path, "the HIERARCHY")
    return joints


def _rotation(axis: str, angle: FloatArray) -> FloatArray:
    """Rotation matrices of shape (n, 3, 3) about ``axis`` by ``angle`` radians."""
    c, s = np.cos(angle), np.sin(angle)
    one, zero = np.ones_like(angle), np.zeros_like(angle)
    if axis == "x":
        rows = [[one, zero, zero], [zero, c, -s], [zero, s, c]]
    elif axis == "y":
        rows = [[c, zero, s], [zero, one, zero], [-s, zero, c]]
    else:
        rows = [[c, -s, zero], [s, c, zero], [zero, zero, one]]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def forward_kinematics(joints: list[_Joint], motion: FloatArray) -> FloatArray:
    """Joint positions (n_frames, n_joints, 3) in file units from channel values."""
    n = len(motion)
    positions = np.zeros((n, len(joints), 3))
    rotations = np.zeros((n, len(joints), 3, 3))
    for j, joint in enumerate(joints):
        local_t = np.broadcast_to(joint.offset, (n, 3)).copy()
        local_r = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
        for k, channel in enumerate(joint.channels):
            values = motion[:, joint.first_channel + k]
            axis = channel[0]
            if channel.endswith("position"):
                local_t[:, "xyz".index(axis)] += values
            else:
                local_r = local_r @ _rotation(axis, np.radians(values))
        if joint.parent < 0:
            positions[:, j], rotations[:, j] = local_t, local_r
        else:
            parent_r = rotations[:, joint.parent]
            positions[:, j] = positions[:, joint.parent] + np.einsum(
                "nij,nj->ni", parent_r, local_t
            )
            rotations[:, j] = parent_r @ local_r
    return positions


def _arm_length(joints: list[_Joint], rest: FloatArray) -> float:
    """The rest pose's median shoulder-to-wrist distance in file units (0 without arms)."""
    names = [j.name for j in joints]
    roles = resolve_joints(names, "bvh")
    lengths = [
        float(
            np.linalg.norm(
                rest[names.index(roles[f"{s}_wrist"])] - rest[names.index(roles[f"{s}_shoulder"])]
            )
        )
        for s in ("left", "right")
        if f"{s}_shoulder" in roles and f"{s}_wrist" in roles
    ]
    return float(np.median(lengths)) if lengths else 0.0


def _guess_unit(joints: list[_Joint], path: Path) -> float:
    """Metres per file unit, from the rest pose's arms or, without arms, its height.

    The arm (shoulder to wrist, about 0.58 m for an adult: 0.332 of stature, Winter 2009)
    comes first because upper-body rigs, the simulated torso's own BVH among them, are far
    shorter than a person is tall: 82 cm of torso read as 2.1 m in inches.
    """
    rest = forward_kinematics(joints, np.zeros((1, sum(len(j.channels) for j in joints))))[0]
    arm = _arm_length(joints, rest)
    if arm > 0:
        size, expected, what = arm, 0.58, "arm"
    else:
        size, expected, what = float((rest.max(axis=0) - rest.min(axis=0)).max()), 1.7, "height"
    if size <= 0:
        return 1.0
    ratios = {unit: abs(np.log(size * scale / expected)) for unit, scale in LENGTH_UNITS.items()}
    unit = min(ratios, key=lambda u: ratios[u])
    if ratios[unit] > np.log(1.6):
        warnings.warn(
            f"length_unit: cannot tell the BVH's unit from its skeleton ({what} {size:.3g} "
            f"units), assuming {unit}; pass length_unit= to set it: {os.fspath(path)}",
            PrimimitWarning,
            stacklevel=2,
        )
    return LENGTH_UNITS[unit]


def _motion(
    lines: list[str], start: int, n_channels: int, path: Path
) -> tuple[FloatArray, float, list[int]]:
    """Parse ``Frames:``, ``Frame Time:`` and the frame rows after the MOTION line."""
    rest = [(i + 1, line.strip()) for i, line in enumerate(lines[start:], start=start)]
    rest = [(n, text) for n, text in rest if text]
    if len(rest) < 2:
        raise fail(
            "truncated MOTION section, expected 'Frames:' and 'Frame Time:'", path, f"line {start}"
        )
    (frames_line, frames_text), (time_line, time_text) = rest[0], rest[1]
    key, _, value = frames_text.partition(":")
    # ASCII digits only: str.isdigit() also accepts "²", which int() then refuses.
    if key.strip().lower() != "frames" or not re.fullmatch(r"[0-9]+", value.strip()):
        raise fail(
            f"expected 'Frames: <count>', got {frames_text[:40]!r}", path, f"line {frames_line}"
        )
    n_frames = int(value.strip())
    key, _, value = time_text.partition(":")
    try:
        frame_time = float(value)
    except ValueError:
        frame_time = float("nan")
    if key.strip().lower() != "frame time" or not (np.isfinite(frame_time) and frame_time > 0):
        raise fail(
            f"expected 'Frame Time: <seconds>', got {time_text[:40]!r}", path, f"line {time_line}"
        )
    # The clock (frame k at k * Frame Time) and its rate must stay finite: 1e308 s per
    # frame, or 5e-324, was refused later by `Tracking`, naming no file.
    if not (np.isfinite(frame_time * min(n_frames, 2**53)) and np.isfinite(1.0 / frame_time)):
        raise fail(
            f"expected a Frame Time whose {n_frames} frame times and rate are finite, got "
            f"{frame_time!r}",
            path,
            f"line {time_line}",
        )
    rows = rest[2:]
    if n_frames == 0:
        raise fail("expected at least one frame, got 'Frames: 0'", path, f"line {frames_line}")
    if len(rows) < n_frames:
        where = f"line {rows[-1][0] + 1 if rows else time_line + 1}"
        raise fail(
            f"truncated file: 'Frames: {n_frames}' but {len(rows)} frame lines", path, where
        )
    if len(rows) > n_frames:
        raise fail(
            f"expected {n_frames} frame lines as 'Frames:' says, got more",
            path,
            f"line {rows[n_frames][0]}",
        )
    check_values(n_frames * n_channels, path)
    numbers = [n for n, _ in rows]
    try:
        motion = np.loadtxt([text for _, text in rows], dtype=np.float64, ndmin=2, comments=None)
    except ValueError:
        motion = np.empty((0, 0))
    if motion.shape != (n_frames, n_channels) or not np.isfinite(motion).all():
        for number, text in rows:
            tokens = text.split()
            if len(tokens) != n_channels:
                raise fail(
                    f"expected {n_channels} channel values, got {len(tokens)}",
                    path,
                    f"line {number}",
                )
            for token in tokens:
                try:
                    ok = np.isfinite(float(token))
                except ValueError:
                    ok = False
                if not ok:
                    raise fail(
                        f"expected a finite number, got {token[:20]!r}", path, f"line {number}"
                    )
        raise fail("cannot parse the frame lines", path)
    return motion, frame_time, numbers


def read_bvh(
    path: str | os.PathLike[str],
    *,
    length_unit: str | float | None = None,
    require_hands: bool = True,
) -> Tracking:
    """Read a BVH file and compute joint positions by forward kinematics.

    Parameters
    ----------
    path : str or path-like
        The ``.bvh`` file.
    length_unit : str or float, optional
        The file's length unit: one of `LENGTH_UNITS` (``"cm"``, ``"in"``, ...) or metres per
        unit. By default it is guessed from the rest pose's shoulder-to-wrist length (about
        0.58 m), or from the skeleton's height (about 1.7 m) if it has no arms; a warning
        says when no unit gives a human size.
    require_hands : bool
        Refuse a skeleton without wrist or hand joints (default True).

    Returns
    -------
    Tracking
        Every joint and end site, metres, the file's axes (normally y up).

    Raises
    ------
    TrackingFormatError
        A malformed hierarchy, an unknown channel, a truncated MOTION section or a
        non-number; the message names the file and line.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> text = '''HIERARCHY
    ... ROOT Hips
    ... {
    ...   OFFSET 0 0 0
    ...   CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
    ...   JOINT LeftHand
    ...   { OFFSET 10 0 0 CHANNELS 3 Zrotation Xrotation Yrotation End Site { OFFSET 5 0 0 } }
    ...   JOINT RightHand
    ...   { OFFSET -10 0 0 CHANNELS 3 Zrotation Xrotation Yrotation End Site { OFFSET -5 0 0 } }
    ... }
    ... MOTION
    ... Frames: 1
    ... Frame Time: 0.033333
    ... 0 100 0 90 0 0 0 0 0 0 0 0
    ... '''
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tiny.bvh"
    >>> _ = path.write_text(text)
    >>> rec = read_bvh(path, length_unit="cm")
    >>> rec.joint_names
    ('Hips', 'LeftHand', 'LeftHand_end', 'RightHand', 'RightHand_end')
    >>> rec.joint("LeftHand")[0].round(3).tolist()  # the root is turned 90 degrees about z
    [0.0, 1.1, 0.0]
    """
    path = Path(path)
    lines = read_lines(path)
    motion_line = next(
        (i for i, line in enumerate(lines) if line.strip().upper() == "MOTION"), None
    )
    if not lines or lines[0].strip().upper() != "HIERARCHY":
        raise fail("expected a BVH file starting with 'HIERARCHY'", path, "line 1")
    if motion_line is None:
        raise fail("truncated file: no MOTION section", path, f"line {len(lines)}")
    joints = _hierarchy(lines[:motion_line], path)
    n_channels = sum(len(j.channels) for j in joints)
    if n_channels == 0:
        raise fail("expected channels in the HIERARCHY, got none", path, "the HIERARCHY")
    motion, frame_time, _ = _motion(lines, motion_line + 1, n_channels, path)
    if length_unit is None:
        scale = _guess_unit(joints, path)
    elif isinstance(length_unit, str):
        if length_unit not in LENGTH_UNITS:
            raise ParameterError(
                f"length_unit: expected one of {list(LENGTH_UNITS)}, got {length_unit!r}"
            )
        scale = LENGTH_UNITS[length_unit]
    else:
        scale = check_positive(length_unit, "length_unit")
    # Forward kinematics holds a position and a rotation (12 values) per joint and frame:
    # joints without channels cost as much as any (the channel count does not bound it).
    check_values(len(motion) * len(joints) * 12, path, "the MOTION section")
    with np.errstate(over="ignore"):
        positions = forward_kinematics(joints, motion) * scale
    if not np.isfinite(positions).all():  # file units times length_unit past 1.8e308 m
        raise ParameterError(
            f"length_unit: expected a unit that keeps positions finite, got {scale!r} "
            f"metres per unit: {os.fspath(path)}"
        )
    times = np.arange(len(motion), dtype=np.float64) * np.float64(frame_time)
    tracking = Tracking(
        positions=positions,
        timestamps_s=times,
        fps=estimate_fps(times) if len(times) > 1 else 1.0 / frame_time,
        joint_names=tuple(j.name for j in joints),
        units="m",
        source=os.fspath(path),
        format="bvh",
    )
    return finish(tracking, path, require_hands=require_hands, joints_where="the HIERARCHY")
