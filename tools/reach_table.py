"""How much of a performance lands beyond the simulated torso's reach once retargeted
(docs/reconstruction.md, "Depth and reach"): the share of finite via-point frames farther
from the robot's shoulder than its workspace radius (``Torso.reach``, 0.95 arm lengths), and
the largest distance beyond it, for two ways of scaling the performer's arm:

- ``arm``: the robot's arm length over the performer's (the paper's ratio read literally;
  primimit before it mapped onto the reach), the hand plane ``depth_m`` ahead;
- ``reach``: ``primimit.retarget`` as it is, the performer's arm length onto the robot's
  reach in the hands' plane.

Rows: the synthetic performer's motions (seed 0, the input paths), any recordings given
(anything ``primimit imitate`` reads; frontal projection, input paths) and, where the data
is beside the repository, every MSRC-12 recording pooled. Run:
``python tools/reach_table.py [FILE ...] [--msrc DIR]``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import numpy.typing as npt

import primimit
from primimit.pipeline import streams_from_file
from primimit.retarget import PerformerProportions, RobotProportions, retarget

Array = npt.NDArray[np.float64]
Count = tuple[int, int, float]
"""Finite frames, frames beyond the reach, the largest distance beyond it (m)."""
DEFAULT_MSRC = Path(__file__).resolve().parents[2] / "shared" / "data" / "msrc12" / "data"
DEPTH_M = 0.1


def _arm_ratio(
    paths: dict[str, Array], body: PerformerProportions, robot: RobotProportions
) -> dict[str, Array]:
    """The hands scaled by robot arm length / performer arm length (image input)."""
    out = {}
    for arm, path in paths.items():
        u = (path - body.shoulders[arm]) * (robot.arm_length_m / body.arm_length[arm])
        offset = np.column_stack([np.full(len(u), DEPTH_M), u[:, 0], -u[:, 1]])
        out[arm] = robot.shoulders[arm] + offset
    return out


def _beyond(via: dict[str, Array], robot: RobotProportions, reach: float) -> Count:
    """Both arms' :data:`Count` against ``reach``."""
    n, over, worst = 0, 0, 0.0
    for arm, points in via.items():
        d = np.linalg.norm(points - robot.shoulders[arm], axis=1)
        d = d[np.isfinite(d)]
        n, over = n + d.size, over + int((d > reach).sum())
        worst = max(worst, float((d - reach).max(initial=0.0)))
    return n, over, worst


def _row(label: str, counts: dict[str, Count]) -> str:
    cells = [f"{100 * o / max(n, 1):.1f} % ({100 * w:.1f} cm)" for n, o, w in counts.values()]
    return f"| {label} | " + " | ".join(cells) + " |"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="*", type=Path)
    parser.add_argument("--msrc", type=Path, default=DEFAULT_MSRC)
    options = parser.parse_args()
    torso = primimit.Torso(engine="articulated")
    robot = RobotProportions.from_torso(torso)

    def measure(paths: dict[str, Array], body: PerformerProportions) -> dict[str, Count]:
        return {
            "arm": _beyond(_arm_ratio(paths, body, robot), robot, torso.reach),
            "reach": _beyond(retarget(paths, body, robot, depth_m=DEPTH_M), robot, torso.reach),
        }

    print(f"workspace radius {torso.reach:.3f} m (arm {torso.arm_length:.3f} m)\n")
    print("| input | beyond reach: arm ratio (largest excess) | reach ratio |")
    print("|---|---:|---:|")
    for name in ("training", *primimit.synth.TEST_MOTIONS):
        motion = (
            primimit.synth.training_motion(seed=0)
            if name == "training"
            else primimit.synth.test_motion(name, seed=0)
        )
        body = PerformerProportions.from_motion(motion)
        print(_row(name, measure(dict(motion.endpoints), body)), flush=True)
    for path in options.files:
        streams = streams_from_file(path)
        if streams.performer is not None:
            print(_row(path.name, measure(streams.endpoints, streams.performer)), flush=True)
    files = sorted(options.msrc.glob("*.csv")) if options.msrc.is_dir() else []
    pooled: dict[str, Count] = {"arm": (0, 0, 0.0), "reach": (0, 0, 0.0)}
    for path in files:
        streams = streams_from_file(path)
        if streams.performer is None:
            continue
        for key, (n, o, w) in measure(streams.endpoints, streams.performer).items():
            pn, po, pw = pooled[key]
            pooled[key] = (pn + n, po + o, max(pw, w))
    if files:
        print(_row(f"MSRC-12, {len(files)} recordings", pooled))


if __name__ == "__main__":
    main()
