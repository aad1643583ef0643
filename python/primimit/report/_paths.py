"""The report's reconstruction figures (the paper's Fig. 8 and 12): paths beside the input.

One row per arm: the input path, then each reconstruction in a panel of its own over the
input in light grey, all at one pixel scale and in the same place, then that arm's valid
segments against its truth. Drawn over the input in one panel, a scaled reconstruction
built from false positives (the throwing motion's right hand) was a tangle in which
neither it nor the input could be read.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ..evaluation.experiment import ExperimentResults, MotionResult
from ._canvas import Shown, figure, slug

__all__ = ["motion_figure", "same_scale"]


def motion_figure(results: ExperimentResults, m: MotionResult, figno: str) -> Shown:
    """``figno`` for one motion: per arm the input, each reconstruction, the segments."""
    from .. import plot

    ps = results.primitives
    arms = sorted(m.streams)
    traces = [m.streams[a].trace for a in arms]
    traced = all(t is not None for t in traces)
    modes = list(traces[0].reconstructions) if traced and traces[0] is not None else []
    n_paths = (1 + len(modes)) if traced else 0
    fig, ax = figure(
        3.0 * n_paths + 5.5, 3.3 * len(arms), len(arms), n_paths + 1, [1.0] * n_paths + [2.0]
    )
    for row, arm in enumerate(arms):
        stream = m.streams[arm]
        trace = stream.trace
        if trace is not None and traced:
            plot.reconstruction(trace.trajectory, {}, ax=ax[row, 0], title=f"{arm}: input")
            for k, mode in enumerate(modes, 1):
                rms = stream.reconstruction_rms.get(mode, np.nan)
                plot.reconstruction(
                    trace.trajectory,
                    {mode: trace.reconstructions[mode]},
                    ax=ax[row, k],
                    title=f"{arm}: {mode} (RMS {rms:.1f} px)",
                    backdrop=True,
                )
            for panel in ax[row, :n_paths]:
                legend = panel.get_legend()
                if legend is not None:  # the titles say what each panel is
                    legend.remove()
        v = stream.validity
        plot.segmentation(
            stream.valid,
            ps,
            truth=[t for t in m.truth if t.arm == arm],
            ax=ax[row, -1],
            title=f"{arm} end-point: {len(stream.valid)} valid segments, TP"
            f" {v.true_positives}, FP {v.false_positives}, FN {v.false_negatives}",
        )
    if traced:
        same_scale([list(ax[row, :n_paths]) for row in range(len(arms))], traces)
    return Shown("recon-" + slug(m.name), f"{figno}: {m.name}", _caption(results, m), fig)


def _caption(results: ExperimentResults, m: MotionResult) -> str:
    counts = "; ".join(
        f"{arm} TP {s.validity.true_positives}, FP {s.validity.false_positives}"
        for arm, s in sorted(m.streams.items())
    )
    note = "" if results.modes else " Reconstruction: " + results.notes.get("reconstruction", "")
    return (
        "One row per arm. Left to right: the input path (black); the basic reconstruction"
        " (orange) and the positioned and scaled one (Eq. 7, blue), each over the input in"
        " light grey, every panel at one pixel scale and in the same place; then that arm's"
        " valid segments (a tick where each starts) against its truth (grey bars, or spans"
        " shaded by kind where the truth has no description of its own). What to see: the"
        " basic path keeps the primitives' shapes but neither the input's size nor its"
        " place, as the paper says (one pixel per frame); the scaled path follows the input"
        " where the valid segments are true positives and tangles where they are false"
        " ones, each of which lays its description's shape into the box of frames it does"
        f" not fit. Here {counts}." + note
    )


def same_scale(rows: Sequence[Sequence[Any]], traces: Sequence[Any]) -> None:
    """Give every path panel one pixel span; each arm's panels share its paths' centre.

    Autoscaled, a hand that holds still filled its panel as a moving one did (the throwing
    motion's left hand: 60 px against the right's 300), and its tracker jitter read as
    motion; a reconstruction in a panel of its own, autoscaled, could not be compared with
    the input beside it.
    """
    boxes = []
    for trace in traces:
        points = np.concatenate(
            [trace.trajectory[:, :2], *(p[:, :2] for p in trace.reconstructions.values())]
        )
        finite = points[np.isfinite(points).all(axis=1)]
        if finite.size:
            boxes.append((finite.min(axis=0), finite.max(axis=0)))
    if len(boxes) != len(rows):
        return
    span = 1.05 * max(float(np.max(high - low)) for low, high in boxes) or 1.0
    for panels, (low, high) in zip(rows, boxes, strict=True):
        cx, cy = (low + high) / 2
        for ax in panels:
            ax.set_xlim(cx - span / 2, cx + span / 2)
            ax.set_ylim(cy + span / 2, cy - span / 2)  # y down
            ax.set_aspect("equal", adjustable="box")  # the limits stay; the box is square
