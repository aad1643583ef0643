"""PrimitiveSet: file format round trip and validation, Eq. 4 derivation, geometric sets."""

from __future__ import annotations

import json
import pickle
from copy import deepcopy
from pathlib import Path

import numpy as np
import pytest

import primimit
from primimit import (
    ParameterError,
    PrimitiveSet,
    PrimitiveSetError,
    SegmentRow,
    ShapeError,
    TrackingFormatError,
)

PATH = np.column_stack(
    [np.r_[np.arange(15.0), np.full(15, 14.0)], np.r_[np.zeros(15), -np.arange(1.0, 16.0)]]
)


def test_save_load_is_exact_and_deterministic(tmp_path: Path) -> None:
    ps = PrimitiveSet.geometric(n_dims=3)
    first = ps.save(tmp_path / "a.json")
    second = PrimitiveSet.load(first).save(tmp_path / "b.json")
    assert first.read_bytes() == second.read_bytes()
    assert PrimitiveSet.load(first) == ps
    assert not list(tmp_path.glob(".*tmp"))  # no temporary left behind


def test_from_segments_follows_eq4(tmp_path: Path) -> None:
    table = tmp_path / "segments.csv"
    table.write_text(
        "arm,start_frame,end_frame,name,kind\nleft,0,14,out,line\nleft,14,29,up,line\n"
    )
    ps = PrimitiveSet.from_segments({"left": PATH}, table)
    assert ps.names == ("out", "up") and ps.lengths == (14, 15)
    np.testing.assert_array_equal(ps["out"].gradients, np.tile([1.0, 0.0], (14, 1)))
    np.testing.assert_array_equal(ps["up"].gradients, np.tile([0.0, -1.0], (15, 1)))
    rows = [
        SegmentRow("left", 0, 14, "out", "line"),
        {"arm": "right", "start_frame": 0, "end_frame": 14, "name": "out", "kind": "line"},
    ]
    both = PrimitiveSet.from_segments({"left": PATH, "right": PATH}, rows)
    assert both.names == ("left_out", "right_out") and both.arms == ("left", "right")


@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        ("arm,start,end\n", "header"),
        ("arm,start_frame,end_frame,name,kind\nleft,x,3,a,line\n", "line 2"),
        ("arm,start_frame,end_frame,name,kind\nleft,0,99,a,line\n", "end_frame"),
        ("arm,start_frame,end_frame,name,kind\nleft,5,5,a,line\n", "start_frame < end_frame"),
        ("arm,start_frame,end_frame,name,kind\nhead,0,5,a,line\n", "arm"),
    ],
)
def test_bad_tables(tmp_path: Path, text: str, pattern: str) -> None:
    table = tmp_path / "t.csv"
    table.write_text(text)
    with pytest.raises((TrackingFormatError, ParameterError, ShapeError), match=pattern):
        PrimitiveSet.from_segments({"left": PATH}, table)


def test_nan_inside_a_training_segment_is_named() -> None:
    path = PATH.copy()
    path[5] = np.nan
    with pytest.raises(ParameterError, match="frame 5"):
        PrimitiveSet.from_segments(path, [SegmentRow("left", 0, 10, "a", "line")])


@pytest.mark.parametrize(
    ("mutate", "pattern"),
    [
        (lambda d: d.update(format="other"), "format"),
        (lambda d: d.update(version=99), "version 1"),
        (lambda d: d.update(primitives=[]), "non-empty"),
        (lambda d: d["primitives"][0].pop("gradients"), "missing field"),
        (
            lambda d: d["primitives"][0].update(gradients=[[1.0, "x"]]),
            r"primitives\[0\]\.gradients\[0\]\[1\]: expected a number",
        ),
        (lambda d: d["primitives"][0].update(gradients=[]), "primitive 0"),
        (lambda d: d["primitives"][0].update(arm="head"), "arm"),
        (lambda d: d["primitives"][1].update(name=d["primitives"][0]["name"]), "unique"),
        (lambda d: d.update(n_dims=3), "n_dims"),
        # a label that is not a string was turned into one ("None", "5") and accepted
        (lambda d: d["primitives"][0].update(name=None), "0: name: expected a non-empty str"),
        (lambda d: d["primitives"][0].update(kind=5), "kind: expected a non-empty string, got 5"),
        (lambda d: d["primitives"][0].update(arm=["left"]), r"arm: expected .*got \['left'\]"),
        (lambda d: d.update(n_dims="2"), "\"n_dims\" 2 or 3, got '2'"),
        (
            lambda d: d["primitives"][0]["gradients"].append([1.0]),
            r"primitives\[0\]\.gradients\[20\]: expected 2 items as in the first row, got 1",
        ),
    ],
)
def test_load_refuses_malformed_files(tmp_path: Path, mutate: object, pattern: str) -> None:
    doc = PrimitiveSet.geometric().to_dict()
    mutate(doc)  # type: ignore[operator]
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(PrimitiveSetError, match=pattern) as info:
        PrimitiveSet.load(path)
    assert str(path) in str(info.value)
    # a primitive set is not tracking: the class says which kind of file was wrong
    assert not isinstance(info.value, TrackingFormatError)
    assert isinstance(info.value, ValueError)


@pytest.mark.parametrize("value", ["0.5", True, "nan"])
def test_load_refuses_gradients_that_are_not_json_numbers(tmp_path: Path, value: object) -> None:
    # np.array(..., dtype=float) read "0.5" as 0.5 and true as 1.0: the file loaded. A
    # results file's embedded set was refused; the standalone file now is too, by key path.
    doc = PrimitiveSet.geometric().to_dict()
    doc["primitives"][3]["gradients"][2][0] = value
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(PrimitiveSetError) as info:
        PrimitiveSet.load(path)
    assert str(info.value) == (
        f"primitives[3].gradients[2][0]: expected a number or null, got {value!r}: {path}"
    )


def test_load_names_the_line_of_a_json_syntax_error(tmp_path: Path) -> None:
    path = tmp_path / "broken.json"
    path.write_text('{"format": "primimit-primitive-set",\n "version": 1,\n oops}')
    with pytest.raises(TrackingFormatError, match="line 3"):
        PrimitiveSet.load(path)


def test_geometric_shapes_are_unit_and_labelled() -> None:
    ps = PrimitiveSet.geometric(
        line_frames=(10,),
        circle_frames=(40,),
        arc_frames=(20,),
        arc_degrees=(90.0, 180.0),
        timing="constant",
    )
    assert ps.kinds.count("line") == 8 and ps.kinds.count("circle") == 2
    assert ps.kinds.count("arc") == 16
    for g in ps.gradients:
        np.testing.assert_allclose(np.linalg.norm(g, axis=1), 1.0)
    assert ps["line_up_10"].gradients[0].tolist() == [0.0, -1.0]  # image y down
    # a clockwise circle starting at the top first moves right
    assert ps["circle_cw_40"].gradients[0][0] > 0.9
    ps3 = PrimitiveSet.geometric(n_dims=3)
    assert ps3.n_dims == 3 and ps3.kinds.count("line") == 2 * 18


@pytest.mark.parametrize(
    "kwargs",
    [
        {"n_dims": 4},
        {"line_frames": (1,)},
        {"arc_degrees": (0.0,)},
        {"timing": "fast"},
        {"arm": "head"},
    ],
)
def test_geometric_refuses_bad_parameters(kwargs: dict[str, object]) -> None:
    with pytest.raises(ParameterError):
        PrimitiveSet.geometric(**kwargs)  # type: ignore[arg-type]


def test_gradients_are_read_only() -> None:
    ps = PrimitiveSet.geometric()
    with pytest.raises(ValueError, match="read-only"):
        ps.gradients[0][0, 0] = 5.0


@pytest.mark.parametrize(
    "rows", [[[5.0, 0.0]], [[1e308, 1e308]], [[0.5, 0.5]], [[1.0, 0.0], [0.0, 1.5]]]
)
def test_rows_that_are_neither_unit_nor_zero_are_refused(tmp_path: Path, rows: object) -> None:
    # Issue 22, item 7: these loaded, and with [[1e308, 1e308]] the scaled reconstruction
    # returned 76 NaN of 80 values. The cause is refused, in `Primitive`, for every source.
    doc = PrimitiveSet.geometric().to_dict()
    doc["primitives"][0]["gradients"] = rows
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(PrimitiveSetError, match="expected rows of unit length or zero") as info:
        PrimitiveSet.load(path)
    assert str(info.value).endswith(str(path))
    with pytest.raises(ParameterError, match="at row"):
        PrimitiveSet.from_arrays([np.array(rows)])


def test_still_rows_and_still_descriptions_are_kept() -> None:
    # Zero rows are "no motion" (encode's still step); a description of them only holds still.
    ps = PrimitiveSet.from_arrays([np.array([[0.6, -0.8], [0.0, 0.0]]), np.zeros((3, 2))])
    assert ps.lengths == (2, 3)


def test_a_set_converts_its_descriptions_once_and_pickles_without_them() -> None:
    ps = PrimitiveSet.default()
    x = np.column_stack([np.linspace(0.0, 50.0, 80), np.sin(np.linspace(0.0, 6.0, 80))])
    first = primimit.respond(x, ps)
    kept = dict(ps._native)
    assert list(kept) == [("bank", None)]
    again = primimit.respond(x, ps)
    assert all(ps._native[key] is value for key, value in kept.items())
    np.testing.assert_array_equal(first.best, again.best)
    np.testing.assert_array_equal(first.best_response, again.best_response)
    # a subset has its own bank; the whole set asked for by its indices shares the first
    primimit.respond(x, ps, arm="left", arms="same")
    primimit.match(x[:30], ps, mode="dtw")
    assert len(ps._native) == 2
    for copy in (pickle.loads(pickle.dumps(ps)), deepcopy(ps)):
        assert copy == ps and len(copy._native) == 0
        np.testing.assert_array_equal(primimit.respond(x, copy).best, first.best)
