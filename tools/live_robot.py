"""Issue 24's robot row: the torso following a live stream against the batch imitation.

For each of the six synthetic test motions (seed 0), the batch imitation is ``primimit
imitate``'s pipeline on the decoder (each hand classified whole, reconstructed scaled with
`IMITATE_BLEND`, retargeted, one rollout on the articulated engine). The live robot is a
`primimit.Stream` per hand at the default ``max_lag_s`` feeding `primimit.LiveImitation`,
one frame per push, at each ``--delays`` (seconds). Printed per motion and delay: the robot
hands' RMS distance from the batch robot's (goal: within 1 cm), and the share of played
frames that came from a final segment's reconstruction (the rest: the tracked hand).

Run: ``python tools/live_robot.py [--delays 1 2 4]``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import primimit
from primimit import LiveImitation, PrimitiveSet, Stream, StreamConfig, synth
from primimit.reconstruction import IMITATE_BLEND
from primimit.robot.retarget import PerformerProportions, RobotProportions

sys.path.insert(0, str(Path(__file__).resolve().parent))
from live_stream import _extent as extent  # the body's extent, as live_stream.py gives it

ARMS = ("left", "right")


def batch(motion: synth.Motion, hands: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    ps = PrimitiveSet.default()
    paths = {}
    for arm in ARMS:
        c = primimit.classify(
            hands[arm], ps, mode="decoder", extent=extent(hands), arm=arm, nan="split"
        )
        path = primimit.reconstruct(
            hands[arm], c, ps, mode="scaled", step_length=1.0, blend=IMITATE_BLEND
        )
        path[~np.isfinite(hands[arm]).all(axis=1)] = np.nan
        paths[arm] = path
    torso = primimit.Torso(engine="articulated")
    via = primimit.retarget(
        paths, PerformerProportions.from_motion(motion), RobotProportions.from_torso(torso)
    )
    return primimit.actuate(via, fps=motion.fps, torso=torso).hand_positions


def live(
    motion: synth.Motion, hands: dict[str, np.ndarray], delay_s: float
) -> tuple[dict[str, np.ndarray], float, float]:
    ps, fps = PrimitiveSet.default(), float(motion.fps)
    streams = {
        arm: Stream(ps, config=StreamConfig(), fps=fps, extent=extent(hands), arm=arm)
        for arm in ARMS
    }
    robot = LiveImitation(
        PerformerProportions.from_motion(motion),
        fps=fps,
        delay_s=delay_s,
        torso=primimit.Torso(engine="articulated"),
    )
    played = []
    started = time.perf_counter()
    for i in range(len(hands["left"])):
        rows = {arm: hands[arm][i : i + 1] for arm in ARMS}
        decisions = [d for arm in ARMS for d in streams[arm].push_decisions(rows[arm])]
        played.append(robot.push(rows, decisions))
    decisions = [d for arm in ARMS for d in streams[arm].flush_decisions()]
    played.append(robot.push({arm: np.zeros((0, 2)) for arm in ARMS}, decisions))
    played.append(robot.flush())
    seconds = time.perf_counter() - started
    done = [p for p in played if p is not None]
    out = {arm: np.concatenate([p.imitation.hand_positions[arm] for p in done]) for arm in ARMS}
    used = np.concatenate([p.reconstructed[arm] for p in done for arm in ARMS])
    return out, float(used.mean()), seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--delays", type=float, nargs="+", default=[1.0, 2.0, 4.0])
    args = parser.parse_args()
    print(f"max_lag_s {StreamConfig().max_lag_s}; RMS of the live robot's hands from the batch")
    print("| motion | frames | " + " | ".join(f"delay {d:g} s" for d in args.delays) + " |")
    print("|---|---:|" + "---|" * len(args.delays))
    pooled: dict[float, list[float]] = {d: [] for d in args.delays}
    for name in synth.TEST_MOTIONS:
        motion = synth.test_motion(name, seed=0)
        hands = {arm: np.asarray(motion.endpoints[arm]) for arm in ARMS}
        reference = batch(motion, hands)
        cells = []
        for delay in args.delays:
            robot, used, seconds = live(motion, hands, delay)
            sq = [np.nansum((robot[a] - reference[a]) ** 2, axis=1) for a in ARMS]
            pooled[delay].extend(np.concatenate(sq).tolist())
            rms = 100 * np.sqrt(np.mean(np.concatenate(sq)))
            cells.append(f"{rms:.2f} cm, {used:.0%} from segments, {seconds:.1f} s")
        print(f"| {name} | {len(hands['left'])} | " + " | ".join(cells) + " |")
    row = [f"{100 * np.sqrt(np.mean(pooled[d])):.2f} cm" for d in args.delays]
    print("| pooled | | " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
