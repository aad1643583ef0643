"""``primimit imitate``: a recording or motion file to the torso's joint angles and files.

Registered by ``_main`` with the other commands; its options are defined there with theirs.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from .._common.arrays import FloatArray
from .._common.fileio import write_atomic
from ..classification import Classification
from ..errors import ParameterError
from ..evaluation.metrics import rms
from ..pipeline import FrameMap, Streams, basic_step
from ..primitives import PrimitiveSet
from ..reconstruction import reconstruct
from ..robot.actuation import Imitation, Torso, actuate
from ..robot.export import upper_arm_error, write_bvh, write_joint_csv
from ..robot.retarget import RobotProportions, retarget
from ._imitation_figure import save_figures
from ._input import classify_streams, load_primitives, read_streams
from ._output import segment_table, strict_json
from ._progress import Progress

# the steps the progress bar counts: read, classify and reconstruct, simulate, write
_STEPS = 4


def cmd_imitate(args: argparse.Namespace) -> int:
    """``primimit imitate``: classify, reconstruct, retarget, drive the torso, write files."""
    progress = Progress(quiet=args.quiet)
    primitives = load_primitives(args.primitives)
    streams = read_streams(args, primitives)
    progress.update("classifying, reconstructing", 1, _STEPS)
    results = classify_streams(streams, primitives, args)
    paths = _reconstructions(args, streams, results, primitives)
    torso = Torso(engine=args.engine)
    via, elbows = _robot_targets(args, streams, paths, torso)
    seconds = next(iter(via.values())).shape[0] / streams.fps
    imitation = progress.wait(
        f"simulating {seconds:.1f} s of motion",
        3,
        _STEPS,
        lambda: actuate(
            via, fps=streams.fps, torso=torso, elbows=elbows if args.follow_elbows else None
        ),
    )
    progress.update("writing files and figures", 3, _STEPS)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    write_joint_csv(imitation, out / "joint_angles.csv")
    write_bvh(imitation, out / "torso.bvh", torso=torso)
    summary = _summary(args, streams, results, paths, imitation, torso, elbows)
    write_atomic(out / "imitation.json", strict_json(summary))
    save_figures(out, streams, results, paths, args.reconstruction, imitation, via)
    progress.finish()
    print(segment_table(results, FrameMap(streams)))
    rms_cm = ", ".join(f"{arm} {100 * v:.2f} cm" for arm, v in imitation.tracking_rms.items())
    print(f"robot hand tracking RMS: {rms_cm}; wrote {out}/")
    return 0


def _reconstructions(
    args: argparse.Namespace,
    streams: Streams,
    results: dict[str, Classification],
    primitives: PrimitiveSet,
) -> dict[str, FloatArray]:
    """Each hand's reconstruction, NaN where the tracker lost it for longer than cleaning bridges.

    The reconstruction interpolates across tracker gaps the cleaning kept (longer than its
    limit); the robot holds through them instead, and imitation.json counts them.
    """
    paths = {
        arm: reconstruct(
            streams.endpoints[arm],
            c,
            primitives,
            mode=args.reconstruction,
            step_length=basic_step(streams),
            blend=args.blend if args.reconstruction == "scaled" else 0,
            anchor=args.anchor,
        )
        for arm, c in results.items()
    }
    for arm, path in paths.items():
        path[~np.isfinite(streams.endpoints[arm]).all(axis=1)] = np.nan
    return paths


def _robot_targets(
    args: argparse.Namespace, streams: Streams, paths: dict[str, FloatArray], torso: Torso
) -> tuple[dict[str, FloatArray], dict[str, FloatArray] | None]:
    """The hands' via-points in the robot's frame, and the performer's elbows there if tracked.

    The elbows are followed with ``--follow-elbows``, and either way are what the robot's
    upper arms are measured against.
    """
    if streams.performer is None:
        why = f" ({streams.performer_error})" if streams.performer_error else ""
        raise ParameterError(
            f"trajectory: cannot measure the performer's body{why}: {streams.source}"
        )
    robot, place = RobotProportions.from_torso(torso), {"depth_m": args.depth_m}
    via = retarget(paths, streams.performer, robot, **place, mirror=args.mirror)
    if args.follow_elbows and not streams.elbows:
        raise ParameterError(f"--follow-elbows: the recording has no elbows: {streams.source}")
    elbows = (
        retarget(streams.elbows, streams.performer, robot, **place, mirror=args.mirror)
        if streams.elbows
        else None
    )
    return via, elbows


def _summary(
    args: argparse.Namespace,
    streams: Streams,
    results: dict[str, Classification],
    paths: dict[str, FloatArray],
    imitation: Imitation,
    torso: Torso,
    elbows: dict[str, FloatArray] | None,
) -> dict[str, Any]:
    """imitation.json: the run's settings and its figures."""
    return {
        "source": streams.source,
        "fps": streams.fps,
        "frames": int(next(iter(streams.endpoints.values())).shape[0]),
        "endpoint": streams.endpoint_joints,
        "reconstruction": args.reconstruction,
        "blend_frames": args.blend if args.reconstruction == "scaled" else 0,
        "anchor": args.anchor,
        "classifier": args.classifier,
        "threshold": args.threshold,
        "arms": args.arms,
        "primitives": args.primitives or "default",
        "mirror": bool(args.mirror),
        "follow_elbows": bool(args.follow_elbows),
        "engine": torso.engine,
        "valid_segments": {arm: len(c.valid) for arm, c in results.items()},
        # reconstruction.png's numbers: how far the via-points' source is from the input
        "units": streams.units,
        "reconstruction_rms": {arm: rms(streams.endpoints[arm], p) for arm, p in paths.items()},
        "tracking_rms_m": imitation.tracking_rms,
        "unreachable_frames": imitation.unreachable_frames,
        "max_saturation_m": imitation.max_saturation_m,
        "gap_frames": imitation.gap_frames,
        "max_abs_torque_nm": dict(
            zip(imitation.joint_names, imitation.max_abs_torque.tolist(), strict=True)
        ),
        "clipped_steps": imitation.clipped_steps,
        "started_from": imitation.started_from,
        "upper_arm_error_deg": (
            upper_arm_error(imitation, elbows, torso=torso) if elbows is not None else None
        ),
    }
