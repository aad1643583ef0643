"""The report's figures: each drawn on its own matplotlib Figure, rendered to PNG or GIF.

:mod:`primimit.report` assembles the page (tables, checks, HTML); this module draws what
the page shows: :func:`_figures` yields every figure of the paper's Section 6 as a
`primimit.report._canvas.Shown` (key, title, caption, Figure, section), in the paper's
order (Fig. 6 to 12, the reconstructions of Fig. 8 and 12 drawn by
`primimit.report._paths`), then the noise sweep and the robot; :func:`_torso_animation`
writes the torso's stick-figure GIF. It is separate so that the page assembly reads
without the plotting; matplotlib is imported only when a figure is drawn.
"""

from __future__ import annotations

import base64
import html
from collections.abc import Iterator, Sequence
from pathlib import Path
from types import SimpleNamespace
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ParameterError
from ..evaluation.experiment import ExperimentResults, MotionResult, StreamResult
from ._canvas import Shown, figure
from ._paths import motion_figure

if TYPE_CHECKING:
    pass


def _figures(results: ExperimentResults) -> Iterator[Shown]:
    from .. import plot

    ps = results.primitives
    training = results.training
    left = training.streams.get("left") or next(iter(training.streams.values()))
    traced = left.trace is not None
    fig, ax = figure(12, 2.6)
    plot.primitive_paths(ps, ax=ax[0, 0])
    yield Shown(
        "fig6-descriptions",
        "Fig. 6 (left): the primitive descriptions",
        f"The {len(ps)} descriptions' unit gradients, unravelled from the origin (a dot"
        " where each starts) and scaled into a cell each, y down as in the image: lines"
        " (blue), circles (red), arcs (green) left to right, one row per arm.",
        fig,
    )
    if traced:
        yield from _response_figures(results, left)
    # The paper's order: Fig. 8 (the training motion's reconstruction), 9, 10, 11, then
    # Fig. 12 (the test motions); the noise sweep and the robot are beyond the paper.
    yield motion_figure(results, training, "Fig. 8")
    yield _fig9(results)
    if traced and results.modes and all(s.trace is not None for s in training.streams.values()):
        yield _segment_figure(training, results.modes[-1])
    yield from _fig11(results)
    for m in results.tests:
        yield motion_figure(results, m, "Fig. 12")
    yield _sweep_figure(results)
    yield from _robot_figures(results)


def _response_figures(results: ExperimentResults, left: StreamResult) -> Iterator[Shown]:
    """Fig. 6 (right) and Fig. 7: the training motion's responses, and its L(t) and Q(t)."""
    from .. import plot

    ps, training = results.primitives, results.training
    # Seed 0's training motion is the performance the default set was cut from: each
    # description then matches its own segment exactly (R = l / eps), which the captions
    # say only when the responses show it.
    exact = left.trace is not None and bool(np.any(left.trace.best_response > 1e9))
    exact_note = (
        f" The descriptions were cut from this performance: each of the {left.arm} arm's"
        " matches its own segment exactly (R = l / eps, about 1e10), one bright mark per"
        " row, in training order."
        if exact
        else ""
    )
    if left.trace is not None and left.trace.responses is not None:
        fig, ax = figure(12, 5)
        plot.responses(left, ax=ax[0, 0], primitives=ps)
        yield Shown(
            "fig6-responses",
            "Fig. 6 (right): responses R_i(t)",
            f"Responses of the training motion's {left.arm} end-point to every"
            " description (rows by arm and kind, each with its index in the set; blank"
            " where a description no longer fits). Each row is coloured from its own 1st"
            " to its own 99th percentile, its baseline to its best matches: R grows with"
            " a description's length, and an exact match scores about 1e10, so one scale"
            " for every row, even a logarithmic one, was nearly one colour. Brighter is a"
            " closer match than that description's usual." + exact_note,
            fig,
        )
    arms = sorted(training.streams)
    fig, ax = figure(12, 2.2 * (2 + len(arms)), 2 + len(arms), 1)
    plot.best_response(left, ax=ax[0, 0], primitives=ps)
    ax[0, 0].set_title(f"L(t), {left.arm} end-point (valid segments shaded)", fontsize=9)
    plot.active_description(left, ax=ax[1, 0], primitives=ps)
    ax[1, 0].set_title(f"Q(t), {left.arm} end-point", fontsize=9)
    for k, arm in enumerate(arms):
        plot.active_description(
            training.streams[arm], ax=ax[2 + k, 0], primitives=ps, valid_only=True
        )
        ax[2 + k, 0].set_title(f"Q(t) after validation, {arm} end-point", fontsize=9)
    yield Shown(
        "fig7",
        "Fig. 7: L(t) and Q(t) of the training motion",
        f"Top: L(t), the {left.arm} end-point's winning response (log axis"
        + ("; the spikes are exact matches" if exact else "")
        + "), its valid segments shaded by kind. Then Q(t), the"
        " index of the winning description (crosses lines, circles circles, triangles"
        " arcs), cluttered between primitives as the paper says, and for each arm Q(t)"
        " inside valid segments only: the stairs of the training order.",
        fig,
    )


def _sweep_figure(results: ExperimentResults) -> Shown:
    """The noise sweep: precision, recall and F1, the segment counts, and the RMS if measured."""
    from .. import plot

    sweep = results.sweep
    rms_metrics = [m for m in sweep.metric_names if ":" in m]
    cols = 3 if rms_metrics else 2
    fig, ax = figure(13, 3.6, 1, cols)
    plot.noise_sweep(sweep, ax=ax[0, 0], metrics=("precision", "recall", "f1"))
    plot.noise_sweep(
        sweep,
        ax=ax[0, 1],
        ylabel="segments",
        metrics=("true_positives", "false_positives", "false_negatives"),
    )
    if rms_metrics:
        plot.noise_sweep(sweep, ax=ax[0, 2], metrics=rms_metrics, ylabel="RMS (px)")
    return Shown(
        "sweep", "Noise sweep", "Means over seeds; bars are one sample standard deviation.", fig
    )


def _fig11(results: ExperimentResults) -> Iterator[Shown]:
    """Fig. 11: the training motion's valid segments, then under increasing noise."""
    from .. import plot

    ps, training = results.primitives, results.training
    fig, ax = figure(10, 4.2)
    found = [s for arm in sorted(training.streams) for s in training.streams[arm].valid]
    plot.segmentation(
        found,
        ps,
        truth=training.truth,
        ax=ax[0, 0],
        title="valid segments (colour) against the manual segmentation (grey)",
    )
    yield Shown(
        "fig11-training",
        "Fig. 11: valid segments of the training motion",
        "Both arms' valid segments at their description's index (blue lines, red circles,"
        " green arcs; a tick where each starts); the grey bars are the ground truth."
        " Descriptions are indexed in training order: a correct segmentation is a stair"
        " of coloured bars on grey ones.",
        fig,
    )
    n = 1 + len(results.sweep.levels)
    cols = 3
    fig, ax = figure(13, 2.9 * -(-n // cols), -(-n // cols), cols)
    panels = list(ax.ravel())
    for extra in panels[n:]:
        extra.set_visible(False)
    plot.noise_segmentation(results.sweep, ps, axes=panels[:n])
    yield Shown(
        "fig11-noise",
        "Fig. 11: segmentation under increasing noise",
        "The manual segmentation, then the valid segments (first seed, both arms; colour"
        " by kind, a tick where each starts) of the training motion distorted at each"
        " level d, titled with that seed's counts: bars off the grey stair are false"
        " positives.",
        fig,
    )


def _fig9(results: ExperimentResults) -> Shown:
    """Fig. 9: whole-motion RMS, mean per-segment RMS and validity per motion."""
    from .. import plot

    levels = ", ".join(f"{d:g}" for d in results.parameters.get("distortion_levels", []))
    fig, ax = figure(13, 3.6, 1, 3)
    for k, metric in enumerate(("rms", "segment_rms", "validity")):
        plot.evaluation_bars(results, metric=metric, ax=ax[0, k])
    return Shown(
        "fig9",
        "Fig. 9: evaluation per motion",
        "Whole-motion RMS against the input (reconstructions, and in grey the distortions"
        f" d = {levels} the paper compares them with), mean per-segment RMS, and segment"
        " validity over both arms: TP + FP are the valid segments found, FN the truth"
        " segments none of them matched.",
        fig,
    )


def _robot_figures(results: ExperimentResults) -> Iterator[Shown]:
    from .. import plot

    driven = [m for m in results.motions if m.robot is not None and m.robot.hand_positions]
    if not driven:
        return
    cols = min(4, len(driven))
    rows = -(-len(driven) // cols)
    fig, ax = figure(13, 3.4 * rows, rows, cols)
    panels = list(ax.ravel())
    for extra in panels[len(driven) :]:
        extra.set_visible(False)
    for panel, m in zip(panels, driven, strict=False):
        assert m.robot is not None  # filtered above
        plot.robot_hand_paths(m.robot.hand_positions, m.robot.targets, ax=panel)
        panel.set_title(m.name, fontsize=9)
    yield Shown(
        "robot",
        "The robot's hand paths against their targets",
        "Seen from the front (the robot's y against z, metres): dashed, the hands' targets"
        " (the retargeted reconstruction, moved to the edge of the robot's reach where it"
        " lies beyond; the table counts those frames); solid, the simulated hands.",
        fig,
        "robot",
    )


def _segment_figure(m: MotionResult, mode: str) -> Shown:
    from .. import plot

    arms = sorted(m.streams)
    fig, ax = figure(13, 4.5, 1, len(arms))
    for k, arm in enumerate(arms):
        trace = m.streams[arm].trace
        assert trace is not None  # the caller checked
        paths: Sequence[Any] = trace.segment_paths.get(mode, ())
        if not paths:
            whole = trace.reconstructions[mode]
            paths = [
                SimpleNamespace(
                    frames=np.arange(s.first_frame, min(s.last_frame + 1, len(whole))),
                    path=whole[s.first_frame : s.last_frame + 1],
                    name=s.name,
                )
                for s in m.streams[arm].valid
            ]
        plot.segment_reconstructions(
            trace.trajectory, paths, ax=ax[0, k], columns=4, title=f"{arm} end-point ({mode})"
        )
    return Shown(
        "fig10",
        "Fig. 10: each valid segment's own reconstruction",
        "Solid: the input over the frames the segment's reconstruction spans;"
        f" dotted: the reconstruction ({mode} mode). Each cell is scaled to fit, so each"
        " gives its RMS against the input (px); their mean is the per-stream table's seg. RMS.",
        fig,
    )


def _animated_motion(results: ExperimentResults) -> MotionResult | None:
    """The first motion whose imitation recorded the torso's joint positions."""
    for m in results.motions:
        if m.robot is not None and m.robot.joint_positions is not None:
            return m
    return None


def _torso_animation(motion: MotionResult, folder: Path, *, embed: bool) -> str:
    """The motion's imitation as a stick figure seen from the front (GIF)."""
    from ..plot import torso_animation
    from ..robot.export import torso_bones

    if motion.robot is None or motion.robot.joint_positions is None:
        raise ParameterError(f"results: motion {motion.name!r} recorded no joint positions")
    (folder / "figures").mkdir(exist_ok=True)
    path = torso_animation(
        motion.robot.joint_positions,
        torso_bones(),
        folder / "figures" / "torso.gif",
        fps=motion.fps,
        every=3,
        # 4 inches at 150 dpi: 600 px, the page's column; at the default 72, 288 px was
        # too small to see the arms' joints move
        dpi=150,
    )
    src = (
        "data:image/gif;base64," + base64.b64encode(path.read_bytes()).decode("ascii")
        if embed
        else "figures/torso.gif"
    )
    title = f"The torso imitating the {motion.name} motion"
    return (
        f'<figure id="torso-animation"><h3>{html.escape(title)}</h3>'
        f'<img src="{src}" alt="{html.escape(title)}">'
        "<figcaption>The simulated torso's joints seen from the front (every third frame,"
        " real time; the clock is the motion's time).</figcaption></figure>"
    )
