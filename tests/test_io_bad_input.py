"""Bad input: every malformed file raises TrackingFormatError naming the file and place."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import tracking_fixtures as FX
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from primimit.errors import ParameterError, TrackingFormatError
from primimit.io import read_tracking, write_table
from primimit.io._model import Tracking


def _raises(path: Path, where: str, **options: object) -> str:
    with pytest.raises(TrackingFormatError) as info:
        read_tracking(path, **options)  # type: ignore[arg-type]
    message = str(info.value)
    assert isinstance(info.value, ValueError)
    assert message.endswith(str(path)), message
    assert where in message, message
    return message


def test_truncated_kinect(tmp_path: Path) -> None:
    path = FX.write_kinect(tmp_path, tags=False)
    text = path.read_text()
    path.write_text(text[: len(text) // 2])
    n_lines = text[: len(text) // 2].count("\n") + 1
    _raises(path, f"line {n_lines}")


def test_truncated_bvh(tmp_path: Path) -> None:
    path = FX.write_bvh(tmp_path / "rig.bvh")
    lines = path.read_text().splitlines()
    path.write_text("\n".join(lines[:-5]) + "\n")
    message = _raises(path, "line ")
    assert "truncated" in message


def test_truncated_json(tmp_path: Path) -> None:
    path = FX.write_openpose_file(tmp_path / "o.json")
    path.write_text(path.read_text()[:500])
    _raises(path, "line 1")


def test_file_of_another_format(tmp_path: Path) -> None:
    bvh = FX.write_bvh(tmp_path / "rig.bvh")
    _raises(bvh, "line 1", format="kinect")
    kinect = FX.write_kinect(tmp_path, tags=False)
    _raises(kinect, "line 1", format="bvh")
    _raises(kinect, "line 1", format="openpose")
    png = tmp_path / "picture.csv"
    png.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00")
    _raises(png, "line 3")


def test_empty_folder_and_empty_file(tmp_path: Path) -> None:
    folder = tmp_path / "frames"
    folder.mkdir()
    assert "got none" in _raises(folder, "")
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    _raises(empty, "line 1")


def test_skeleton_with_no_hands(tmp_path: Path) -> None:
    path = tmp_path / "legs.csv"
    path.write_text("# units: m\ntime_s,LeftKnee_x,LeftKnee_y,LeftKnee_z\n0,0,0,0\n0.1,0,0,0\n")
    assert "no left hand or wrist" in _raises(path, "the header")
    bvh = tmp_path / "legs.bvh"
    bvh.write_text(
        "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n"
        " End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n"
    )
    _raises(bvh, "the HIERARCHY", length_unit="m")


def test_all_nan_joints(tmp_path: Path) -> None:
    positions = np.full((4, 2, 2), np.nan)
    rec = Tracking(positions, np.arange(4.0), 1.0, ("LWrist", "RWrist"), "px", "x", "table")
    path = write_table(rec, tmp_path / "nan.npz")
    assert "frames 0-3" in _raises(path, "every joint is missing")
    positions[:, 1] = 1.0
    rec = Tracking(positions, np.arange(4.0), 1.0, ("LWrist", "RWrist"), "px", "x", "table")
    path = write_table(rec, tmp_path / "half.npz")
    assert "LWrist" in _raises(path, "frames 0-3")


def test_bvh_unknown_channel(tmp_path: Path) -> None:
    path = FX.write_bvh(tmp_path / "rig.bvh")
    lines = path.read_text().splitlines()
    target = next(i for i, line in enumerate(lines) if "CHANNELS 3" in line)
    lines[target] = lines[target].replace("Zrotation", "Wrotation", 1)
    path.write_text("\n".join(lines) + "\n")
    assert "Wrotation" in _raises(path, f"line {target + 1}")


def test_timestamps_going_backwards(tmp_path: Path) -> None:
    path = FX.write_kinect(tmp_path, tags=False)
    lines = path.read_text().splitlines()
    lines[8], lines[9] = lines[9], lines[8]
    path.write_text("\n".join(lines) + "\n")
    assert "backwards" in _raises(path, "line 10")
    table = tmp_path / "t.csv"
    table.write_text(
        "# units: px\ntime_s,l_wrist_x,l_wrist_y,r_wrist_x,r_wrist_y\n"
        "0,1,1,1,1\n1,1,1,1,1\n0.5,1,1,1,1\n"
    )
    # plain numbers, not numpy 2's reprs ("np.float64(1.0) then np.float64(0.5)")
    assert "(1.0 then 0.5)" in _raises(table, "line 5")
    with pytest.raises(ParameterError, match=r"got 1\.0 then 0\.5 at frame 2"):
        Tracking(np.zeros((3, 1, 2)), np.array([0.0, 1.0, 0.5]), 1.0, ("a",), "px", "s", "table")


def test_malformed_tagstream(tmp_path: Path) -> None:
    path = FX.write_kinect(tmp_path)
    tags = tmp_path / "P9_9_5_p99.tagstream"
    tags.write_text("XQPCTick;Tag\n123;G1\nnot a tag\n")
    with pytest.raises(TrackingFormatError, match=r"line 3: .*tagstream"):
        read_tracking(path)


def test_npz_with_objects_or_huge_declared_arrays(tmp_path: Path) -> None:
    path = tmp_path / "obj.npz"
    np.savez(path, positions=np.array([object()], dtype=object))
    _raises(path, "")
    bogus = tmp_path / "bogus.npz"
    bogus.write_bytes(b"PK\x03\x04" + b"\x00" * 60)
    _raises(bogus, "")


def test_npz_table_without_units_names_the_member(tmp_path: Path) -> None:
    # It asked for "a units entry ('# units: px' ...) at the header", a CSV's, of an NPZ
    # (e.g. the MSRC-12 subset file, 48 takes in one array with no units).
    path = tmp_path / "take.npz"
    np.savez(path, positions=np.zeros((3, 2, 3)), joint_names=np.array(["l_wrist", "r_wrist"]))
    message = _raises(path, "expected a 'units' member ('px', 'm', 'cm' or 'mm'), got none")
    assert "header" not in message


# ---------------------------------------------------------------- fuzz

_WRITERS: dict[str, Callable[[Path], Path]] = {
    "kinect": lambda d: FX.write_kinect(d, n_frames=12, tags=False),
    "openpose": lambda d: FX.write_openpose_file(d / "o.json", n_frames=4),
    "mediapipe_csv": lambda d: FX.write_mediapipe_csv(d / "m.csv", n_frames=6),
    "mediapipe_json": lambda d: FX.write_mediapipe_json(d / "m.json", n_frames=4),
    "bvh": lambda d: FX.write_bvh(d / "r.bvh", n_frames=4),
    "table": lambda d: write_table(read_tracking(FX.write_kinect(d, n_frames=6)), d / "t.csv"),
}


@st.composite
def _mutations(draw: st.DrawFn, size: int) -> list[tuple[str, int, bytes]]:
    ops = []
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["cut", "flip", "insert", "delete", "duplicate"]))
        at = draw(st.integers(0, max(size - 1, 0)))
        blob = draw(
            st.sampled_from(
                [
                    b"",
                    b" ",
                    b"\n",
                    b",",
                    b"-",
                    b"nan",
                    b"1e309",
                    b"{",
                    b"]",
                    b"\x00",
                    b"\xff",
                    b"999999999999",
                    b"End Site",
                    b"JOINT x",
                    b"CHANNELS 7",
                    b"Frames: 99999999",
                    b'"people"',
                    b"0",
                ]
            )
        )
        ops.append((kind, at, blob))
    return ops


def _mutate(data: bytes, ops: list[tuple[str, int, bytes]]) -> bytes:
    for kind, at, blob in ops:
        at = min(at, len(data))
        if kind == "cut":
            data = data[:at]
        elif kind == "flip" and at < len(data):
            data = data[:at] + bytes([data[at] ^ 0x20]) + data[at + 1 :]
        elif kind == "insert":
            data = data[:at] + blob + data[at:]
        elif kind == "delete":
            data = data[:at] + data[at + 8 :]
        elif kind == "duplicate":
            data = data[:at] + data[at : at + 40] + data[at:]
    return data


@pytest.mark.parametrize("name", sorted(_WRITERS))
@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(data=st.data())
def test_fuzz_text_readers_raise_only_tracking_format_error(
    tmp_path_factory: pytest.TempPathFactory, name: str, data: st.DataObject
) -> None:
    folder = tmp_path_factory.mktemp(name)
    original = _WRITERS[name](folder)
    raw = original.read_bytes()
    mutated = _mutate(raw, data.draw(_mutations(len(raw))))
    original.write_bytes(mutated)
    fmt = {"mediapipe_csv": "mediapipe", "mediapipe_json": "mediapipe"}.get(name, name)
    per_format: dict[str, dict[str, object]] = {
        "openpose": {"fps": 30},
        "bvh": {"length_unit": "cm"},
        "mediapipe": {"frame_size": (640, 480)},
    }
    options = per_format.get(fmt, {})
    message: str | None
    try:
        rec = read_tracking(original, format=fmt, require_hands=False, **options)
    except TrackingFormatError as exc:
        message = str(exc)
    else:
        message = None
    if message is not None:
        assert str(original) in message
        return
    assert rec.n_frames >= 1
    assert rec.positions.dtype == np.float64
    assert not np.isinf(rec.positions).any()
