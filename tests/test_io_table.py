"""write_table -> read_table gives back every field of a Tracking, and refuses bad entries."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import tracking_fixtures as FX
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from primimit.errors import ParameterError, TrackingFormatError
from primimit.io import Annotation, Tracking, read_table, read_tracking, write_table


def assert_same_tracking(again: Tracking, original: Tracking) -> None:
    """Every field but ``source`` and ``format`` is identical, NaN where NaN."""
    assert again.format == "table"
    assert np.array_equal(again.positions, original.positions, equal_nan=True)
    assert np.array_equal(again.timestamps_s, original.timestamps_s)
    assert again.fps == original.fps
    assert again.joint_names == original.joint_names
    assert again.units == original.units
    if original.confidence is None:
        assert again.confidence is None
    else:
        assert again.confidence is not None
        assert np.array_equal(again.confidence, original.confidence)
    assert again.frame_size == original.frame_size
    assert again.annotations == original.annotations


def _synth(folder: Path) -> Path:
    synth = pytest.importorskip("primimit.synth")
    path: Path = synth.training_motion(seed=0).save(folder / "m.npz")
    return path


def _c3d(folder: Path) -> Path:
    pytest.importorskip("c3d")
    path: Path = FX.write_c3d(folder / "m.c3d")
    return path


_READERS: dict[str, Callable[[Path], Path]] = {
    "kinect": lambda d: FX.write_kinect(d),  # with its tagstream: three action points
    "openpose_folder": lambda d: FX.write_openpose_folder(d / "op", n_frames=20),
    "openpose_file": lambda d: FX.write_openpose_file(d / "o.json", n_frames=20),
    "mediapipe_wide": lambda d: FX.write_mediapipe_csv(d / "w.csv", layout="wide"),
    "mediapipe_long": lambda d: FX.write_mediapipe_csv(d / "l.csv", layout="long"),
    "mediapipe_json": lambda d: FX.write_mediapipe_json(d / "m.json"),
    "bvh": lambda d: FX.write_bvh(d / "r.bvh"),
    "c3d": _c3d,
    "synth": _synth,
}


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
@pytest.mark.parametrize("reader", sorted(_READERS))
def test_every_readers_fixture_round_trips(tmp_path: Path, reader: str, suffix: str) -> None:
    options: dict[str, Any] = {"fps": 30} if reader.startswith("openpose") else {}
    original = read_tracking(_READERS[reader](tmp_path), **options)
    again = read_table(write_table(original, tmp_path / f"copy{suffix}"))
    assert_same_tracking(again, original)
    if reader == "kinect":
        assert len(again.annotations) == 3
    if reader.startswith(("openpose_file", "mediapipe", "synth")):
        assert again.frame_size is not None


# ---------------------------------------------------------------- property

_LABELS = st.text(
    st.characters(blacklist_categories=["Cs"], blacklist_characters="\x00"), max_size=12
) | st.sampled_from(["G5  Wind it up", " a, b: c ", 'say "hi"', "é\u2028ü\x85\n\r#", ""])
_CSV_NAMES = st.text(
    st.characters(
        blacklist_categories=["Cs", "Zs", "Zl", "Zp", "Cc"], blacklist_characters=',"\x85'
    ),
    min_size=1,
    max_size=8,
)


@st.composite
def _trackings(draw: st.DrawFn, *, csv: bool) -> Tracking:
    n_frames = draw(st.integers(1, 6))
    n_joints = draw(st.integers(1, 4))
    n_dims = draw(st.sampled_from([2, 3]))
    names_strategy = _CSV_NAMES if csv else _CSV_NAMES | _LABELS.filter(bool)
    names = draw(st.lists(names_strategy, min_size=n_joints, max_size=n_joints, unique=True))
    floats = st.floats(-1e6, 1e6, allow_nan=False) | st.just(float("nan"))
    positions = np.array(
        draw(
            st.lists(
                floats,
                min_size=n_frames * n_joints * n_dims,
                max_size=n_frames * n_joints * n_dims,
            )
        )
    ).reshape(n_frames, n_joints, n_dims)
    positions[draw(st.integers(0, n_frames - 1)), draw(st.integers(0, n_joints - 1))] = 0.25
    steps = draw(st.lists(st.floats(1e-3, 10.0), min_size=n_frames, max_size=n_frames))
    timestamps = draw(st.floats(-100.0, 100.0)) + np.cumsum(steps)
    if n_frames > 1 and not (np.diff(timestamps) > 0).all():
        timestamps = np.arange(n_frames, dtype=np.float64) * 0.5
    confidence: np.ndarray | None = None
    if draw(st.booleans()):
        confidence = np.array(
            draw(
                st.lists(
                    st.floats(0.0, 1.0), min_size=n_frames * n_joints, max_size=n_frames * n_joints
                )
            )
        ).reshape(n_frames, n_joints)
    notes = draw(
        st.lists(
            st.builds(
                Annotation,
                st.integers(0, n_frames - 1),
                st.floats(-1e6, 1e6, allow_nan=False),
                _LABELS,
                _LABELS,
            ),
            max_size=3,
        )
    )
    frame_size = draw(st.none() | st.tuples(st.integers(1, 10_000), st.integers(1, 10_000)))
    return Tracking(
        positions,
        timestamps,
        draw(st.floats(0.01, 1000.0)),
        tuple(names),
        draw(st.sampled_from(["px", "m"])),
        "generated",
        draw(st.sampled_from(["kinect", "openpose", "table"])),
        confidence,
        annotations=tuple(notes),
        frame_size=frame_size,
    )


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
@settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(data=st.data())
def test_random_trackings_round_trip(
    tmp_path_factory: pytest.TempPathFactory, suffix: str, data: st.DataObject
) -> None:
    original = data.draw(_trackings(csv=suffix == ".csv"))
    path = write_table(original, tmp_path_factory.mktemp("t") / f"t{suffix}")
    assert_same_tracking(read_table(path, require_hands=False), original)


# ---------------------------------------------------------------- refusals


_GOOD = (
    "# units: px\n# fps: 2\n{meta}time_s,LWrist_x,LWrist_y,RWrist_x,RWrist_y\n"
    "0,1,2,3,4\n0.5,1,2,3,4\n"
)


@pytest.mark.parametrize(
    ("meta", "message"),
    [
        ("# frame_size: 640\n", "frame_size: expected '<width> <height>'"),
        ("# frame_size: 640 -480\n", "frame_size"),
        ("# frame_size: 640x480\n", "frame_size"),
        ("# annotation: 0.5 clap\n", "annotation: expected a JSON object"),
        (
            '# annotation: {"frame": 0, "time_s": 0.5, "kind": "a"}\n',
            "expected an object with keys",
        ),
        ("# annotation: [1, 2]\n", "expected an object with keys"),
        (
            '# annotation: {"frame": 2, "time_s": 0, "kind": "a", "label": "b"}\n',
            r"frame: expected an integer in \[0, 2\)",
        ),
        (
            '# annotation: {"frame": 1.0, "time_s": 0, "kind": "a", "label": "b"}\n',
            "frame: expected an integer",
        ),
        (
            '# annotation: {"frame": 1, "time_s": "0", "kind": "a", "label": "b"}\n',
            "time_s: expected a finite number",
        ),
        (
            '# annotation: {"frame": 1, "time_s": NaN, "kind": "a", "label": "b"}\n',
            "time_s: expected a finite number",
        ),
        (
            '# annotation: {"frame": 1, "time_s": 0, "kind": 3, "label": "b"}\n',
            "kind: expected a string",
        ),
        (
            '# annotation: {"frame": 1, "time_s": 0, "kind": "a", "label": null}\n',
            "label: expected a string",
        ),
    ],
)
def test_csv_malformed_entries_name_the_file_and_line(
    tmp_path: Path, meta: str, message: str
) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(_GOOD.format(meta=meta))
    with pytest.raises(TrackingFormatError, match=message) as caught:
        read_table(path)
    assert str(caught.value).endswith(f"at line 3: {path}")


def _npz(tmp_path: Path, **extra: np.ndarray) -> Path:
    rec = Tracking(
        np.zeros((2, 2, 2)), np.array([0.0, 0.5]), 2.0, ("LWrist", "RWrist"), "px", "x", "table"
    )
    path = write_table(rec, tmp_path / "ok.npz")
    with np.load(path) as npz:
        arrays = {k: npz[k] for k in npz.files}
    np.savez(tmp_path / "bad.npz", **{**arrays, **extra})
    return tmp_path / "bad.npz"


_NOTES = {
    "annotation_frames": np.array([1]),
    "annotation_times_s": np.array([0.5]),
    "annotation_labels": np.array(["clap"]),
    "annotation_kinds": np.array(["action_point"]),
}


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"annotation_labels": None}, "expected the annotation arrays"),
        ({"annotation_frames": np.array([1.5])}, "'annotation_frames' to be 1 integers"),
        ({"annotation_frames": np.array([2])}, r"'annotation_frames' in \[0, 2\), got 2"),
        ({"annotation_times_s": np.array([np.inf])}, "finite 'annotation_times_s'"),
        ({"annotation_kinds": np.array(["a", "b"])}, "'annotation_kinds' to be 1 strings"),
        ({"annotation_labels": np.array([3])}, "'annotation_labels' to be 1 strings"),
        ({"frame_size": np.array([640.0, 480.0])}, "'frame_size' as two positive integers"),
    ],
)
def test_npz_malformed_entries_name_the_file_and_array(
    tmp_path: Path, change: dict[str, np.ndarray | None], message: str
) -> None:
    notes = {k: v for k, v in {**_NOTES, **change}.items() if v is not None}
    path = _npz(tmp_path, **notes)
    with pytest.raises(TrackingFormatError, match=message) as caught:
        read_table(path)
    assert str(caught.value).endswith(str(path))


def _tracking(**fields: object) -> Tracking:
    base: dict[str, object] = dict(
        positions=np.zeros((2, 2, 2)),
        timestamps_s=np.array([0.0, 0.5]),
        fps=2.0,
        joint_names=("LWrist", "RWrist"),
        units="px",
        source="x",
        format="table",
    )
    return Tracking(**{**base, **fields})  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("fields", "suffix", "message"),
    [
        (
            {"joint_names": ("L,Wrist", "RWrist")},
            ".csv",
            "joint_names: expected names without commas",
        ),
        ({"joint_names": (" LWrist", "RWrist")}, ".csv", "surrounding spaces"),
        ({"joint_names": ("L\nWrist", "RWrist")}, ".csv", "line breaks"),
        ({"joint_names": ("LWrist\x00", "RWrist")}, ".npz", "NUL"),
        (
            {"annotations": (Annotation(2, 1.0, "x"),)},
            ".csv",
            r"annotations\[0\].frame: expected a frame in \[0, 2\)",
        ),
        ({"annotations": (Annotation(0, float("nan"), "x"),)}, ".npz", r"annotations\[0\].time_s"),
        (
            {"annotations": (Annotation(0, 0.0, "x\x00"),)},
            ".npz",
            r"annotations\[0\].label: .*NUL",
        ),
        ({"annotations": (Annotation(0, 0.0, "\ud800"),)}, ".csv", "UTF-8"),
        ({"frame_size": (640, 0)}, ".npz", "frame_size: expected"),
        (
            {"confidence": np.full((2, 2), 1.5)},
            ".csv",
            r"confidence: expected values in \[0, 1\], got 1.5",
        ),
        ({"confidence": np.full((2, 2), np.nan)}, ".npz", "confidence"),
    ],
)
def test_write_table_refuses_what_would_not_come_back(
    tmp_path: Path, fields: dict[str, object], suffix: str, message: str
) -> None:
    with pytest.raises(ParameterError, match=message):
        write_table(_tracking(**fields), tmp_path / f"t{suffix}")
    assert not list(tmp_path.iterdir())  # nothing written, not even a temporary


def test_npz_names_that_csv_refuses_round_trip(tmp_path: Path) -> None:
    rec = _tracking(joint_names=("L,Wrist ", 'R"Wrist\n'))
    assert_same_tracking(
        read_table(write_table(rec, tmp_path / "t.npz"), require_hands=False), rec
    )
