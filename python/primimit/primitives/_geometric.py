"""Position paths of the geometric primitive set (``PrimitiveSet.geometric``).

Shapes are drawn on a unit scale (gradients carry no size) in image convention: x right,
y down, so "up" is ``(0, -1)`` and "clockwise" is clockwise as seen on the screen.
"""

from __future__ import annotations

import numpy as np

from .._common.arrays import FloatArray

_DIRECTIONS = {
    "right": (1.0, 0.0),
    "up_right": (1.0, -1.0),
    "up": (0.0, -1.0),
    "up_left": (-1.0, -1.0),
    "left": (-1.0, 0.0),
    "down_left": (-1.0, 1.0),
    "down": (0.0, 1.0),
    "down_right": (1.0, 1.0),
}
# start angle on the screen, measured clockwise from the top
_STARTS = {"top": 0.0, "right": 0.5 * np.pi, "bottom": np.pi, "left": 1.5 * np.pi}
_PLANES = {"xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}


def progress(frames: int, *, minimum_jerk: bool) -> FloatArray:
    """Fraction of the path covered at each of ``frames + 1`` instants.

    Minimum jerk (Flash and Hogan 1985): ``s = 10 u^3 - 15 u^4 + 6 u^5``.
    """
    u = np.linspace(0.0, 1.0, frames + 1)
    return 10 * u**3 - 15 * u**4 + 6 * u**5 if minimum_jerk else u


def _circle(start: float, sweep: float, s: FloatArray) -> FloatArray:
    angle = start + sweep * s
    return np.column_stack([np.sin(angle), -np.cos(angle)])


def planar_shapes(
    *,
    line_frames: list[int],
    circle_frames: list[int],
    arc_frames: list[int],
    arc_degrees: list[float],
    minimum_jerk: bool,
) -> list[tuple[str, str, FloatArray]]:
    """``(name, kind, (frames + 1, 2) path)`` for every 2D shape and duration."""
    shapes: list[tuple[str, str, FloatArray]] = []
    for frames in line_frames:
        s = progress(frames, minimum_jerk=minimum_jerk)
        for name, (dx, dy) in _DIRECTIONS.items():
            shapes.append((f"line_{name}_{frames}", "line", np.outer(s, [dx, dy])))
    for frames in circle_frames:
        s = progress(frames, minimum_jerk=minimum_jerk)
        for sense, sign in (("cw", 1.0), ("ccw", -1.0)):
            shapes.append(
                (f"circle_{sense}_{frames}", "circle", _circle(0.0, sign * 2 * np.pi, s))
            )
    for frames in arc_frames:
        s = progress(frames, minimum_jerk=minimum_jerk)
        for degrees in arc_degrees:
            for start_name, start in _STARTS.items():
                for sense, sign in (("cw", 1.0), ("ccw", -1.0)):
                    sweep = sign * np.deg2rad(degrees)
                    name = f"arc_{start_name}_{sense}_{degrees:g}deg_{frames}"
                    shapes.append((name, "arc", _circle(start, sweep, s)))
    return shapes


def geometric_shapes(
    *,
    n_dims: int,
    line_frames: list[int],
    circle_frames: list[int],
    arc_frames: list[int],
    arc_degrees: list[float],
    minimum_jerk: bool,
) -> list[tuple[str, str, FloatArray]]:
    """The planar shapes, or for 3D each drawn in the three coordinate planes."""
    planar = planar_shapes(
        line_frames=line_frames,
        circle_frames=circle_frames,
        arc_frames=arc_frames,
        arc_degrees=arc_degrees,
        minimum_jerk=minimum_jerk,
    )
    if n_dims == 2:
        return planar
    shapes: list[tuple[str, str, FloatArray]] = []
    seen_lines: set[tuple[int, tuple[float, ...]]] = set()
    for plane, (a, b) in _PLANES.items():
        for name, kind, path in planar:
            spatial = np.zeros((path.shape[0], 3))
            spatial[:, a], spatial[:, b] = path[:, 0], path[:, 1]
            if kind == "line":
                key = (path.shape[0], tuple(np.sign(spatial[-1]).tolist()))
                if key in seen_lines:
                    continue  # an axis line already drawn in another plane
                seen_lines.add(key)
            shapes.append((f"{name}_{plane}", kind, spatial))
    return shapes
