"""The simulated torso and its imitation of via-points (Sec. 5.5 of the paper, DESIGN.md 6).

:class:`Torso` is the 20-DOF humanoid torso simulated with Rapier (reduced-coordinate
multibody, fixed waist, human segment lengths, masses and joint limits; docs/torso.md cites
the tables), or with primimit's own articulated-body engine on the same model
(``engine="articulated"``, about 20 times faster). :func:`actuate` drives both hands along
via-points in the robot frame with a Cartesian impedance controller and returns an
:class:`Imitation`.
"""

from __future__ import annotations

import contextlib
import math
import threading
import warnings
from collections.abc import Iterator, Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from .. import _core
from .._common import limits as _limits
from .._common.arrays import ArrayLike, FloatArray
from .._common.reprs import summary
from .._common.validate import (
    as_float_array,
    check_choice,
    check_count,
    check_nonnegative,
    check_positive,
)
from ..errors import ParameterError, PrimimitWarning, ShapeError

__all__ = ["Imitation", "ImpedanceGains", "Torso", "actuate"]

ARMS = ("left", "right")
ENGINES = ("rapier", "articulated")
"""The torso's physics engines (:class:`Torso`'s ``engine``)."""
_DEFAULTS = _core.Gains()  # the Rust controller's measured defaults, one source


@dataclass(frozen=True, slots=True)
class ImpedanceGains:
    r"""Controller gains in SI units (defaults measured on the circle task, docs/torso.md).

    Per hand, every physics step:

    .. math::

        F = K (x_d - x) + B (\dot x_d - \dot x), \qquad \tau = J^T F + \tau_{posture}
            + \tau_{gravity}

    with the upper arm held at the paper's constant orientation (perpendicular to the body,
    parallel to the shoulder line) in the null space of the hand task, and torques clipped
    to human limits. Where :func:`actuate` is given elbow targets, the posture held is
    instead, frame by frame, the arm's pose that puts the hand on its target with the upper
    arm pointing as nearly as it can at the elbow target (inverse kinematics), with the same
    gains.

    Attributes
    ----------
    hand_stiffness : float
        K, N/m.
    hand_damping : float
        B, N·s/m.
    shoulder_stiffness, wrist_stiffness, waist_stiffness, neck_stiffness : float
        Joint-space posture stiffness, N·m/rad.
    shoulder_damping, wrist_damping, waist_damping, neck_damping, joint_damping : float
        Joint damping, N·m·s/rad.
    torque_limit_scale : float
        Factor on the human torque limits (1 = the cited limits).
    max_target_speed : float
        Target speeds from the via-point spline are clipped to this, m/s.
    damping_mode : {"track_velocity", "absolute"}
        ``"track_velocity"`` damps the velocity error (no lag); ``"absolute"`` is the paper's
        pure spring-damper ``-B v``, which lags a moving target by about ``B |v| / K``.
    gravity_compensation : bool
        Add the model's gravity torques.
    """

    hand_stiffness: float = _DEFAULTS.hand_stiffness
    hand_damping: float = _DEFAULTS.hand_damping
    shoulder_stiffness: float = _DEFAULTS.shoulder_stiffness
    shoulder_damping: float = _DEFAULTS.shoulder_damping
    wrist_stiffness: float = _DEFAULTS.wrist_stiffness
    wrist_damping: float = _DEFAULTS.wrist_damping
    waist_stiffness: float = _DEFAULTS.waist_stiffness
    waist_damping: float = _DEFAULTS.waist_damping
    neck_stiffness: float = _DEFAULTS.neck_stiffness
    neck_damping: float = _DEFAULTS.neck_damping
    joint_damping: float = _DEFAULTS.joint_damping
    torque_limit_scale: float = _DEFAULTS.torque_limit_scale
    max_target_speed: float = _DEFAULTS.max_target_speed
    damping_mode: str = "track_velocity"
    gravity_compensation: bool = True

    def __post_init__(self) -> None:
        # The ranges the Rust controller checks again (STYLE.md 3.2): every gain finite and
        # >= 0, the torque scale and the speed clip > 0. An integer like 10**400 is refused
        # here, not left to overflow in float().
        for name, value in asdict(self).items():
            if name in ("damping_mode", "gravity_compensation"):
                continue
            if name in ("torque_limit_scale", "max_target_speed"):
                check_positive(value, f"gains.{name}")
            else:
                check_nonnegative(value, f"gains.{name}")
        check_choice(self.damping_mode, "gains.damping_mode", ("track_velocity", "absolute"))

    def _native(self) -> _core.Gains:
        """The gains as the Rust controller takes them (validated there again)."""
        return _core.Gains(
            hand_stiffness=float(self.hand_stiffness),
            hand_damping=float(self.hand_damping),
            shoulder_stiffness=float(self.shoulder_stiffness),
            shoulder_damping=float(self.shoulder_damping),
            wrist_stiffness=float(self.wrist_stiffness),
            wrist_damping=float(self.wrist_damping),
            waist_stiffness=float(self.waist_stiffness),
            waist_damping=float(self.waist_damping),
            neck_stiffness=float(self.neck_stiffness),
            neck_damping=float(self.neck_damping),
            joint_damping=float(self.joint_damping),
            torque_limit_scale=float(self.torque_limit_scale),
            max_target_speed=float(self.max_target_speed),
            damping_mode=self.damping_mode,
            gravity_compensation=self.gravity_compensation,
        )


@dataclass(frozen=True, slots=True, eq=False)
class Imitation:
    """What the torso did while following the via-points.

    Attributes
    ----------
    times : ndarray of shape (n,)
        Seconds from the start, one row per recorded step (by default one per via-point
        frame).
    joint_names : tuple of str
        The 20 joints, in column order.
    joint_angles, joint_velocities, torques : ndarray of shape (n, 20)
        Radians, rad/s, N·m.
    hand_positions, targets : dict of str to ndarray of shape (n, 3)
        The hands and their (spline, workspace-saturated) targets, metres, robot frame.
    tracking_rms : dict of str to float
        RMS hand-to-target distance per arm over every physics step after the first
        ``rms_after_s`` seconds, metres.
    unreachable_frames, gap_frames : dict of str to int
        Via-point frames moved to the workspace boundary, and frames that were NaN gaps
        (the last valid target is held), per arm.
    max_saturation_m : dict of str to float
        The largest distance a via-point was moved to reach the workspace, metres, per arm
        (0 when none was out of reach): how far out of reach the unreachable frames were.
    max_abs_torque : ndarray of shape (20,)
        Largest |torque| per joint over every step, N·m.
    clipped_steps, n_steps : int
        Steps with a torque at its limit; physics steps run.
    fps : float
        The via-points' rate.
    dt_s : float
        The physics step.
    started_from : {"home", "current"}
        The torso state the rollout started from: ``"home"``, the torso's initial state
        (:meth:`Torso.reset`; the default, so that the same call gives the same result), or
        ``"current"``, where the torso was (``actuate(..., from_current=True)``).
    """

    times: FloatArray
    joint_names: tuple[str, ...]
    joint_angles: FloatArray
    joint_velocities: FloatArray
    torques: FloatArray
    hand_positions: dict[str, FloatArray]
    targets: dict[str, FloatArray]
    tracking_rms: dict[str, float]
    unreachable_frames: dict[str, int]
    max_saturation_m: dict[str, float]
    gap_frames: dict[str, int]
    max_abs_torque: FloatArray
    clipped_steps: int
    n_steps: int
    fps: float
    dt_s: float
    started_from: str

    def __repr__(self) -> str:
        """A summary: frames, rate, start state, tracking error; no arrays."""
        return summary(
            "Imitation",
            n_frames=int(self.times.shape[0]),
            fps=self.fps,
            duration_s=float(self.times[-1]) if self.times.size else 0.0,
            started_from=self.started_from,
            tracking_rms_m=self.tracking_rms,
            unreachable_frames=self.unreachable_frames,
            clipped_steps=self.clipped_steps,
            n_steps=self.n_steps,
        )


class Torso:
    """The simulated 20-DOF humanoid torso, for step-by-step control.

    Parameters
    ----------
    stature_m : float, default 1.741
        Body height; every segment length and mass scales with it and ``mass_kg`` (de Leva
        1996, males).
    mass_kg : float, default 73.0
        Body mass.
    gravity : bool, default True
        Gravity on.
    engine : {"rapier", "articulated"}, default "rapier"
        The physics engine. ``"rapier"``: Rapier's reduced-coordinate multibody
        (``rapier3d-f64``), the reference. ``"articulated"``: primimit's own recursive
        algorithms on the same model, same coordinates, damping and limits (Newton-Euler
        bias forces, composite-rigid-body mass matrix, exact joint-limit impulses): about 20
        times faster, its hands within 0.04 mm of Rapier's on the benchmark circle task
        (``docs/torso.md``). Use it for long recordings and batches.

    Examples
    --------
    >>> from primimit import Torso
    >>> torso = Torso()
    >>> len(torso.joint_names), round(torso.arm_length, 3)
    (20, 0.619)
    >>> sorted(torso.shoulder_positions())
    ['left', 'right']
    """

    def __init__(
        self,
        stature_m: float = 1.741,
        mass_kg: float = 73.0,
        *,
        gravity: bool = True,
        engine: str = "rapier",
    ) -> None:
        stature = check_positive(stature_m, "stature_m")
        mass = check_positive(mass_kg, "mass_kg")
        check_choice(engine, "engine", ENGINES)
        self._sim = _core.TorsoSim(stature, mass, bool(gravity), engine)
        self._stature, self._mass, self._gravity = stature, mass, bool(gravity)
        self._in_use = threading.RLock()

    @contextlib.contextmanager
    def _claim(self, *, changes: bool = False) -> Iterator[_core.TorsoSim]:
        """The simulator, for one call at a time.

        A rollout runs with the GIL released, holding the simulator: a call from another
        thread meanwhile failed with pyo3's ``RuntimeError: Already borrowed``. A call that
        only reads waits for the other to finish; one that ``changes`` the state (a step,
        a rollout) is refused, since two threads driving one torso would each see the
        other's motion, in an order that changes from run to run.
        """
        if not self._in_use.acquire(blocking=not changes):
            raise ParameterError(
                "torso: expected a Torso no other call is using; a Torso serves one call at a"
                " time (give each thread its own Torso)"
            )
        try:
            yield self._sim
        finally:
            self._in_use.release()

    @property
    def engine(self) -> str:
        """The physics engine: ``"rapier"`` or ``"articulated"``."""
        with self._claim() as sim:
            return sim.engine()

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The 20 joint names, in the column order of every ``(n, 20)`` array."""
        with self._claim() as sim:
            return tuple(sim.joint_names())

    @property
    def arm_length(self) -> float:
        """Shoulder to hand point (the hand's centre of mass) at full extension, metres."""
        with self._claim() as sim:
            return float(sim.arm_length())

    @property
    def reach(self) -> float:
        """Radius of each hand's workspace about its rest shoulder, metres.

        0.95 :attr:`arm_length` (a straight arm is singular). :func:`actuate` moves
        via-points beyond it onto it, and :func:`primimit.retarget` maps a performer's arm
        length onto it.
        """
        with self._claim() as sim:
            return float(sim.reach())

    def shoulder_positions(self) -> dict[str, FloatArray]:
        """Shoulder joint centres in the robot frame (x forward, y left, z up), metres."""
        with self._claim() as sim:
            left, right = sim.shoulder_positions()
        return {"left": np.array(left), "right": np.array(right)}

    @property
    def joint_limits(self) -> FloatArray:
        """``(20, 2)`` lower and upper joint limits, radians."""
        with self._claim() as sim:
            return np.array(sim.joint_limits())

    @property
    def torque_limits(self) -> FloatArray:
        """``(20,)`` torque limits, N·m."""
        with self._claim() as sim:
            return np.array(sim.torque_limits())

    def reset(self) -> None:
        """Back to the home pose, at rest, time 0."""
        with self._claim(changes=True) as sim:
            sim.reset()

    def set_state(
        self, joint_angles: ArrayLike, joint_velocities: ArrayLike | None = None
    ) -> None:
        """Set the joint angles (radians) and velocities (rad/s, default 0)."""
        q = _vector20(joint_angles, "joint_angles")
        qd = (
            np.zeros(20)
            if joint_velocities is None
            else _vector20(joint_velocities, "joint_velocities")
        )
        with self._claim(changes=True) as sim:
            sim.set_state(q.tolist(), qd.tolist())

    def set_gains(self, gains: ImpedanceGains) -> None:
        """Use these gains for :meth:`step`."""
        with self._claim(changes=True) as sim:
            sim.set_gains(gains._native())

    def set_dt(self, dt_s: float) -> None:
        """The physics step of :meth:`step`, seconds."""
        with self._claim(changes=True) as sim:
            sim.set_dt(check_positive(dt_s, "dt_s"))

    def state(self) -> dict[str, Any]:
        """A copy of the current state: time, joint angles and velocities, hands, torques."""
        with self._claim() as sim:
            return dict(sim.state())

    def step(
        self,
        targets: Mapping[str, ArrayLike],
        velocities: Mapping[str, ArrayLike] | None = None,
    ) -> dict[str, Any]:
        """Advance one physics step with both hands pulled towards ``targets`` (metres).

        ``velocities`` are the targets' velocities (m/s, default 0).
        """
        pos = [_point(targets, arm, "targets") for arm in ARMS]
        vel = [
            _point(velocities, arm, "velocities") if velocities is not None else [0.0] * 3
            for arm in ARMS
        ]
        with self._claim(changes=True) as sim:
            return dict(sim.step(pos, vel))

    def __repr__(self) -> str:
        return (
            f"Torso(stature_m={self._stature}, mass_kg={self._mass}, "
            f"gravity={self._gravity}, engine={self.engine!r})"
        )


def _finite_vector(value: ArrayLike, name: str, size: int) -> FloatArray:
    # A wrong shape is a ShapeError, a NaN a ParameterError: "got shape (3,)" for a NaN
    # target named the one thing that was right.
    array = as_float_array(value, name)
    if array.shape != (size,):
        raise ShapeError(f"{name}: expected {size} values, got shape {array.shape}")
    if not np.isfinite(array).all():
        raise ParameterError(f"{name}: expected finite values, got {array.tolist()}")
    return array


def _vector20(value: ArrayLike, name: str) -> FloatArray:
    return _finite_vector(value, name, 20)


def _point(values: Mapping[str, ArrayLike], arm: str, name: str) -> list[float]:
    if arm not in values:
        raise ParameterError(f"{name}: expected keys 'left' and 'right', got {sorted(values)}")
    return [float(v) for v in _finite_vector(values[arm], f"{name}[{arm!r}]", 3)]


def _per_arm(values: Mapping[str, ArrayLike], name: str) -> dict[str, FloatArray]:
    """Both arms' ``(n_frames, 3)`` float arrays, NaN rows allowed, the same shape."""
    if not isinstance(values, Mapping) or set(values) != set(ARMS):
        raise ParameterError(f"{name}: expected a mapping with keys 'left' and 'right'")
    arrays = {}
    for arm in ARMS:
        points = as_float_array(values[arm], f"{name}[{arm!r}]")
        if points.ndim != 2 or points.shape[1] != 3 or points.shape[0] < 1:
            raise ShapeError(f"{name}[{arm!r}]: expected shape (n_frames, 3), got {points.shape}")
        if np.isinf(points).any():
            frame = int(np.flatnonzero(np.isinf(points).any(axis=1))[0])
            raise ParameterError(
                f"{name}[{arm!r}]: expected finite values or NaN gaps, got inf at frame {frame}"
            )
        arrays[arm] = points
    if arrays["left"].shape != arrays["right"].shape:
        raise ShapeError(
            f"{name}['right']: expected shape {arrays['left'].shape} like 'left',"
            f" got {arrays['right'].shape}"
        )
    return arrays


def _physics_steps(n_frames: int, rate: float, dt_s: float, record: str) -> int:
    """The rollout's physics steps (as Rust counts them), refused outside [1, STEPS]."""
    duration = n_frames / rate
    steps = math.ceil(max(duration / dt_s - 1e-9, 0.0)) if duration / dt_s < 2**62 else 2**62
    what = f"fps: {n_frames} via-point frames at {rate!r} fps last {duration!r} s"
    if steps < 1:
        # Nothing would be simulated, and the tracking RMS of no step read as 0: perfect.
        raise ParameterError(f"{what}, less than one physics step of dt_s={dt_s!r}")
    if steps > _limits.STEPS:
        raise ParameterError(
            _limits.too_large(f"{what} in steps of dt_s={dt_s!r}", steps, _limits.STEPS, "steps")
        )
    # record="step" keeps 73 values a step (time, 3 x 20 joint values, 2 x 2 x 3 points).
    if record == "step" and steps * 73 > _limits.VALUES:
        raise ParameterError(
            _limits.too_large(f"record: 'step' over {steps} steps", steps * 73, _limits.VALUES)
        )
    return steps


def actuate(
    via_points: Mapping[str, ArrayLike],
    *,
    fps: float,
    torso: Torso | None = None,
    gains: ImpedanceGains | None = None,
    dt_s: float = 0.001,
    record: str = "frame",
    rms_after_s: float = 0.0,
    elbows: Mapping[str, ArrayLike] | None = None,
    from_current: bool = False,
    start_frame: int = 0,
    frames: int | None = None,
) -> Imitation:
    """Make the torso's hands follow via-points under Cartesian impedance control.

    The via-points arrive at the tracking rate and are interpolated to the physics rate
    by a C1 (Catmull-Rom) spline, which also gives the target velocity. The whole rollout
    runs in Rust with the GIL released, in chunks (Ctrl-C works). Before the first step the
    arms are placed (by inverse kinematics) at the first via-points; the rollout lasts
    ``n_frames / fps`` seconds (the last via-point is held for one frame period).

    Parameters
    ----------
    via_points : mapping with keys "left" and "right" of array_like of shape (n_frames, 3)
        Hand targets in the robot frame (metres; x forward, y left, z up, origin at the
        waist), e.g. from :func:`primimit.retarget`. NaN rows are gaps: the last valid
        target is held. Points beyond reach are moved to the workspace boundary and counted.
    fps : float
        The via-points' rate, frames per second.
    torso : Torso, optional
        The robot; a default adult torso if omitted. It is reset to its initial state
        (:meth:`Torso.reset`) first unless ``from_current``; its state is changed.
    gains : ImpedanceGains, optional
        Controller gains; the measured defaults if omitted.
    dt_s : float, default 0.001
        Physics step, seconds.
    record : {"frame", "step", "none"}, default "frame"
        Record one row per via-point frame, per physics step, or only the summary.
    rms_after_s : float, default 0.0
        Start the tracking RMS this many seconds in (skip the settling). At or past the
        rollout's last step the RMS is not defined: NaN.
    elbows : mapping with keys "left" and "right" of array_like of shape (n_frames, 3), optional
        Elbow targets in the robot frame, one row per via-point frame: the performer's
        tracked elbows through :func:`primimit.retarget`. At each frame the arm posture
        held in the null space of the hand task is then the pose that puts the hand on its
        via-point with the upper arm pointing as nearly as it can at the elbow target
        (inverse kinematics, each frame starting from the last), instead of the paper's
        constant posture; the hand task is unchanged. NaN rows are gaps: the last elbow
        target's direction holds (before the first one, the paper's posture).
    from_current : bool, default False
        Start from the torso's current state (where a previous rollout or
        :meth:`Torso.set_state` left it) instead of its initial state, the arms going on at
        their speed; either way ``Imitation.started_from`` says which.
    start_frame, frames : int
        Simulate only ``frames`` via-point frames from ``start_frame`` (default: all); the
        via-points around them shape the spline the targets follow, so that a stream's next
        frames, given with a frame before and two after and ``from_current``, go on from the
        last call's targets and speeds (`primimit.LiveImitation`). The rows are those frames'.

    Returns
    -------
    Imitation

    Raises
    ------
    ShapeError, ParameterError
        Malformed via-points or options; via-points that last less than one physics step
        (``n_frames / fps < dt_s``) or more than `primimit._common.limits.STEPS` steps; a
        ``torso`` another thread is using.
    SimulationError
        The simulation diverged (with the time and the joint); never returns garbage.

    Warns
    -----
    PrimimitWarning
        When some via-points were unreachable and saturated at the workspace boundary.

    Examples
    --------
    >>> import numpy as np
    >>> from primimit import Torso, actuate
    >>> torso = Torso()
    >>> t = np.linspace(0, 1, 31)[:, None]
    >>> sh = torso.shoulder_positions()
    >>> via = {arm: sh[arm] + [0.35, 0.0, -0.1] + 0.05 * np.hstack([0 * t, np.sin(6 * t),
    ...        np.cos(6 * t)]) for arm in ("left", "right")}
    >>> out = actuate(via, fps=30.0, torso=torso)
    >>> out.joint_angles.shape, out.tracking_rms["left"] < 0.01
    ((31, 20), True)
    """
    rate = check_positive(fps, "fps")
    step = check_positive(dt_s, "dt_s")
    check_choice(record, "record", ("frame", "step", "none"))
    settle = check_nonnegative(rms_after_s, "rms_after_s")
    arrays = _per_arm(via_points, "via_points")
    n_frames = len(arrays["left"])
    first = check_count(start_frame, "start_frame", minimum=0, maximum=max(n_frames - 1, 0))
    count = n_frames - first if frames is None else check_count(frames, "frames", minimum=1)
    if first + count > n_frames:
        raise ParameterError(
            f"frames: expected at most {n_frames - first} frames from start_frame {first} of "
            f"{n_frames} via-points, got {count}"
        )
    n_steps = _physics_steps(count, rate, step, record)
    targets = None
    if elbows is not None:
        targets = _per_arm(elbows, "elbows")
        if targets["left"].shape != arrays["left"].shape:
            raise ShapeError(
                f"elbows['left']: expected shape {arrays['left'].shape} like the via-points,"
                f" got {targets['left'].shape}"
            )
    robot = torso if torso is not None else Torso()
    if not from_current:  # a batch call must not depend on what ran before it
        robot.reset()
    native = (gains if gains is not None else ImpedanceGains())._native()
    # From the current state the arms go on from where they are, at their speed; from home
    # they start at the first via-points (placed by inverse kinematics, at rest).
    options = _core.RolloutOptions(
        fps=rate,
        dt_s=step,
        record=record,
        rms_after_s=settle,
        start_at_first_target=not from_current,
        start_frame=first,
        frames=count,
    )
    with robot._claim(changes=True) as sim:
        out = sim.rollout(
            arrays["left"],
            arrays["right"],
            native,
            options,
            None if targets is None else targets["left"],
            None if targets is None else targets["right"],
        )
    unreachable = dict(zip(ARMS, (int(v) for v in out["unreachable_frames"]), strict=True))
    saturation = dict(zip(ARMS, (float(v) for v in out["max_saturation_m"]), strict=True))
    if any(unreachable.values()):
        warnings.warn(
            f"{unreachable['left']} left and {unreachable['right']} right via-point frames"
            " were out of reach and moved onto the workspace boundary, by at most"
            f" {100 * saturation['left']:.1f} / {100 * saturation['right']:.1f} cm",
            PrimimitWarning,
            stacklevel=2,
        )
    return Imitation(
        times=out["times_s"],
        joint_names=robot.joint_names,
        joint_angles=out["joint_angles"],
        joint_velocities=out["joint_velocities"],
        torques=out["torques"],
        hand_positions={"left": out["hand_left"], "right": out["hand_right"]},
        targets={"left": out["target_left"], "right": out["target_right"]},
        # No step at or after rms_after_s: the RMS is not defined (NaN), not perfect (0).
        tracking_rms={
            arm: float(v) if (n_steps - 1) * step >= settle else math.nan
            for arm, v in zip(ARMS, out["tracking_rms_m"], strict=True)
        },
        unreachable_frames=unreachable,
        max_saturation_m=saturation,
        gap_frames=dict(zip(ARMS, (int(v) for v in out["gap_frames"]), strict=True)),
        max_abs_torque=out["max_abs_torque_nm"],
        clipped_steps=int(out["clipped_steps"]),
        n_steps=int(out["n_steps"]),
        fps=rate,
        dt_s=step,
        started_from="current" if from_current else "home",
    )
