"""Evaluation figures: reconstructions, Fig. 9 bars, the noise sweep."""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from .._common.arrays import ArrayLike
from .._common.validate import as_float_array, as_trajectory, check_choice, check_count
from ..errors import ShapeError
from ..evaluation.metrics import rms
from ._common import axes, image_axes, view_axes

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from ..evaluation.experiment import ExperimentResults, NoiseSweep


_MODE_COLOURS = ("tab:orange", "tab:blue", "tab:green")
"""The k-th reconstruction's colour, in :func:`reconstruction` and :func:`evaluation_bars`
alike (basic orange, scaled blue in the experiment's order)."""
_MODES = ("basic", "scaled")
"""The experiment's reconstruction modes, in order: a sweep metric ``"...:basic"`` takes the
first colour."""
_DISTORTION_GREYS = ("0.45", "0.7", "0.85")
"""Distortion bars are grey: references, and clear of the kinds' and TP/FP colours."""


def reconstruction(
    trajectory: ArrayLike,
    reconstructions: Mapping[str, ArrayLike],
    ax: Axes | None = None,
    *,
    title: str | None = None,
    units: str = "px",
    view: tuple[int, int] | None = None,
    backdrop: bool = False,
) -> Axes:
    """Draw reconstructions against the input path in the image plane (Fig. 8, 12).

    Parameters
    ----------
    trajectory : array_like of shape (n_frames, 2) or (n_frames, 3)
        The input end-point path (image-plane axes, y down: pixels for the synthetic
        performer, shoulder widths for a recording's streams; or 3-D end-points).
    reconstructions : mapping of str to array_like of the same width
        Label to reconstructed path (e.g. ``{"basic": ..., "scaled": ...}``). A label
        starting with a mode's name takes that mode's style (basic orange dashed, scaled
        blue dotted, as in :func:`evaluation_bars`); others take these in order.
    ax : matplotlib Axes, optional
        Where to draw; a new figure if None.
    title : str, optional
        Axes title.
    units : str, default "px"
        The paths' unit, for the axis labels (``Streams.units`` of a recording:
        ``"shoulder_width"``).
    view : (int, int), optional
        The two coordinates to draw, horizontal then vertical. By default a 2-D path is
        drawn in the image plane (y down) and a 3-D one by the two coordinates it spans
        most (labelled by their indices, up drawn up): for ``attend(...,
        projection="3d")`` end-points (forward, left, up) of a hand moving in front of the
        body, left and up.
    backdrop : bool, default False
        Draw the input thin and light grey behind the reconstructions, a reference to read
        them against (one reconstruction per panel beside the input's own panel), rather
        than as a black line of its own.

    Returns
    -------
    matplotlib Axes
        ``1 + len(reconstructions)`` lines.
    """
    x = as_trajectory(trajectory, "trajectory", allow_nan=True)
    i, j = view_axes(x, view)
    drawn = []
    for k, (label, path) in enumerate(reconstructions.items()):
        r = as_trajectory(path, f"reconstructions[{label!r}]", allow_nan=True)
        if r.shape[1] != x.shape[1]:
            raise ShapeError(
                f"reconstructions[{label!r}]: expected {x.shape[1]}-D points as the "
                f"trajectory's, got {r.shape[1]}-D"
            )
        drawn.append((k, label, r))
    ax = axes(ax, (5.0, 4.5))
    if backdrop:
        ax.plot(x[:, i], x[:, j], color="0.8", linewidth=0.8, label="input", zorder=0)
    else:
        ax.plot(x[:, i], x[:, j], color="black", linewidth=1.2, label="input")
    styles = ["--", ":", "-."]
    for k, label, r in drawn:
        # A mode's style follows its name ("scaled ..." is blue wherever it is drawn,
        # alone or after "basic"); other labels take the styles in order.
        word = label.split(" ", 1)[0]
        style = _MODES.index(word) if word in _MODES else k % 3
        ax.plot(
            r[:, i],
            r[:, j],
            linestyle=styles[style],
            color=_MODE_COLOURS[style],
            linewidth=1.0,
            label=label,
        )
    unit = units.replace("_", " ")
    if x.shape[1] == 2 and (i, j) == (0, 1):
        image_axes(ax)
        ax.set_xlabel(f"x ({unit})")
        ax.set_ylabel(f"y ({unit}, down)")
    else:
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel(f"coordinate {i} ({unit})")
        ax.set_ylabel(f"coordinate {j} ({unit})")
    ax.legend(fontsize=7, loc="upper right")  # not "best": slow, and it warns, on long paths
    if title:
        ax.set_title(title, fontsize=9)
    return ax


def segment_reconstructions(
    trajectory: ArrayLike,
    paths: Iterable[Any],
    ax: Axes | None = None,
    *,
    columns: int = 6,
    title: str | None = None,
    units: str = "px",
    view: tuple[int, int] | None = None,
) -> Axes:
    """Draw each valid segment's own reconstruction against the input (the paper's Fig. 10).

    Each segment gets a cell: the input over the frames its path spans (solid) and the
    path (dotted), both scaled by the input's extent there, y down. Since every cell has
    its own scale, each is labelled with its RMS against the input
    (:func:`primimit.evaluate.rms`, in ``units``, over every coordinate); their mean is
    :func:`primimit.evaluate.segment_path_rms`.

    Parameters
    ----------
    trajectory : array_like of shape (n_frames, 2) or (n_frames, 3)
        The input end-point path.
    paths : iterable of objects with ``frames`` (n,) and ``path`` (n, 2) (or (n, 3))
        Segment reconstructions (``primimit.experiment.SegmentPath``, or
        ``primimit.reconstruction.SegmentReconstruction``); a ``name`` attribute, or a
        ``segment.name``, labels the cell.
    ax : matplotlib Axes, optional
        Where to draw; a new figure if None.
    columns : int, default 6
        Cells per row, at least 1.
    title : str, optional
        Axes title.
    units : str, default "px"
        The paths' unit, for the cells' RMS labels.
    view : (int, int), optional
        The two coordinates to draw, as in :func:`reconstruction` (a 3-D path by the two
        coordinates the whole input spans most, up drawn up).

    Returns
    -------
    matplotlib Axes
        Two lines and one label per segment.
    """
    x = as_trajectory(trajectory, "trajectory", allow_nan=True)
    i, j = view_axes(x, view)
    # the image plane is drawn y down; any other view with its second coordinate up
    down = 1.0 if x.shape[1] == 2 and (i, j) == (0, 1) else -1.0
    items = list(paths)
    cells = []
    for k, item in enumerate(items):
        frames = np.asarray(item.frames, dtype=np.int64)
        path = as_float_array(item.path, f"paths[{k}].path")
        if path.ndim != 2 or path.shape[1] != x.shape[1]:
            raise ShapeError(
                f"paths[{k}].path: expected (n, {x.shape[1]}) points as the trajectory's, "
                f"got shape {path.shape}"
            )
        keep = (frames >= 0) & (frames < len(x))
        cells.append((k, item, x[frames[keep]], path[keep]))
    columns = check_count(columns, "columns", minimum=1)  # (0 was a ZeroDivisionError)
    ax = axes(ax, (10.0, 4.0))
    for k, item, original, path in cells:
        if not len(original):
            continue
        low, high = np.nanmin(original, axis=0)[[i, j]], np.nanmax(original, axis=0)[[i, j]]
        scale = float(np.max(high - low)) or 1.0
        centre = (low + high) / 2
        col, row = k % columns, k // columns
        for data, style in ((original[:, [i, j]], "-"), (path[:, [i, j]], ":")):
            cell = (data - centre) / scale * 0.85 * [1.0, down] + [col, row]
            ax.plot(
                cell[:, 0],
                cell[:, 1],
                linestyle=style,
                color="black" if style == "-" else "tab:orange",
                linewidth=1.0,
            )
        name = getattr(item, "name", "") or getattr(getattr(item, "segment", None), "name", "")
        error = rms(original, path)
        label = f"{name} ({error:.1f} {units.replace('_', ' ')})".lstrip()
        ax.text(col, row - 0.5, label, ha="center", va="bottom", fontsize=6)
    rows = max(1, -(-len(items) // columns))
    ax.set_xlim(-0.6, columns - 0.4)
    ax.set_ylim(rows - 0.4, -0.6)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title, fontsize=9)
    return ax


_BAR_METRICS = ("rms", "segment_rms", "validity")


def evaluation_bars(
    results: ExperimentResults, *, metric: str = "rms", ax: Axes | None = None
) -> Axes:
    """Draw the paper's Fig. 9 evaluations per motion as grouped bars.

    - ``"rms"``: whole-motion RMS against the input (mean of the arms) of each
      reconstruction mode (coloured as in :func:`reconstruction`: basic orange, scaled
      blue) and of each distortion level (grey);
    - ``"segment_rms"``: mean per-segment RMS of each reconstruction mode;
    - ``"validity"``: true positives, false positives and false negatives, stacked.

    When reconstruction did not run, its bars are absent and a note says so.

    Parameters
    ----------
    results : ExperimentResults
        From ``primimit.experiment.paper_experiment``.
    metric : {"rms", "segment_rms", "validity"}, default "rms"
        Which panel.
    ax : matplotlib Axes, optional
        Where to draw; a new figure if None.

    Returns
    -------
    matplotlib Axes
        One bar patch per motion and series.
    """
    check_choice(metric, "metric", _BAR_METRICS)
    ax = axes(ax, (9.0, 3.5))
    motions = results.motions
    x = np.arange(len(motions))
    if metric == "validity":
        bottom = np.zeros(len(motions))
        parts = (
            ("true_positives", "TP", "tab:green"),
            ("false_positives", "FP", "tab:red"),
            ("false_negatives", "FN", "0.6"),
        )
        for attr, label, colour in parts:
            counts = np.asarray([getattr(m.validity, attr) for m in motions], dtype=float)
            ax.bar(x, counts, 0.6, bottom=bottom, label=label, color=colour)
            bottom += counts
        ax.set_ylabel("segments")
    else:
        series: list[tuple[str, list[float], str]] = []
        field = "reconstruction_rms" if metric == "rms" else "segment_rms"
        for k, mode in enumerate(results.modes):
            values = [m.mean(field, mode) for m in motions]
            series.append((f"reconstruction ({mode})", values, _MODE_COLOURS[k % 3]))
        if metric == "rms":
            for k, d in enumerate(results.parameters.get("distortion_levels", [])):
                values = [m.mean("distortion_rms", float(d)) for m in motions]
                series.append((f"distortion d={d:g}", values, _DISTORTION_GREYS[k % 3]))
        width = 0.8 / max(1, len(series))
        for k, (label, values, colour) in enumerate(series):
            ax.bar(
                x + (k - (len(series) - 1) / 2) * width,
                np.nan_to_num(values),
                width,
                label=label,
                color=colour,
            )
        if not results.modes:
            ax.text(
                0.5,
                0.9,
                "reconstruction not available: " + results.notes.get("reconstruction", ""),
                transform=ax.transAxes,
                ha="center",
                fontsize=7,
            )
        ax.set_ylabel("RMS (px)")
    ax.set_xticks(x, [m.name for m in motions], rotation=20, fontsize=7)
    if ax.patches:
        ax.legend(fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.28), ncols=2)
    titles = {
        "rms": "Whole-motion RMS against the input",
        "segment_rms": "Mean per-segment RMS",
        "validity": "Segment validity",
    }
    ax.set_title(titles[metric], fontsize=9)
    return ax


def noise_sweep(
    sweep: NoiseSweep,
    ax: Axes | None = None,
    *,
    metrics: Sequence[str] = ("precision", "recall", "f1"),
    ylabel: str | None = None,
) -> Axes:
    """Draw metrics against the distortion level: mean over seeds, with the spread.

    Parameters
    ----------
    sweep : NoiseSweep
        From ``primimit.experiment.noise_sweep``.
    ax : matplotlib Axes, optional
        Where to draw; a new figure if None.
    metrics : sequence of str
        Metric names of the sweep's levels (``sweep.metric_names``); the legend spells
        them out (``"reconstruction_rms:scaled"`` is "RMS (scaled)", ``"f1"`` is "F1").
        Metrics of a reconstruction mode take its colour in :func:`reconstruction` (basic
        orange, scaled blue); per-segment RMS is dashed.
    ylabel : str, optional
        Y-axis label.

    Returns
    -------
    matplotlib Axes
        One error-bar container per metric (``ax.containers``).
    """
    ax = axes(ax, (6.0, 3.5))
    levels = np.asarray([lv.level for lv in sweep.levels])
    for metric in metrics:
        name, _, mode = metric.partition(":")
        style: dict[str, Any] = {}
        if mode in _MODES:  # the modes' colours of Fig. 8 and 9; per-segment RMS dashed
            style["color"] = _MODE_COLOURS[_MODES.index(mode)]
            style["linestyle"] = "--" if name == "segment_rms" else "-"
        ax.errorbar(
            levels,
            sweep.means(metric),
            yerr=sweep.stds(metric),
            marker="o",
            markersize=3,
            capsize=3,
            label=_metric_label(metric),
            **style,
        )
    ax.set_xlabel("distortion level d (px)")
    if ylabel:
        ax.set_ylabel(ylabel)
    if metrics:
        ax.legend(fontsize=7)
    ax.set_title(
        f"Noise sweep on the {sweep.motion} motion ({len(sweep.levels[0].seeds)} seeds)"
        if sweep.levels
        else "Noise sweep",
        fontsize=9,
    )
    return ax


_METRIC_WORDS = {
    "f1": "F1",
    "n_valid": "valid segments",
    "reconstruction_rms": "RMS",
    "segment_rms": "per-segment RMS",
    "distortion_rms": "distortion RMS",
}


def _metric_label(metric: str) -> str:
    """A sweep metric's name in words: ``"segment_rms:basic"`` -> "per-segment RMS (basic)"."""
    name, _, mode = metric.partition(":")
    words = _METRIC_WORDS.get(name, name.replace("_", " "))
    return f"{words} ({mode})" if mode else words
