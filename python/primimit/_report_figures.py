"""The report's figures: each drawn on its own matplotlib Figure, rendered to PNG or GIF.

:mod:`primimit.report` assembles the page (tables, checks, HTML); this module draws what
the page shows: :func:`_figures` yields every figure of the paper's Section 6 as a
:class:`_Shown` (key, title, caption, Figure, section), :func:`_png` renders one, and
:func:`_torso_animation` writes the torso's stick-figure GIF. It is separate so that the
page assembly reads without the plotting; matplotlib is imported only when a figure is
drawn (in :func:`_figure` and through :mod:`primimit.plot`).
"""

from __future__ import annotations

import base64
import hashlib
import html
import io
import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace
from typing import TYPE_CHECKING, Any

import numpy as np

from ._results import ExperimentResults, MotionResult
from .errors import ParameterError, PrimimitError

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def _figure(width: float, height: float, rows: int = 1, cols: int = 1) -> tuple[Figure, Any]:
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:  # pragma: no cover - depends on the environment
        raise PrimimitError("the report needs matplotlib: pip install 'primimit[plot]'") from None
    # Figure, not pyplot: no global state, nothing to close, no "too many figures" warning.
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.subplots(rows, cols, squeeze=False)


def slug(name: str) -> str:
    """A name from a file made safe for an HTML id and a file name.

    Letters, digits, ``-`` and ``_`` are kept (at most 40); any other character becomes
    ``-``. A name that had to change gets 8 hex digits of its SHA-256, so that two names
    differing only in the characters replaced keep distinct slugs.

    Examples
    --------
    >>> slug("arm_waves")
    'arm_waves'
    >>> slug("a/../../ESCAPED")
    'a-------ESCAPED-d81b828f'
    """
    kept = re.sub(r"[^A-Za-z0-9_-]", "-", name)[:40]
    if kept == name and name:
        return name
    return f"{kept}-{hashlib.sha256(name.encode('utf-8', 'surrogatepass')).hexdigest()[:8]}"


@dataclass(frozen=True, slots=True)
class _Shown:
    key: str
    title: str
    caption: str
    figure: Figure
    section: str = "figures"


def _figures(results: ExperimentResults) -> Iterator[_Shown]:
    from . import plot

    ps = results.primitives
    training = results.training
    left = training.streams.get("left") or next(iter(training.streams.values()))
    traced = left.trace is not None
    fig, ax = _figure(12, 2.6)
    plot.primitive_paths(ps, ax=ax[0, 0])
    yield _Shown(
        "fig6-descriptions",
        "Fig. 6 (left): the primitive descriptions",
        f"The {len(ps)} descriptions' unit gradients, unravelled from the origin (a dot"
        " where each starts) and scaled into a cell each, y down as in the image: lines"
        " (blue), circles (red), arcs (green) left to right, one row per arm.",
        fig,
    )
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
    if traced and left.trace is not None and left.trace.responses is not None:
        fig, ax = _figure(12, 5)
        plot.responses(left, ax=ax[0, 0], primitives=ps)
        yield _Shown(
            "fig6-responses",
            "Fig. 6 (right): responses R_i(t)",
            f"Responses of the training motion's {left.arm} end-point to every"
            " description (rows by arm and kind, each with its index in the set; log"
            " colours, blank where a description no longer fits); brighter is a closer"
            " match." + exact_note,
            fig,
        )
    if traced:
        arms = sorted(training.streams)
        fig, ax = _figure(12, 2.2 * (2 + len(arms)), 2 + len(arms), 1)
        plot.best_response(left, ax=ax[0, 0], primitives=ps)
        ax[0, 0].set_title(f"L(t), {left.arm} end-point (valid segments shaded)", fontsize=9)
        plot.active_description(left, ax=ax[1, 0], primitives=ps)
        ax[1, 0].set_title(f"Q(t), {left.arm} end-point", fontsize=9)
        for k, arm in enumerate(arms):
            plot.active_description(
                training.streams[arm], ax=ax[2 + k, 0], primitives=ps, valid_only=True
            )
            ax[2 + k, 0].set_title(f"Q(t) after validation, {arm} end-point", fontsize=9)
        yield _Shown(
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
    fig, ax = _figure(10, 4.2)
    found = [s for arm in sorted(training.streams) for s in training.streams[arm].valid]
    plot.segmentation(
        found,
        ps,
        truth=training.truth,
        ax=ax[0, 0],
        title="valid segments (colour) against the manual segmentation (grey)",
    )
    yield _Shown(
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
    fig, ax = _figure(13, 2.9 * -(-n // cols), -(-n // cols), cols)
    panels = list(ax.ravel())
    for extra in panels[n:]:
        extra.set_visible(False)
    plot.noise_segmentation(results.sweep, ps, axes=panels[:n])
    yield _Shown(
        "fig11-noise",
        "Fig. 11: segmentation under increasing noise",
        "The manual segmentation, then the valid segments (first seed, both arms; colour"
        " by kind, a tick where each starts) of the training motion distorted at each"
        " level d, titled with that seed's counts: bars off the grey stair are false"
        " positives.",
        fig,
    )
    yield from _reconstruction_figures(results)
    levels = ", ".join(f"{d:g}" for d in results.parameters.get("distortion_levels", []))
    fig, ax = _figure(13, 3.6, 1, 3)
    for k, metric in enumerate(("rms", "segment_rms", "validity")):
        plot.evaluation_bars(results, metric=metric, ax=ax[0, k])
    yield _Shown(
        "fig9",
        "Fig. 9: evaluation per motion",
        "Whole-motion RMS against the input (reconstructions, and in grey the distortions"
        f" d = {levels} the paper compares them with), mean per-segment RMS, and segment"
        " validity over both arms: TP + FP are the valid segments found, FN the truth"
        " segments none of them matched.",
        fig,
    )
    sweep = results.sweep
    rms_metrics = [m for m in sweep.metric_names if ":" in m]
    cols = 3 if rms_metrics else 2
    fig, ax = _figure(13, 3.6, 1, cols)
    plot.noise_sweep(sweep, ax=ax[0, 0], metrics=("precision", "recall", "f1"))
    plot.noise_sweep(
        sweep,
        ax=ax[0, 1],
        ylabel="segments",
        metrics=("true_positives", "false_positives", "false_negatives"),
    )
    if rms_metrics:
        plot.noise_sweep(sweep, ax=ax[0, 2], metrics=rms_metrics, ylabel="RMS (px)")
    yield _Shown(
        "sweep", "Noise sweep", "Means over seeds; bars are one sample standard deviation.", fig
    )
    yield from _robot_figures(results)


def _robot_figures(results: ExperimentResults) -> Iterator[_Shown]:
    from . import plot

    driven = [m for m in results.motions if m.robot is not None and m.robot.hand_positions]
    if not driven:
        return
    cols = min(4, len(driven))
    rows = -(-len(driven) // cols)
    fig, ax = _figure(13, 3.4 * rows, rows, cols)
    panels = list(ax.ravel())
    for extra in panels[len(driven) :]:
        extra.set_visible(False)
    for panel, m in zip(panels, driven, strict=False):
        assert m.robot is not None  # filtered above
        plot.robot_hand_paths(m.robot.hand_positions, m.robot.targets, ax=panel)
        panel.set_title(m.name, fontsize=9)
    yield _Shown(
        "robot",
        "The robot's hand paths against their targets",
        "Seen from the front (the robot's y against z, metres): dashed, the hands' targets"
        " (the retargeted reconstruction, moved to the edge of the robot's reach where it"
        " lies beyond; the table counts those frames); solid, the simulated hands.",
        fig,
        "robot",
    )


def _reconstruction_figures(results: ExperimentResults) -> Iterator[_Shown]:
    from . import plot

    ps = results.primitives
    available = bool(results.modes)
    note = "" if available else " Reconstruction: " + results.notes.get("reconstruction", "")
    for m in results.motions:
        arms = sorted(m.streams)
        traced = all(m.streams[a].trace is not None for a in arms)
        # One column per arm: its path above, its own segments against its own truth
        # below (both arms in one panel hid which hand the false positives came from).
        fig, ax = _figure(6.5 * len(arms), 7.6 if traced else 3.4, 1 + traced, len(arms))
        for k, arm in enumerate(arms):
            stream = m.streams[arm]
            if stream.trace is not None and traced:
                # Each path's RMS in its legend: the tables' number beside its picture.
                labelled = {
                    f"{mode} (RMS {stream.reconstruction_rms.get(mode, np.nan):.1f} px)": path
                    for mode, path in stream.trace.reconstructions.items()
                }
                plot.reconstruction(
                    stream.trace.trajectory, labelled, ax=ax[0, k], title=f"{arm} end-point"
                )
            if k == len(arms) - 1 and traced:
                _same_scale(list(ax[0]), [m.streams[a].trace for a in arms])
            v = stream.validity
            plot.segmentation(
                stream.valid,
                ps,
                truth=[t for t in m.truth if t.arm == arm],
                ax=ax[-1, k],
                title=f"{arm} end-point: {len(stream.valid)} valid segments, TP"
                f" {v.true_positives}, FP {v.false_positives}, FN {v.false_negatives}",
            )
        figno = "Fig. 8" if m.name == "training" else "Fig. 12"
        yield _Shown(
            "recon-" + slug(m.name),
            f"{figno}: {m.name}",
            "Per arm, above: the input path (black) and the reconstructions (basic, and"
            " positioned and scaled by Eq. 7), each with its whole-motion RMS against the"
            " input, both arms at one pixel scale; below: that arm's valid segments (a"
            " tick where each starts) against its truth (grey bars, or spans shaded by"
            " kind where the truth has no description of its own)." + note,
            fig,
        )
        if m.name == "training" and traced and available:
            yield _segment_figure(m, results.modes[-1])


def _same_scale(panels: Sequence[Any], traces: Sequence[Any]) -> None:
    """Give the arms' path panels one pixel span, each centred on its own paths.

    Autoscaled, a hand that holds still filled its panel as a moving one did (the throwing
    motion's left hand: 60 px against the right's 300), and its tracker jitter read as
    motion.
    """
    boxes = []
    for trace in traces:
        points = np.concatenate(
            [trace.trajectory[:, :2], *(p[:, :2] for p in trace.reconstructions.values())]
        )
        finite = points[np.isfinite(points).all(axis=1)]
        if finite.size:
            boxes.append((finite.min(axis=0), finite.max(axis=0)))
    if len(boxes) != len(panels):
        return
    span = 1.05 * max(float(np.max(high - low)) for low, high in boxes) or 1.0
    for ax, (low, high) in zip(panels, boxes, strict=True):
        cx, cy = (low + high) / 2
        ax.set_xlim(cx - span / 2, cx + span / 2)
        ax.set_ylim(cy + span / 2, cy - span / 2)  # y down
        ax.set_aspect("equal", adjustable="box")  # the limits stay; the box is square
        # Beside the square box, where the wide figure has room: inside it, the legend
        # covered the paths of whichever arm fills its span.
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)


def _segment_figure(m: MotionResult, mode: str) -> _Shown:
    from . import plot

    arms = sorted(m.streams)
    fig, ax = _figure(13, 4.5, 1, len(arms))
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
    return _Shown(
        "fig10",
        "Fig. 10: each valid segment's own reconstruction",
        "Solid: the input over the frames the segment's reconstruction spans;"
        f" dotted: the reconstruction ({mode} mode). Each cell is scaled to fit, so each"
        " gives its RMS against the input (px); their mean is the per-stream table's seg. RMS.",
        fig,
    )


def _png(fig: Figure, dpi: int) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()


def _animated_motion(results: ExperimentResults) -> MotionResult | None:
    """The first motion whose imitation recorded the torso's joint positions."""
    for m in results.motions:
        if m.robot is not None and m.robot.joint_positions is not None:
            return m
    return None


def _torso_animation(motion: MotionResult, folder: Path, *, embed: bool) -> str:
    """The motion's imitation as a stick figure seen from the front (GIF)."""
    from .export import torso_bones
    from .plot import torso_animation

    if motion.robot is None or motion.robot.joint_positions is None:
        raise ParameterError(f"results: motion {motion.name!r} recorded no joint positions")
    (folder / "figures").mkdir(exist_ok=True)
    path = torso_animation(
        motion.robot.joint_positions,
        torso_bones(),
        folder / "figures" / "torso.gif",
        fps=motion.fps,
        every=3,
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
