"""ExperimentResults.load refuses values of the wrong type, naming the key path and the file.

A real results file (a small ``paper_experiment``: one test motion, one sweep level, with
traces and the robot) is changed at one random place: a leaf or a whole node replaced by a
value of another JSON type, a key deleted, or a number made NaN. Loading must then either
raise ``TrackingFormatError`` or give an object that took the file's value as it is (a
number stays a number, a null stays null) and that works afterwards.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from primimit.cli import main
from primimit.errors import TrackingFormatError
from primimit.evaluate import Validity
from primimit.experiment import ExperimentResults, StreamResult, paper_experiment
from primimit.report import summary_markdown

Key = str | int


@pytest.fixture(scope="module")
def saved(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Any]:
    results = paper_experiment(motions=("arm_waves",), sweep_levels=(0.0,), sweep_seeds=1)
    path = results.save(tmp_path_factory.mktemp("results") / "results.json")
    return path, json.loads(path.read_text())


def _is_numeric_array(value: Any) -> bool:
    return (
        isinstance(value, list)
        and bool(value)
        and all(
            type(v) in (int, float) or v is None or (isinstance(v, list) and _is_numeric_array(v))
            for v in value
        )
    )


def _paths(doc: Any, path: tuple[Key, ...] = ()) -> Iterator[tuple[Key, ...]]:
    """Every node's path; of a numeric array, only the array, its first item and first leaf."""
    yield path
    if isinstance(doc, dict):
        for key, value in doc.items():
            yield from _paths(value, (*path, key))
    elif _is_numeric_array(doc):
        yield (*path, 0)
        if isinstance(doc[0], list) and doc[0]:
            yield (*path, 0, 0)
    elif isinstance(doc, list):
        for i, value in enumerate(doc):
            yield from _paths(value, (*path, i))


def _at(doc: Any, path: tuple[Key, ...]) -> Any:
    for key in path:
        doc = doc[key]
    return doc


def _kind(value: Any) -> str:
    if isinstance(value, bool):
        return "bool"
    if value is None or isinstance(value, int | float):
        return "number or null"  # null is how a NaN is saved
    return type(value).__name__


_OTHERS: list[Any] = [0, 2.5, "x", "", True, None, [], [1.0], ["a"], {}, {"a": 1}]


def _written(doc: Any, tmp: Path) -> Path:
    path = tmp / "changed.json"
    path.write_text(json.dumps(doc))  # NaN, when drawn, is written as the literal NaN
    return path


def _works(loaded: ExperimentResults, tmp: Path) -> dict[str, Any]:
    """Use the loaded object the way report and the CLI do; return what it saves."""
    summary_markdown(loaded)
    text = loaded.save(tmp / "again.json").read_text()
    assert ExperimentResults.load(tmp / "again.json").save(tmp / "third.json").read_text() == text
    result: dict[str, Any] = json.loads(text)
    return result


@settings(
    max_examples=30,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(data=st.data())
def test_a_changed_value_loads_as_written_or_is_refused(
    saved: tuple[Path, Any], tmp_path_factory: pytest.TempPathFactory, data: st.DataObject
) -> None:
    _, original = saved
    paths = [p for p in _paths(original) if p]
    path = data.draw(st.sampled_from(paths), label="path")
    parent, old = _at(original, path[:-1]), _at(original, path)
    action = data.draw(st.sampled_from(["replace", "delete", "nan"]), label="action")
    new: Any = _DELETE
    if action == "nan" and _kind(old) == "number or null":
        new = math.nan
    elif action != "delete" or not isinstance(parent, dict):
        new = data.draw(st.sampled_from([v for v in _OTHERS if _kind(v) != _kind(old)]))
        action = "replace"
    file = _written(_replaced(original, path, new), tmp_path_factory.mktemp("changed"))
    tmp = file.parent
    try:
        loaded = ExperimentResults.load(file)
    except TrackingFormatError as exc:
        message = str(exc)
        assert message.endswith(f": {file}")
        assert "\n" not in message
        assert message.startswith("results")
        return
    resaved = _works(loaded, tmp)
    if action == "replace":
        assert _kind(_at(resaved, path)) == _kind(new), (
            f"{path}: {new!r} was loaded as another type"
        )


def _replaced(doc: Any, path: tuple[Key, ...], value: Any) -> Any:
    """A copy of ``doc`` with ``value`` at ``path`` (deleted for _DELETE); shares the rest."""
    copy: Any = dict(doc) if isinstance(doc, dict) else list(doc)
    if len(path) > 1:
        copy[path[0]] = _replaced(doc[path[0]], path[1:], value)
    elif value is _DELETE:
        del copy[path[0]]
    else:
        copy[path[0]] = value
    return copy


def _changed(original: Any, tmp: Path, path: tuple[Key, ...], value: Any) -> Path:
    return _written(_replaced(original, path, value), tmp)


_DELETE = object()
_CASES = [
    (
        ("training", "n_frames"),
        "599",
        r"results\.training\.n_frames: expected an integer >= 0, got '599'",
    ),
    (
        ("tests", 0, "streams", "left", "validity", "f1"),
        "high",
        r"results\.tests\[0\]\.streams\.left\.validity\.f1: expected a finite number or null",
    ),
    (
        ("tests", 0, "fps"),
        math.nan,
        r"results\.tests\[0\]\.fps: expected a finite number, got nan",
    ),
    (
        ("training", "streams"),
        [1, 2],
        r"results\.training\.streams: expected an object, got a list",
    ),
    (
        ("sweep", "levels", 0, "metrics", "f1"),
        {"a": 1},
        r"results\.sweep\.levels\[0\]\.metrics\.f1: expected a list",
    ),
    (
        ("training", "streams", "left", "trace", "trajectory"),
        _DELETE,
        r"results\.training\.streams\.left\.trace\.trajectory: expected a value, got none"
        r" \(missing key\)",
    ),
    (
        ("training", "streams", "left", "trace", "best", 3),
        1.5,
        r"trace\.best\[3\]: expected an integer, got 1.5",
    ),
    (
        ("training", "streams", "left", "trace", "trajectory", 2, 1),
        "7",
        r"trace\.trajectory\[2\]\[1\]: expected a number or null, got '7'",
    ),
    (
        ("training", "streams", "left", "valid", 0, "valid"),
        1,
        r"valid\[0\]\.valid: expected true or false, got 1",
    ),
    (
        ("training", "streams", "left", "distortion_rms"),
        {"five": 1.0},
        r"distortion_rms\.five: expected a distortion level >= 0 as the key, got 'five'",
    ),
    (
        ("parameters", "distortion_levels"),
        "5,15",
        r"results\.parameters\.distortion_levels: expected a list, got '5,15'",
    ),
    (
        ("parameters", "sweep_seeds", 0),
        None,
        r"results\.parameters\.sweep_seeds\[0\]: expected an integer, got None",
    ),
    (("notes", "robot"), 3, r"results\.notes\.robot: expected a string, got 3"),
    (("elapsed_s",), math.inf, r"results\.elapsed_s: expected a finite number >= 0, got inf"),
    (("version",), 1, r"results\.version: expected a string, got 1"),
    (
        ("sweep", "levels", 0, "metrics", "recall"),
        _DELETE,
        r"results\.sweep\.levels\[0\]\.metrics: expected every metric of SWEEP_METRICS, got"
        r" none for \['recall'\]",
    ),
    (
        ("sweep", "levels", 0, "metrics", "f1"),
        [0.5, 0.5],
        r"results\.sweep\.levels\[0\]\.metrics\.f1: expected one value per seed \(1\)",
    ),
    (
        ("training", "robot", "unreachable_frames"),
        None,
        r"robot\.unreachable_frames: expected an object, got None",
    ),
    (
        ("training", "robot", "max_saturation_m", "left"),
        -0.1,
        r"robot\.max_saturation_m\.left: expected a finite number >= 0",
    ),
    (
        ("primitives", "primitives", 0, "gradients", 0),
        ["0.5", "0.5"],
        r"^results\.primitives\.primitives\[0\]\.gradients\[0\]\[0\]: expected a number or null,"
        r" got '0\.5': /",
    ),
]


@pytest.mark.parametrize(("path", "value", "message"), _CASES)
def test_wrong_types_name_the_key_path_and_the_file(
    saved: tuple[Path, Any], tmp_path: Path, path: tuple[Key, ...], value: Any, message: str
) -> None:
    file = _changed(saved[1], tmp_path, path, value)
    with pytest.raises(TrackingFormatError, match=message) as caught:
        ExperimentResults.load(file)
    assert str(caught.value).endswith(f": {file}")


def test_optional_keys_of_older_files_may_be_missing(
    saved: tuple[Path, Any], tmp_path: Path
) -> None:
    doc = json.loads(json.dumps(saved[1]))
    robot = doc["training"]["robot"]
    kept = saved[1]["training"]["robot"]["max_saturation_m"]
    assert set(kept) == {"left", "right"} and all(v >= 0 for v in kept.values())
    del robot["unreachable_frames"], robot["joint_positions"], robot["max_saturation_m"]
    del doc["tests"][0]["robot"]
    loaded = ExperimentResults.load(_written(doc, tmp_path))
    assert loaded.tests[0].robot is None
    assert loaded.training.robot is not None
    assert loaded.training.robot.unreachable_frames == {}
    assert loaded.training.robot.max_saturation_m == {}


@pytest.mark.parametrize("case", [0, 3, 7, 14])
def test_report_on_a_malformed_file_is_one_line_and_exit_1(
    saved: tuple[Path, Any], tmp_path: Path, capsys: pytest.CaptureFixture[str], case: int
) -> None:
    path, value, _ = _CASES[case]
    file = _changed(saved[1], tmp_path, path, value)
    assert main(["report", str(file), "--out", str(tmp_path / "report")]) == 1
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("primimit report: error: results")
    assert lines[0].endswith(str(file))
    assert not (tmp_path / "report").exists()


def test_distortion_levels_keep_every_digit_as_keys() -> None:
    # The keys were written with %g: 12.3456789 came back as 12.3457, and a lookup of the
    # level the experiment ran (report, MotionResult.mean) found nothing.
    levels = {12.3456789: 1.5, 5.0: 0.5, 1e-7: 0.25}
    stream = StreamResult("left", 3, 0, 0, (), Validity(0, 0, 0, 0), {}, {}, levels)
    doc = stream.to_dict()
    assert set(doc["distortion_rms"]) == {"12.3456789", "5", "1e-07"}
    assert StreamResult.from_dict(doc).distortion_rms == levels


def test_json_nested_too_deeply_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "deep.json"
    path.write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(TrackingFormatError, match="nested too deeply"):
        ExperimentResults.load(path)
