"""Hand-path scripts: the actions a performer's arm can be told to do.

Every action is written in the arm's shoulder frame (metres; ``x`` outward, ``y`` up,
see :mod:`primimit.synth._figure`), so one script on both arms gives a mirror-symmetric
movement. Angles are radians, measured from "outward" towards "up"; a positive sweep is
counter-clockwise in that frame (for the left arm, counter-clockwise as the camera sees
it; mirrored for the right arm).

An action starts where the previous one ended. :class:`Reach`, :class:`Hold` and
:class:`Spline` start from the current hand position; :class:`Circle`, :class:`Arc` and
:class:`FigureEight` have their own start point on their path. When that point is more
than :data:`SNAP_M` away, the performer first moves there along a minimum-jerk
``transition``; when it is closer, the shape is shifted to start at the hand, as a person
draws a circle from wherever the hand is.

A script is a sequence of these objects, or of mappings such as ``{"action": "reach",
"target_m": [0.15, 0.5], "duration_s": 1.0, "name": "up"}`` (see :func:`parse_action`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

from ..errors import ParameterError
from ._truth import KINDS

__all__ = [
    "ACTIONS",
    "REST_POSE_M",
    "SNAP_M",
    "Action",
    "Arc",
    "Circle",
    "FigureEight",
    "Hold",
    "Move",
    "Point",
    "Reach",
    "Spline",
    "parse_action",
]

Point = tuple[float, float]
"""A point (outward, up) in the shoulder frame, metres."""

REST_POSE_M: Point = (0.08, -0.55)
"""Where a script starts unless told otherwise: the arm hanging beside the body."""

SNAP_M = 0.01
"""A shape whose start is closer than this to the hand is shifted instead of approached."""


@dataclass(frozen=True, slots=True)
class Reach:
    """A straight reach from the current hand position to ``target_m`` (kind ``line``).

    Examples
    --------
    >>> Reach((0.15, 0.5), duration_s=1.0, name="up").kind
    'line'
    """

    target_m: Point
    duration_s: float = 1.0
    name: str = "reach"

    kind = "line"


@dataclass(frozen=True, slots=True)
class Move:
    """A straight move to ``target_m`` that is not a primitive (kind ``transition``).

    Used to get into position between demonstrations; it moves like a :class:`Reach`.
    """

    target_m: Point
    duration_s: float = 0.7
    name: str = "transition"

    kind = "transition"


@dataclass(frozen=True, slots=True)
class Circle:
    """One or more full turns around ``center_m`` (kind ``circle``, one segment per turn).

    ``start_angle`` fixes the start point; ``clockwise`` is the sense in the shoulder frame.
    One turn is a single minimum-jerk stroke; several turns are one continuous stroke whose
    speed ramps up during the first quarter turn and down during the last.
    """

    center_m: Point
    radius_m: float
    duration_s: float = 2.0
    start_angle: float = math.pi / 2.0
    turns: int = 1
    clockwise: bool = True
    name: str = "circle"

    kind = "circle"


@dataclass(frozen=True, slots=True)
class Arc:
    """Part of a circle: ``sweep`` radians from ``start_angle`` (kind ``arc``)."""

    center_m: Point
    radius_m: float
    start_angle: float
    sweep: float
    duration_s: float = 1.0
    name: str = "arc"

    kind = "arc"


@dataclass(frozen=True, slots=True)
class FigureEight:
    """Two touching loops of radius ``radius_m`` meeting at ``center_m`` (four ``arc`` s).

    The loops' centres lie on a line at ``angle`` through ``center_m`` (0: side by side).
    The first loop is drawn counter-clockwise, the second clockwise; each loop is one
    minimum-jerk stroke of ``duration_s / 2`` split into two half-loop arcs named
    ``name_1`` .. ``name_4``.
    """

    center_m: Point
    radius_m: float
    duration_s: float = 3.2
    angle: float = 0.0
    name: str = "arc"

    kind = "arc"


@dataclass(frozen=True, slots=True)
class Hold:
    """Hold the hand still (kind ``rest``); tremor and tracker noise still apply."""

    duration_s: float = 0.5
    name: str = "hold"

    kind = "rest"


@dataclass(frozen=True, slots=True)
class Spline:
    """A free path through ``points_m`` (a Catmull-Rom spline from the current position).

    ``kind`` labels the ground truth; it defaults to ``transition`` (no primitive).
    """

    points_m: tuple[Point, ...]
    duration_s: float = 1.0
    name: str = "spline"
    kind: str = "transition"


Action = Reach | Move | Circle | Arc | FigureEight | Hold | Spline
"""Any scripted action."""

ACTIONS: dict[str, type[Action]] = {
    "reach": Reach,
    "move": Move,
    "circle": Circle,
    "arc": Arc,
    "figure_eight": FigureEight,
    "hold": Hold,
    "spline": Spline,
}
"""Action names accepted by :func:`parse_action`, with their classes."""

_POINT_FIELDS = ("target_m", "center_m")


def parse_action(spec: Action | Mapping[str, Any], index: int = 0) -> Action:
    """Turn a mapping such as ``{"action": "reach", ...}`` into an action object.

    Parameters
    ----------
    spec : Action or mapping
        An action object (returned unchanged) or a mapping with an ``"action"`` key naming
        one of :data:`ACTIONS` and the action's fields as the other keys.
    index : int
        Position of the action in its script, for messages.

    Returns
    -------
    Action

    Raises
    ------
    ParameterError
        Unknown action or field, or a field of the wrong type.

    Examples
    --------
    >>> parse_action({"action": "hold", "duration_s": 0.3})
    Hold(duration_s=0.3, name='hold')
    >>> parse_action({"action": "wobble"})
    Traceback (most recent call last):
    ...
    primimit.errors.ParameterError: action 0: action: expected one of 'reach', 'move', \
'circle', 'arc', 'figure_eight', 'hold', 'spline', got 'wobble'
    """
    if isinstance(spec, Reach | Move | Circle | Arc | FigureEight | Hold | Spline):
        return spec
    if not isinstance(spec, Mapping):
        raise ParameterError(
            f"action {index}: expected an action object or a mapping, got {type(spec).__name__}"
        )
    kind = spec.get("action")
    if not isinstance(kind, str) or kind not in ACTIONS:
        listed = ", ".join(repr(k) for k in ACTIONS)
        raise ParameterError(f"action {index}: action: expected one of {listed}, got {kind!r}")
    cls = ACTIONS[kind]
    known = {f.name for f in fields(cls)}
    values: dict[str, Any] = {}
    for key, value in spec.items():
        if key == "action":
            continue
        if key not in known:
            listed = ", ".join(sorted(known))
            raise ParameterError(
                f"action {index} ({kind}): {key}: unknown field, expected one of {listed}"
            )
        values[key] = _coerce_field(kind, index, key, value)
    try:
        return cls(**values)
    except TypeError as exc:
        raise ParameterError(f"action {index} ({kind}): {exc}") from None


def _coerce_field(kind: str, index: int, key: str, value: object) -> object:
    where = f"action {index} ({kind}): {key}"
    if key in _POINT_FIELDS:
        return _as_point(value, where)
    if key == "points_m":
        if not isinstance(value, list | tuple) or not value:
            raise ParameterError(f"{where}: expected a non-empty list of points, got {value!r}")
        return tuple(_as_point(p, where) for p in value)
    if key in ("name", "kind"):
        if not isinstance(value, str):
            raise ParameterError(f"{where}: expected a string, got {value!r}")
        return value
    if key == "clockwise":
        if not isinstance(value, bool):
            raise ParameterError(f"{where}: expected true or false, got {value!r}")
        return value
    if key == "turns":
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParameterError(f"{where}: expected an integer, got {value!r}")
        return value
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ParameterError(f"{where}: expected a number, got {value!r}")
    return float(value)


def _as_point(value: object, where: str) -> Point:
    if (
        isinstance(value, list | tuple)
        and len(value) == 2
        and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    ):
        return (float(value[0]), float(value[1]))
    raise ParameterError(f"{where}: expected a point [outward_m, up_m], got {value!r}")


def check_kind(kind: str, where: str) -> None:
    """Raise ParameterError unless ``kind`` is a truth kind."""
    if kind not in KINDS:
        listed = ", ".join(repr(k) for k in KINDS)
        raise ParameterError(f"{where}: kind: expected one of {listed}, got {kind!r}")
