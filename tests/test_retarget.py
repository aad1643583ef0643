"""retarget(): the image-to-robot mapping, 3D pass-through, mirroring, proportions and the
error contract."""

from __future__ import annotations

import contextlib
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import primimit
from primimit import ParameterError, PrimimitError, ShapeError
from primimit.retarget import PerformerProportions, RobotProportions, retarget

Array = npt.NDArray[np.float64]

PERFORMER = PerformerProportions(
    {"left": np.array([200.0, 115.0]), "right": np.array([126.0, 116.0])},
    {"left": 100.0, "right": 80.0},
)
ROBOT = RobotProportions(
    shoulders={"left": np.array([0.02, 0.2, 0.5]), "right": np.array([0.02, -0.2, 0.5])},
    arm_length_m=0.6,
)

coords = st.floats(-500, 500, width=32)


def _paths(n_dims: int) -> st.SearchStrategy[Array]:
    return hnp.arrays(np.float64, st.tuples(st.integers(1, 30), st.just(n_dims)), elements=coords)


def test_directions_in_the_image() -> None:
    left, right = PERFORMER.shoulders["left"], PERFORMER.shoulders["right"]
    out = retarget(
        {
            "left": left + np.array([[0.0, 0.0], [100.0, 0.0], [0.0, -100.0], [0.0, 50.0]]),
            "right": right + np.array([[0.0, 0.0], [-80.0, 0.0]]),
        },
        PERFORMER,
        ROBOT,
        depth_m=0.25,
    )
    # Shoulder to shoulder; image right (the performer's left side) to robot +y; image up to +z.
    # A full reach in the image becomes the robot's full reach in the plane 0.25 m ahead.
    rho = np.sqrt(0.6**2 - 0.25**2)
    np.testing.assert_allclose(out["left"][0], [0.27, 0.2, 0.5])
    np.testing.assert_allclose(out["left"][1], [0.27, 0.2 + rho, 0.5])
    np.testing.assert_allclose(out["left"][2], [0.27, 0.2, 0.5 + rho])
    np.testing.assert_allclose(out["left"][3], [0.27, 0.2, 0.5 - rho / 2])
    np.testing.assert_allclose(np.linalg.norm(out["left"][1] - [0.02, 0.2, 0.5]), 0.6)
    # The right arm, 80 px long, reaching out to its own side (image left): robot -y.
    np.testing.assert_allclose(out["right"][1], [0.27, -0.2 - rho, 0.5])


def test_synthetic_performer_arms_land_on_their_own_sides() -> None:
    motion = primimit.synth.training_motion(seed=0)
    out = retarget(motion.endpoints, motion)
    assert np.nanmedian(out["left"][:, 1]) > 0 > np.nanmedian(out["right"][:, 1])
    robot = RobotProportions()
    for arm in ("left", "right"):
        reach = np.linalg.norm(out[arm] - robot.shoulders[arm], axis=1)
        # The image reach maps onto the robot's; the 90th-percentile arm length is a little
        # shorter than the longest shoulder-to-wrist distance seen.
        assert np.nanpercentile(reach, 95) < robot.arm_length_m * 1.03
        assert np.nanmax(reach) < robot.arm_length_m * 1.1
    mirrored = retarget(motion.endpoints, motion, mirror=True)
    assert np.nanmedian(mirrored["right"][:, 1]) < 0 < np.nanmedian(mirrored["left"][:, 1])


def test_attention_and_motion_agree() -> None:
    motion = primimit.synth.test_motion("arm_waves", seed=0)
    attention = primimit.attend(motion, origin="mean")
    from_motion = retarget(motion.endpoints, motion)
    from_attention = retarget(attention.endpoints, attention)
    for arm in ("left", "right"):
        assert np.nanmax(np.abs(from_motion[arm] - from_attention[arm])) < 0.01  # metres


@given(_paths(2), st.floats(0.0, 0.59), st.booleans())
def test_image_mapping_is_the_formula(path: Array, depth: float, mirror: bool) -> None:
    out = retarget({"left": path, "right": path}, PERFORMER, ROBOT, depth_m=depth, mirror=mirror)
    sign = -1.0 if mirror else 1.0
    for arm in ("left", "right"):
        robot_arm = {"left": "right", "right": "left"}[arm] if mirror else arm
        u = (
            (path - PERFORMER.shoulders[arm])
            * np.sqrt(0.36 - depth**2)
            / PERFORMER.arm_length[arm]
        )
        want = ROBOT.shoulders[robot_arm] + np.column_stack(
            [np.full(len(path), depth), sign * u[:, 0], -u[:, 1]]
        )
        np.testing.assert_allclose(out[robot_arm], want, rtol=1e-12, atol=1e-12)
        assert out[robot_arm].shape == (len(path), 3)
        assert out[robot_arm].flags.c_contiguous and out[robot_arm].flags.writeable


@given(_paths(3), st.booleans())
def test_3d_goes_through_without_projection(path: Array, mirror: bool) -> None:
    shoulders = {"left": np.array([0.0, 0.18, 0.0]), "right": np.array([0.0, -0.18, 0.0])}
    performer = PerformerProportions(shoulders, {"left": 0.55, "right": 0.55}, "m")
    robot = RobotProportions(arm_length_m=0.55)
    out = retarget({"left": path}, performer, robot, depth_m=0.3, mirror=mirror)
    robot_arm = "right" if mirror else "left"
    relative = path - shoulders["left"]
    if mirror:
        relative[:, 1] *= -1
    # Same arm length: a rigid move from shoulder to shoulder; depth_m is not used.
    np.testing.assert_allclose(out[robot_arm], robot.shoulders[robot_arm] + relative, atol=1e-9)


@given(
    hnp.arrays(np.float64, st.tuples(st.integers(1, 30), st.just(3)), elements=st.floats(-1, 1)),
    st.integers(2, 3),
    st.floats(0.5, 1.0),
    st.floats(0.0, 0.3),
)
def test_the_performers_reach_lands_in_the_robots(
    unit: Array, n_dims: int, fraction: float, depth: float
) -> None:
    # Hands anywhere within the performer's arm length of the shoulder, in the image or in
    # 3D, land within the robot's workspace; at the arm's length, on its boundary.
    direction = (
        unit[:, :n_dims] / np.maximum(np.linalg.norm(unit[:, :n_dims], axis=1), 1e-9)[:, None]
    )
    radius = np.clip(np.abs(unit[:, 2]), 0.0, 1.0)[:, None]
    radius[0] = 1.0
    shoulders = {"left": np.full(n_dims, 3.0), "right": np.full(n_dims, -3.0)}
    performer = PerformerProportions(shoulders, {"left": 2.0, "right": 2.0}, "m")
    robot = RobotProportions(arm_length_m=0.6, reach_fraction=fraction)
    path = shoulders["left"] + 2.0 * radius * direction
    out = retarget({"left": path}, performer, robot, depth_m=depth)["left"]
    distance = np.linalg.norm(out - robot.shoulders["left"], axis=1)
    assert (distance <= robot.reach_m * (1 + 1e-12)).all()
    if np.linalg.norm(unit[0, :n_dims]) > 1e-6:
        assert distance[0] == pytest.approx(robot.reach_m, rel=1e-12)


@given(_paths(2))
def test_mirror_is_the_reflection_of_the_swapped_performance(path: Array) -> None:
    # A symmetric performer and robot: mirroring the left arm's path equals the anatomical
    # retargeting of the reflected path performed by the right arm, reflected back.
    performer = PerformerProportions(
        {"left": np.array([200.0, 100.0]), "right": np.array([120.0, 100.0])},
        {"left": 90.0, "right": 90.0},
    )
    mirrored = retarget({"left": path}, performer, mirror=True)["right"]
    reflected = path.copy()
    reflected[:, 0] = 320.0 - reflected[:, 0]  # about the body's midline x = 160
    anatomical = retarget({"right": reflected}, performer)["right"]
    np.testing.assert_allclose(mirrored, anatomical, atol=1e-9)


def test_scale_is_per_arm() -> None:
    left = PERFORMER.shoulders["left"] + np.array([[10.0, 0.0]])
    right = PERFORMER.shoulders["right"] + np.array([[10.0, 0.0]])
    out = retarget({"left": left, "right": right}, PERFORMER, ROBOT)
    rho = np.sqrt(0.6**2 - 0.1**2)  # the robot's reach in the plane 0.1 m (depth_m) ahead
    assert out["left"][0, 1] - 0.2 == pytest.approx(10.0 * rho / 100.0)
    assert out["right"][0, 1] + 0.2 == pytest.approx(10.0 * rho / 80.0)


def test_nan_rows_stay_nan_and_per_frame_shoulders() -> None:
    path = np.array([[200.0, 115.0], [np.nan, np.nan], [210.0, 115.0]])
    out = retarget({"left": path}, PERFORMER, ROBOT)["left"]
    assert np.isnan(out[1]).all() and np.isfinite(out[[0, 2]]).all()
    moving = PerformerProportions(
        {"left": np.tile([200.0, 115.0], (3, 1)), "right": np.zeros((3, 2))},
        {"left": 100.0, "right": 100.0},
    )
    np.testing.assert_allclose(retarget({"left": path}, moving, ROBOT)["left"], out)
    with pytest.raises(ShapeError, match=r"^via_points\['left'\]: expected 3 frames"):
        retarget({"left": path[:2]}, moving, ROBOT)


def test_from_motion_per_frame_has_no_nan() -> None:
    performer = PerformerProportions.from_motion(MOTION, origin="per_frame")
    assert performer.shoulders["left"].shape == (MOTION.n_frames, 2)
    assert np.isfinite(performer.shoulders["left"]).all()


def test_robot_from_torso() -> None:
    class FakeTorso:
        arm_length = 0.55

        def shoulder_positions(self) -> dict[str, Array]:
            return {"left": np.array([0.0, 0.2, 0.4]), "right": np.array([0.0, -0.2, 0.4])}

    robot = RobotProportions.from_torso(FakeTorso())
    assert robot.arm_length_m == 0.55 and robot.shoulders["right"].tolist() == [0.0, -0.2, 0.4]
    assert robot.reach_m == 0.55  # no .reach: the whole arm
    with pytest.raises(ParameterError, match=r"^torso: "):
        RobotProportions.from_torso(object())
    torso = primimit.Torso(engine="articulated")
    robot = RobotProportions.from_torso(torso)
    assert robot.reach_m == pytest.approx(torso.reach) and torso.reach == pytest.approx(
        0.95 * torso.arm_length
    )


def test_defaults_are_documented_numbers() -> None:
    robot = RobotProportions()
    assert robot.arm_length_m == pytest.approx(0.332 * 1.75, abs=1e-3)
    assert robot.shoulders["left"].tolist() == [0.0, 0.19, 0.45]
    assert robot.shoulders["right"].tolist() == [0.0, -0.19, 0.45]
    assert not robot.shoulders["left"].flags.writeable


Z2 = np.zeros((2, 2))
LEFT = r"via_points\['left'\]"
SHOULDER = r"shoulders\['left'\]"
MOTION = primimit.synth.training_motion(seed=0)


def _performer(left: Any, right: Any, reach: float = 1.0) -> PerformerProportions:
    return PerformerProportions({"left": left, "right": right}, {"left": 1.0, "right": reach})


BAD: list[tuple[Any, type[Exception], str]] = [
    (lambda: retarget({}, PERFORMER), ParameterError, "via_points"),
    (lambda: retarget([[0.0, 0.0]], PERFORMER), ParameterError, "via_points"),  # type: ignore[arg-type]
    (lambda: retarget({"middle": Z2}, PERFORMER), ParameterError, "via_points"),
    (lambda: retarget({"left": np.zeros((2, 3))}, PERFORMER), ShapeError, LEFT),
    (lambda: retarget({"left": np.zeros(2)}, PERFORMER), ShapeError, LEFT),
    (lambda: retarget({"left": [[np.inf, 0.0]]}, PERFORMER), ParameterError, LEFT),
    (lambda: retarget({"left": Z2}, "me"), ParameterError, "performer"),
    (lambda: retarget({"left": Z2}, PERFORMER, "robot"), ParameterError, "robot"),  # type: ignore[arg-type]
    (lambda: retarget({"left": Z2}, PERFORMER, depth_m=-0.1), ParameterError, "depth_m"),
    (lambda: retarget({"left": Z2}, PERFORMER, depth_m=np.nan), ParameterError, "depth_m"),
    (lambda: retarget({"left": Z2}, PERFORMER, mirror=1), ParameterError, "mirror"),  # type: ignore[arg-type]
    (lambda: retarget({"left": Z2}, PERFORMER, ROBOT, depth_m=0.6), ParameterError, "depth_m"),
    (lambda: RobotProportions(arm_length_m=0.0), ParameterError, "arm_length_m"),
    (lambda: RobotProportions(reach_fraction=0.0), ParameterError, "reach_fraction"),
    (lambda: RobotProportions(reach_fraction=1.01), ParameterError, "reach_fraction"),
    (lambda: RobotProportions(shoulders={"left": np.zeros(3)}), ParameterError, "shoulders"),
    (lambda: RobotProportions(shoulders={"left": Z2[0], "right": Z2[1]}), ShapeError, SHOULDER),
    (lambda: _performer([0.0, 0.0], [0.0, 0.0, 0.0]), ShapeError, "shoulders"),
    (lambda: _performer([0.0, 0.0], [0.0, 0.0], -1.0), ParameterError, r"arm_length\['right'\]"),
    (lambda: _performer([0.0, np.nan], [0.0, 0.0]), ParameterError, r"shoulders\['left'\]"),
    (lambda: PerformerProportions.from_motion(object()), ParameterError, "motion"),
    (lambda: PerformerProportions.from_motion(MOTION, origin="x"), ParameterError, "origin"),
    (lambda: PerformerProportions.from_attention(object()), ParameterError, "performer"),
]  # fmt: skip


@pytest.mark.parametrize(("call", "error", "name"), BAD)
def test_bad_input(call: Any, error: type[Exception], name: str) -> None:
    with pytest.raises(error, match=f"^{name}: "):
        call()


anything = st.one_of(
    st.none(),
    st.integers(-3, 3),
    st.floats(allow_nan=True),
    st.text(max_size=3),
    hnp.arrays(np.float64, hnp.array_shapes(min_dims=0, max_dims=3, max_side=5)),
)


@given(anything, anything, anything)
def test_panic_hunt(points: Any, depth: Any, mirror: Any) -> None:
    with contextlib.suppress(PrimimitError, TypeError):
        retarget({"left": points}, PERFORMER, depth_m=depth, mirror=mirror)
    with contextlib.suppress(PrimimitError, TypeError):
        retarget(points, points)
