"""``primimit imitate``'s figures: ``reconstruction.png`` and ``hand_paths.png``.

Kept out of :mod:`primimit.cli` (which only calls :func:`save_figures`) so that the
command stays short; matplotlib is imported only here, and the figures are skipped when it
is missing.
"""

from __future__ import annotations

import importlib.util
import io
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._common.arrays import FloatArray
from .._common.fileio import write_atomic
from ..evaluation.metrics import rms

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..classification import Classification
    from ..pipeline import Streams

__all__ = ["hand_paths_figure", "reconstruction_figure", "save_figures"]


def save_figures(
    out: Path,
    streams: Streams,
    found: Mapping[str, Classification],
    paths: Mapping[str, FloatArray],
    mode: str,
    imitation: Any,
    via_points: Mapping[str, FloatArray],
) -> list[Path]:
    """Write both figures into ``out``; nothing (an empty list) without matplotlib."""
    if importlib.util.find_spec("matplotlib") is None:
        return []
    figures = {
        "reconstruction.png": reconstruction_figure(streams, found, paths, mode),
        "hand_paths.png": hand_paths_figure(imitation, via_points, source=streams.source),
    }
    written = []
    for name, fig in figures.items():
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=100)
        written.append(write_atomic(out / name, buffer.getvalue()))
    return written


def _figure(width: float, height: float, cols: int) -> tuple[Figure, list[Any]]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig, list(fig.subplots(1, cols, squeeze=False)[0])


def reconstruction_figure(
    streams: Streams,
    found: Mapping[str, Classification],
    paths: Mapping[str, FloatArray],
    mode: str,
) -> Figure:
    """Per arm the input against the reconstruction the robot was given, then the segments.

    Each arm's panel is in the streams' units (pixels, or a recording's shoulder widths),
    seen from the front, y down (3-D streams by their left and up axes), its legend
    giving the reconstruction's RMS against the input (in all its dimensions); the last panel
    is both arms' valid segments at their descriptions' indices (a tick where each starts).
    """
    from ..plot import reconstruction, segmentation

    arms = sorted(paths)
    fig, axes = _figure(4.6 * (len(arms) + 1), 4.6, len(arms) + 1)
    unit = streams.units.replace("_", " ")
    primitives = None
    for ax, arm in zip(axes, arms, strict=False):
        error = rms(streams.endpoints[arm], paths[arm])
        reconstruction(
            _front(streams.endpoints[arm]),
            {f"{mode} (RMS {error:.2f} {unit})": _front(paths[arm])},
            ax=ax,
            title=f"{arm} end-point: {len(found[arm].valid)} valid segments",
            units=streams.units,
        )
        # below the panel: a recording's path fills its panel, and the corner hid it
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncols=2)
        primitives = found[arm].primitives
    if primitives is not None:
        valid = [s for arm in arms for s in found[arm].valid]
        segmentation(valid, primitives, ax=axes[-1], title="valid segments, both arms")
    fig.suptitle(f"{Path(streams.source).name}: classification and reconstruction", fontsize=9)
    return fig


def _front(path: FloatArray) -> FloatArray:
    """A stream as a front camera sees it (x right, y down, as ``primimit.attend``).

    2-D streams already are; 3-D ones (forward, left, up: ``projection="3d"``) become
    (left, -up).
    """
    if path.shape[1] == 3:
        return np.column_stack([path[:, 1], -path[:, 2]])
    return path


def hand_paths_figure(
    imitation: Any, via_points: Mapping[str, FloatArray], *, source: str
) -> Figure:
    """The hands, their targets and the via-points asked for, from the front.

    The title names the recording and gives, per arm, the hand's RMS against its targets
    and how many via-point frames lay beyond the robot's reach (moved to its edge) and by
    how much at most: the numbers of ``imitation.json``, beside the picture that shows
    where they come from.
    """
    from ..plot import robot_hand_paths

    fig, (ax,) = _figure(6.4, 5.0, 1)
    robot_hand_paths(imitation.hand_positions, imitation.targets, ax=ax, requested=via_points)
    n = {arm: int(np.shape(v)[0]) for arm, v in via_points.items()}
    farthest = getattr(imitation, "max_saturation_m", {})
    numbers = "".join(
        f"\n{arm} hand: RMS {100 * value:.2f} cm to its targets,"
        f" {imitation.unreachable_frames.get(arm, 0)} of {n.get(arm, 0)} frames out of reach"
        + (f" (by up to {100 * farthest[arm]:.1f} cm)" if farthest.get(arm) else "")
        for arm, value in sorted(imitation.tracking_rms.items())
    )
    ax.set_title(f"{Path(source).name}: the robot's hands from the front{numbers}", fontsize=8)
    ax.legend(fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncols=3)
    return fig
