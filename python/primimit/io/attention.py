"""Attention: the end-points of both arms in a body frame, and the body's measurements.

The paper's Attention step keeps only the arms' end-points (Section 5.1, after Matarić and
Pomplun): the classifier sees the hand paths and nothing else. `attend` picks them from a
`Tracking` and expresses them in a frame tied to the body, so that people of different
sizes, at different distances from the camera, give comparable paths:

- **origin** at the shoulder centre (the midpoint of the two shoulders), per frame by default
  so that a performer who steps or sways does not move the hands' paths;
- **scale** by the median shoulder width (default) or the mean arm length;
- **axes**: for image data, the image's own (x right, y down, pixels, as DESIGN.md says);
  for 3D data, the body's axes, estimated once per recording from the median shoulder line
  (the performer's left) and the median trunk direction (hips to shoulders, up).
  ``projection="frontal"`` then gives 2D coordinates as a camera in front of the performer
  would see them (x towards the performer's left, which is the image's right, and y down),
  ready for the 2D primitive set; ``projection="3d"`` keeps ``(forward, left, up)``, the
  robot frame's axes (DESIGN.md section 2).

Left and right are the performer's own. The measurements (shoulder positions, upper-arm,
forearm and hand lengths) come both in the data's units and in the normalized frame, for
retargeting to the robot's proportions.

References
----------
O. C. Jenkins, M. J. Matarić, S. Weber. "Primitive-Based Movement Classification for
Humanoid Imitation." Proc. IEEE-RAS Humanoids 2000, Section 5.1.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from .._common.arrays import FloatArray
from .._common.reprs import summary
from .._common.validate import check_choice, check_positive
from ..errors import ParameterError
from ._joints import resolve_joints
from ._model import Annotation, Tracking
from ._synth import MotionLike, motion_to_tracking

__all__ = ["Attention", "BodyFrame", "BodyMeasurements", "attend"]

ARMS = ("left", "right")


@dataclass(frozen=True, slots=True)
class BodyMeasurements:
    """The body's proportions, in one unit system.

    Attributes
    ----------
    shoulders : dict of str to ndarray of shape (n_dims,)
        ``{"left": ..., "right": ...}``: median shoulder positions in the body frame
        (relative to the shoulder centre, in the end-points' axes).
    shoulder_width : float
        Median distance between the shoulders.
    upper_arm, forearm, hand : dict of str to float
        Per arm: shoulder-elbow, elbow-wrist and wrist-hand lengths (NaN where a joint is
        missing; ``hand`` is 0 when the end-point is the wrist).
    arm_length : dict of str to float
        Per arm: the reach retargeting scales by, the larger of the lengths along the chain
        and the 99th percentile of the shoulder-to-end-point distance (a tracker's bones
        stretch when the arm straightens).
    units : str
        ``"px"``, ``"m"``, ``"shoulder_width"`` or ``"arm_length"``.
    """

    shoulders: dict[str, FloatArray]
    shoulder_width: float
    upper_arm: dict[str, float]
    forearm: dict[str, float]
    hand: dict[str, float]
    arm_length: dict[str, float]
    units: str

    def scaled(self, factor: float, units: str) -> BodyMeasurements:
        """Return the same measurements multiplied by ``factor``, labelled ``units``.

        ``factor`` is a unit conversion: a finite number > 0 (a negative one mirrored the
        body) whose products stay finite (1e308 overflowed them to infinity).
        """
        factor = check_positive(factor, "factor")
        with np.errstate(over="ignore"):  # an overflow is refused below, not warned of
            out = BodyMeasurements(
                shoulders={k: v * factor for k, v in self.shoulders.items()},
                shoulder_width=self.shoulder_width * factor,
                upper_arm={k: v * factor for k, v in self.upper_arm.items()},
                forearm={k: v * factor for k, v in self.forearm.items()},
                hand={k: v * factor for k, v in self.hand.items()},
                arm_length={k: v * factor for k, v in self.arm_length.items()},
                units=units,
            )
        lengths = [out.shoulder_width, *out.arm_length.values(), *out.upper_arm.values()]
        lengths += [*out.forearm.values(), *out.hand.values()]
        shoulders = list(out.shoulders.values())
        # NaN is a joint the tracker never saw (documented above); infinity is an overflow
        if np.isinf(lengths).any() or any(np.isinf(v).any() for v in shoulders):
            raise ParameterError(
                f"factor: expected a number keeping the measurements finite, got {factor!r}"
            )
        return out


@dataclass(frozen=True, slots=True)
class BodyFrame:
    """Where `attend` puts a frame's points: the origin, axes and scale it measured.

    A point ``x`` of a frame whose shoulders are ``l`` and ``r`` goes to ``((x - c) @
    matrix.T) / scale``, with ``c`` the frame's shoulder centre ``(l + r) / 2`` (or the fixed
    ``centre``). `attend` maps every frame of a recording this way, and
    `primimit.io.LiveAttention` maps frames one at a time with a frame measured once.

    Attributes
    ----------
    frame : str
        The axes: ``"image"`` (the image's own), ``"frontal"`` or ``"body"``, as
        `Attention.frame`.
    matrix : ndarray of shape (n_dims_out, n_dims_in) or None
        The body axes as rows, in the recording's coordinates; None for image data (the
        axes stay as they are).
    scale : float
        Data units per end-point unit (the shoulder width or arm length).
    units : str
        The end-points' units, as `Attention.units`.
    data_units : str
        The recording's units, ``"px"`` or ``"m"``.
    centre : ndarray of shape (n_dims_in,) or None
        The fixed origin (``origin="mean"``: the recording's median shoulder centre); None
        for each frame's own shoulder centre.
    """

    frame: str
    matrix: FloatArray | None
    scale: float
    units: str
    data_units: str
    centre: FloatArray | None = None

    @property
    def n_dims_in(self) -> int:
        """The recording's dimensions: 2 for image data, 3 for 3D data."""
        return 2 if self.matrix is None else int(self.matrix.shape[1])

    @property
    def n_dims_out(self) -> int:
        """The end-points' dimensions."""
        return 2 if self.matrix is None else int(self.matrix.shape[0])

    def origin(self, left_shoulder: FloatArray, right_shoulder: FloatArray) -> FloatArray:
        """The ``(n, n_dims_in)`` origins of frames with these shoulders (NaN where missing)."""
        centre = (left_shoulder + right_shoulder) / 2
        if self.centre is None:
            return np.asarray(centre)
        return np.array(np.broadcast_to(self.centre, centre.shape), dtype=np.float64)

    def unscaled(self, points: FloatArray, origin: FloatArray) -> FloatArray:
        """``points`` in the body's axes relative to ``origin``, still in the data's units."""
        offset = np.asarray(points - origin)
        if self.matrix is None:
            return offset
        # Row by row in a fixed order, not a matrix product: BLAS may sum a block of rows
        # in another order than a single row, and frames mapped one at a time
        # (LiveAttention) must give the bits of a whole recording's.
        out = np.zeros((*offset.shape[:-1], self.matrix.shape[0]))
        for k in range(self.matrix.shape[1]):
            out += offset[..., k : k + 1] * self.matrix[:, k]
        return out

    def apply(self, points: FloatArray, origin: FloatArray) -> FloatArray:
        """``points`` in the body frame and units: `unscaled`, divided by ``scale``."""
        return self.unscaled(points, origin) / self.scale


@dataclass(frozen=True, slots=True)
class Attention:
    """End-point paths of both arms in the body frame, with the body's measurements.

    Attributes
    ----------
    endpoints : dict of str to ndarray of shape (n_frames, n_dims)
        ``{"left": ..., "right": ...}``, like a synthetic ``Motion``'s, in ``units``; NaN
        where the end-point or the shoulders were missing.
    fps : float
        Frame rate.
    timestamps_s : ndarray of shape (n_frames,)
        Frame times in seconds.
    units : str
        Units of ``endpoints``: ``"shoulder_width"``, ``"arm_length"``, or the data's
        ``"px"``/``"m"`` when not normalized.
    scale : float
        Data units per end-point unit (the shoulder width or arm length, in px or m).
    data_units : str
        The recording's units, ``"px"`` or ``"m"``.
    measurements : BodyMeasurements
        In the data's units.
    normalized : BodyMeasurements
        In ``units``.
    frame : str
        The end-points' axes: ``"image"`` (x right, y down), ``"frontal"`` (x towards the
        performer's left, y down) or ``"body"`` (forward, left, up).
    axes : ndarray of shape (3, 3) or None
        For 3D data, the rows forward, left, up as unit vectors in the recording's
        coordinates; None for image data.
    shoulder_centre : ndarray of shape (n_frames, n_dims_in)
        The origin used at each frame, in the recording's coordinates and units.
    joints : dict of str to str
        The role -> joint-name mapping used.
    endpoint : str
        ``"hand"`` or ``"wrist"`` when both arms end at the same joint, ``"mixed"`` when
        they differ (``endpoint="auto"`` falls back to the wrist, per arm, when a hand is
        never tracked); ``endpoint_joints`` has the answer per arm.
    source : str
        The recording's source.
    annotations : tuple of Annotation
        The recording's annotations (frames unchanged).
    endpoint_joints : dict of str to str
        Per arm, the joint the end-point is: ``{"left": "wrist", "right": "hand"}``; its
        name in the recording is ``joints[f"{arm}_{endpoint_joints[arm]}"]``. Empty only
        for an `Attention` built by hand without it.
    elbows : dict of str to ndarray of shape (n_frames, n_dims)
        The elbows in the end-points' frame and units (NaN where untracked), for the
        robot's elbows to follow (:func:`primimit.actuate`'s ``elbows``); empty when the
        mapping has no elbow joints.
    """

    endpoints: dict[str, FloatArray]
    fps: float
    timestamps_s: FloatArray
    units: str
    scale: float
    data_units: str
    measurements: BodyMeasurements
    normalized: BodyMeasurements
    frame: str
    axes: FloatArray | None
    shoulder_centre: FloatArray
    joints: dict[str, str]
    endpoint: str
    source: str
    annotations: tuple[Annotation, ...] = field(default=())
    endpoint_joints: dict[str, str] = field(default_factory=dict)
    elbows: dict[str, FloatArray] = field(default_factory=dict)
    body_frame: BodyFrame | None = None
    """The origin, axes and scale the end-points were put in, for frames to come
    (`primimit.io.LiveAttention`); None only for an `Attention` built by hand."""

    def __repr__(self) -> str:
        """A summary: source, frames, rate, units, frame, end-point joints; no arrays."""
        return summary(
            "Attention",
            source=self.source,
            n_frames=self.n_frames,
            fps=self.fps,
            units=self.units,
            frame=self.frame,
            endpoints=self.endpoints,
            endpoint_joints=self.endpoint_joints,
        )

    @property
    def n_frames(self) -> int:
        """Number of frames."""
        return int(self.timestamps_s.shape[0])

    def endpoints_in_data_units(self) -> dict[str, FloatArray]:
        """Return the end-points in the body frame but in the data's units (px or m)."""
        return {arm: path * self.scale for arm, path in self.endpoints.items()}


def _as_tracking(data: object) -> Tracking:
    if isinstance(data, Tracking):
        return data
    if isinstance(data, MotionLike):
        return motion_to_tracking(data, str(getattr(data, "name", "synth")))
    raise ParameterError(
        "tracking: expected a primimit.io.Tracking or a synthetic Motion, "
        f"got {type(data).__name__}"
    )


def _lengths(a: FloatArray, b: FloatArray, planar: bool) -> float:
    """Robust segment length between two joint paths (NaN if never both seen).

    3D: the median. 2D: the 90th percentile, since a limb is foreshortened in the image
    except when it lies parallel to it.
    """
    length = np.linalg.norm(a - b, axis=1)
    length = length[np.isfinite(length)]
    if not length.size:
        return float("nan")
    return float(np.percentile(length, 90) if planar else np.median(length))


EXTENT_PERCENTILE = 99.0
"""The percentile of the shoulder-to-end-point distance taken as the arm's far reach: above
what a straight arm measures from frame to frame, below a tracker's rare glitches."""


def _extent(shoulder: FloatArray, end: FloatArray) -> float:
    """The far end of the shoulder-to-end-point distance (NaN if never both seen)."""
    distance = np.linalg.norm(end - shoulder, axis=1)
    distance = distance[np.isfinite(distance)]
    return float(np.percentile(distance, EXTENT_PERCENTILE)) if distance.size else float("nan")


def _body_axes(
    tracking: Tracking,
    roles: Mapping[str, str],
    left: FloatArray,
    right: FloatArray,
    centre: FloatArray,
) -> FloatArray:
    """Rows forward, left, up (unit vectors) from the median shoulder line and trunk."""
    lateral = np.nanmedian(left - right, axis=0)
    if "hip_centre" in roles:
        hips = tracking.joint(roles["hip_centre"])
    elif "left_hip" in roles and "right_hip" in roles:
        hips = (tracking.joint(roles["left_hip"]) + tracking.joint(roles["right_hip"])) / 2
    elif "head" in roles:
        hips = 2 * centre - tracking.joint(roles["head"])  # head above: mirror it below
    else:
        raise ParameterError(
            "joints: expected a hip or head joint to find the body's up direction in 3D, "
            f"got none among {list(tracking.joint_names)}"
        )
    trunk = np.nanmedian(centre - hips, axis=0)
    if not (np.isfinite(lateral).all() and np.isfinite(trunk).all()):
        raise ParameterError("tracking: shoulders or hips are never tracked together")
    lateral = lateral / np.linalg.norm(lateral)
    up = trunk - lateral * float(trunk @ lateral)
    norm = float(np.linalg.norm(up))
    if norm < 1e-9:
        raise ParameterError("tracking: the trunk is parallel to the shoulder line")
    up = up / norm
    forward = np.cross(lateral, up)
    return np.stack([forward, lateral, up])


def attend(
    tracking: Tracking | MotionLike,
    *,
    endpoint: str = "auto",
    normalize: str | None = "shoulder_width",
    projection: str = "frontal",
    origin: str = "per_frame",
    joints: Mapping[str, str] | None = None,
) -> Attention:
    """Pick both arms' end-points and express them in a body frame.

    Parameters
    ----------
    tracking : Tracking or Motion
        A recording (normally cleaned first with `primimit.io.clean`), or a synthetic
        performer's ``Motion``.
    endpoint : {"auto", "hand", "wrist"}
        Which joint ends the arm; ``"auto"`` takes the hand where the format's mapping has
        one (Kinect, Plug-in Gait) and is tracked in some frame, and the wrist otherwise
        (OpenPose, MediaPipe, BVH). It decides per arm, so the arms may differ; the result's
        ``endpoint_joints`` says which joint each arm used (and ``endpoint`` is then
        ``"mixed"``).
    normalize : {"shoulder_width", "arm_length", None}
        Divide by the median shoulder width (default) or the mean arm length, or keep the
        data's units.
    projection : {"frontal", "3d"}
        For 3D data: project onto the body's frontal plane (2D, x towards the performer's
        left, y down, as a front camera sees it) or keep 3D ``(forward, left, up)``.
        Ignored for image data.
    origin : {"per_frame", "mean"}
        The shoulder centre of each frame (default), or its median over the recording.
    joints : mapping of str to str, optional
        Role -> joint-name overrides (roles: ``left_shoulder``, ``left_elbow``,
        ``left_wrist``, ``left_hand``, the same for ``right_``, and ``neck``, ``head``,
        ``hip_centre``, ``left_hip``, ``right_hip``) on top of the format's default mapping.

    Returns
    -------
    Attention
        ``.endpoints = {"left": (T, d), "right": (T, d)}``, ``.fps``, ``.measurements``
        (data units) and ``.normalized`` (end-point units), and the frame used.

    Raises
    ------
    ParameterError
        A choice out of range, or the shoulders or end-points cannot be found (the message
        lists the joint names; pass ``joints=`` to map them).

    Examples
    --------
    >>> import numpy as np
    >>> from primimit.io import Tracking
    >>> names = ("LShoulder", "RShoulder", "LWrist", "RWrist")
    >>> frame = np.array([[120.0, 100.0], [80.0, 100.0], [140.0, 60.0], [60.0, 140.0]])
    >>> rec = Tracking(np.stack([frame, frame + 5.0]), np.array([0.0, 0.1]), 10.0, names,
    ...                "px", "example", "openpose")
    >>> att = attend(rec)
    >>> att.scale, att.units
    (40.0, 'shoulder_width')
    >>> att.endpoints["left"][0].tolist()   # up and to the image's right, in shoulder widths
    [1.0, -1.0]
    >>> att.measurements.shoulders["left"].tolist()
    [20.0, 0.0]
    """
    tracking = _as_tracking(tracking)
    check_choice(endpoint, "endpoint", ("auto", "hand", "wrist"))
    if normalize is not None:
        check_choice(normalize, "normalize", ("shoulder_width", "arm_length"))
    check_choice(projection, "projection", ("frontal", "3d"))
    check_choice(origin, "origin", ("per_frame", "mean"))
    roles = resolve_joints(tracking.joint_names, tracking.format, joints)
    missing = [r for r in ("left_shoulder", "right_shoulder") if r not in roles]
    if missing:
        raise ParameterError(
            f"joints: expected a joint for {missing}, got none among "
            f"{list(tracking.joint_names)}; "
            "pass joints={role: name}"
        )
    chosen = _endpoint_roles(roles, endpoint, list(tracking.joint_names), tracking)
    left_sh = tracking.joint(roles["left_shoulder"])
    right_sh = tracking.joint(roles["right_shoulder"])
    centre = (left_sh + right_sh) / 2
    if not np.isfinite(centre).all(axis=1).any():
        raise ParameterError("tracking: the shoulders are never tracked together")
    fixed = np.nanmedian(centre, axis=0) if origin == "mean" else None
    if tracking.n_dims == 2:
        frame, axes, matrix = "image", None, None
    else:
        axes = _body_axes(tracking, roles, left_sh, right_sh, centre)
        frame = "frontal" if projection == "frontal" else "body"
        # Frontal: (left, -up), what a camera facing the performer sees, y down.
        matrix = np.stack([axes[1], -axes[2]]) if frame == "frontal" else axes
    unscaled = BodyFrame(frame, matrix, 1.0, tracking.units, tracking.units, fixed)
    centre = unscaled.origin(left_sh, right_sh)

    def to_body(points: FloatArray) -> FloatArray:
        return unscaled.unscaled(points, centre)

    measurements = _measure(tracking, roles, chosen, to_body, tracking.n_dims == 2)
    if normalize is None:
        scale, units = 1.0, tracking.units
    elif normalize == "shoulder_width":
        scale, units = measurements.shoulder_width, "shoulder_width"
    else:
        scale = float(np.mean([measurements.arm_length[a] for a in ARMS]))
        units = "arm_length"
    if not (np.isfinite(scale) and scale > 0):
        raise ParameterError(f"normalize: cannot measure the {normalize} of this recording")
    body = BodyFrame(frame, matrix, float(scale), units, tracking.units, fixed)
    endpoints = {arm: body.apply(tracking.joint(chosen[arm]), centre) for arm in ARMS}
    parts = {arm: "hand" if chosen[arm] == roles.get(f"{arm}_hand") else "wrist" for arm in ARMS}
    elbow_roles = [f"{arm}_elbow" for arm in ARMS]
    elbows = (
        {arm: body.apply(tracking.joint(roles[f"{arm}_elbow"]), centre) for arm in ARMS}
        if all(r in roles for r in elbow_roles)
        else {}
    )
    return Attention(
        endpoints=endpoints,
        fps=tracking.fps,
        timestamps_s=tracking.timestamps_s.copy(),
        units=units,
        scale=float(scale),
        data_units=tracking.units,
        measurements=measurements,
        normalized=measurements.scaled(1.0 / scale, units),
        frame=frame,
        axes=axes,
        shoulder_centre=centre,
        joints=dict(roles),
        endpoint=parts["left"] if parts["left"] == parts["right"] else "mixed",
        source=tracking.source,
        annotations=tracking.annotations,
        endpoint_joints=parts,
        elbows=elbows,
        body_frame=body,
    )


def _endpoint_roles(
    roles: Mapping[str, str], endpoint: str, names: list[str], tracking: Tracking
) -> dict[str, str]:
    chosen = {}
    for arm in ARMS:
        order = {"auto": ("hand", "wrist"), "hand": ("hand",), "wrist": ("wrist",)}[endpoint]
        found = [roles[f"{arm}_{part}"] for part in order if f"{arm}_{part}" in roles]
        if not found:
            raise ParameterError(
                f"joints: expected a {arm} {' or '.join(order)} joint, got none among {names}; "
                "pass joints={role: name}"
            )
        # "auto" passes over a joint the tracker never delivered (a Kinect hand missing in
        # every frame) to the wrist; a chosen end-point that is never tracked is refused.
        tracked = [n for n in found if np.isfinite(tracking.joint(n)).all(axis=1).any()]
        if not tracked or (endpoint != "auto" and tracked[0] != found[0]):
            raise ParameterError(
                f"endpoint: the {arm} {' or '.join(order)} joint {found[0]} is never tracked "
                f"in {tracking.source}"
            )
        chosen[arm] = tracked[0]
    return chosen


def _measure(
    tracking: Tracking,
    roles: Mapping[str, str],
    chosen: Mapping[str, str],
    to_body: Callable[[FloatArray], FloatArray],
    planar: bool,
) -> BodyMeasurements:
    def path(role: str) -> FloatArray | None:
        return tracking.joint(roles[role]) if role in roles else None

    shoulders = {
        arm: np.nanmedian(to_body(tracking.joint(roles[f"{arm}_shoulder"])), axis=0)
        for arm in ARMS
    }
    upper, fore, hand, reach = {}, {}, {}, {}
    nan = float("nan")
    for arm in ARMS:
        shoulder = tracking.joint(roles[f"{arm}_shoulder"])
        elbow, wrist = path(f"{arm}_elbow"), path(f"{arm}_wrist")
        end = tracking.joint(chosen[arm])
        upper[arm] = _lengths(shoulder, elbow, planar) if elbow is not None else nan
        fore[arm] = (
            _lengths(elbow, wrist, planar) if elbow is not None and wrist is not None else nan
        )
        uses_hand = wrist is not None and chosen[arm] != roles.get(f"{arm}_wrist")
        hand[arm] = _lengths(wrist, end, planar) if uses_hand and wrist is not None else 0.0
        chain = upper[arm] + fore[arm] + hand[arm]
        # A tracker's bones are not rigid: a straight Kinect arm measures longer than its
        # median bones (17 % of MSRC-12 hand frames did), so the reach is also at least the
        # far end of the shoulder-to-end-point distance; without an elbow it is only that.
        extent = _extent(shoulder, end)
        reach[arm] = float(np.fmax(chain, extent))  # NaN only where both are
    width = np.linalg.norm(
        tracking.joint(roles["left_shoulder"]) - tracking.joint(roles["right_shoulder"]), axis=1
    )
    width = width[np.isfinite(width)]
    return BodyMeasurements(
        shoulders=shoulders,
        shoulder_width=float(np.median(width)) if width.size else nan,
        upper_arm=upper,
        forearm=fore,
        hand=hand,
        arm_length=reach,
        units=tracking.units,
    )
