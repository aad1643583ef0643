"""Issue 22: every public numeric parameter, across its whole type, gives a result or a
primimit error, within a memory and a time limit.

Each case is one public call with one parameter replaced by a drawn value: integers up to
2**70 of either sign, floats across the double range (subnormals, 1e308, infinities, NaN,
-0.0), and the values at the edges. The other inputs are tiny, so that no accepted value
can make legitimate work slow: whatever takes long, or allocates much, did so because of
the drawn number and should have been refused. Each call runs in its own process, forked
from a server that has imported primimit, with 300 MB more address space
(``RLIMIT_AS``) and a time limit (tests/bounded.py); anything but a return or a
``PrimimitError`` fails, naming the case and the value.

The normal run draws a short, derandomised sample (half of it edge values); ``-m slow``
tries every edge value on every case and draws many more.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from bounded import run_bounded

# Each case: the call (after _SETUP, in the child), with ``v`` the drawn value, and a value
# it accepts (test_every_case_runs: the harness judges the drawn number only).
_SETUP = """
import numpy as np, primimit as pm, primimit.event_evaluation, primimit.matching
from primimit import synth
SET = pm.PrimitiveSet.geometric(line_frames=(5,), circle_frames=(8,), arc_frames=(6,))
X = np.column_stack([np.cos(np.linspace(0, 6, 40)), np.sin(np.linspace(0, 6, 40))]) * 50
"""
_TORSO = """
torso = pm.Torso(engine="articulated")
sh = torso.shoulder_positions()
VIA = {a: np.tile(sh[a] + [0.35, 0.0, -0.1], (3, 1)) for a in sh}
"""
_REC = """
rec = pm.io.Tracking(np.cumsum(np.ones((30, 2, 2)), axis=0), np.arange(30) / 30.0, 30.0,
                     ("LWrist", "RWrist"), "px", "t", "table")
"""
_CLASSIFIED = "c = pm.classify(X, SET, mode='paper')\n"

CASES: dict[str, tuple[str, Any]] = {
    "encode min_step": ("pm.encode(X, min_step=v)", 0.0),
    "classify threshold": ("pm.classify(X, SET, threshold=v, mode='paper')", 0.5),
    "classify min_step": ("pm.classify(X, SET, min_step=v, mode='paper')", 0.0),
    "classify threads": ("pm.classify(X, SET, threads=v, mode='paper')", 1),
    "respond min_step": ("pm.respond(X, SET, min_step=v)", 0.0),
    "respond threads": ("pm.respond(X, SET, threads=v)", 1),
    "match length paper": ("pm.match(X, SET, length=v)", 8),
    "match length dtw": ("pm.match(X, SET, length=v, mode='dtw')", 8),
    "reconstruct blend": (_CLASSIFIED + "pm.reconstruct(X, c, SET, mode='scaled', blend=v)", 2),
    "reconstruct step_length": (_CLASSIFIED + "pm.reconstruct(X, c, SET, step_length=v)", 1.0),
    "geometric line_frames": ("pm.PrimitiveSet.geometric(line_frames=(v,))", 5),
    "geometric circle_frames": ("pm.PrimitiveSet.geometric(circle_frames=(v,))", 8),
    "geometric arc_degrees": ("pm.PrimitiveSet.geometric(arc_degrees=(v,))", 90.0),
    "actuate fps": (_TORSO + "pm.actuate(VIA, fps=v, torso=torso, record='none')", 30.0),
    "actuate dt_s": (
        _TORSO + "pm.actuate(VIA, fps=30.0, dt_s=v, torso=torso, record='none')",
        0.002,
    ),
    "actuate rms_after_s": (
        _TORSO + "pm.actuate(VIA, fps=30.0, rms_after_s=v, torso=torso)",
        0.01,
    ),
    "actuate hand_stiffness": (
        _TORSO
        + "pm.actuate(VIA, fps=30.0, torso=torso, gains=pm.ImpedanceGains(hand_stiffness=v))",
        100.0,
    ),
    "gains max_target_speed": ("pm.ImpedanceGains(max_target_speed=v)", 1.0),
    "torso stature_m": ("pm.Torso(stature_m=v, engine='articulated')", 1.5),
    "torso mass_kg": ("pm.Torso(mass_kg=v, engine='articulated')", 60.0),
    "torso set_dt": ("pm.Torso(engine='articulated').set_dt(v)", 0.002),
    "clean rate_hz": (_REC + "pm.io.clean(rec, rate_hz=v)", 20.0),
    "clean min_confidence": (_REC + "pm.io.clean(rec, min_confidence=v)", 0.5),
    "clean max_gap_s": (_REC + "pm.io.clean(rec, max_gap_s=v)", 0.1),
    "clean glitch_threshold": (_REC + "pm.io.clean(rec, glitch_threshold=v)", 1.0),
    "clean glitch_window": (_REC + "pm.io.clean(rec, glitch_window=v)", 2),
    "clean smooth_window": (_REC + "pm.io.clean(rec, smooth='savgol', smooth_window=v)", 5),
    "clean smooth_order": (_REC + "pm.io.clean(rec, smooth='savgol', smooth_order=v)", 1),
    "split_gaps min_frames": (_REC + "pm.io.split_gaps(rec, min_frames=v)", 3),
    "read_table fps": ("pm.io.read_table(TABLE, fps=v)", 10.0),
    "read_openpose fps": ("pm.io.read_openpose(OPENPOSE, fps=v)", 10.0),
    "read_openpose person": ("pm.io.read_openpose(OPENPOSE, person=v)", None),
    "read_mediapipe fps": ("pm.io.read_mediapipe(MEDIAPIPE, fps=v)", 10.0),
    "read_bvh length_unit": ("pm.io.read_bvh(BVH, length_unit=v)", 0.01),
    "training_motion seed": ("synth.training_motion(seed=v)", 3),
    "test_motion speed": ("synth.test_motion('arm_waves', speed=v)", 2.0),
    "test_motion repeat": ("synth.test_motion('arm_waves', repeat=v)", 1),
    "test_motion fps": ("synth.test_motion('arm_waves', fps=v)", 20.0),
    "distort level": ("synth.distort(X, v)", 1.0),
    "distort seed": ("synth.distort(X, 1.0, seed=v)", 3),
    "expected_distortion_rms level": ("pm.evaluate.expected_distortion_rms(v)", 1.0),
    "expected_distortion_rms n_dims": ("pm.evaluate.expected_distortion_rms(1.0, v)", 3),
    "segment_validity min_overlap": (
        _CLASSIFIED + "pm.evaluate.segment_validity(c.valid, [], min_overlap=v)",
        0.5,
    ),
    "torso_animation fps": (
        "pm.plot.torso_animation(np.zeros((2, 2, 3)), [(0, 1)], GIF, fps=v)",
        10.0,
    ),
    "torso_animation every": (
        "pm.plot.torso_animation(np.zeros((2, 2, 3)), [(0, 1)], GIF, every=v)",
        2,
    ),
    "torso_animation dpi": (
        "pm.plot.torso_animation(np.zeros((2, 2, 3)), [(0, 1)], GIF, dpi=v)",
        30,
    ),
}

# The rest of the public numeric parameters (issue 22's "every public function"): the
# decoder mode, the remaining arguments of the pipeline and the performer, the evaluation,
# the plots and the containers a caller builds.
_MOTION = "M = synth.perform([synth.Circle((0.3, -0.2), 0.1, duration_s=0.5)])\n"
_ATTENDED = "A = pm.attend(synth.test_motion('arm_waves'))\n"
CASES |= {
    "classify decoder threshold": ("pm.classify(X, SET, threshold=v, mode='decoder')", 0.5),
    "classify decoder threads": ("pm.classify(X, SET, threads=v, mode='decoder')", 1),
    "classify decoder extent": ("pm.classify(X, SET, extent=v, mode='decoder')", 100.0),
    "classify decoder min_step": ("pm.classify(X, SET, min_step=v, mode='decoder')", 0.0),
    "match threads": ("pm.match(X, SET, threads=v)", 1),
    "match_many length": ("pm.matching.match_many([X, X], SET, length=v)", 8),
    "match_many threads": ("pm.matching.match_many([X, X], SET, threads=v)", 1),
    "resample_path n_positions": ("pm.matching.resample_path(X, v)", 10),
    "reconstruct_segments step_length": (
        _CLASSIFIED + "pm.reconstruct_segments(X, c, SET, step_length=v)",
        1.0,
    ),
    "reconstruct_segments fps": (_CLASSIFIED + "pm.reconstruct_segments(X, c, SET, fps=v)", 30.0),
    "reconstruct_segments blend": (
        _CLASSIFIED + "pm.reconstruct_segments(X, c, SET, mode='scaled', blend=v)",
        1,
    ),
    "from_segments min_step": (
        "pm.PrimitiveSet.from_segments(X, [('left', 0, 10, 'a', 'line')], min_step=v)",
        0.0,
    ),
    "geometric n_dims": ("pm.PrimitiveSet.geometric(n_dims=v)", 3),
    "retarget depth_m": (
        _ATTENDED
        + "pm.retarget(A.endpoints, pm.PerformerProportions.from_attention(A), depth_m=v)",
        0.1,
    ),
    "robot arm_length_m": (
        _ATTENDED + "pm.retarget(A.endpoints, pm.PerformerProportions.from_attention(A), "
        "pm.RobotProportions(arm_length_m=v))",
        0.5,
    ),
    "robot reach_fraction": (
        _ATTENDED + "pm.retarget(A.endpoints, pm.PerformerProportions.from_attention(A), "
        "pm.RobotProportions(reach_fraction=v))",
        0.9,
    ),
    "measurements scaled": (_ATTENDED + "A.measurements.scaled(v, 'm')", 2.0),
    "evaluate_events fps": (
        _CLASSIFIED + "pm.event_evaluation.evaluate_events({'left': c}, [3], fps=v)",
        30.0,
    ),
    "evaluate_events frames": (
        _CLASSIFIED + "pm.event_evaluation.evaluate_events({'left': c}, [v], fps=30.0)",
        3,
    ),
    "noise_sweep levels": (
        _MOTION + "pm.experiment.noise_sweep(M, SET, levels=(v,), seeds=1)",
        1.0,
    ),
    "noise_sweep seeds": (
        _MOTION + "pm.experiment.noise_sweep(M, SET, levels=(1.0,), seeds=v)",
        1,
    ),
    "noise_sweep threshold": (
        _MOTION + "pm.experiment.noise_sweep(M, SET, levels=(1.0,), seeds=1, threshold=v)",
        0.5,
    ),
    "noise_sweep min_overlap": (
        _MOTION + "pm.experiment.noise_sweep(M, SET, levels=(1.0,), seeds=1, min_overlap=v)",
        0.5,
    ),
    "perform seed": (_MOTION.replace("])", "], seed=v)"), 3),
    "perform speed": (_MOTION.replace("])", "], speed=v)"), 2.0),
    "perform repeat": (_MOTION.replace("])", "], repeat=v)"), 2),
    "perform fps": (_MOTION.replace("])", "], fps=v)"), 20.0),
    "perform start_m": (_MOTION.replace("])", "], start_m=(v, -0.5))"), 0.1),
    "test_motion image_size": ("synth.test_motion('arm_waves', image_size=(v, 240))", 640),
    "training_motion speed": ("synth.training_motion(speed=v)", 2.0),
    "training_motion fps": ("synth.training_motion(fps=v)", 20.0),
    "Tracking fps": (_REC.replace("30.0,\n", "v,\n"), 30.0),
    "Tracking frame_size": (_REC.replace('"table")', '"table", frame_size=(v, 240))'), 320),
    "Annotation frame": ("pm.io.Annotation(v, 0.5, 'a')", 3),
    "Annotation time_s": ("pm.io.Annotation(3, v, 'a')", 0.5),
    "Motion fps": (_MOTION + "synth.Motion(M.figure, M.joint_names, v)", 30.0),
    "Motion image_size": (
        _MOTION + "synth.Motion(M.figure, M.joint_names, 30.0, image_size=(v, 240))",
        320,
    ),
    "read_mediapipe frame_size": ("pm.io.read_mediapipe(MEDIAPIPE, frame_size=(v, 480))", 640),
    "read_openpose frame_size": ("pm.io.read_openpose(OPENPOSE, frame_size=(v, 480))", 640),
    "segment_reconstructions columns": (
        "from types import SimpleNamespace\nfrom matplotlib.figure import Figure\n"
        "pm.plot.segment_reconstructions(X, [SimpleNamespace(frames=[0, 1], path=X[:2])], "
        "Figure().add_subplot(), columns=v)",
        3,
    ),
}


def _field_cases(prefix: str, build: str, use: str, cls: Any) -> dict[str, tuple[str, Any]]:
    """A case per numeric field of the dataclass ``cls``: ``build`` (with the field's name
    for ``{name}``) makes one, ``use`` hands it to the call that reads it."""
    from dataclasses import MISSING, fields

    out: dict[str, tuple[str, Any]] = {}
    for item in fields(cls):
        good = item.default
        if good is MISSING or isinstance(good, bool) or not isinstance(good, int | float):
            continue
        out[f"{prefix} {item.name}"] = (f"made = {build.format(name=item.name)}\n{use}", good)
    return out


def _all_field_cases() -> dict[str, tuple[str, Any]]:
    import primimit as pm
    from primimit import synth as performer

    circle = "synth.Circle((0.3, -0.2), 0.1, {name}=v)"
    arc = "synth.Arc((0.3, -0.2), 0.1, 0.0, 1.5, {name}=v)"
    return {
        **_field_cases(
            "DecoderConfig",
            "pm.DecoderConfig({name}=v)",
            "pm.classify(X, SET, mode='decoder', config=made)",
            pm.DecoderConfig,
        ),
        **_field_cases("ImpedanceGains", "pm.ImpedanceGains({name}=v)", "", pm.ImpedanceGains),
        **_field_cases(
            "TrackerNoise",
            "synth.TrackerNoise({name}=v)",
            "synth.test_motion('arm_waves', tracker=made)",
            performer.TrackerNoise,
        ),
        **_field_cases(
            "Variability",
            "synth.Variability({name}=v)",
            "synth.test_motion('arm_waves', variability=made)",
            performer.Variability,
        ),
        **_field_cases("Camera", "synth.Camera({name}=v)", "", performer.Camera),
        **_field_cases("Body", "synth.Body({name}=v)", "", performer.Body),
        **_field_cases("Circle", circle, "synth.perform([made])", performer.Circle),
        **_field_cases("Arc", arc, "synth.perform([made])", performer.Arc),
        **_field_cases("Hold", "synth.Hold({name}=v)", "synth.perform([made])", performer.Hold),
        **_field_cases(
            "Move", "synth.Move((0.3, -0.2), {name}=v)", "synth.perform([made])", performer.Move
        ),
        **_field_cases(
            "Reach", "synth.Reach((0.3, -0.2), {name}=v)", "synth.perform([made])", performer.Reach
        ),
        **_field_cases(
            "FigureEight",
            "synth.FigureEight((0.3, -0.2), 0.1, {name}=v)",
            "synth.perform([made])",
            performer.FigureEight,
        ),
    }


CASES |= _all_field_cases()

EDGES: list[Any] = [
    0,
    -1,
    1,
    2**31,
    2**63,
    2**64,
    -(2**70),
    2**70,
    0.0,
    -0.0,
    5e-324,
    1e-320,
    1e-300,
    0.5,
    1e12,
    1e308,
    -1e308,
    math.inf,
    -math.inf,
    math.nan,
]
numbers: st.SearchStrategy[Any] = st.one_of(
    st.sampled_from(EDGES),
    st.sampled_from(EDGES),  # twice: half the draws are edge values
    st.integers(-(2**70), 2**70),
    st.integers(-3, 100),
    st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=True),
    st.floats(-1e3, 1e3),
)


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    import tracking_fixtures as fx

    from primimit.io import Tracking, write_table

    folder = tmp_path_factory.mktemp("numbers")
    import numpy as np

    table = write_table(
        Tracking(
            np.zeros((4, 2, 2)), np.arange(4.0), 1.0, ("LWrist", "RWrist"), "px", "t", "table"
        ),
        folder / "t.csv",
    )
    table.write_text(
        "\n".join(line for line in table.read_text().splitlines() if "fps" not in line)
    )
    return {
        "TABLE": str(table),
        "OPENPOSE": str(fx.write_openpose_file(folder / "o.json", 5)),
        "MEDIAPIPE": str(fx.write_mediapipe_json(folder / "m.json", 5)),
        "BVH": str(fx.write_bvh(folder / "r.bvh", 3)),
        "GIF": str(folder / "a.gif"),
    }


def _legitimately_slow(case: str, value: Any) -> bool:
    """A rollout the limits accept but that takes long: seconds of motion are real work.

    Three via-point frames at ``fps`` last ``3 / fps`` seconds, ``3 / fps / dt_s`` physics
    steps; up to `primimit._common.limits.STEPS` (10**7) are accepted, and past some 10**5 the
    articulated engine takes more than the time limit. Such values are not drawn.
    """
    from primimit._common import limits as _limits

    fps, dt_s = {"actuate fps": (value, 0.001), "actuate dt_s": (30.0, value)}.get(
        case, (None, None)
    )
    if fps is None or not isinstance(value, int | float):
        return False
    try:
        steps = 3.0 / float(fps) / float(dt_s)
    except (ZeroDivisionError, OverflowError):
        return False
    return 2e5 < steps <= _limits.STEPS


def _check(case: str, value: Any, files: dict[str, str]) -> None:
    outcome = run_bounded(_SETUP + CASES[case][0], memory_mb=300, timeout_s=20.0, v=value, **files)
    ok = outcome.kind == "ok" or (outcome.kind == "raised" and outcome.primimit)
    assert ok, f"{case} with {value!r}: {outcome.describe()}"
    assert outcome.elapsed_s < 10.0, f"{case} with {value!r}: {outcome.describe()}"


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(CASES))
def test_edge_values(case: str, files: dict[str, str]) -> None:
    for value in EDGES:
        if not _legitimately_slow(case, value):
            _check(case, value, files)


_FEW = settings(max_examples=100, deadline=None, derandomize=True)
_MANY = settings(max_examples=2000, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@_FEW
@given(st.sampled_from(sorted(CASES)), numbers)
def test_drawn_values(files: dict[str, str], case: str, value: Any) -> None:
    assume(not _legitimately_slow(case, value))
    _check(case, value, files)


@pytest.mark.slow
@_MANY
@given(st.sampled_from(sorted(CASES)), numbers)
def test_drawn_values_long(files: dict[str, str], case: str, value: Any) -> None:
    assume(not _legitimately_slow(case, value))
    _check(case, value, files)


# Values the edge run (-m slow) found escaping as a raw error or a warning when the cases
# above were added: pyo3's OverflowError and TypeError for the decoder's counts, a 2**31-
# turn circle's MemoryError, an overflow to infinity (RuntimeWarning) in the performer for a
# subnormal duration, a noise, a distortion level or a unit factor of 1e308, int(inf) in
# Motion and in evaluate_events, np.isfinite(2**64) in Tracking, range(2**31) seeds, a
# robot arm of 1e308 m squared, zero plot columns. Each is now checked at the door; the
# default run holds them.
FOUND: list[tuple[str, Any]] = [
    ("Circle turns", 2**31),
    ("Circle turns", 2**64),
    ("DecoderConfig max_skip", -1),
    ("DecoderConfig max_skip", 2**64),
    ("DecoderConfig max_stays", 0.5),
    ("Hold duration_s", 5e-324),
    ("Move duration_s", 1e-320),
    ("Reach duration_s", 5e-324),
    ("Motion image_size", math.inf),
    ("Motion image_size", math.nan),
    ("Tracking fps", 2**64),
    *[
        (f"TrackerNoise {name}", 1e308)
        for name in ("drift_px", "drift_time_s", "jitter_px", "timing_jitter_s")
    ],
    *[
        (f"Variability {name}", 1e308)
        for name in ("curvature_sd", "position_sd_m", "sway_sd_m", "sway_time_s", "tremor_rms_m")
    ],
    ("Variability sway_time_s", math.inf),
    ("measurements scaled", 1e308),
    ("measurements scaled", -1e308),
    ("noise_sweep levels", 1e308),
    ("noise_sweep seeds", 2**31),
    ("evaluate_events frames", math.inf),
    ("robot arm_length_m", 1e308),
    ("segment_reconstructions columns", 0),
]


@pytest.mark.parametrize(("case", "value"), FOUND)
def test_values_the_edge_run_found(files: dict[str, str], case: str, value: Any) -> None:
    _check(case, value, files)


def test_a_step_length_past_its_limit_is_refused(files: dict[str, str]) -> None:
    # 1e308 overflowed the reconstructed path to infinity (a RuntimeWarning, unchecked)
    code = _SETUP + CASES["reconstruct step_length"][0]
    for value in (1e308, 1e9 * (1 + 1e-15)):
        outcome = run_bounded(code, memory_mb=300, timeout_s=20.0, v=value, **files)
        assert outcome.kind == "raised" and outcome.primimit, outcome.describe()
        assert outcome.message == f"step_length: expected a number in (0, 1e+09], got {value!r}"
    done = run_bounded(
        _SETUP + _CLASSIFIED + "result = pm.reconstruct(X, c, SET, step_length=v)",
        memory_mb=300,
        timeout_s=20.0,
        v=1e9,
        **files,
    )
    assert done.kind == "ok" and np.isfinite(done.result).all(), done.describe()


def test_every_case_runs(files: dict[str, str]) -> None:
    for case, (code, good) in sorted(CASES.items()):
        outcome = run_bounded(_SETUP + code, memory_mb=300, timeout_s=20.0, v=good, **files)
        assert outcome.kind == "ok", f"{case} with {good!r}: {outcome.describe()}"
