"""How closely the robot's arms take the performer's pose, with and without elbow targets.

``primimit.actuate(..., elbows=...)`` holds, frame by frame, the arm pose that puts the hand
on its via-point and points the upper arm at the performer's retargeted elbow; without it
the paper's constant posture (upper arm out to the side) resolves the arm's redundancy.
For each input the robot (articulated engine) is driven along the retargeted input itself
both ways, and per arm this prints:

- *upper arm*: the median angle between the robot's upper arm (shoulder to elbow) and the
  retargeted performer's (robot shoulder to elbow target), degrees;
- *swivel*: the median angle between the robot's and the performer's elbow offsets from
  the shoulder-hand line (where round that line the elbow lies), degrees, over the frames
  at which the performer's arm is bent by at least ``BENT_DEG`` (a straight arm's offset
  is too short to have a direction), and the share of such frames;
- *hand RMS*: the robot hand against its own targets, cm; *clipped*: physics steps with a
  torque at its limit (both arms).

Inputs: the synthetic motions (seed 0, saved with ``Motion.save``) and any recordings given
(anything ``primimit imitate`` reads). Run:
``python tools/elbow_table.py FILE...``.
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np
import numpy.typing as npt

from primimit.actuation import Imitation, Torso, actuate
from primimit.export import joint_positions, upper_arm_error
from primimit.pipeline import Streams, streams_from_file
from primimit.retarget import RobotProportions, retarget

Array = npt.NDArray[np.float64]
ARMS = ("left", "right")
BENT_DEG = 30.0


def _unit(v: Array) -> Array:
    out: Array = v / np.linalg.norm(v, axis=1, keepdims=True)
    return out


def _angle(a: Array, b: Array) -> float:
    """Median angle between the rows of two direction arrays, degrees (NaN rows skipped)."""
    cos = np.clip((_unit(a) * _unit(b)).sum(axis=1), -1.0, 1.0)
    return float(np.nanmedian(np.degrees(np.arccos(cos))))


def pose_errors(
    imitation: Imitation, torso: Torso, elbow_targets: dict[str, Array], hands: dict[str, Array]
) -> dict[str, tuple[float, float, float]]:
    """Per arm: median upper-arm and swivel angles against the elbow targets, degrees, and
    the share of frames the swivel is taken over (the performer's arm, elbow target to
    hand target, bent by at least BENT_DEG)."""
    points = joint_positions(imitation, torso=torso)
    names = torso.joint_names
    upper = upper_arm_error(imitation, elbow_targets, torso=torso)
    out = {}
    for arm in ARMS:
        shoulder = points[:, names.index(f"{arm}_shoulder_abduction") + 1]
        elbow = points[:, names.index(f"{arm}_elbow_flexion") + 1]
        target = elbow_targets[arm][: len(elbow)]
        hand = hands[arm][: len(elbow)]
        axis = _unit(imitation.hand_positions[arm] - shoulder)
        cos = (_unit(shoulder - target) * _unit(hand - target)).sum(axis=1)
        bent = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))) <= 180.0 - BENT_DEG

        def offset(e: Array, axis: Array = axis, shoulder: Array = shoulder) -> Array:
            d = e - shoulder
            return d - (d * axis).sum(axis=1, keepdims=True) * axis

        out[arm] = (
            upper[arm],
            _angle(offset(elbow)[bent], offset(target)[bent]),
            float(np.mean(bent)),
        )
    return out


def rows(label: str, streams: Streams) -> list[str]:
    torso = Torso(engine="articulated")
    robot = RobotProportions.from_torso(torso)
    assert streams.performer is not None
    via = retarget(streams.endpoints, streams.performer, robot)
    targets = retarget(streams.elbows, streams.performer, robot)
    lines = []
    for follow in (False, True):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            imitation = actuate(
                via, fps=streams.fps, torso=torso, elbows=targets if follow else None
            )
        errors = pose_errors(imitation, torso, targets, via)
        upper = " / ".join(f"{errors[a][0]:.0f}" for a in ARMS)
        swivel = " / ".join(f"{errors[a][1]:.0f} ({100 * errors[a][2]:.0f} %)" for a in ARMS)
        hand = " / ".join(f"{100 * imitation.tracking_rms[a]:.2f}" for a in ARMS)
        how = "elbows" if follow else "paper posture"
        lines.append(
            f"| {label} | {how} | {upper} | {swivel} | {hand} | {imitation.clipped_steps} |"
        )
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="+")
    options = parser.parse_args()
    print(
        "| input | posture | upper arm (deg, L / R) | swivel, bent arm (deg (frames), L / R) "
        "| hand RMS (cm, L / R) | clipped |"
    )
    print("|---|---|---:|---:|---:|---:|")
    for path in options.files:
        streams = streams_from_file(path)
        if streams.performer is None or not streams.elbows:
            print(f"| {path} | skipped: no performer or no elbows | | | | |")
            continue
        for line in rows(path.rsplit("/", 1)[-1], streams):
            print(line, flush=True)


if __name__ == "__main__":
    main()
