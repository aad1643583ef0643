"""Turn a script of actions into timed strokes, applying per-repetition variability.

A *stroke* is one timed movement: a path ``s -> point`` over ``s`` in [0, 1], a duration
and a timing profile, plus breakpoints in ``s`` that split it into ground-truth segments
(a three-turn circle is one stroke and three ``circle`` segments). Validation happens here,
against the nominal script, so a bad script fails the same way whatever the seed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._common import limits as _limits
from .._common.arrays import FloatArray
from ..errors import ParameterError
from ._actions import (
    SNAP_M,
    Action,
    Arc,
    Circle,
    FigureEight,
    Hold,
    Move,
    Point,
    Reach,
    Spline,
    check_kind,
    parse_action,
)
from ._circles import PathFn, tilted, uneven
from ._figure import Body
from ._variability import Variability

__all__ = ["Stroke", "expand_script", "transition_duration_s"]


@dataclass(frozen=True, slots=True)
class Stroke:
    """One timed movement of one arm (internal)."""

    duration_s: float
    path: PathFn
    profile: str
    ramp: float
    breaks: tuple[float, ...]
    labels: tuple[tuple[str, str], ...]


def transition_duration_s(distance_m: float) -> float:
    """Duration of an unhurried move between two shapes: 0.25 s plus 0.9 s per metre.

    The minimum-jerk peak speed is then 1.875 * D / T, about 1 m/s for a 0.3 m move, in the
    range of the self-paced reaches of Flash and Hogan (1985).
    """
    return 0.25 + 0.9 * distance_m


class _Draws:
    """Per-action random factors; always drawn, so scripts stay aligned across arms."""

    def __init__(self, rngs: _Streams, variability: Variability, tilt_direction: float) -> None:
        z = np.clip(rngs.geometry.standard_normal(4), -3.0, 3.0)
        t = np.clip(rngs.timing.standard_normal(2), -3.0, 3.0)
        v = variability
        self.amplitude = 1.0 + v.amplitude_cv * float(z[0])
        self.offset = (v.position_sd_m * float(z[1]), v.position_sd_m * float(z[2]))
        self.shape = v.curvature_sd * float(z[3])
        self.duration = 1.0 + v.duration_cv * float(t[0])
        self.transition = 1.0 + v.duration_cv * float(t[1])
        # Own streams, so that switching tilt or uneven speed on leaves the rest as it was.
        self.cos_tilt = math.cos(v.circle_tilt_rad)
        self.tilt_direction = tilt_direction
        self.speed_ratio = v.circle_speed_ratio
        self.speed_phase = float(rngs.circle_speed.uniform(0.0, 2.0 * math.pi))

    def seen(self, path: PathFn, center: Point) -> PathFn:
        """The path as the camera sees it when drawn in the tilted plane."""
        return tilted(path, center, cos_tilt=self.cos_tilt, direction_rad=self.tilt_direction)


@dataclass(frozen=True, slots=True)
class _Streams:
    """One arm's random streams for the per-action factors."""

    geometry: np.random.Generator
    timing: np.random.Generator
    circle_speed: np.random.Generator


def _line(start: Point, end: Point, bow: float) -> PathFn:
    p0 = np.asarray(start)
    d = np.asarray(end) - p0
    normal = np.array([-d[1], d[0]])  # |normal| = |d|, so bow is a fraction of the length

    def path(s: FloatArray) -> FloatArray:
        bulge = bow * np.sin(np.pi * s)
        return np.asarray(p0 + s[:, None] * d + bulge[:, None] * normal, dtype=np.float64)

    return path


def _round(center: Point, radius: float, start_angle: float, sweep: float, ecc: float) -> PathFn:
    c = np.asarray(center)

    def path(s: FloatArray) -> FloatArray:
        theta = start_angle + sweep * s
        rho = radius * (1.0 + ecc * np.cos(2.0 * (theta - start_angle)))
        return np.asarray(
            c + rho[:, None] * np.column_stack([np.cos(theta), np.sin(theta)]), dtype=np.float64
        )

    return path


def _still(point: Point) -> PathFn:
    p = np.asarray(point, dtype=np.float64)

    def path(s: FloatArray) -> FloatArray:
        return np.array(np.broadcast_to(p, (s.shape[0], 2)), dtype=np.float64)

    return path


def _spline(points: Sequence[Point]) -> PathFn:
    # Uniform Catmull-Rom through the points, end points repeated as phantom neighbours.
    ctrl = np.asarray(points, dtype=np.float64)
    padded = np.vstack([ctrl[:1], ctrl, ctrl[-1:]])
    n_spans = ctrl.shape[0] - 1

    def path(s: FloatArray) -> FloatArray:
        u = np.clip(s, 0.0, 1.0) * n_spans
        k = np.minimum(u.astype(np.int64), n_spans - 1)
        t = (u - k)[:, None]
        p0, p1, p2, p3 = padded[k], padded[k + 1], padded[k + 2], padded[k + 3]
        return np.asarray(
            0.5
            * (
                2.0 * p1
                + (p2 - p0) * t
                + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t**2
                + (3.0 * p1 - p0 - 3.0 * p2 + p3) * t**3
            ),
            dtype=np.float64,
        )

    return path


def _shift(path: PathFn, by: FloatArray) -> PathFn:
    def shifted(s: FloatArray) -> FloatArray:
        return np.asarray(path(s) + by, dtype=np.float64)

    return shifted


def _first(path: PathFn) -> FloatArray:
    return np.asarray(path(np.zeros(1))[0], dtype=np.float64)


def _last(path: PathFn) -> Point:
    end = path(np.ones(1))[0]
    return (float(end[0]), float(end[1]))


class _Checker:
    """Validates one action against the nominal script; messages name action and field."""

    def __init__(self, arm: str, index: int, action: Action, body: Body) -> None:
        self.where = f"{arm} arm, action {index} ({type(action).__name__} {action.name!r})"
        self.body = body

    def fail(self, field: str, expected: str, got: object) -> ParameterError:
        return ParameterError(f"{self.where}: {field}: expected {expected}, got {got}")

    def positive(self, field: str, value: float) -> float:
        if not (isinstance(value, int | float) and math.isfinite(value) and value > 0.0):
            raise self.fail(field, "a finite number > 0", repr(value))
        return float(value)

    def duration(self, value: float) -> float:
        # a subnormal duration overflowed the stroke's time scale (time / duration) to inf
        shortest = _limits.SHORTEST_S
        if not (isinstance(value, int | float) and math.isfinite(value) and value >= shortest):
            raise self.fail("duration_s", f"a finite number >= {shortest:g}", repr(value))
        return float(value)

    def finite(self, field: str, value: float) -> float:
        if not (isinstance(value, int | float) and math.isfinite(value)):
            raise self.fail(field, "a finite number", repr(value))
        return float(value)

    def name(self, value: str) -> None:
        if not isinstance(value, str) or not value or any(c in value for c in ',\n\r"'):
            raise self.fail("name", "a non-empty name without commas, quotes or newlines", value)

    def reachable(self, field: str, path: PathFn) -> None:
        points = path(np.linspace(0.0, 1.0, 257))
        if not np.isfinite(points).all():
            raise self.fail(field, "finite coordinates", "non-finite values")
        far = float(np.hypot(points[:, 0], points[:, 1]).max())
        if far > self.body.arm_m + 1e-9:
            raise self.fail(
                field,
                f"a path within the arm's reach of {self.body.arm_m:.3f} m from the shoulder",
                f"a point {far:.3f} m away",
            )


def expand_script(
    script: Sequence[Action | dict[str, Any]],
    arm: str,
    *,
    start_m: Point,
    body: Body,
    variability: Variability,
    geometry_rng: np.random.Generator,
    timing_rng: np.random.Generator,
    tilt_rng: np.random.Generator,
    circle_speed_rng: np.random.Generator,
    speed: float,
) -> list[Stroke]:
    """Validate ``script`` and expand it into strokes for ``arm``.

    Raises
    ------
    ParameterError
        An unknown action, a bad field, or a path beyond the arm's reach; the message names
        the arm, the action's index and type, and the field.
    """
    current = np.asarray(start_m, dtype=np.float64)  # where the hand actually is
    nominal: Point = start_m  # where the script says it is
    strokes: list[Stroke] = []
    rngs = _Streams(geometry_rng, timing_rng, circle_speed_rng)
    # Drawn up front: a reach into a tilted shape aims at where that shape starts.
    directions = tilt_rng.uniform(0.0, math.pi, len(script))
    cos_tilt = math.cos(variability.circle_tilt_rad)
    for index, raw in enumerate(script):
        action = parse_action(raw, index)
        check = _Checker(arm, index, action, body)
        check.name(action.name)
        duration = check.duration(action.duration_s)
        draws = _Draws(rngs, variability, float(directions[index]))
        time_s = duration * draws.duration / speed
        if isinstance(action, Hold):
            strokes.append(_stroke(time_s, _still(_pt(current)), [(action.name, "rest")]))
            continue
        if isinstance(action, Reach | Move):
            target = _point(check, "target_m", action.target_m)
            check.reachable("target_m", _line(nominal, target, 0.0))
            ahead = _tilted_start(script, index, target, arm, body, cos_tilt, directions)
            aim = np.asarray(target if ahead is None else ahead) + draws.offset
            end = current + draws.amplitude * (aim - current)
            path = _line(_pt(current), _pt(end), draws.shape)
            strokes.append(_stroke(time_s, path, [(action.name, action.kind)]))
            current, nominal = path(np.ones(1))[0], target
            continue
        if isinstance(action, Spline):
            check_kind(action.kind, check.where)
            pts = [_point(check, "points_m", p) for p in action.points_m]
            if not pts:
                raise check.fail("points_m", "at least one point", "none")
            check.reachable("points_m", _spline([nominal, *pts]))
            moved = [
                _pt(current + draws.amplitude * (np.asarray(p) + draws.offset - current))
                for p in pts
            ]
            path = _spline([_pt(current), *moved])
            strokes.append(_stroke(time_s, path, [(action.name, action.kind)]))
            current, nominal = np.asarray(_last(path)), pts[-1]
            continue
        shapes, nominal_shapes, labels = _round_action(action, check, draws)
        for s in nominal_shapes:
            check.reachable("center_m, radius_m", s)
        gap = float(np.hypot(*(np.asarray(nominal) - _first(nominal_shapes[0]))))
        offset = current - _first(shapes[0])
        if gap < SNAP_M:
            shapes = [_shift(s, offset) for s in shapes]
        else:
            approach = _line(_pt(current), _pt(_first(shapes[0])), 0.0)
            trans_s = transition_duration_s(gap) * draws.transition / speed
            strokes.append(_stroke(trans_s, approach, [("transition", "transition")]))
        per = time_s / len(shapes)
        for s, lab in zip(shapes, labels, strict=True):
            strokes.append(_stroke(per, s, lab, turns=len(lab) if action.kind == "circle" else 1))
        current, nominal = np.asarray(_last(shapes[-1])), _last(nominal_shapes[-1])
    return strokes


def _tilted_start(
    script: Sequence[Action | dict[str, Any]],
    index: int,
    target: Point,
    arm: str,
    body: Body,
    cos_tilt: float,
    directions: FloatArray,
) -> Point | None:
    """Where a tilted circle or arc that the reach at ``index`` leads into starts.

    A script that reaches to the start of a circle or arc (past any holds) means the hand
    to arrive there; drawn in a tilted plane, the shape starts elsewhere, so the reach
    aims there instead (still a straight line; its truth is unchanged). Otherwise, or if
    the shape is malformed (the main loop reports that), None.
    """
    if cos_tilt == 1.0:
        return None
    for ahead in range(index + 1, len(script)):
        try:
            action = parse_action(script[ahead], ahead)
            if isinstance(action, Hold):
                continue
            if not isinstance(action, Circle | Arc):
                return None
            check = _Checker(arm, ahead, action, body)
            center = _point(check, "center_m", action.center_m)
            radius = check.positive("radius_m", action.radius_m)
            angle = check.finite("start_angle", action.start_angle)
        except ParameterError:
            return None
        start = (center[0] + radius * math.cos(angle), center[1] + radius * math.sin(angle))
        if math.hypot(start[0] - target[0], start[1] - target[1]) >= SNAP_M:
            return None
        direction = float(directions[ahead])
        seen = tilted(_still(start), center, cos_tilt=cos_tilt, direction_rad=direction)
        return _last(seen)
    return None


def _round_action(
    action: Circle | Arc | FigureEight, check: _Checker, draws: _Draws
) -> tuple[list[PathFn], list[PathFn], list[list[tuple[str, str]]]]:
    """Actual shapes, nominal shapes and the labels of each shape's segments."""
    center = _point(check, "center_m", action.center_m)
    radius = check.positive("radius_m", action.radius_m)
    moved = (center[0] + draws.offset[0], center[1] + draws.offset[1])
    scaled = radius * draws.amplitude
    ecc = draws.shape
    if isinstance(action, Circle):
        turns = action.turns
        if (
            isinstance(turns, bool)
            or not isinstance(turns, int)
            or not 1 <= turns <= _limits.TURNS
        ):
            raise check.fail("turns", f"an integer in [1, {_limits.TURNS}]", repr(action.turns))
        angle = check.finite("start_angle", action.start_angle)
        sweep = (-2.0 if action.clockwise else 2.0) * math.pi * action.turns
        labels = [[(action.name, "circle")] * action.turns]
        drawn = uneven(
            _round(moved, scaled, angle, sweep, ecc),
            revolutions=action.turns,
            ratio=draws.speed_ratio,
            phase_rad=draws.speed_phase,
        )
        return (
            [draws.seen(drawn, moved)],
            [_round(center, radius, angle, sweep, 0.0)],
            labels,
        )
    if isinstance(action, Arc):
        angle = check.finite("start_angle", action.start_angle)
        sweep = check.finite("sweep", action.sweep)
        if sweep == 0.0 or abs(sweep) >= 2.0 * math.pi:
            raise check.fail("sweep", "a non-zero angle under one full turn (radians)", sweep)
        return (
            [draws.seen(_round(moved, scaled, angle, sweep, ecc), moved)],
            [_round(center, radius, angle, sweep, 0.0)],
            [[(action.name, "arc")]],
        )
    angle = check.finite("angle", action.angle)
    axis = (math.cos(angle), math.sin(angle))

    def lobes(c: Point, r: float, e: float) -> list[PathFn]:
        first = (c[0] + r * axis[0], c[1] + r * axis[1])
        second = (c[0] - r * axis[0], c[1] - r * axis[1])
        return [
            _round(first, r, angle + math.pi, 2.0 * math.pi, e),
            _round(second, r, angle, -2.0 * math.pi, -e),
        ]

    names = [f"{action.name}_{k}" for k in range(1, 5)]
    labels = [[(names[0], "arc"), (names[1], "arc")], [(names[2], "arc"), (names[3], "arc")]]
    seen = [draws.seen(lobe, moved) for lobe in lobes(moved, scaled, ecc)]
    return seen, lobes(center, radius, 0.0), labels


def _stroke(
    duration_s: float, path: PathFn, labels: Sequence[tuple[str, str]], *, turns: int = 1
) -> Stroke:
    n = len(labels)
    breaks = tuple(k / n for k in range(n))
    if turns > 1:
        # Several turns in one go: speed up over the first quarter turn, cruise, slow down.
        return Stroke(duration_s, path, "ramped", min(0.5, 0.25 / turns), breaks, tuple(labels))
    return Stroke(duration_s, path, "minimum_jerk", 0.5, breaks, tuple(labels))


def _point(check: _Checker, field: str, value: object) -> Point:
    if (
        isinstance(value, list | tuple)
        and len(value) == 2
        and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
        and all(math.isfinite(v) for v in value)
    ):
        return (float(value[0]), float(value[1]))
    raise check.fail(field, "a finite point (outward_m, up_m)", repr(value))


def _pt(array: FloatArray) -> Point:
    return (float(array[0]), float(array[1]))
