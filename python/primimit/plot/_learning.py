"""The learned descriptions with their clusters' members."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ._classification import _ARM_ORDER, _ROW_PITCH, primitive_paths
from ._common import axes, colour, rank

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from .._common.arrays import FloatArray
    from ..learning import Learning


def _cell(path: FloatArray) -> FloatArray:
    """A path centred on its box and scaled into a unit cell, as Fig. 6 draws one."""
    extent = float(np.max(np.ptp(path, axis=0))) or 1.0
    centred: FloatArray = (path - (path.max(axis=0) + path.min(axis=0)) / 2) / extent * 0.85
    return centred


def learned_primitives(learning: Learning, ax: Axes | None = None, *, members: int = 12) -> Axes:
    """Draw a learned set as Fig. 6 draws the default set, its clusters' members overlaid.

    Each description is drawn by :func:`primitive_paths` (a cell per description, one
    row per arm, lines, circles, then arcs); behind it, in its kind's colour and faint,
    up to ``members`` segments of its cluster (the cheapest first), each scaled into the
    cell as the description is. The cell's label adds the cluster's size.

    Parameters
    ----------
    learning : Learning
        From :func:`primimit.learning.learn_clusters`.
    ax : matplotlib Axes, optional
        Where to draw; a new figure if None.
    members : int, default 12
        The most members drawn per description.

    Returns
    -------
    matplotlib Axes
    """
    primitives = learning.primitives
    ax = axes(ax, (max(6.0, 1.0 * len(primitives) + 1.0), 3.0))
    order = sorted(range(len(primitives)), key=lambda i: rank(primitives, i))
    arms = [a for a in _ARM_ORDER if a in primitives.arms]
    column: dict[str, int] = dict.fromkeys(arms, 0)
    for i in order:
        arm = primitives.arms[i]
        row, col = _ROW_PITCH * arms.index(arm), column[arm]
        column[arm] += 1
        cluster = np.flatnonzero(learning.labels == i)
        cheapest = cluster[np.argsort(learning.costs[cluster], kind="stable")][:members]
        for k in cheapest.tolist():
            path = _cell(learning.segments[k].positions[:, :2])
            ax.plot(
                path[:, 0] + col,
                path[:, 1] + row,
                color=colour(primitives.kinds[i]),
                alpha=0.25,
                linewidth=0.8,
            )
        ax.text(col, row - 0.47, f"{cluster.size} segments", ha="center", fontsize=5)
    primitive_paths(primitives, ax)
    ax.set_title(
        f"Learned descriptions ({len(primitives)}) and their clusters' members"
        f" ({len(learning.segments)} segments; x right, y down)"
    )
    return ax
