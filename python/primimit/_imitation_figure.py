"""``primimit imitate``'s figure: the robot's hand paths, written as ``hand_paths.png``.

Kept out of :mod:`primimit.cli` (which only calls :func:`save_hand_paths`) so that the
command stays short; matplotlib is imported only here, and the figure is skipped when it is
missing.
"""

from __future__ import annotations

import importlib.util
import io
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ._fileio import write_atomic
from ._typing import FloatArray

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["hand_paths_figure", "save_hand_paths"]


def save_hand_paths(
    imitation: Any, via_points: Mapping[str, FloatArray], path: Path, *, source: str
) -> Path | None:
    """Write :func:`hand_paths_figure` as a PNG; None (nothing written) without matplotlib."""
    if importlib.util.find_spec("matplotlib") is None:
        return None
    fig = hand_paths_figure(imitation, via_points, source=source)
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=100)
    return write_atomic(path, buffer.getvalue())


def hand_paths_figure(
    imitation: Any, via_points: Mapping[str, FloatArray], *, source: str
) -> Figure:
    """The hands, their targets and the via-points asked for, from the front.

    The title names the recording and gives, per arm, the hand's RMS against its targets
    and how many via-point frames lay beyond the robot's reach (moved to its edge): the
    numbers of ``imitation.json``, beside the picture that shows where they come from.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from .plot import robot_hand_paths

    fig = Figure(figsize=(6.4, 5.0), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    robot_hand_paths(imitation.hand_positions, imitation.targets, ax=ax, requested=via_points)
    n = {arm: int(np.shape(v)[0]) for arm, v in via_points.items()}
    numbers = "".join(
        f"\n{arm} hand: RMS {100 * rms:.2f} cm to its targets,"
        f" {imitation.unreachable_frames.get(arm, 0)} of {n.get(arm, 0)} frames out of reach"
        for arm, rms in sorted(imitation.tracking_rms.items())
    )
    ax.set_title(f"{Path(source).name}: the robot's hands from the front{numbers}", fontsize=8)
    ax.legend(fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncols=3)
    return fig
