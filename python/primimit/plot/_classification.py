"""Classification figures: descriptions, responses, ``L`` and ``Q``, stair steps."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from .._common.validate import check_choice, check_count
from ..errors import ParameterError
from ._common import KIND_MARKERS, axes, colour, rank, signals

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from ..evaluation.experiment import NoiseSweep
    from ..primitives import PrimitiveSet

_KIND_ORDER = ("line", "circle", "arc")
_ARM_ORDER = ("left", "right", "any")
_ROW_PITCH = 1.35


def primitive_paths(primitives: PrimitiveSet, ax: Axes | None = None) -> Axes:
    """Draw every description's unravelled gradients (the paper's Fig. 6, left).

    Each description's path (unit steps from the origin, a dot at its start) is scaled
    into a cell of a grid with one row per arm and, left to right, lines, circles, then
    arcs. One line each.

    Parameters
    ----------
    primitives : PrimitiveSet
        The set (2-D descriptions; 3-D ones are drawn by their first two axes).
    ax : matplotlib Axes, optional
        Where to draw; a new figure if None.

    Returns
    -------
    matplotlib Axes
    """
    ax = axes(ax, (12.0, 2.8))
    order = sorted(range(len(primitives)), key=lambda i: rank(primitives, i))
    arms = [a for a in _ARM_ORDER if a in primitives.arms]
    column: dict[str, int] = dict.fromkeys(arms, 0)
    for i in order:
        path = primitives[i].path()[:, :2]
        extent = float(np.max(np.ptp(path, axis=0))) or 1.0
        centred = (path - (path.max(axis=0) + path.min(axis=0)) / 2) / extent * 0.85
        arm = primitives.arms[i]
        row, col = _ROW_PITCH * arms.index(arm), column[arm]
        column[arm] += 1
        ax.plot(
            centred[:, 0] + col,
            centred[:, 1] + row,
            color=colour(primitives.kinds[i]),
            marker="o",
            markersize=3,
            markevery=[0],
        )
        ax.text(col, row + 0.47, primitives.names[i], ha="center", va="top", fontsize=6)
    ax.set_yticks([_ROW_PITCH * k for k in range(len(arms))], [f"{a} arm" for a in arms])
    ax.set_xticks([])
    ax.set_xlim(-0.6, max(column.values(), default=1) - 0.4)
    ax.set_ylim(_ROW_PITCH * (len(arms) - 1) + 0.75, -0.5)  # image coordinates: y down
    ax.set_aspect("equal")
    ax.set_title("Descriptions: unravelled unit gradients (x right, y down)")
    return ax


def responses(
    classification: Any,
    ax: Axes | None = None,
    *,
    primitives: PrimitiveSet | None = None,
    scale: str = "row",
) -> Axes:
    """Draw ``R_i(t)`` of one stream as a heat map (the paper's Fig. 6, right).

    Rows are descriptions grouped by arm (the paper's two columns), then lines, circles
    and arcs, each labelled with its name and its index in the set (the ``Q(t)`` of
    :func:`active_description`); a white line separates the arms. Where a description
    does not fit (``R = 0``) the cell is blank. One image and a colour bar.

    The colour scale: ``R_i`` grows with the description's length ``l_i``, and an exact
    match scores ``l_i / eps`` (about 1e10), so one scale for every row, even a
    logarithmic one, is nearly one colour. By default (``scale="row"``) each row runs from
    its own 1st to its own 99th percentile (its baseline to its best matches; higher values
    take the top colour): when each description responds, against itself, which is what
    the paper's figure shows. ``scale="log"`` is one logarithmic scale for all rows, from
    the 1st percentile to the maximum, for comparing rows.

    Parameters
    ----------
    classification : Classification or StreamResult
        One stream's classification, or its ``primimit.experiment.StreamResult`` (kept
        with traces).
    ax : matplotlib Axes, optional
        Where to draw; a new figure if None.
    primitives : PrimitiveSet, optional
        The set, needed with a StreamResult (a Classification carries its own).
    scale : {"row", "log"}, default "row"
        Each row from its own 1st to 99th percentile, or one log scale for all rows.

    Returns
    -------
    matplotlib Axes

    Raises
    ------
    ParameterError
        No responses were kept (classify with ``keep_responses=True``), or a bad ``scale``.
    """
    check_choice(scale, "scale", ("row", "log"))
    sig = signals(classification, primitives)
    if sig.responses is None:
        raise ParameterError(
            "classification: expected responses; classify with keep_responses=True"
        )
    matrix = np.asarray(sig.responses, dtype=np.float64)
    ps = sig.primitives
    ax = axes(ax, (10.0, 5.0))
    order = sorted(range(len(ps)), key=lambda i: rank(ps, i))
    shown = np.ma.masked_less_equal(matrix[order], 0.0)  # 0: the description does not fit
    if scale == "row":
        shown, norm, label = _per_row(shown), None, "$R_i(t)$, per row: 1st to 99th percentile"
    else:
        shown, norm, label = shown, _log_norm(shown.compressed()), "$R_i(t)$ (log scale)"
    image = ax.imshow(
        shown,
        aspect="auto",
        interpolation="nearest",
        cmap="viridis",
        norm=norm,
        vmin=0.0 if norm is None else None,
        vmax=1.0 if norm is None else None,
        extent=(-0.5, matrix.shape[1] - 0.5, len(order) - 0.5, -0.5),
    )
    bar = ax.figure.colorbar(image, ax=ax, label=label)
    if scale == "row":
        bar.set_ticks([0.0, 1.0], labels=["row's 1st", "99th"])
    # Each row's index too: Q(t) and the stair plots number descriptions in the set's
    # order, these rows are grouped by arm and kind.
    ax.set_yticks(range(len(order)), [f"{ps.names[i]} ({i})" for i in order], fontsize=6)
    arms = [ps.arms[i] for i in order]
    for k in range(1, len(arms)):
        if arms[k] != arms[k - 1]:
            ax.axhline(k - 0.5, color="white", linewidth=1.5)
    ax.set_xlabel("t (frame)")
    stream = f"{sig.arm} end-point" if sig.arm else "stream"
    ax.set_title(f"Responses of the {stream} to every description", fontsize=9)
    return ax


def _per_row(shown: np.ma.MaskedArray) -> np.ma.MaskedArray:
    """Each row mapped from its 1st to its 99th percentile onto 0 to 1, clipped."""
    rows = []
    for row in shown:
        values = row.compressed()
        low, high = np.percentile(values, [1, 99]) if values.size else (0.0, 1.0)
        rows.append(np.ma.clip((row - low) / (high - low if high > low else 1.0), 0.0, 1.0))
    return np.ma.array(rows, mask=np.ma.getmaskarray(shown))


def _log_norm(positive: np.ndarray) -> Any:
    """A log scale from the 1st percentile to the maximum, or None without values."""
    if not positive.size:
        return None
    from matplotlib.colors import LogNorm

    return LogNorm(vmin=float(np.percentile(positive, 1)), vmax=float(positive.max()))


def best_response(
    classification: Any,
    ax: Axes | None = None,
    *,
    primitives: PrimitiveSet | None = None,
) -> Axes:
    """Draw ``L(t)``, the winning response, with the valid segments shaded (Fig. 7, top).

    Parameters
    ----------
    classification : Classification or StreamResult
        One stream's classification, or its ``primimit.experiment.StreamResult`` (kept
        with traces).
    ax : matplotlib Axes, optional
        Where to draw; a new figure if None.
    primitives : PrimitiveSet, optional
        The set, needed with a StreamResult (a Classification carries its own).

    Returns
    -------
    matplotlib Axes
        One line (log y axis); one shaded span per valid segment.
    """
    sig = signals(classification, primitives)
    ax = axes(ax, (10.0, 2.5))
    for seg in sig.valid:
        ax.axvspan(seg.start - 0.5, seg.end + 0.5, color=colour(seg.kind), alpha=0.15, lw=0)
    n = len(sig.best_response)
    ax.plot(np.arange(n), sig.best_response, color="black", linewidth=0.8)
    if np.any(sig.best_response > 0):
        ax.set_yscale("log")  # exact matches reach l / eps; see responses()
    ax.set_xlabel("t (frame)")
    ax.set_ylabel("$L(t)$")
    ax.set_xlim(-0.5, n - 0.5)
    return ax


def active_description(
    classification: Any,
    ax: Axes | None = None,
    *,
    primitives: PrimitiveSet | None = None,
    valid_only: bool = False,
) -> Axes:
    """Draw ``Q(t)`` with the kinds by marker (the paper's Fig. 7).

    Crosses for lines, circles for circles, triangles for arcs, named by a legend beside the
    axes. With ``valid_only=True`` only the instants inside valid segments are drawn (Fig.
    7, right: after thresholding).

    Parameters
    ----------
    classification : Classification or StreamResult
        One stream's classification, or its ``primimit.experiment.StreamResult`` (kept
        with traces).
    ax : matplotlib Axes, optional
        Where to draw; a new figure if None.
    primitives : PrimitiveSet, optional
        The set, needed with a StreamResult (a Classification carries its own).
    valid_only : bool, default False
        Only instants of valid segments.

    Returns
    -------
    matplotlib Axes
        One marker line per kind present.
    """
    sig = signals(classification, primitives)
    ps = sig.primitives
    ax = axes(ax, (10.0, 3.0))
    q = sig.best
    t = np.arange(len(q))
    keep = q >= 0
    if valid_only:
        inside = np.zeros(len(q), dtype=bool)
        for seg in sig.valid:
            inside[seg.start : seg.end + 1] = True
        keep &= inside
    kinds = np.asarray(ps.kinds, dtype=object)
    for kind in dict.fromkeys(ps.kinds):
        mask = keep.copy()
        mask[keep] = kinds[q[keep]] == kind
        if mask.any():
            ax.plot(
                t[mask],
                q[mask],
                linestyle="none",
                marker=KIND_MARKERS.get(kind, "s"),
                markersize=3,
                markerfacecolor="none",
                color=colour(kind),
                label=kind,
            )
    ax.set_ylim(len(ps), -1)
    ax.set_xlim(-0.5, len(q) - 0.5)
    ax.set_xlabel("t (frame)")
    ax.set_ylabel("$Q(t)$ (description)")
    if ax.lines:
        # Beside the axes, not in them: inside, any corner hides markers (lower right: the
        # arcs, which come last in index and in time in the training motion).
        ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=7, frameon=False)
    return ax


def segmentation(
    segments: Iterable[Any],
    primitives: PrimitiveSet,
    *,
    truth: Iterable[Any] = (),
    ax: Axes | None = None,
    title: str | None = None,
) -> Axes:
    """Draw valid segments as a stair step against ground truth (the paper's Fig. 11).

    A segment is a horizontal bar at its description's index over the frames it explains,
    coloured by kind, with a tick where it starts (overlapping detections of one
    description would otherwise merge into one bar). A truth segment whose name is a
    description's (``name`` or ``<arm>_<name>``) is a wide grey bar at that index; the
    descriptions are indexed in the order they appear in the training motion, hence the
    stairs. Other primitive truth segments (test motions) are shaded spans coloured by
    kind.

    Parameters
    ----------
    segments : iterable of Segment
        Valid segments (``index``, ``kind``, ``first_frame``, ``last_frame``); several
        streams may be mixed.
    primitives : PrimitiveSet
        The set the indices refer to.
    truth : iterable of TruthSegment or SegmentRow
        Ground truth (``arm``, ``name``, ``kind``, ``start_frame``, ``end_frame``).
    ax : matplotlib Axes, optional
        Where to draw; a new figure if None.
    title : str, optional
        Axes title.

    Returns
    -------
    matplotlib Axes
        One line per detected segment and per matched truth segment, one span per other
        primitive truth segment.
    """
    ax = axes(ax, (8.0, 4.0))
    names = {n: i for i, n in enumerate(primitives.names)}
    for t in truth:
        if t.kind not in _KIND_ORDER:
            continue
        index = names.get(f"{t.arm}_{t.name}", names.get(t.name))
        if index is None:
            ax.axvspan(t.start_frame, t.end_frame, color=colour(t.kind), alpha=0.12, lw=0)
        else:
            ax.plot(
                [t.start_frame, t.end_frame],
                [index, index],
                color="0.75",
                linewidth=7,
                solid_capstyle="butt",
            )
    for seg in segments:
        # The tick at the start tells segments apart: consecutive detections of one
        # description overlap (each explains l_i frames past its last window start) and
        # their bars would merge into one, hiding dozens of segments on a recording.
        ax.plot(
            [seg.first_frame, seg.last_frame],
            [seg.index, seg.index],
            color=colour(seg.kind),
            linewidth=2.5,
            solid_capstyle="butt",
            marker="|",
            markersize=7,
            markeredgewidth=1.2,
            markevery=[0],
        )
    ax.set_ylim(len(primitives) - 0.5, -0.5)
    ax.set_xlabel("frame")
    ax.set_ylabel("description")
    if title:
        ax.set_title(title, fontsize=9)
    return ax


def noise_segmentation(
    sweep: NoiseSweep,
    primitives: PrimitiveSet,
    *,
    axes: Sequence[Axes] | None = None,
    columns: int = 3,
) -> list[Axes]:
    """One stair-step panel per noise level, after the manual segmentation (Fig. 11).

    Panel 0 is the ground truth alone; panel ``k`` the first seed's valid segments (both
    arms) at the sweep's ``k``-th level, titled with that seed's true positives, false
    positives and false negatives (the default sweep's ``d = 1: TP 43, FP 55, FN 3``).

    Parameters
    ----------
    sweep : NoiseSweep
        From ``primimit.experiment.noise_sweep``.
    primitives : PrimitiveSet
        The set classified against.
    axes : sequence of matplotlib Axes, optional
        At least ``1 + len(sweep.levels)`` axes; a new figure if None.
    columns : int, default 3
        Grid columns of the new figure, 1 to 100.

    Returns
    -------
    list of matplotlib Axes
        The panels used.
    """
    n = 1 + len(sweep.levels)
    if axes is None:
        import matplotlib.pyplot as plt

        # bounded: each column is a row of subplots of 4 inches
        columns = check_count(columns, "columns", minimum=1, maximum=100)
        rows = -(-n // columns)
        _, grid = plt.subplots(rows, columns, figsize=(4.0 * columns, 2.8 * rows), squeeze=False)
        axes = list(grid.ravel())
        for extra in axes[n:]:
            extra.set_visible(False)
    if len(axes) < n:
        raise ParameterError(f"axes: expected at least {n} axes, got {len(axes)}")
    panels = list(axes[:n])
    segmentation([], primitives, truth=sweep.truth, ax=panels[0], title="manual segmentation")
    for ax, level in zip(panels[1:], sweep.levels, strict=True):
        found = [s for arm in sorted(level.valid) for s in level.valid[arm]]
        # The panel's counts (its seed's), so that it reads against the sweep's table.
        counts = ", ".join(
            f"{short} {level.metrics[name][0]:.0f}"
            for name, short in _COUNTS
            if level.metrics.get(name)
        )
        title = f"d = {level.level:g}" + (f": {counts}" if counts else "")
        segmentation(found, primitives, truth=sweep.truth, ax=ax, title=title)
    return panels


_COUNTS = (("true_positives", "TP"), ("false_positives", "FP"), ("false_negatives", "FN"))
