"""The stick figure: body proportions, two-link arm inverse kinematics and the camera.

Coordinates
-----------
Hand paths are scripted per arm in that arm's *shoulder frame*, in metres: origin at the
shoulder, ``x`` pointing outward (away from the body's midline) and ``y`` up. The same
script on both arms is therefore a mirror-symmetric movement. The *body frame* has its
origin midway between the shoulders, ``x`` towards the image's right (the performer's own
left, since the performer faces the camera) and ``y`` up. The camera maps the body frame
to pixels: origin top-left, ``x`` right, ``y`` down.

Proportions
-----------
Segment lengths are fractions of stature from Winter's anthropometric table (D. A. Winter,
*Biomechanics and Motor Control of Human Movement*, 4th ed., Wiley 2009, Fig. 4.1):
upper arm 0.186 H, forearm 0.146 H, hip joint 0.288 H below the shoulder; the shoulder
breadth (biacromial, 0.40 m) and head centre are rounded from the same figure. Stature
H = 1.75 m.

Elbow
-----
The arm is a 3-D two-link chain seen from the front. The wrist lies in the body plane
unless it comes closer to the shoulder than the elbow's flexion limit allows (150 degrees,
the normal range of motion in the American Academy of Orthopaedic Surgeons' tables), in
which case it moves towards the camera just enough. The elbow is the point of the swivel
circle that is furthest along a fixed "outward, down and back" direction. That direction
is parallel to the shoulder-wrist axis only for a wrist close in front of the shoulder,
inward and up, where no script goes: elsewhere the elbow is a continuous function of the
wrist position, always on the same side, and never flips. Its projection is drawn.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._common.arrays import FloatArray

__all__ = ["ARMS", "BODY", "JOINT_NAMES", "Body", "Camera", "arm_elbows", "side_sign"]

ARMS = ("left", "right")
"""The two arms, the performer's own left and right."""

JOINT_NAMES = (
    "head",
    "neck",
    "left_shoulder",
    "right_shoulder",
    "left_elbow",
    "right_elbow",
    "left_wrist",
    "right_wrist",
    "left_hip",
    "right_hip",
)
"""Joints of the stick figure, in the order of a Motion's ``figure`` axis 1."""

# "Outward, down and back" in the shoulder frame (outward, up, towards the camera).
_ELBOW_PULL = np.array([0.45, -0.75, -0.5])


@dataclass(frozen=True, slots=True)
class Body:
    """Proportions of the performer, in metres (see the module notes for the sources).

    Parameters
    ----------
    stature_m : float
        Body height H.
    """

    stature_m: float = 1.75

    @property
    def upper_arm_m(self) -> float:
        """Shoulder to elbow, 0.186 H."""
        return 0.186 * self.stature_m

    @property
    def forearm_m(self) -> float:
        """Elbow to wrist, 0.146 H."""
        return 0.146 * self.stature_m

    @property
    def arm_m(self) -> float:
        """Shoulder to wrist at full extension."""
        return self.upper_arm_m + self.forearm_m

    @property
    def min_reach_m(self) -> float:
        """Shoulder-to-wrist distance at the elbow's flexion limit of 150 degrees."""
        a, b = self.upper_arm_m, self.forearm_m
        return float(np.sqrt(a * a + b * b - 2.0 * a * b * np.cos(np.radians(30.0))))

    @property
    def shoulder_half_width_m(self) -> float:
        """Half the biacromial breadth (0.40 m at H = 1.75 m)."""
        return 0.40 / 1.75 * self.stature_m / 2.0

    def fixed_joints_m(self) -> dict[str, tuple[float, float]]:
        """Body-frame positions of the joints that do not belong to an arm."""
        h = self.stature_m
        half = self.shoulder_half_width_m
        hip_y = -0.288 * h
        hip_x = 0.05 * h
        return {
            "head": (0.0, 0.115 * h),
            "neck": (0.0, 0.02 * h),
            "left_shoulder": (half, 0.0),
            "right_shoulder": (-half, 0.0),
            "left_hip": (hip_x, hip_y),
            "right_hip": (-hip_x, hip_y),
        }


BODY = Body()
"""The default performer."""


def side_sign(arm: str) -> float:
    """+1 for the left arm (outward is the image's +x), -1 for the right arm."""
    return 1.0 if arm == "left" else -1.0


@dataclass(frozen=True, slots=True)
class Camera:
    """A fronto-parallel camera looking at the performer.

    At the default 320 x 240 image the scale is 185 pixels per metre: the shoulders sit at
    48 % of the image height, a hand raised at full extension stays about 8 px below the top
    edge and the hips at 207 px; with arms stretched sideways the hands reach 15 px from the
    side edges. Other sizes scale with the image height.

    Parameters
    ----------
    width_px, height_px : int
        Image size.
    """

    width_px: int = 320
    height_px: int = 240

    @property
    def px_per_m(self) -> float:
        """Image scale."""
        return 185.0 * self.height_px / 240.0

    @property
    def origin_px(self) -> tuple[float, float]:
        """Pixel position of the body-frame origin (midway between the shoulders)."""
        return (self.width_px / 2.0, 0.48 * self.height_px)

    def project(self, points_m: FloatArray) -> FloatArray:
        """Map body-frame points ``(..., 2)`` in metres to pixels (y down)."""
        cx, cy = self.origin_px
        out = np.empty_like(points_m)
        out[..., 0] = cx + self.px_per_m * points_m[..., 0]
        out[..., 1] = cy - self.px_per_m * points_m[..., 1]
        return out


def arm_elbows(wrist: FloatArray, body: Body = BODY) -> FloatArray:
    """Projected elbow positions for wrist positions in the shoulder frame.

    Parameters
    ----------
    wrist : array of shape (n, 2)
        Wrist positions (outward, up) in metres, each within ``body.arm_m`` of the shoulder.
    body : Body
        Proportions.

    Returns
    -------
    array of shape (n, 2)
        Elbow positions (outward, up) in metres, projected onto the body plane.

    Examples
    --------
    >>> import numpy as np
    >>> elbow = arm_elbows(np.array([[0.4, 0.0]]))
    >>> bool(elbow[0, 1] < 0.0)  # reaching sideways, the elbow hangs below the line
    True
    """
    a, b = body.upper_arm_m, body.forearm_m
    planar = np.hypot(wrist[:, 0], wrist[:, 1])
    dist = np.clip(planar, body.min_reach_m, a + b)
    depth = np.sqrt(np.maximum(dist * dist - planar * planar, 0.0))
    hand = np.column_stack([wrist[:, 0], wrist[:, 1], depth])
    axis = hand / dist[:, None]
    along = (a * a - b * b + dist * dist) / (2.0 * dist)
    radius = np.sqrt(np.maximum(a * a - along * along, 0.0))
    pull = _ELBOW_PULL - (axis @ _ELBOW_PULL)[:, None] * axis
    norm = np.linalg.norm(pull, axis=1, keepdims=True)
    # Only a wrist close in front of the shoulder, inward and up, makes the pull parallel to
    # the axis; there any perpendicular will do, so take the one nearest to "outward".
    outward = np.array([1.0, 0.0, 0.0]) - axis[:, :1] * axis
    outward /= np.maximum(np.linalg.norm(outward, axis=1, keepdims=True), 1e-12)
    pull = np.where(norm > 1e-9, pull / np.maximum(norm, 1e-12), outward)
    elbow = along[:, None] * axis + radius[:, None] * pull
    return np.ascontiguousarray(elbow[:, :2])
