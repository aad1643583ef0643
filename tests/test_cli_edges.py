"""The command's smaller edges: ``--version``, ``--debug``, n/a, long gaps, classify's summary."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import primimit
from command import run_primimit
from primimit.experiment import paper_motion
from primimit.pipeline import motion_streams


def test_version_prints_the_package_version(tmp_path: Path) -> None:
    run = run_primimit(tmp_path, "--version")
    assert run.returncode == 0, run.stderr
    assert run.stdout == f"primimit {primimit.__version__}\n"


def test_debug_works_after_the_command_too(tmp_path: Path) -> None:
    for argv in (["--debug", "classify", "missing.csv"], ["classify", "missing.csv", "--debug"]):
        run = run_primimit(tmp_path, *argv)
        assert run.returncode == 1
        assert "Traceback" in run.stderr and "TrackingFormatError" in run.stderr, argv
    run = run_primimit(tmp_path, "classify", "missing.csv")
    assert run.returncode == 1 and "Traceback" not in run.stderr
    assert run.stderr.count("\n") == 1


def test_a_rate_with_nothing_to_count_prints_n_a_and_json_null(tmp_path: Path) -> None:
    # The demo's throwing motion has no truth segment on the left arm: TP = FN = 0, so its
    # recall is not defined. The table printed it as "nan"; the JSON keeps null.
    motion = paper_motion("throwing", 0)
    motion.save(tmp_path / "motion.npz")
    motion.write_segment_table(tmp_path / "truth.csv")
    run = run_primimit(
        tmp_path, "evaluate", "motion.npz", "--truth", "truth.csv", "--json", "scores.json"
    )
    assert run.returncode == 0, run.stderr
    header, left = run.stdout.splitlines()[:2]
    assert "RMS Eq.7 px" in header and "filled frames" in header
    arm, tp, _, fn, _, recall = left.split()[:6]
    assert (arm, tp, fn, recall) == ("left", "0", "0", "n/a")
    assert "nan" not in run.stdout
    assert json.loads((tmp_path / "scores.json").read_text())["left"]["validity"]["recall"] is None


@pytest.mark.parametrize("command", ["classify", "imitate"])
def test_a_long_tracker_gap_is_said_in_one_line(tmp_path: Path, command: str) -> None:
    # 300 frames without the left wrist: the cleaning cannot bridge them and the stream is
    # classified on each side of the gap. That was silent, with exit 0.
    motion = paper_motion("training", 0)
    figure = motion.figure.copy()
    figure[200:500, motion.joint_names.index("left_wrist")] = np.nan
    names = np.array(motion.joint_names)
    np.savez(tmp_path / "gap.npz", positions=figure, joint_names=names, units="px", fps=30.0)
    np.savez(
        tmp_path / "whole.npz", positions=motion.figure, joint_names=names, units="px", fps=30.0
    )
    extra = ["--out", "robot"] if command == "imitate" else []
    run = run_primimit(tmp_path, command, "gap.npz", *extra)
    assert run.returncode == 0, run.stderr
    notes = [line for line in run.stderr.splitlines() if "tracker gap" in line]
    assert len(notes) == 1, run.stderr
    assert notes[0].startswith(f"primimit {command}: note:")
    assert "left hand rows 200..499 (300 frames)" in notes[0] and "right hand" not in notes[0]
    if command == "classify":
        run = run_primimit(tmp_path, command, "whole.npz")
        assert run.returncode == 0 and "tracker gap" not in run.stderr, run.stderr


def test_classify_prints_a_header_and_a_summary_per_arm_the_rows_with_table(
    tmp_path: Path,
) -> None:
    # It printed 175 overlapping rows on a real recording and never said which classifier,
    # format, frame rate or frame count it used.
    motion = paper_motion("throwing", 0)
    motion.save(tmp_path / "motion.npz")
    run = run_primimit(tmp_path, "classify", "motion.npz", "--classifier", "decoder")
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    assert lines[0] == "input synth:throwing: synth, 467 frames at 30 fps"
    assert lines[1] == "long gaps: none; classifier decoder, threshold 0.02"
    head, left, right = lines[2].split(), lines[3].split(), lines[4].split()
    assert head[:3] == ["arm", "n", "valid"] and "%" in head and "idle" in head
    found = primimit.classify_body(
        motion_streams(motion).endpoints, primimit.PrimitiveSet.default(), mode="decoder"
    )
    for row, arm in ((left, "left"), (right, "right")):
        c = found[arm]
        n_line = sum(s.kind == "line" for s in c.valid)
        idle = round(100 * sum(b - a + 1 for a, b in c.idle_runs) / c.n_frames)
        assert row[:3] == [arm, str(len(c.valid)), str(n_line)]
        assert row[-2] == str(idle)
    assert "--table lists them" in run.stdout and "(idle)" not in run.stdout
    table = run_primimit(tmp_path, "classify", "motion.npz", "--classifier", "decoder", "--table")
    assert table.returncode == 0, table.stderr
    assert "(idle)" in table.stdout and table.stdout.startswith(lines[0])
    assert table.stdout.splitlines()[len(lines) - 1].split()[:3] == ["arm", "file", "rows"]
