"""Plots of the performer's hand paths (matplotlib, the optional ``plot`` extra)."""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._common.fileio import write_atomic
from ..errors import PrimimitError
from ._figure import ARMS
from ._motion import Motion

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["plot_hand_paths", "save_hand_path_plots"]

_KIND_COLOURS = {
    "line": "tab:blue",
    "circle": "tab:red",
    "arc": "tab:green",
    "rest": "0.75",
    "transition": "0.6",
}


def _pyplot() -> Any:
    try:
        import matplotlib

        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt
    except ImportError:  # pragma: no cover - depends on the environment
        raise PrimimitError("plotting needs matplotlib: pip install 'primimit[plot]'") from None
    return plt


def plot_hand_paths(motion: Motion, ax: Axes | None = None, *, show_figure: bool = True) -> Axes:
    """Draw both wrists' paths in image coordinates, coloured by ground-truth kind.

    Parameters
    ----------
    motion : Motion
        The motion to draw.
    ax : matplotlib Axes, optional
        Where to draw; a new figure if None.
    show_figure : bool
        Also draw the stick figure at the first frame, for orientation.

    Returns
    -------
    matplotlib Axes
    """
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots(figsize=(6.4, 4.8))
    width, height = motion.image_size
    if show_figure:
        _draw_stick(ax, motion)
    for arm in ARMS:
        path = motion.endpoints[arm]
        kinds = motion.frame_kinds(arm)
        for kind, colour in _KIND_COLOURS.items():
            masked = np.where((kinds == kind)[:, None], path, np.nan)
            primitive = kind in ("line", "circle", "arc")
            ax.plot(
                masked[:, 0],
                masked[:, 1],
                color=colour,
                lw=1.4 if primitive else 0.8,
                label=kind if arm == "left" else None,
            )
    ax.set_xlim(0, width)
    ax.set_ylim(height, 0)  # image coordinates: y down
    ax.set_aspect("equal")
    ax.set_title(f"{motion.name} ({motion.n_frames} frames at {motion.fps:g} fps)")
    ax.legend(loc="lower right", fontsize="small")
    return ax


def _draw_stick(ax: Axes, motion: Motion) -> None:
    first = next((k for k in range(motion.n_frames) if np.isfinite(motion.figure[k]).all()), 0)
    joints = dict(zip(motion.joint_names, motion.figure[first], strict=True))
    bones = [("head", "neck"), ("left_shoulder", "right_shoulder"), ("left_hip", "right_hip")]
    for arm in ARMS:
        bones += [(f"{arm}_shoulder", f"{arm}_elbow"), (f"{arm}_elbow", f"{arm}_wrist")]
        bones += [(f"{arm}_shoulder", f"{arm}_hip")]
    for a, b in bones:
        if a in joints and b in joints:
            xs, ys = zip(joints[a], joints[b], strict=True)
            ax.plot(xs, ys, color="0.85", lw=3, zorder=0)
    if "head" in joints and "neck" in joints:
        radius = 0.6 * float(np.hypot(*(joints["head"] - joints["neck"])))
        ax.add_patch(_circle(joints["head"], radius))


def _circle(centre: np.ndarray, radius: float) -> Any:
    from matplotlib.patches import Circle

    return Circle((float(centre[0]), float(centre[1])), radius, color="0.85", fill=False, lw=3)


def save_hand_path_plots(out_dir: str | os.PathLike[str], *, seed: int = 0) -> list[Path]:
    """Write PNGs of the training motion's and the six test motions' hand paths.

    Parameters
    ----------
    out_dir : path
        Directory to write ``training.png`` and ``<test motion>.png`` into (created).
    seed : int
        Seed of the motions.

    Returns
    -------
    list of Path
        The files written.
    """
    from ._motions import TEST_MOTIONS, test_motion, training_motion

    plt = _pyplot()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    motions = [training_motion(seed=seed)] + [test_motion(n, seed=seed) for n in TEST_MOTIONS]
    written = []
    for motion in motions:
        fig, ax = plt.subplots(figsize=(6.4, 4.8))
        plot_hand_paths(motion, ax)
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=100)
        plt.close(fig)
        # as every writer (docs/io.md, "What the writers promise"): a link is not followed
        written.append(write_atomic(out / f"{motion.name}.png", buffer.getvalue()))
    return written
