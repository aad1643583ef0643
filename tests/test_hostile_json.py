"""Issue 22, item 6: a malformed file gives a TrackingFormatError naming it, never a raw error.

JSON integers such as ``10**400`` used to escape as ``OverflowError`` wherever a reader
turned them into floats, integers of more than 4,300 digits as ``ValueError: Exceeds the
limit`` from ``json.loads``, a damaged motion ``.npz`` as ``zlib.error`` or ``BadZipFile``,
and a BVH ``Frames: ²`` as ``ValueError`` (``str.isdigit`` accepts superscripts).
"""

from __future__ import annotations

import copy
import json
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import tracking_fixtures as fx

import primimit as pm
from primimit import synth
from primimit.errors import PrimitiveSetError, TrackingFormatError
from primimit.experiment import ExperimentResults, paper_experiment

LITERALS = {"1e400 as an integer": "1" + "0" * 400, "5000 digits": "-" + "9" * 5000}
Reader = Callable[[Path], object]


def _openpose(folder: Path) -> Any:
    return json.loads(fx.write_openpose_file(folder / "op.json").read_text())


def _mediapipe(folder: Path) -> Any:
    return json.loads(fx.write_mediapipe_json(folder / "mp.json").read_text())


def _motion(folder: Path) -> Any:
    return json.loads(synth.test_motion("arm_waves", seed=0).save(folder / "m.json").read_text())


def _primitives(folder: Path) -> Any:
    ps = pm.PrimitiveSet.geometric(line_frames=(5,), circle_frames=(8,), arc_frames=(6,))
    return json.loads(ps.save(folder / "ps.json").read_text())


@pytest.fixture(scope="module")
def results_doc() -> Any:
    results = paper_experiment(
        motions=("arm_waves",), sweep_levels=(0.0,), sweep_seeds=1, keep_traces=False
    )
    return results.to_dict(traces=False)


CASES: dict[str, tuple[Callable[[Path], Any], list[Any], Reader]] = {
    "openpose keypoint": (
        _openpose,
        ["frames", 3, "people", 0, "pose_keypoints_2d", 0],
        pm.read_tracking,
    ),
    "openpose fps": (_openpose, ["fps"], lambda p: pm.read_tracking(p, format="openpose")),
    "openpose width": (_openpose, ["width"], lambda p: pm.read_tracking(p, format="openpose")),
    "mediapipe x": (_mediapipe, ["frames", 40, "landmarks", 15, "x"], pm.read_tracking),
    "mediapipe width": (_mediapipe, ["width"], lambda p: pm.read_tracking(p, format="mediapipe")),
    "mediapipe timestamp_ms": (_mediapipe, ["frames", 40, "timestamp_ms"], pm.read_tracking),
    "motion coordinate": (_motion, ["figure", 3, 2, 0], synth.Motion.load),
    "motion fps": (_motion, ["fps"], synth.Motion.load),
    "motion image_size": (_motion, ["image_size", 0], synth.Motion.load),
    "motion truth": (_motion, ["truth", 0, "end_frame"], synth.Motion.load),
    "primitive gradient": (
        _primitives,
        ["primitives", 0, "gradients", 0, 0],
        pm.PrimitiveSet.load,
    ),
    "primitive version": (_primitives, ["version"], pm.PrimitiveSet.load),
}
RESULTS_KEYS = [
    ["elapsed_s"],
    ["parameters", "seed"],
    ["training", "n_frames"],
    ["training", "fps"],
]


def _with_literal(doc: Any, keys: list[Any], literal: str) -> str:
    doc = copy.deepcopy(doc)
    node = doc
    for key in keys[:-1]:
        node = node[key]
    node[keys[-1]] = "__LITERAL__"
    return json.dumps(doc).replace('"__LITERAL__"', literal)


def _refused(path: Path, read: Reader) -> None:
    # a primitive set's content raises its own class (issue 21), tracking files theirs
    with pytest.raises((TrackingFormatError, PrimitiveSetError)) as info:
        read(path)
    assert str(info.value).endswith(str(path)), info.value


@pytest.mark.parametrize("literal", sorted(LITERALS))
@pytest.mark.parametrize("case", sorted(CASES))
def test_huge_json_integers_are_refused(tmp_path: Path, case: str, literal: str) -> None:
    build, keys, read = CASES[case]
    path = tmp_path / "hostile.json"
    path.write_text(_with_literal(build(tmp_path), keys, LITERALS[literal]))
    _refused(path, read)


@pytest.mark.parametrize("literal", sorted(LITERALS))
@pytest.mark.parametrize("keys", RESULTS_KEYS, ids=".".join)
def test_huge_json_integers_in_results_are_refused(
    tmp_path: Path, results_doc: Any, keys: list[str], literal: str
) -> None:
    path = tmp_path / "results.json"
    path.write_text(_with_literal(results_doc, keys, LITERALS[literal]))
    _refused(path, ExperimentResults.load)


@pytest.mark.parametrize("literal", sorted(LITERALS))
@pytest.mark.parametrize("field", ["frame", "time_s"])
def test_huge_json_integers_in_a_table_annotation_are_refused(
    tmp_path: Path, field: str, literal: str
) -> None:
    values = {"frame": "1", "time_s": "0.1", field: LITERALS[literal]}
    path = tmp_path / "t.csv"
    path.write_text(
        f'# units: px\n# annotation: {{"frame": {values["frame"]}, "time_s": {values["time_s"]},'
        ' "kind": "k", "label": "l"}\ntime_s,LWrist_x,LWrist_y,RWrist_x,RWrist_y\n'
        "0,1,1,2,2\n0.1,1,1,2,2\n"
    )
    _refused(path, pm.read_tracking)


def _corrupt(path: Path, how: str) -> None:
    data = bytearray(path.read_bytes())
    if how == "truncated":
        del data[len(data) // 2 :]
    else:  # a flipped byte inside the compressed figure: the CRC no longer matches
        with zipfile.ZipFile(path) as archive:
            info = archive.getinfo("figure.npy")
        start = info.header_offset + 30 + len(info.filename) + len(info.extra)
        data[start + info.compress_size // 2] ^= 0xFF
    path.write_bytes(bytes(data))


@pytest.mark.parametrize("how", ["truncated", "bad CRC"])
def test_a_damaged_motion_npz_is_refused(tmp_path: Path, how: str) -> None:
    path = synth.test_motion("arm_waves", seed=0).save(tmp_path / "m.npz")
    _corrupt(path, how)
    _refused(path, synth.Motion.load)
    _refused(path, lambda p: pm.read_tracking(p, format="synth"))


@pytest.mark.parametrize("count", ["²", "٣", "1e3", "-1", ""])
def test_bvh_frame_counts_are_ascii_digits(tmp_path: Path, count: str) -> None:
    path = fx.write_bvh(tmp_path / "rig.bvh")
    lines = path.read_text(encoding="utf-8").splitlines()
    at = next(k for k, line in enumerate(lines) if line.startswith("Frames:"))
    lines[at] = f"Frames: {count}"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    with pytest.raises(TrackingFormatError, match=f"line {at + 1}"):
        pm.read_tracking(path)
