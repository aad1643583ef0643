"""The command line: exit codes and error lines."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from primimit.cli import main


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
    assert max(summary["tracking_rms_m"].values()) < 0.05
    assert (out / "joint_angles.csv").read_text().startswith("time_s,waist_yaw")
    assert "HIERARCHY" in (out / "torso.bvh").read_text()
    assert (out / "hand_paths.png").stat().st_size > 1000
