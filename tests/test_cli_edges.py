"""The command's smaller edges: ``--version``, ``--debug``, rates not defined, long gaps."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import primimit
from command import run_primimit
from primimit.experiment import paper_motion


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
