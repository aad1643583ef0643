"""The motion file format: round trips, validation of untrusted input, atomic writes."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from primimit import synth
from primimit._common import limits as _limits
from primimit.errors import ParameterError, TrackingFormatError


@pytest.fixture(scope="module")
def motion() -> synth.Motion:
    return synth.test_motion("roof_circular", seed=0)


@pytest.mark.parametrize("suffix", [".json", ".npz"])
def test_round_trip_is_exact(motion: synth.Motion, tmp_path: Path, suffix: str) -> None:
    assert np.isnan(motion.figure).any()  # dropped frames survive the trip
    path = motion.save(tmp_path / f"m{suffix}")
    loaded = synth.Motion.load(path)
    assert np.array_equal(loaded.figure, motion.figure, equal_nan=True)
    assert loaded.truth == motion.truth
    assert loaded.joint_names == motion.joint_names
    assert loaded.fps == motion.fps
    assert loaded.image_size == motion.image_size
    assert loaded.name == motion.name
    assert loaded.meta == motion.meta
    assert [p.name for p in tmp_path.iterdir()] == [f"m{suffix}"]  # no temporary left


def test_json_is_documented_and_editable(motion: synth.Motion, tmp_path: Path) -> None:
    path = motion.save(tmp_path / "m.json")
    doc = json.loads(path.read_text())
    assert doc["format"] == "primimit.motion"
    assert doc["version"] == 1
    assert doc["units"] == "px"
    assert doc["y_axis"] == "down"
    assert len(doc["figure"]) == motion.n_frames
    # The io sniffer recognises the file from its first 4 KiB.
    assert '"figure"' in path.read_text()[:4096]
    doc["truth"] = doc["truth"][:3]
    doc["name"] = "edited"
    path.write_text(json.dumps(doc))
    edited = synth.Motion.load(path)
    assert edited.name == "edited"
    assert len(edited.truth) == 3


def _write(path: Path, doc: object) -> Path:
    path.write_text(json.dumps(doc))
    return path


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"format": "other"}, "format"),
        ({"version": 2}, "version"),
        ({"fps": "fast"}, "fps"),
        ({"fps": -1.0}, "fps"),
        ({"units": "m"}, "units"),
        ({"joint_names": [1, 2]}, "joint_names"),
        ({"figure": []}, "figure"),
        ({"figure": [[[1, 2]], [[1]]]}, "figure"),
        ({"figure": [[["a", 2]]]}, "figure"),
        ({"image_size": [320]}, "image_size"),
        ({"truth": [{"arm": "left"}]}, "truth"),
        ({"meta": []}, "meta"),
    ],
)
def test_malformed_json_is_refused(
    motion: synth.Motion, tmp_path: Path, change: dict[str, object], match: str
) -> None:
    doc = json.loads(motion.save(tmp_path / "m.json").read_text())
    doc.update(change)
    path = _write(tmp_path / "bad.json", doc)
    with pytest.raises(TrackingFormatError, match=match) as info:
        synth.Motion.load(path)
    assert str(info.value).endswith(str(path))


def test_truth_out_of_range_is_refused(motion: synth.Motion, tmp_path: Path) -> None:
    doc = json.loads(motion.save(tmp_path / "m.json").read_text())
    doc["truth"][0]["end_frame"] = motion.n_frames + 5
    with pytest.raises(TrackingFormatError, match="truth"):
        synth.Motion.load(_write(tmp_path / "bad.json", doc))


def test_non_json_and_nan_literals_are_refused(tmp_path: Path) -> None:
    path = tmp_path / "bad.json"
    path.write_text("{not json")
    with pytest.raises(TrackingFormatError, match="JSON"):
        synth.Motion.load(path)
    path.write_text('{"figure": [[[NaN, 1]]]}')
    with pytest.raises(TrackingFormatError, match="NaN"):
        synth.Motion.load(path)


def test_missing_file_and_suffix(tmp_path: Path, motion: synth.Motion) -> None:
    with pytest.raises(TrackingFormatError, match="cannot open"):
        synth.Motion.load(tmp_path / "absent.json")
    with pytest.raises(TrackingFormatError, match=r"json or \.npz"):
        synth.Motion.load(tmp_path / "m.txt")
    with pytest.raises(ParameterError, match="path"):
        motion.save(tmp_path / "m.txt")


def test_npz_with_pickled_objects_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "evil.npz"
    np.savez(path, figure=np.array([object()], dtype=object), meta=np.array("{}"))
    with pytest.raises(TrackingFormatError):
        synth.Motion.load(path)


def test_npz_with_extra_or_wrong_arrays_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "extra.npz"
    np.savez(path, figure=np.zeros((2, 10, 2)), meta=np.array("{}"), more=np.zeros(1))
    with pytest.raises(TrackingFormatError, match="exactly"):
        synth.Motion.load(path)
    np.savez(path, figure=np.zeros((2, 10, 2), dtype=np.float32), meta=np.array("{}"))
    with pytest.raises(TrackingFormatError, match="float64"):
        synth.Motion.load(path)
    path.write_bytes(b"PK not a zip")
    with pytest.raises(TrackingFormatError, match="npz archive"):
        synth.Motion.load(path)


def test_oversized_npz_member_is_refused_before_reading(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "big.npz"
    np.savez_compressed(path, figure=np.zeros((1000, 10, 2)), meta=np.array("{}"))
    monkeypatch.setattr(_limits, "VALUES", 1000)
    with pytest.raises(TrackingFormatError, match="exceed the limit of 8000"):
        synth.Motion.load(path)


def test_oversized_file_is_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "m.json"
    path.write_text("{}")
    monkeypatch.setattr(_limits, "TEXT_BYTES", 1)
    with pytest.raises(TrackingFormatError, match="bytes"):
        synth.Motion.load(path)


def test_motion_validates_its_fields() -> None:
    good = np.zeros((3, len(synth.JOINT_NAMES), 2))
    synth.Motion(good, synth.JOINT_NAMES, 30.0)
    with pytest.raises(ValueError, match="figure"):
        synth.Motion(np.zeros((3, 2)), synth.JOINT_NAMES, 30.0)
    with pytest.raises(ValueError, match="joint_names"):
        synth.Motion(good, synth.JOINT_NAMES[:-1], 30.0)
    with pytest.raises(ValueError, match="fps"):
        synth.Motion(good, synth.JOINT_NAMES, 0.0)
    truth = (synth.TruthSegment("left", 0, 5, "up", "line"),)
    with pytest.raises(ValueError, match="truth"):
        synth.Motion(good, synth.JOINT_NAMES, 30.0, truth=truth)
    with pytest.raises(ValueError, match="kind"):
        synth.TruthSegment("left", 0, 1, "up", "zigzag")
    motion = synth.Motion(good, synth.JOINT_NAMES, 30.0)
    with pytest.raises(ValueError, match="read-only"):
        motion.figure[0, 0, 0] = 1.0
