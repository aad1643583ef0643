"""The performer's round-shape options: circles drawn in a tilted plane, at uneven speed."""

from __future__ import annotations

import dataclasses
import hashlib
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from primimit import synth
from primimit.errors import ParameterError
from primimit.synth import TrackerNoise, Variability
from primimit.synth._circles import uneven

ALL_MOTIONS = ("training", *synth.TEST_MOTIONS)
TILT = math.radians(60.0)
ROUND_KINDS = ("circle", "arc")

# sha256 of ``figure.tobytes()`` and of ``repr(truth)`` at seed 0 (first 16 hex digits),
# recorded at commit a39fac7, before the options existed.
BEFORE = {
    "throwing": ("3b8a308d380630ac", "84dc915527a0ffbd"),
    "aerobic_thrusts": ("f6f3f00c29e355fc", "d5a4a500b5a2722d"),
    "arm_waves": ("a6b35216cacfb135", "d6f04adc93b42ceb"),
    "egyptian": ("1d25b40bfde41c6b", "e05d6a7cb8747d92"),
    "roof_linear": ("7f2b1a8b966992c4", "93aa37f139858979"),
    "roof_circular": ("7b75611f1d7ca7cf", "d64882d087ceeb22"),
}


def make(name: str, **options: object) -> synth.Motion:
    if name == "training":
        return synth.training_motion(**options)  # type: ignore[arg-type]
    return synth.test_motion(name, **options)  # type: ignore[arg-type]


def plotted(
    name: str, seed: int, *, circle_tilt_rad: float = 0.0, circle_speed_ratio: float = 1.0
) -> synth.Motion:
    """A noise-free performance with only the round-shape options on."""
    variability = dataclasses.replace(
        Variability.off(), circle_tilt_rad=circle_tilt_rad, circle_speed_ratio=circle_speed_ratio
    )
    return make(name, seed=seed, variability=variability, tracker=TrackerNoise.off())


def digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()[:16]


def pca_aspect(points: np.ndarray) -> float:
    points = points[np.isfinite(points).all(axis=1)]  # the tracker's dropped frames
    spread = np.linalg.eigvalsh(np.cov((points - points.mean(axis=0)).T))
    return math.sqrt(spread[0] / spread[1])


def conic_aspect(points: np.ndarray) -> float:
    """Minor over major axis of the conic through ``points`` (any part of an ellipse)."""
    q = (points - points.mean(axis=0)) / points.std()
    x, y = q.T
    design = np.column_stack([x * x, x * y, y * y, x, y, np.ones_like(x)])
    a, b, c = np.linalg.svd(design)[2][-1][:3]
    eig = np.linalg.eigvalsh(np.array([[a, b / 2.0], [b / 2.0, c]]))
    assert eig[0] * eig[1] > 0.0  # an ellipse, not a hyperbola
    return math.sqrt(np.abs(eig).min() / np.abs(eig).max())


def cruise_revolutions(motion: synth.Motion, arm: str) -> list[synth.TruthSegment]:
    """roof_circular's steady turns: the second to fourth of each five-turn circle."""
    turns = [s for s in motion.truth if s.arm == arm and s.kind == "circle"]
    assert len(turns) == 10
    return turns[1:4] + turns[6:9]


def hand(motion: synth.Motion, segment: synth.TruthSegment) -> np.ndarray:
    return motion.endpoints[segment.arm][segment.start_frame : segment.end_frame + 1]


# --- defaults and ground truth -----------------------------------------------------------


@pytest.mark.parametrize("name", synth.TEST_MOTIONS)
def test_defaults_leave_test_motions_bit_identical(name: str) -> None:
    motion = synth.test_motion(name, seed=0)
    assert (digest(motion.figure.tobytes()), digest(repr(motion.truth).encode())) == BEFORE[name]
    off = synth.test_motion(
        name, seed=0, variability=Variability(circle_tilt_rad=0.0, circle_speed_ratio=1.0)
    )
    assert np.array_equal(off.figure, motion.figure, equal_nan=True)


@pytest.mark.parametrize("name", ALL_MOTIONS)
def test_options_leave_truth_and_dropouts_unchanged(name: str) -> None:
    base = make(name, seed=4)
    cases = (({"circle_tilt_rad": TILT}, ROUND_KINDS), ({"circle_speed_ratio": 10.0}, ("circle",)))
    for fields, kinds in cases:
        changed = make(name, seed=4, variability=Variability(**fields))  # type: ignore[arg-type]
        assert changed.truth == base.truth
        assert np.array_equal(np.isnan(changed.figure), np.isnan(base.figure))
        affected = any(s.kind in kinds for s in base.truth)
        # Lines are untouched (and arcs by the speed option): such a motion stays as it was.
        assert np.array_equal(changed.figure, base.figure, equal_nan=True) != affected


@pytest.mark.parametrize("name", ["training", "throwing", "roof_circular"])
def test_options_are_deterministic_by_seed(name: str) -> None:
    options = Variability(circle_tilt_rad=TILT, circle_speed_ratio=10.0)
    a, b = make(name, seed=2, variability=options), make(name, seed=2, variability=options)
    assert np.array_equal(a.figure, b.figure, equal_nan=True)
    c = make(name, seed=3, variability=options)
    n = min(a.n_frames, c.n_frames)
    assert not np.array_equal(a.figure[:n], c.figure[:n], equal_nan=True)


# --- tilt --------------------------------------------------------------------------------


def test_tilted_circle_has_aspect_one_half_by_pca_over_a_revolution() -> None:
    # Measured at seeds 0-2, both arms, six steady turns each: 0.481 to 0.519.
    aspects = []
    for seed in range(3):
        motion = plotted("roof_circular", seed, circle_tilt_rad=TILT)
        for arm in ("left", "right"):
            aspects += [pca_aspect(hand(motion, s)) for s in cruise_revolutions(motion, arm)]
    assert len(aspects) == 36
    assert np.allclose(aspects, 0.5, atol=0.05)


def test_tilt_with_the_performers_variability_is_about_one_half() -> None:
    # The performer's own ellipticity (curvature_sd) adds to the tilt: measured over seeds
    # 0-4, 60 steady turns, aspect 0.41 to 0.60, median 0.493 (0.95 untilted).
    aspects = []
    for seed in range(5):
        motion = synth.test_motion(
            "roof_circular", seed=seed, variability=Variability(circle_tilt_rad=TILT)
        )
        for arm in ("left", "right"):
            aspects += [pca_aspect(hand(motion, s)) for s in cruise_revolutions(motion, arm)]
    assert abs(float(np.median(aspects)) - 0.5) < 0.03


@pytest.mark.parametrize("name", ["training", "throwing", "roof_circular"])
def test_every_circle_and_arc_is_an_ellipse_of_aspect_cos_tilt(name: str) -> None:
    # A conic fit does not care how the frames are spread along the shape, so it also holds
    # for single minimum-jerk circles, figure-eight half-loops and the throwing arcs.
    for tilt, aspect in ((TILT, 0.5), (math.radians(30.0), math.cos(math.radians(30.0)))):
        motion = plotted(name, 1, circle_tilt_rad=tilt)
        shapes = [s for s in motion.truth if s.kind in ROUND_KINDS]
        assert shapes
        for segment in shapes:
            assert conic_aspect(hand(motion, segment)) == pytest.approx(aspect, abs=1e-6)


def test_a_reach_into_a_tilted_arc_aims_at_where_it_starts() -> None:
    # The throw is an arc of 0.54 m about the shoulder, reached into by a straight move. Its
    # tilted image stays centred on the shoulder (within 0.54 m of it) because the move
    # aims at the tilted start; shifting the ellipse to the untilted start instead would
    # carry it up to 0.62 m out, beyond the arm's 0.58 m reach.
    joints = list(synth.JOINT_NAMES)
    px_per_m = synth.Camera().px_per_m
    for seed in range(3):
        motion = plotted("throwing", seed, circle_tilt_rad=TILT)
        offsets = (
            motion.figure[:, joints.index("right_wrist")]
            - motion.figure[:, joints.index("right_shoulder")]
        )
        distance_m = np.hypot(*offsets.T) / px_per_m
        throws = [s for s in motion.truth if s.name == "throw"]
        assert len(throws) == 4
        for throw in throws:
            assert distance_m[throw.start_frame : throw.end_frame + 1].max() < 0.54 + 1e-6
        assert min(distance_m[t.start_frame] for t in throws) < 0.50


def test_tilt_direction_is_drawn_per_action() -> None:
    def major_axis_deg(points: np.ndarray) -> float:
        vectors = np.linalg.eigh(np.cov((points - points.mean(axis=0)).T))[1]
        return math.degrees(math.atan2(vectors[1, 1], vectors[0, 1])) % 180.0

    angles = []
    for seed in range(3):
        motion = plotted("roof_circular", seed, circle_tilt_rad=TILT)
        turns = cruise_revolutions(motion, "left")
        angles += [major_axis_deg(hand(motion, turns[0])), major_axis_deg(hand(motion, turns[3]))]
    # Six actions, six different orientations (both turns of one action share theirs).
    assert min(abs(a - b) for i, a in enumerate(angles) for b in angles[i + 1 :]) > 1.0


# --- uneven speed ------------------------------------------------------------------------


def test_circle_speed_varies_by_the_ratio_within_a_revolution() -> None:
    # Per-frame hand step over each steady turn, noise-free: measured max/min 9.33 to 9.72
    # at seeds 0-2 (sampling 23-24 frames per turn misses the exact extremes).
    ratios = []
    for seed in range(3):
        motion = plotted("roof_circular", seed, circle_speed_ratio=10.0)
        for arm in ("left", "right"):
            for segment in cruise_revolutions(motion, arm):
                path = motion.endpoints[arm][segment.start_frame : segment.end_frame + 2]
                step = np.hypot(*np.diff(path, axis=0).T)
                ratios.append(step.max() / step.min())
    assert len(ratios) == 36
    assert min(ratios) >= 9.0
    assert max(ratios) <= 10.0


def test_even_speed_is_the_ratio_one() -> None:
    motion = plotted("roof_circular", 0)
    path = hand(motion, cruise_revolutions(motion, "left")[1])
    step = np.hypot(*np.diff(path, axis=0).T)
    assert step.max() / step.min() < 1.01


@settings(max_examples=60, deadline=None)
@given(
    revolutions=st.integers(1, 6),
    ratio=st.floats(1.0, 100.0),
    phase=st.floats(-10.0, 10.0),
)
def test_uneven_timing_is_monotone_and_keeps_whole_turns(
    revolutions: int, ratio: float, phase: float
) -> None:
    def progress(s: np.ndarray) -> np.ndarray:
        return np.column_stack([s, np.zeros_like(s)])

    warped = uneven(progress, revolutions=revolutions, ratio=ratio, phase_rad=phase)
    s = np.linspace(0.0, 1.0, 4001)
    w = warped(s)[:, 0]
    assert (np.diff(w) >= 0.0).all()
    turns = np.arange(revolutions + 1) / revolutions
    assert np.allclose(warped(turns)[:, 0], turns, atol=1e-12)
    rate = np.diff(w) / np.diff(s)
    assert rate.max() / rate.min() == pytest.approx(ratio, rel=0.01)


# --- bad values --------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("circle_tilt_rad", -0.1),
        ("circle_tilt_rad", math.pi / 2.0),
        ("circle_tilt_rad", float("nan")),
        ("circle_tilt_rad", True),
        ("circle_tilt_rad", "60"),
        ("circle_speed_ratio", 0.5),
        ("circle_speed_ratio", 0.0),
        ("circle_speed_ratio", float("inf")),
        ("circle_speed_ratio", float("nan")),
        ("circle_speed_ratio", None),
    ],
)
def test_bad_values_raise_parameter_error_naming_the_field(field: str, value: object) -> None:
    with pytest.raises(ParameterError, match=f"^{field}: "):
        Variability(**{field: value})  # type: ignore[arg-type]
