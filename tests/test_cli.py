"""The command line: exit codes and error lines."""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from primimit.cli import main

ARM_JOINTS = ("left_shoulder", "right_shoulder", "left_wrist", "right_wrist")


def _arm_table(path: Path, wrist: np.ndarray, *, positions: np.ndarray | None = None) -> Path:
    """A tracking table of two shoulders 50 px apart and two wrists (the right one the left
    one shifted by the shoulders' offset), or the given ``(n, 4, 2)`` positions."""
    if positions is None:
        shoulder, apart = np.zeros_like(wrist), np.array([50.0, 0.0])
        positions = np.stack([shoulder, shoulder + apart, wrist, wrist + apart], axis=1)
    np.savez(path, positions=positions, joint_names=np.array(ARM_JOINTS), units="px", fps=30.0)
    return path


def _figure_table(path: Path, motion: Any) -> Path:
    """The performer's whole figure as a tracking table, its left wrist lost in 200-259."""
    figure = motion.figure.copy()
    figure[200:260, motion.joint_names.index("left_wrist")] = np.nan  # too long to fill
    np.savez(
        path, positions=figure, joint_names=np.array(motion.joint_names), units="px", fps=30.0
    )
    return path


def test_classify_writes_json_and_csv(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from primimit import synth

    path = synth.test_motion("roof_circular", seed=1).save(tmp_path / "m.json")
    assert (
        main(
            [
                "classify",
                str(path),
                "--json",
                str(tmp_path / "o.json"),
                "--csv",
                str(tmp_path / "o.csv"),
            ]
        )
        == 0
    )
    assert "circle" in capsys.readouterr().out
    doc = json.loads((tmp_path / "o.json").read_text())
    assert set(doc["streams"]) == {"left", "right"}
    assert (tmp_path / "o.csv").read_text().startswith("arm,start,end")


def test_bad_file_is_one_line_and_exit_1(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "x.csv"
    bad.write_text("not,a\ntracking,file\n")
    assert main(["classify", str(bad)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("primimit classify: error:") and err.count("\n") == 1


def test_usage_error_exits_2() -> None:
    with pytest.raises(SystemExit) as info:
        main(["classify"])
    assert info.value.code == 2


def test_debug_reraises(tmp_path: Path) -> None:
    from primimit import PrimimitError

    with pytest.raises(PrimimitError):
        main(["--debug", "classify", str(tmp_path / "missing.csv")])


@pytest.mark.filterwarnings("ignore:.*out of reach:primimit.errors.PrimimitWarning")
@pytest.mark.parametrize("engine", ["rapier", "articulated"])
def test_imitate_writes_the_robot_files(tmp_path: Path, engine: str) -> None:
    from primimit import synth

    path = synth.test_motion("egyptian", seed=2).save(tmp_path / "m.npz")
    out = tmp_path / "robot"
    assert main(["imitate", str(path), "--out", str(out), "--engine", engine]) == 0
    summary = json.loads((out / "imitation.json").read_text())
    assert summary["engine"] == engine
    assert (summary["classifier"], summary["threshold"], summary["arms"]) == ("paper", 0.02, "all")
    assert (summary["primitives"], summary["mirror"]) == ("default", False)
    assert max(summary["tracking_rms_m"].values()) < 0.05
    assert (out / "joint_angles.csv").read_text().startswith("time_s,waist_yaw")
    assert "HIERARCHY" in (out / "torso.bvh").read_text()
    assert (out / "hand_paths.png").stat().st_size > 1000


def test_evaluate_scores_a_motion_and_says_which_gaps_it_bridged(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from primimit import synth

    motion = synth.default_training_motion()
    scores = tmp_path / "scores.json"
    assert main(["evaluate", str(motion.save(tmp_path / "m.npz")), "--json", str(scores)]) == 0
    assert "note:" not in capsys.readouterr().out
    doc = json.loads(scores.read_text())
    assert doc["left"]["validity"]["true_positives"] == 12 and doc["left"]["n_filled"] == 0

    # The same figure as a tracking table with a 2 s tracker gap in the left wrist: the
    # cleaning keeps it (too long to interpolate), the evaluation bridges it and says so.
    table = _figure_table(tmp_path / "tracked.npz", motion)
    truth = tmp_path / "truth.csv"
    truth.write_text(
        "arm,start_frame,end_frame,name,kind\n"
        + "".join(
            f"{t.arm},{t.start_frame},{t.end_frame},{t.name},{t.kind}\n" for t in motion.truth
        )
    )
    assert main(["evaluate", str(table), "--truth", str(truth), "--json", str(scores)]) == 0
    out = capsys.readouterr().out
    assert "note: 60 frames in tracker gaps were interpolated" in out
    doc = json.loads(scores.read_text())
    assert (doc["left"]["n_filled"], doc["right"]["n_filled"]) == (60, 0)


def test_evaluate_scores_the_classifier_asked_for(tmp_path: Path) -> None:
    from primimit import synth
    from primimit.experiment import evaluate_motion

    motion = synth.test_motion("arm_waves", seed=0)
    path = str(motion.save(tmp_path / "m.npz"))
    for classifier in ("paper", "decoder"):
        scores = tmp_path / f"{classifier}.json"
        assert main(["evaluate", path, "--classifier", classifier, "--json", str(scores)]) == 0
        doc = json.loads(scores.read_text())
        expected = evaluate_motion(motion, mode=classifier, reconstructor=None)
        for arm, stream in expected.streams.items():
            assert doc[arm]["validity"] == stream.validity.to_dict()


@pytest.mark.parametrize("command", ["classify", "imitate"])
def test_threshold_help_says_what_the_decoder_validates_against(
    command: str, capsys: pytest.CaptureFixture[str]
) -> None:
    # Eq. 6 compares with the stream's heaviest segment; the decoder compares a segment's
    # confidence with the threshold itself, and the help must say so.
    with pytest.raises(SystemExit):
        main([command, "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "heaviest segment (paper, Eq. 6), or when its confidence reaches a (decoder)" in text


def test_decoder_idle_shows_in_the_table_and_the_json(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from primimit import synth

    path = synth.test_motion("throwing", seed=0).save(tmp_path / "m.npz")
    out = tmp_path / "o.json"
    argv = ["classify", str(path), "--classifier", "decoder", "--json", str(out), "--table"]
    assert main(argv) == 0
    assert "(idle)" in capsys.readouterr().out
    streams = json.loads(out.read_text())["streams"]
    for stream in streams.values():
        idle = np.zeros(stream["n_frames"] - 1, dtype=bool)
        for first, last in stream["idle"]:
            idle[first:last] = True  # gradients first ..= last - 1
        best = np.asarray(stream["best"])
        assert idle.any() and (best[idle] == -1).all()
    assert main(["classify", str(path), "--json", str(out), "--table"]) == 0
    assert "(idle)" not in capsys.readouterr().out
    assert all("idle" not in s for s in json.loads(out.read_text())["streams"].values())
    # `--mode`, the API's name for the option, is the same option, and calibrated the
    # decoder's other name
    paper = json.loads(out.read_text())
    assert (
        main(["classify", str(path), "--mode", "calibrated", "--json", str(out), "--table"]) == 0
    )
    assert "(idle)" in capsys.readouterr().out
    assert json.loads(out.read_text())["streams"] == streams
    assert paper["streams"] != streams


class _ClosedPipe:
    """A stdout whose reader has gone (`primimit classify x | head`)."""

    def write(self, text: str) -> int:
        raise BrokenPipeError(32, "Broken pipe")

    def flush(self) -> None:
        raise BrokenPipeError(32, "Broken pipe")


def test_a_closed_stdout_stops_quietly_after_writing_the_files(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from primimit import synth

    path = synth.test_motion("roof_circular", seed=1).save(tmp_path / "m.json")
    monkeypatch.setattr("sys.stdout", _ClosedPipe())
    out = tmp_path / "o.json"
    table = tmp_path / "o.csv"
    assert main(["classify", str(path), "--json", str(out), "--csv", str(table)]) == 141
    assert json.loads(out.read_text())["streams"] and table.exists()


@pytest.mark.parametrize(
    ("row", "message"),
    [
        ("left,50,10,x,line", "got 50..10"),  # reversed
        ("left,-5,10,x,line", "got -5..10"),
        ("left,5,100000,x,line", "end_frame < 40"),  # past the motion's last frame
        ("left,5,10,x", "expected non-empty strings at line 2"),  # was kind "None"
    ],
)
def test_evaluate_refuses_truth_rows_that_could_only_count_as_misses(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], row: str, message: str
) -> None:
    path = _arm_table(tmp_path / "m.npz", np.column_stack([np.arange(40.0), np.full(40, 60.0)]))
    truth = tmp_path / "truth.csv"
    truth.write_text(f"arm,start_frame,end_frame,name,kind\n{row}\n")
    assert main(["evaluate", str(path), "--truth", str(truth)]) == 1
    assert message in capsys.readouterr().err


def test_evaluate_json_is_strict_json_with_null_for_what_was_not_measured(
    tmp_path: Path,
) -> None:
    # No description fits a 12-frame stream: no valid segment, so no per-segment RMS. It
    # was written as a bare NaN, which jq, browsers and other languages refuse.
    wrist = np.column_stack([np.arange(12.0) * 3, np.full(12, 60.0)])
    path = _arm_table(tmp_path / "short.npz", wrist)
    truth = tmp_path / "truth.csv"
    truth.write_text("arm,start_frame,end_frame,name,kind\nleft,0,11,x,line\n")
    out = tmp_path / "scores.json"
    assert main(["evaluate", str(path), "--truth", str(truth), "--json", str(out)]) == 0

    def refuse(constant: str) -> None:
        raise ValueError(constant)

    doc = json.loads(out.read_text(), parse_constant=refuse)
    assert doc["left"]["segment_rms"] == {"basic": None, "scaled": None}
    assert (doc["left"]["endpoint"], doc["right"]["endpoint"]) == ("wrist", "wrist")


def test_a_body_that_cannot_be_measured_still_classifies(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # No elbows, and a left hand that never leaves its shoulder: no arm length to retarget
    # by. Classifying needs none, so only imitate refuses, and says why.
    n = 60
    positions = np.zeros((n, 4, 2))
    positions[:, 0] = positions[:, 2] = [120.0, 100.0]  # left shoulder = left wrist
    positions[:, 1] = [80.0, 100.0]
    positions[:, 3] = np.column_stack([60.0 + 2.0 * np.arange(n), np.full(n, 140.0)])
    table = _arm_table(tmp_path / "arms.npz", positions[:, 2], positions=positions)
    assert main(["classify", str(table)]) == 0
    capsys.readouterr()
    assert main(["imitate", str(table), "--out", str(tmp_path / "robot")]) == 1
    err = capsys.readouterr().err
    assert "cannot measure the performer's body (arm_length['left']" in err


def test_match_labels_a_cut_gesture_with_each_mode(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from primimit import PrimitiveSet, synth
    from primimit.matching import match
    from primimit.pipeline import streams_from_file

    motion = synth.default_training_motion()
    path = str(motion.save(tmp_path / "m.npz"))
    circle = next(t for t in motion.truth if t.arm == "left" and t.name == "circle_large")
    frames = f"{circle.start_frame}-{circle.end_frame}"
    x = streams_from_file(path).endpoints["left"][circle.start_frame : circle.end_frame + 1]
    for mode in ("paper", "calibrated", "dtw"):
        out = tmp_path / f"{mode}.json"
        args = ["match", path, "--frames", frames, "--classifier", mode, "--json", str(out)]
        assert main(args) == 0
        assert "left" in capsys.readouterr().out
        doc = json.loads(out.read_text())
        expected = match(x, PrimitiveSet.default(), mode=mode)
        assert doc["streams"]["left"]["name"] == expected.name
        assert doc["streams"]["left"]["kind"] == "circle"
        assert list(doc["streams"]["left"]["distances"].values()) == expected.distances.tolist()
    assert main(["match", path, "--frames", "60-20"]) == 1
    assert "--frames: expected FIRST < LAST" in capsys.readouterr().err


def test_match_names_an_untracked_frame(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from primimit import synth

    motion = synth.default_training_motion()
    table = _figure_table(tmp_path / "tracked.npz", motion)
    assert main(["match", str(table), "--frames", "150-250"]) == 1
    assert "left hand: untracked at frame 200" in capsys.readouterr().err
    assert main(["match", str(table), "--frames", "20-54"]) == 0


@pytest.mark.filterwarnings("ignore:.*out of reach:primimit.errors.PrimimitWarning")
def test_the_json_files_say_which_joint_each_arm_followed(tmp_path: Path) -> None:
    # A Kinect take whose left hand is never tracked: attend() follows the left wrist and the
    # right hand, and the files say so per arm (one "endpoint" word would be wrong for one).
    import dataclasses
    import importlib.util

    from primimit.io import read_tracking, write_table

    spec = importlib.util.spec_from_file_location(
        "tracking_fixtures", Path(__file__).parent / "data" / "tracking_fixtures.py"
    )
    assert spec is not None
    assert spec.loader is not None
    fixtures = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(fixtures)
    rec = read_tracking(fixtures.write_kinect(tmp_path))
    positions = rec.positions.copy()
    positions[:, rec.index("HAND_LEFT")] = np.nan
    table = write_table(dataclasses.replace(rec, positions=positions), tmp_path / "take.npz")
    expected = {"left": "wrist", "right": "hand"}
    assert main(["classify", str(table), "--json", str(tmp_path / "c.json")]) == 0
    assert json.loads((tmp_path / "c.json").read_text())["endpoint"] == expected
    match = ["match", str(table), "--frames", "10-60", "--json", str(tmp_path / "m.json")]
    assert main(match) == 0
    assert json.loads((tmp_path / "m.json").read_text())["endpoint"] == expected
    assert main(["imitate", str(table), "--out", str(tmp_path / "robot")]) == 0
    summary = json.loads((tmp_path / "robot" / "imitation.json").read_text())
    assert summary["endpoint"] == expected


def test_demo_table_gives_both_arms_robot_rms(capsys: pytest.CaptureFixture[str]) -> None:
    # The column was the worse arm's RMS beside a mean-of-arms reconstruction RMS, unsaid.
    from types import SimpleNamespace

    from primimit.cli._main import _print_results
    from primimit.experiment import paper_experiment

    def fake_actuate(via_points: Mapping[str, np.ndarray], *, fps: float) -> Any:
        hands = {
            arm: v + np.array([0.0, 0.0, 0.01 if arm == "left" else 0.02])
            for arm, v in via_points.items()
        }
        return SimpleNamespace(hand_positions=hands, targets=via_points)

    results = paper_experiment(
        motions=("egyptian",), sweep_levels=(0.0,), sweep_seeds=1, imitator=fake_actuate
    )
    _print_results(results)
    header, *rows = capsys.readouterr().out.splitlines()[1:]
    assert header.endswith("robot RMS cm L/R")
    assert rows[-1].split()[0] == "egyptian" and rows[-1].endswith("1.00/2.00")
