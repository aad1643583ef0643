"""What the scaled reconstruction's segment junctions do to the robot (docs/reconstruction.md,
"Junctions"): ``primimit imitate``'s pipeline run with the retargeted input itself, with
Eq. 7 (``--blend 0``) and with junction blending, on the same takes, and the torso's
clipped torque steps, joints at their limit, the via-points' largest steps and where they
lie, the robot hand's RMS against the retargeted input and against its own (saturated,
interpolated) targets, and unreachable frames (with the largest distance a via-point was
moved onto the workspace).

The MSRC-12 data is research-use only and never copied into the project. Run, e.g.:
``python tools/junction_table.py ../shared/data/msrc12/data/P3_1_5_p01.csv
--blend 0 10`` (any file ``primimit imitate`` reads; a synthetic motion saved with
``Motion.save`` too). Prints one Markdown row per take, classifier and
via-points.
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

import numpy as np
import numpy.typing as npt

from primimit.actuation import Torso, actuate
from primimit.cli._input import classify_streams, load_primitives, read_streams
from primimit.cli._main import _parser
from primimit.reconstruction import Reconstruction, reconstruct_segments
from primimit.retarget import RobotProportions, retarget

Array = npt.NDArray[np.float64]
BIG_STEP_M = 0.10
"""A via-point step longer than this (metres per frame, 3 m/s at 30 fps) is counted."""


def _junction_steps(via: Array, r: Reconstruction | None) -> tuple[float, int, int]:
    """Largest step (held through gaps), steps over BIG_STEP_M, and those at junctions."""
    idx = np.flatnonzero(np.isfinite(via).all(axis=1))
    if idx.size < 2:
        return 0.0, 0, 0
    steps = np.linalg.norm(np.diff(via[idx], axis=0), axis=1)
    big = steps > BIG_STEP_M
    if r is None:
        return float(steps.max()), int(big.sum()), 0
    n = via.shape[0]
    starts, ends = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
    for s in r.segments:
        starts[s.frames[0]], ends[s.frames[-1]] = True, True
    a, b = idx[:-1], idx[1:]
    edge = r.covered[a] != r.covered[b]
    junction = (b - a == 1) & (edge | (r.covered[a] & r.covered[b] & (starts[b] | ends[a])))
    return float(steps.max()), int(big.sum()), int((big & junction).sum())


def measure(path: str, classifier: str, blend: int | None, engine: str) -> str:
    """One table row; ``blend=None`` drives the robot with the retargeted input itself."""
    args = _parser().parse_args(["imitate", path, "--classifier", classifier])
    primitives = load_primitives(None)
    streams = read_streams(args, primitives)
    results = classify_streams(streams, primitives, args)
    if streams.performer is None:
        raise SystemExit(f"{path}: no performer measurements")
    torso = Torso(engine=engine)
    robot = RobotProportions.from_torso(torso)
    inputs = {arm: streams.endpoints[arm] for arm in results}
    reference = retarget(inputs, streams.performer, robot)
    paths: dict[str, Array] = {}
    pieces: dict[str, Reconstruction | None] = {}
    for arm, c in results.items():
        if blend is None:
            paths[arm], pieces[arm] = inputs[arm].copy(), None
            continue
        r = reconstruct_segments(inputs[arm], c, primitives, mode="scaled", blend=blend)
        paths[arm], pieces[arm] = r.trajectory.copy(), r
        paths[arm][~np.isfinite(inputs[arm]).all(axis=1)] = np.nan  # as imitate does
    via = retarget(paths, streams.performer, robot)
    im = actuate(via, fps=streams.fps, torso=torso)
    at_limit = int((im.max_abs_torque >= 0.999 * torso.torque_limits).sum())
    largest, big, at_junctions, rms = 0.0, 0, 0, []
    for arm in results:
        step, n_big, n_junction = _junction_steps(via[arm], pieces[arm])
        largest, big, at_junctions = max(largest, step), big + n_big, at_junctions + n_junction
        hand, target = im.hand_positions[arm], reference[arm]
        ok = np.isfinite(target).all(axis=1) & np.isfinite(hand).all(axis=1)
        rms.append(float(np.sqrt(np.mean(np.sum((hand[ok] - target[ok]) ** 2, axis=1)))))
    label = "input" if blend is None else ("Eq. 7" if blend == 0 else f"blend {blend}")
    return (
        f"| {Path(path).stem} | {classifier} | {label} | {im.clipped_steps} | {at_limit} | "
        f"{100 * largest:.1f} | {big} ({at_junctions}) | {100 * np.mean(rms):.1f} | "
        f"{100 * np.mean(list(im.tracking_rms.values())):.1f} | "
        f"{sum(im.unreachable_frames.values())} ({100 * max(im.max_saturation_m.values()):.1f}) |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="+")
    parser.add_argument("--blend", type=int, nargs="+", default=[0, 10])
    parser.add_argument("--engine", default="articulated", choices=("articulated", "rapier"))
    options = parser.parse_args()
    warnings.simplefilter("ignore")  # out-of-reach warnings: counted in the table
    print(
        "| take | classifier | via-points | clipped | at limit | largest step (cm) | "
        "steps > 10 cm (at junctions) | RMS to input (cm) | RMS to own targets (cm) | "
        "unreachable frames (by at most, cm) |"
    )
    print("|---|---|---|---:|---:|---:|---:|---:|---:|---:|")
    for path in options.files:
        for classifier in ("paper", "decoder"):
            for blend in (None, *options.blend):
                print(measure(path, classifier, blend, options.engine), flush=True)


if __name__ == "__main__":
    main()
