"""Robot figures: hand paths against via-points, the torso's stick figure and its GIF."""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._common.arrays import ArrayLike, FloatArray
from .._common.fileio import atomic_output
from .._common.validate import as_float_array, as_trajectory, check_count, check_positive
from ..errors import ParameterError, PrimimitError, ShapeError
from ._common import axes

if TYPE_CHECKING:
    from matplotlib.axes import Axes


def robot_hand_paths(
    hand_positions: Mapping[str, ArrayLike],
    targets: Mapping[str, ArrayLike],
    ax: Axes | None = None,
    *,
    requested: Mapping[str, ArrayLike] | None = None,
) -> Axes:
    """Draw the robot's hand paths against their targets, from the front (y against z).

    Parameters
    ----------
    hand_positions : mapping of str to array_like of shape (n, 3)
        Per arm, the simulated hand positions (metres, robot frame).
    targets : mapping of str to array_like of shape (n, 3)
        Per arm, the via-points (same frame): ``Imitation.targets``, which are moved to the
        edge of the workspace where the via-points given lie beyond the robot's reach.
    ax : matplotlib Axes, optional
        Where to draw; a new figure if None.
    requested : mapping of str to array_like of shape (m, 3), optional
        Per arm, the via-points as given to ``primimit.actuate``, before that move: drawn
        in grey under the rest, so that what the robot could not reach shows. With them the
        ``targets`` are labelled "targets (within reach)", else "targets" (never
        "via-points": where the via-points lie beyond reach, the targets are not them).

    Returns
    -------
    matplotlib Axes
        Two lines per arm, plus one per arm of ``requested`` (drawn first).
    """
    ax = axes(ax, (5.0, 4.5))
    colours = {"left": "tab:blue", "right": "tab:red"}
    asked_for = dict(requested or {})
    for arm in sorted(asked_for):
        asked = as_trajectory(asked_for[arm], f"requested[{arm!r}]", dims=(3,), allow_nan=True)
        ax.plot(
            asked[:, 1],
            asked[:, 2],
            color="0.6",
            linewidth=0.8,
            linestyle=":" if arm == "right" else "-",
            label=f"{arm} via-points requested",
        )
    reached = "targets (within reach)" if requested else "targets"
    for arm in sorted(set(hand_positions) | set(targets)):
        colour = colours.get(arm, "tab:purple")
        if arm in targets:
            via = as_trajectory(targets[arm], f"targets[{arm!r}]", dims=(3,), allow_nan=True)
            ax.plot(
                via[:, 1],
                via[:, 2],
                linestyle="--",
                color=colour,
                linewidth=0.8,
                label=f"{arm} {reached}",
            )
        if arm in hand_positions:
            hand = as_trajectory(
                hand_positions[arm], f"hand_positions[{arm!r}]", dims=(3,), allow_nan=True
            )
            ax.plot(hand[:, 1], hand[:, 2], color=colour, linewidth=1.2, label=f"{arm} hand")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("y (m, robot's left)")
    ax.set_ylabel("z (m, up)")
    if ax.lines:
        ax.legend(fontsize=7)
    return ax


def torso_frame(
    points: ArrayLike,
    bones: Sequence[tuple[int, int]],
    ax: Axes | None = None,
) -> Axes:
    """Draw one frame of the torso's stick figure from the front (y against z).

    Parameters
    ----------
    points : array_like of shape (n_points, 3)
        Joint positions (metres, robot frame).
    bones : sequence of (int, int)
        Pairs of point indices joined by a bone.
    ax : matplotlib Axes, optional
        Where to draw; a new figure if None.

    Returns
    -------
    matplotlib Axes
        One line per bone.
    """
    ax = axes(ax, (4.0, 4.0))
    p = _points(points)
    for a, b in _bones(bones, len(p)):
        ax.plot(p[[a, b], 1], p[[a, b], 2], color="black", linewidth=2, marker="o", markersize=3)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("y (m)")
    ax.set_ylabel("z (m)")
    return ax


def torso_animation(
    frames: ArrayLike,
    bones: Sequence[tuple[int, int]],
    path: str | os.PathLike[str],
    *,
    fps: float = 30.0,
    every: int = 1,
    dpi: int = 72,
) -> Path:
    """Write the torso's stick figure over time as a GIF (matplotlib's PillowWriter).

    Seen from the front (y against z, metres), with the time of each frame in a corner.

    Parameters
    ----------
    frames : array_like of shape (n_frames, n_points, 3)
        Joint positions over time (metres, robot frame).
    bones : sequence of (int, int)
        Pairs of point indices joined by a bone.
    path : path-like
        The GIF to write (written under a temporary name, then renamed).
    fps : float, default 30.0
        Frame rate of ``frames``; the GIF plays in real time.
    every : int, default 1
        Keep every ``every``-th frame.
    dpi : int, default 72
        Resolution, 10 to 600.

    Returns
    -------
    Path

    Raises
    ------
    PrimimitError
        Pillow is not installed.
    ShapeError
        ``frames`` is not ``(n_frames, n_points, 3)``.
    ParameterError
        ``fps``, ``every`` or ``dpi`` out of range, or bones out of ``frames``.
    """
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from PIL import Image
    except ImportError:
        raise PrimimitError(
            "the torso animation needs matplotlib and pillow: pip install pillow"
        ) from None
    data = as_float_array(frames, "frames")
    if data.ndim != 3 or data.shape[2] != 3 or not data.shape[0] or not data.shape[1]:
        raise ShapeError(f"frames: expected shape (n_frames, n_points, 3), got shape {data.shape}")
    rate = check_positive(fps, "fps")
    check_count(every, "every", minimum=1)
    # A figure is (4 dpi)^2 pixels a frame: dpi=0 failed inside matplotlib, dpi=10**5 would
    # ask for gigabytes.
    check_count(dpi, "dpi", minimum=10, maximum=600)
    pairs = _bones(bones, data.shape[1])
    kept = data[::every]
    fig = Figure(figsize=(4.0, 4.0), dpi=dpi)
    canvas: Any = FigureCanvasAgg(fig)  # its blitting methods are untyped
    draw = _animation_frames(fig, kept, pairs, every / rate)
    # The axes, ticks and labels are the same in every frame: draw them once and blit the
    # moving artists over them (redrawing the text every frame was most of the time).
    moving = draw(0)
    for artist in moving:
        artist.set_animated(True)
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    images = []
    for k in range(kept.shape[0]):
        draw(k)
        canvas.restore_region(background)
        for artist in moving:
            fig.draw_artist(artist)
        images.append(Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3].copy()))
    target = Path(path)
    with atomic_output(target) as handle:
        images[0].save(
            handle,
            format="GIF",
            save_all=True,
            append_images=images[1:],
            duration=round(1000.0 / max(1, round(rate / every))),
            loop=0,
        )
    return target


def _animation_frames(
    fig: Any, data: FloatArray, pairs: list[tuple[int, int]], dt_s: float
) -> Callable[[int], list[Any]]:
    """Lay out the stick figure's axes on ``fig``; return the function drawing frame k.

    The layout is fixed once, before the first frame, so that the labels stay inside the
    image (the GIF's frames are all the same size), and a clock in the corner says which
    moment of the motion a frame shows.
    """
    ax = fig.add_subplot()
    lines = [
        ax.plot([], [], color="black", linewidth=2, marker="o", markersize=3)[0] for _ in pairs
    ]
    clock = ax.text(0.03, 0.97, "", transform=ax.transAxes, va="top", fontsize=8)
    finite = data[np.isfinite(data).all(axis=2)]
    low, high = finite.min(axis=0), finite.max(axis=0)
    pad = 0.1 * float(np.max(high - low) or 1.0)
    ax.set_xlim(low[1] - pad, high[1] + pad)
    ax.set_ylim(low[2] - pad, high[2] + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("y (m, robot's left)")
    ax.set_ylabel("z (m, up)")
    fig.tight_layout()

    def draw(k: int) -> list[Any]:
        for line, (a, b) in zip(lines, pairs, strict=True):
            line.set_data(data[k, [a, b], 1], data[k, [a, b], 2])
        clock.set_text(f"t = {k * dt_s:.1f} s")
        return [*lines, clock]

    return draw


def _points(points: ArrayLike) -> FloatArray:
    p = as_float_array(points, "points")
    if p.ndim != 2 or p.shape[1] != 3:
        raise ShapeError(f"points: expected shape (n_points, 3), got shape {p.shape}")
    return p


def _bones(bones: Sequence[tuple[int, int]], n_points: int) -> list[tuple[int, int]]:
    pairs = [(int(a), int(b)) for a, b in bones]
    for a, b in pairs:
        if not (0 <= a < n_points and 0 <= b < n_points):
            raise ParameterError(f"bones: expected indices in [0, {n_points}), got ({a}, {b})")
    return pairs
