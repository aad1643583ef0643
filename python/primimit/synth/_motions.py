"""The paper's motions: the training motion of Table 1 and the six test motions of Table 2.

Scripts are in the shoulder frame (metres, x outward, y up; the arm reaches 0.581 m). For
orientation: the head's centre is 0.20 m above the shoulders, the waist (hip joints) 0.50 m
below, and the hands hang at about (0.08, -0.55).
"""

from __future__ import annotations

import math

from .._common.validate import check_choice
from ._actions import Action, Arc, Circle, FigureEight, Hold, Move, Reach
from ._motion import Motion
from ._perform import perform
from ._variability import TrackerNoise, Variability

__all__ = ["TEST_MOTIONS", "test_motion", "test_scripts", "training_motion", "training_script"]

TEST_MOTIONS = (
    "throwing",
    "aerobic_thrusts",
    "arm_waves",
    "egyptian",
    "roof_linear",
    "roof_circular",
)
"""The six test motions of the paper's Table 2, in its order."""

TRAINING_DESCRIPTIONS = (
    "up",
    "down",
    "out",
    "in",
    "diag_up",
    "diag_down",
    "circle_large",
    "circle_small",
    "arc_1",
    "arc_2",
    "arc_3",
    "arc_4",
)
"""Names of the training motion's twelve primitive segments per arm, in performed order."""


def training_script() -> list[Action]:
    """Return the training motion of Table 1 for one arm (both arms perform it, mirrored).

    Vertical reach (up, down), horizontally outward reach (out, in), diagonally outward
    reach (diagonal up, diagonal down), a large circle, a small circle and a figure eight
    whose four half-loops are four arcs: 6 lines, 2 circles and 4 arcs. Holds separate the
    actions, as a performer pausing between demonstrations would.

    Examples
    --------
    >>> sum(1 for a in training_script() if a.kind not in ("rest", "transition"))
    9
    """
    return [
        Hold(0.6, name="hold"),
        Reach((0.15, 0.50), duration_s=1.0, name="up"),
        Hold(0.35),
        Reach((0.15, -0.45), duration_s=1.0, name="down"),
        Hold(0.4),
        Move((0.0, -0.08), duration_s=0.7),
        Hold(0.35),
        Reach((0.52, -0.08), duration_s=0.9, name="out"),
        Hold(0.35),
        Reach((0.0, -0.08), duration_s=0.9, name="in"),
        Hold(0.4),
        Move((0.0, -0.32), duration_s=0.5),
        Hold(0.35),
        Reach((0.36, 0.34), duration_s=1.0, name="diag_up"),
        Hold(0.35),
        Reach((0.0, -0.32), duration_s=1.0, name="diag_down"),
        Hold(0.4),
        Circle((0.22, 0.02), 0.25, duration_s=2.0, start_angle=math.pi / 2, name="circle_large"),
        Hold(0.4),
        Circle((0.26, -0.05), 0.11, duration_s=1.3, start_angle=math.pi / 2, name="circle_small"),
        Hold(0.4),
        FigureEight((0.24, 0.02), 0.12, duration_s=3.0, angle=0.0, name="arc"),
        Hold(0.6),
    ]


def _finish(moves: list[Action]) -> list[Action]:
    return [Hold(0.5), *moves, Hold(0.5)]


def test_scripts(name: str) -> tuple[list[Action], list[Action] | None]:
    """Return the left and right scripts of a test motion (right None: mirrored).

    Parameters
    ----------
    name : str
        One of :data:`TEST_MOTIONS`.
    """
    check_choice(name, "name", TEST_MOTIONS)
    return _SCRIPTS[name]()


def _throwing() -> tuple[list[Action], list[Action] | None]:
    # "Sky hook": the right hand swings at near full extension (0.54 of 0.58 m) from waist
    # level out to the side up to above the head, pauses, and comes back down in front.
    reach = 0.54
    low, high = math.radians(-50.0), math.radians(100.0)
    start = (reach * math.cos(low), reach * math.sin(low))
    throws: list[Action] = [Move(start, duration_s=0.8), Hold(0.4)]
    for _ in range(4):
        throws += [
            Arc((0.0, 0.0), reach, low, high - low, duration_s=0.9, name="throw"),
            Hold(0.35),
            Reach(start, duration_s=1.0, name="return"),
            Hold(0.6),
        ]
    still: list[Action] = [Hold(sum(a.duration_s for a in throws))]
    return _finish(still), _finish(throws)


def _aerobic_thrusts() -> tuple[list[Action], list[Action] | None]:
    # Both hands start at waist level and thrust out and in while rising to head height.
    moves: list[Action] = []
    for _ in range(2):
        moves += [Move((0.06, -0.42), duration_s=0.8), Hold(0.3)]
        height = -0.42
        for _ in range(6):
            moves.append(Reach((0.42, height + 0.04), duration_s=0.45, name="out"))
            height += 0.11
            moves.append(Reach((0.06, height), duration_s=0.45, name="in"))
        moves.append(Hold(0.4))
    return _finish(moves), None


def _arm_waves() -> tuple[list[Action], list[Action] | None]:
    # One hand at head height, the other at waist level; they swap with brief pauses.
    head, waist = (0.10, 0.22), (0.16, -0.42)
    left: list[Action] = [Move(head, duration_s=0.9), Hold(0.4)]
    right: list[Action] = [Move(waist, duration_s=0.9), Hold(0.4)]
    for k in range(8):
        up_left = k % 2 == 1
        left.append(
            Reach(head if up_left else waist, duration_s=0.7, name="up" if up_left else "down")
        )
        right.append(
            Reach(waist if up_left else head, duration_s=0.7, name="down" if up_left else "up")
        )
        left.append(Hold(0.35))
        right.append(Hold(0.35))
    return _finish(left), _finish(right)


def _egyptian() -> tuple[list[Action], list[Action] | None]:
    # Left hand at shoulder height, right hand at waist, elbows bent; both hands sweep
    # sideways in the same image direction at similar speed. Image right is the left arm's
    # outward and the right arm's inward.
    left: list[Action] = [Move((0.17, 0.02), duration_s=0.9), Hold(0.3)]
    right: list[Action] = [Move((0.30, -0.36), duration_s=0.9), Hold(0.3)]
    for k in range(10):
        to_image_right = k % 2 == 0
        left.append(
            Reach(
                (0.31 if to_image_right else 0.17, 0.02),
                duration_s=0.55,
                name="out" if to_image_right else "in",
            )
        )
        right.append(
            Reach(
                (0.17 if to_image_right else 0.30, -0.36),
                duration_s=0.55,
                name="in" if to_image_right else "out",
            )
        )
        left.append(Hold(0.1))
        right.append(Hold(0.1))
    return _finish(left), _finish(right)


def _roof_linear() -> tuple[list[Action], list[Action] | None]:
    # Palms pushed up and pulled back above the shoulders, eight times.
    moves: list[Action] = [Move((0.10, 0.12), duration_s=0.9), Hold(0.3)]
    for _ in range(8):
        moves += [
            Reach((0.14, 0.43), duration_s=0.4, name="up"),
            Reach((0.10, 0.12), duration_s=0.4, name="down"),
        ]
    return _finish(moves), None


def _roof_circular() -> tuple[list[Action], list[Action] | None]:
    # Hands circle above the shoulders: five turns one way, a pause, five the other way.
    moves: list[Action] = [
        Circle(
            (0.12, 0.28),
            0.10,
            duration_s=4.0,
            start_angle=-math.pi / 2,
            turns=5,
            clockwise=True,
            name="circle",
        ),
        Hold(0.5),
        Circle(
            (0.12, 0.28),
            0.10,
            duration_s=4.0,
            start_angle=-math.pi / 2,
            turns=5,
            clockwise=False,
            name="circle",
        ),
    ]
    return _finish(moves), None


_SCRIPTS = {
    "throwing": _throwing,
    "aerobic_thrusts": _aerobic_thrusts,
    "arm_waves": _arm_waves,
    "egyptian": _egyptian,
    "roof_linear": _roof_linear,
    "roof_circular": _roof_circular,
}


def training_motion(
    seed: int | None = 0,
    *,
    speed: float = 1.0,
    repeat: int = 1,
    fps: float = 30.0,
    image_size: tuple[int, int] = (320, 240),
    variability: Variability | None = None,
    tracker: TrackerNoise | None = None,
    clean: bool = False,
) -> Motion:
    """Generate the training motion of Table 1, both arms at once, with ground truth.

    Per arm, twelve primitive segments named as in :data:`TRAINING_DESCRIPTIONS`: six
    lines (``up``, ``down``, ``out``, ``in``, ``diag_up``, ``diag_down``), two circles
    (``circle_large``, ``circle_small``) and four arcs (``arc_1`` .. ``arc_4``) from the
    figure eight; the frames between are ``rest`` or ``transition``. About 24 s at 30 fps.

    Parameters
    ----------
    seed : int or None
        Seed of every random effect.
    speed, repeat, fps, image_size, variability, tracker, clean
        As for :func:`perform`: tempo factor (1.4 is 1.4 times as fast), repetitions,
        camera frame rate and size, the performer's variability, the tracker's artefacts,
        and ``clean=True`` to switch both off.

    Returns
    -------
    Motion

    Examples
    --------
    >>> motion = training_motion(seed=0)
    >>> prims = [s for s in motion.truth if s.is_primitive]
    >>> len(prims), sum(s.kind == "line" for s in prims)
    (24, 12)
    """
    return perform(
        training_script(),
        None,
        seed=seed,
        name="training",
        speed=speed,
        repeat=repeat,
        fps=fps,
        image_size=image_size,
        variability=variability,
        tracker=tracker,
        clean=clean,
    )


def test_motion(
    name: str,
    seed: int | None = 0,  # noqa: PT028 - public API, not a test
    *,
    speed: float = 1.0,  # noqa: PT028 - public API, not a test
    repeat: int = 1,  # noqa: PT028 - public API, not a test
    fps: float = 30.0,  # noqa: PT028 - public API, not a test
    image_size: tuple[int, int] = (320, 240),  # noqa: PT028 - public API, not a test
    variability: Variability | None = None,  # noqa: PT028 - public API, not a test
    tracker: TrackerNoise | None = None,  # noqa: PT028 - public API, not a test
    clean: bool = False,  # noqa: PT028 - public API, not a test
) -> Motion:
    """Generate one of the six test motions of Table 2, with ground truth.

    Parameters
    ----------
    name : str
        One of :data:`TEST_MOTIONS`: ``"throwing"`` (the "sky hook": the right hand swings
        at near full extension from waist level to above the head, four times),
        ``"aerobic_thrusts"`` (both hands thrust in and out while rising from the waist),
        ``"arm_waves"`` (one hand at head height, the other at the waist, swapping with brief
        pauses), ``"egyptian"`` (left hand at shoulder height, right at the waist, elbows
        bent, sweeping sideways together), ``"roof_linear"`` (hands pushed up and down above
        the shoulders) and ``"roof_circular"`` (hands circling above the shoulders).
    seed : int or None
        Seed of every random effect.
    speed, repeat, fps, image_size, variability, tracker, clean
        As for :func:`perform`: tempo factor (1.4 is 1.4 times as fast), repetitions,
        camera frame rate and size, the performer's variability, the tracker's artefacts,
        and ``clean=True`` to switch both off.

    Returns
    -------
    Motion

    Raises
    ------
    ParameterError
        Unknown name or a bad option.

    Examples
    --------
    >>> motion = test_motion("roof_circular", seed=0, speed=1.4)
    >>> sum(s.kind == "circle" for s in motion.truth)
    20
    """
    left, right = test_scripts(name)
    return perform(
        left,
        right,
        seed=seed,
        name=name,
        speed=speed,
        repeat=repeat,
        fps=fps,
        image_size=image_size,
        variability=variability,
        tracker=tracker,
        clean=clean,
    )


# The public name starts with "test_": tell pytest it is not a test if a test module imports it.
setattr(test_motion, "__test__", False)  # noqa: B010 - mypy rejects attribute assignment
setattr(test_scripts, "__test__", False)  # noqa: B010
