r"""Retargeting: end-point via-points from the performer's body to the robot's.

The paper transforms the reconstructed via-points "using the proportions of the
simulation, specifically the ratios of the lengths of each arm and positions of shoulders"
(Sec. 5.5). :func:`retarget` does that: each hand's path is taken relative to its own
shoulder, scaled by ``robot reach / performer arm length`` (per arm), and placed at the
robot's shoulder, in the robot frame (DESIGN.md section 2: metres, x forward, y left, z up,
origin at the waist joint). The robot's reach is the radius its hands may go to: its arm
length for :class:`RobotProportions`' defaults, 0.95 of it for the simulated torso
(:meth:`RobotProportions.from_torso`), whose workspace stops short of a straight arm. So a
performer's outstretched or hanging arm becomes the robot's arm as far out as it goes, not a
target beyond its workspace (measured on the 48 MSRC-12 recordings: docs/torso.md).

- **Image input** (``n_dims = 2``: pixels, x right, y down; or an ``Attention``'s frontal
  end-points, x towards the performer's left, y down). The performer faces the camera, so
  the image's right (+x) is the performer's own left, which becomes the robot's left
  (+y); image down (+y) becomes robot down (-z). The hand plane lies ``depth_m`` in front
  of the robot's shoulders (+x), and the performer's reach maps onto the robot's reach in
  that plane, ``sqrt(reach**2 - depth_m**2)``.
- **3D input** (``n_dims = 3``: metres, the body frame ``(forward, left, up)``, e.g.
  ``attend(..., projection="3d")``) goes through the same mapping without the projection;
  ``depth_m`` is not used.
- **Anatomical** imitation (default): the performer's left arm drives the robot's left.
  **Mirrored** (``mirror=True``): it drives the robot's right, and the lateral axis is
  reflected, as a mirror image of the performer.

References
----------
O. C. Jenkins, M. J. Matarić, S. Weber. "Primitive-Based Movement Classification for
Humanoid Imitation." Proc. IEEE-RAS Humanoids 2000, Section 5.5.

D. A. Winter. *Biomechanics and Motor Control of Human Movement*, 4th ed., Wiley 2009,
Fig. 4.1 (segment lengths as fractions of stature), for :class:`RobotProportions`'s
defaults.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._common.arrays import ArrayLike, FloatArray, bridge_nan_rows
from .._common.validate import (
    as_float_array,
    as_trajectory,
    check_choice,
    check_nonnegative,
    check_positive,
)
from ..errors import ParameterError, ShapeError

__all__ = [
    "ARMS",
    "PerformerProportions",
    "RobotProportions",
    "retarget",
]

ARMS = ("left", "right")
"""The two arms, each side's own left and right."""

_STATURE_M = 1.75
"""Stature of the standard adult behind the defaults (as the synthetic performer's)."""

_ARM_M = round((0.186 + 0.146) * _STATURE_M, 3)
"""Shoulder to wrist: upper arm 0.186 H + forearm 0.146 H (Winter Fig. 4.1) = 0.581 m; the
end-point is the wrist, as the synthetic performer's."""

_HALF_SHOULDER_M = 0.19
"""Half the distance between the shoulder joint centres: biacromial breadth 0.40 m (rounded
from Winter Fig. 4.1, as the synthetic performer's) less about 1 cm from each acromion to
the glenohumeral joint centre."""

_SHOULDER_HEIGHT_M = 0.45
"""Shoulder joints above the waist joint: the hip joints are 0.288 H (0.50 m) below the
shoulders (Winter Fig. 4.1); the waist (lumbosacral) joint is taken about 0.03 H above the
hip joints, giving 0.258 H = 0.45 m."""


def _default_shoulders() -> dict[str, FloatArray]:
    return {
        "left": np.array([0.0, _HALF_SHOULDER_M, _SHOULDER_HEIGHT_M]),
        "right": np.array([0.0, -_HALF_SHOULDER_M, _SHOULDER_HEIGHT_M]),
    }


def _frozen(value: ArrayLike, name: str) -> FloatArray:
    array = as_float_array(value, name)
    array.setflags(write=False)
    return array


def _check_arms(mapping: object, name: str) -> Mapping[str, Any]:
    if not isinstance(mapping, Mapping) or set(mapping) != set(ARMS):
        keys = sorted(mapping) if isinstance(mapping, Mapping) else type(mapping).__name__
        raise ParameterError(
            f'{name}: expected a mapping with keys "left" and "right", got {keys}'
        )
    return mapping


@dataclass(frozen=True, slots=True)
class RobotProportions:
    """The robot's shoulders and arm length, in the robot frame.

    Parameters
    ----------
    shoulders : mapping of {"left", "right"} to array of shape (3,)
        Shoulder joint centres in metres (x forward, y left, z up, origin at the waist
        joint). Default: ``(0, +-0.19, 0.45)``.
    arm_length_m : float
        Shoulder to the hand point, metres, at most 1,000. Default 0.581 m.
    reach_fraction : float, default 1.0
        How far the hands may go, as a share of ``arm_length_m`` (0 < f <= 1): the robot's
        workspace radius about each shoulder. :func:`retarget` maps the performer's arm
        length onto ``reach_m``. :meth:`from_torso` takes the torso's own (0.95).

    Notes
    -----
    The defaults are a standard adult of stature 1.75 m from Winter's anthropometric table
    (D. A. Winter, *Biomechanics and Motor Control of Human Movement*, 4th ed., Fig. 4.1):
    arm = upper arm 0.186 H + forearm 0.146 H (shoulder to wrist); half shoulder width from
    the 0.40 m biacromial breadth less about 1 cm to each joint centre; shoulders 0.258 H
    above the waist joint (the hips are 0.288 H below the shoulders and the lumbosacral
    joint is taken 0.03 H above the hips). Use :meth:`from_torso` for the simulated torso's
    own measurements.

    Examples
    --------
    >>> robot = RobotProportions()
    >>> robot.shoulders["left"].tolist(), robot.arm_length_m, robot.reach_m
    ([0.0, 0.19, 0.45], 0.581, 0.581)
    """

    shoulders: Mapping[str, FloatArray] = field(default_factory=_default_shoulders)
    arm_length_m: float = _ARM_M
    reach_fraction: float = 1.0

    def __post_init__(self) -> None:
        shoulders = _check_arms(self.shoulders, "shoulders")
        checked = {}
        for arm in ARMS:
            position = _frozen(shoulders[arm], f"shoulders[{arm!r}]")
            if position.shape != (3,) or not np.isfinite(position).all():
                raise ShapeError(
                    f"shoulders[{arm!r}]: expected 3 finite coordinates (metres), "
                    f"got {position.tolist()}"
                )
            checked[arm] = position
        object.__setattr__(self, "shoulders", checked)
        # (1e308 overflowed reach_m**2 in retarget, an OverflowError)
        length = check_positive(self.arm_length_m, "arm_length_m", maximum=1e3)
        object.__setattr__(self, "arm_length_m", length)
        fraction = check_positive(self.reach_fraction, "reach_fraction")
        if fraction > 1.0:
            raise ParameterError(
                f"reach_fraction: expected a share of the arm length in (0, 1], got {fraction}"
            )
        object.__setattr__(self, "reach_fraction", fraction)

    @property
    def reach_m(self) -> float:
        """The hands' workspace radius about each shoulder, metres."""
        return self.reach_fraction * self.arm_length_m

    @classmethod
    def from_torso(cls, torso: Any) -> RobotProportions:
        """Read a torso's ``.shoulder_positions()``, ``.arm_length`` and ``.reach``.

        Parameters
        ----------
        torso : primimit.Torso or alike
            ``shoulder_positions()`` returns ``{"left": (3,), "right": (3,)}`` in metres,
            robot frame; ``arm_length`` and ``reach`` (the workspace radius; the arm length
            where absent) are in metres.

        Returns
        -------
        RobotProportions
        """
        try:
            shoulders = torso.shoulder_positions()
            length = float(torso.arm_length)
        except AttributeError:
            raise ParameterError(
                "torso: expected .shoulder_positions() and .arm_length, "
                f"got {type(torso).__name__}"
            ) from None
        reach = float(getattr(torso, "reach", length))
        return cls(shoulders=shoulders, arm_length_m=length, reach_fraction=reach / length)


@dataclass(frozen=True, slots=True)
class PerformerProportions:
    """The performer's shoulders and arm lengths, in the via-points' coordinates and units.

    Parameters
    ----------
    shoulders : mapping of {"left", "right"} to array of shape (n_dims,) or (n_frames, n_dims)
        Each shoulder's position, fixed or per frame, in the same coordinates as the
        via-points (pixels for image paths, metres in the body frame for 3D).
    arm_length : mapping of {"left", "right"} to float
        Each arm's reach, shoulder to end-point, in the same units.
    units : str, default "px"
        What the units are (for messages and records only).

    Examples
    --------
    >>> p = PerformerProportions({"left": [200.0, 115.0], "right": [126.0, 116.0]},
    ...                          {"left": 106.0, "right": 106.0})
    >>> p.n_dims, p.arm_length["left"]
    (2, 106.0)
    """

    shoulders: Mapping[str, FloatArray]
    arm_length: Mapping[str, float]
    units: str = "px"

    def __post_init__(self) -> None:
        shoulders = _check_arms(self.shoulders, "shoulders")
        lengths = _check_arms(self.arm_length, "arm_length")
        checked = {}
        for arm in ARMS:
            position = _frozen(shoulders[arm], f"shoulders[{arm!r}]")
            if position.ndim not in (1, 2) or position.shape[-1] not in (2, 3):
                raise ShapeError(
                    f"shoulders[{arm!r}]: expected shape (n_dims,) or (n_frames, n_dims) "
                    f"with n_dims 2 or 3, got shape {position.shape}"
                )
            if not np.isfinite(position).all():
                raise ParameterError(f"shoulders[{arm!r}]: expected finite values")
            checked[arm] = position
        if checked["left"].shape[-1] != checked["right"].shape[-1]:
            raise ShapeError(
                "shoulders: expected the same n_dims for both arms, got "
                f"{checked['left'].shape} and {checked['right'].shape}"
            )
        reach = {arm: check_positive(lengths[arm], f"arm_length[{arm!r}]") for arm in ARMS}
        object.__setattr__(self, "shoulders", checked)
        object.__setattr__(self, "arm_length", reach)

    @property
    def n_dims(self) -> int:
        """2 for image coordinates, 3 for the body frame."""
        return int(self.shoulders["left"].shape[-1])

    @classmethod
    def from_motion(cls, motion: Any, *, origin: str = "median") -> PerformerProportions:
        """Measure a synthetic ``Motion`` (or any object with ``figure`` and ``joint_names``).

        The shoulders are the figure's ``left_shoulder`` and ``right_shoulder`` joints in
        image pixels, the coordinates of ``motion.endpoints``; the arm lengths are those of
        :func:`primimit.attend` (90th percentile of each projected segment, summed, or the
        99th percentile of the shoulder-to-hand distance where that is longer).

        Parameters
        ----------
        motion : Motion
            The performance, in pixels.
        origin : {"median", "per_frame"}, default "median"
            Fixed shoulders (the median over frames) or each frame's own (dropped frames
            bridged linearly), for a performer who sways or steps.

        Returns
        -------
        PerformerProportions
        """
        from ..io.attention import attend

        check_choice(origin, "origin", ("median", "per_frame"))
        try:
            names = list(motion.joint_names)
            figure = np.asarray(motion.figure, dtype=np.float64)
        except AttributeError:
            raise ParameterError(
                f"motion: expected .figure and .joint_names, got {type(motion).__name__}"
            ) from None
        measured = attend(motion, normalize=None).measurements
        shoulders = {}
        for arm in ARMS:
            path = figure[:, names.index(f"{arm}_shoulder")]
            shoulders[arm] = (
                np.nanmedian(path, axis=0) if origin == "median" else bridge_nan_rows(path)
            )
        return cls(shoulders, dict(measured.arm_length), "px")

    @classmethod
    def from_attention(cls, attention: Any) -> PerformerProportions:
        """The proportions in the coordinates of an ``Attention``'s ``endpoints``.

        Those end-points are relative to the shoulder centre and in ``attention.units``
        (shoulder widths by default), so the shoulders and arm lengths are the
        ``normalized`` measurements.

        Parameters
        ----------
        attention : Attention
            The result of :func:`primimit.attend`.

        Returns
        -------
        PerformerProportions
        """
        try:
            normalized = attention.normalized
            units = str(attention.units)
        except AttributeError:
            raise ParameterError(
                f"performer: expected an Attention, got {type(attention).__name__}"
            ) from None
        return cls(dict(normalized.shoulders), dict(normalized.arm_length), units)


def _performer(value: Any) -> PerformerProportions:
    if isinstance(value, PerformerProportions):
        return value
    if hasattr(value, "normalized") and hasattr(value, "measurements"):
        return PerformerProportions.from_attention(value)
    if hasattr(value, "figure") and hasattr(value, "joint_names"):
        return PerformerProportions.from_motion(value)
    raise ParameterError(
        "performer: expected PerformerProportions, an Attention or a Motion, "
        f"got {type(value).__name__}"
    )


def retarget(
    via_points: Mapping[str, ArrayLike],
    performer: PerformerProportions | Any,
    robot: RobotProportions | None = None,
    *,
    depth_m: float = 0.1,
    mirror: bool = False,
) -> dict[str, FloatArray]:
    r"""Map end-point via-points from the performer's body to the robot frame.

    For performer arm :math:`a` driving robot arm :math:`r` (:math:`r = a`, or the other
    arm with ``mirror=True``), with shoulders :math:`S^p_a`, :math:`S^r_r` and arm lengths
    :math:`L^p_a`, :math:`L^r`:

    .. math::

        u(t) = \frac{\rho}{L^p_a} \bigl(x(t) - S^p_a\bigr), \qquad
        y(t) = S^r_r + \begin{cases}
            (\delta,\ \sigma u_x,\ -u_y) & \text{image input (y down)} \\
            (u_1,\ \sigma u_2,\ u_3) & \text{3D input (forward, left, up)}
        \end{cases}

    with :math:`\delta` = ``depth_m``, :math:`\sigma = -1` when mirrored, else 1, and the
    robot's reach in the hands' space: :math:`\rho = R` (``robot.reach_m``) for 3D input,
    :math:`\rho = \sqrt{R^2 - \delta^2}` in the image's plane. The performer's arm length
    maps onto it, so the performer's whole reach lands inside the robot's.

    Parameters
    ----------
    via_points : mapping of {"left", "right"} to array_like of shape (n_frames, n_dims)
        The performer's end-point paths (either arm or both), in the performer's
        coordinates: pixels (x right, y down) for ``n_dims = 2``, metres in the body frame
        for ``n_dims = 3``. NaN rows (dropped frames) stay NaN.
    performer : PerformerProportions, Attention or Motion
        The performer's shoulders and arm lengths in the via-points' coordinates. A
        ``Motion`` is measured with :meth:`PerformerProportions.from_motion` (pixels, like
        ``motion.endpoints``); an ``Attention`` with
        :meth:`PerformerProportions.from_attention` (like ``attention.endpoints``).
    robot : RobotProportions, optional
        The robot's shoulders and arm length; the standard adult of
        :class:`RobotProportions` by default.
    depth_m : float, default 0.1
        Image input only: the hand plane's distance in front of the shoulders, metres,
        less than ``robot.reach_m``. Small, so that the plane keeps most of the robot's
        reach (``sqrt(0.581**2 - 0.1**2) = 0.572`` m of the default 0.581 m).
    mirror : bool, default False
        Mirrored imitation: the performer's left drives the robot's right.

    Returns
    -------
    dict of str to ndarray of float64, shape (n_frames, 3)
        Robot hand targets keyed by the robot's arm, metres, robot frame.

    Raises
    ------
    ShapeError
        A path that is not ``(n_frames, n_dims)`` with the performer's ``n_dims``, or
        per-frame shoulders of another length.
    ParameterError
        Unknown arm keys, infinite values, a negative or non-finite ``depth_m`` or one not
        less than the robot's reach, a non-bool ``mirror``, or a performer that cannot be
        measured.

    Examples
    --------
    >>> import numpy as np
    >>> performer = PerformerProportions({"left": [200.0, 115.0], "right": [126.0, 116.0]},
    ...                                  {"left": 100.0, "right": 100.0})
    >>> robot = RobotProportions(arm_length_m=0.5)
    >>> hand = np.array([[300.0, 115.0], [200.0, 15.0]])   # out to the left; straight up
    >>> out = retarget({"left": hand}, performer, robot)
    >>> out["left"].round(3).tolist()   # reach in the plane: sqrt(0.5**2 - 0.1**2) = 0.49
    [[0.1, 0.68, 0.45], [0.1, 0.19, 0.94]]
    >>> retarget({"left": hand}, performer, robot, mirror=True)["right"].round(3).tolist()
    [[0.1, -0.68, 0.45], [0.1, -0.19, 0.94]]
    """
    body = _performer(performer)
    target = RobotProportions() if robot is None else robot
    if not isinstance(target, RobotProportions):
        raise ParameterError(f"robot: expected RobotProportions, got {type(target).__name__}")
    if not isinstance(mirror, bool):
        raise ParameterError(f"mirror: expected a bool, got {mirror!r}")
    depth = check_nonnegative(depth_m, "depth_m")
    if body.n_dims == 2 and depth >= target.reach_m:
        raise ParameterError(
            f"depth_m: expected less than the robot's reach {target.reach_m:.3f} m, got {depth}"
        )
    # The performer's arm length maps onto the robot's reach in the hands' space.
    reach = target.reach_m if body.n_dims == 3 else float(np.sqrt(target.reach_m**2 - depth**2))
    if not isinstance(via_points, Mapping) or not via_points:
        raise ParameterError(
            "via_points: expected a non-empty mapping of arm to trajectory, "
            f"got {type(via_points).__name__}"
        )
    unknown = sorted(str(k) for k in via_points if k not in ARMS)
    if unknown:
        raise ParameterError(f'via_points: expected keys "left" and/or "right", got {unknown}')
    sign = -1.0 if mirror else 1.0
    out = {}
    for arm, points in via_points.items():
        path = as_trajectory(points, f"via_points[{arm!r}]", min_frames=1, allow_nan=True)
        if path.shape[1] != body.n_dims:
            raise ShapeError(
                f"via_points[{arm!r}]: expected n_dims {body.n_dims} like the performer's "
                f"shoulders, got shape {path.shape}"
            )
        shoulder = body.shoulders[arm]
        if shoulder.ndim == 2 and shoulder.shape[0] != path.shape[0]:
            raise ShapeError(
                f"via_points[{arm!r}]: expected {shoulder.shape[0]} frames like the "
                f"performer's per-frame shoulders, got shape {path.shape}"
            )
        robot_arm = ("right" if arm == "left" else "left") if mirror else arm
        relative = (path - shoulder) * (reach / body.arm_length[arm])
        if body.n_dims == 2:
            offset = np.column_stack(
                [np.full(path.shape[0], depth), sign * relative[:, 0], -relative[:, 1]]
            )
        else:
            offset = relative * np.array([1.0, sign, 1.0])
        mapped = target.shoulders[robot_arm] + offset
        mapped[np.isnan(path).any(axis=1)] = np.nan  # a dropped frame stays wholly dropped
        out[robot_arm] = np.ascontiguousarray(mapped)
    return out
