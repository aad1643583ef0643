"""``primimit learn FILES... --out set.json`` (issue 27)."""

from __future__ import annotations

from pathlib import Path

import pytest

import primimit
from primimit import synth
from primimit.cli import main


def test_learn_writes_a_set_the_other_commands_read(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    motion = synth.training_motion(seed=0, tracker=synth.TrackerNoise(dropout_rate=0.0))
    source = motion.save(tmp_path / "training.json")
    out = tmp_path / "set.json"
    assert main(["learn", str(source), "--out", str(out), "--quiet"]) == 0
    printed = capsys.readouterr().out
    learned = primimit.PrimitiveSet.load(out)
    assert printed.startswith(f"{len(learned)} descriptions from ")
    assert all(name in printed for name in learned.names)
    assert main(["classify", str(source), "--primitives", str(out)]) == 0


def test_learn_refuses_a_still_recording_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    table = tmp_path / "still.csv"
    rows = ["frame,left_wrist_x,left_wrist_y"] + [f"{t},1.0,2.0" for t in range(50)]
    table.write_text("\n".join(rows) + "\n")
    status = main(["learn", str(table), "--out", str(tmp_path / "set.json")])
    err = capsys.readouterr().err
    assert status == 1 and err.count("\n") == 1
    assert err.startswith("primimit learn: error:")
    assert not (tmp_path / "set.json").exists()
    assert main(["learn", str(tmp_path / "none.csv"), "--out", "x.json"]) == 1
    assert "FILES: expected an existing file" in capsys.readouterr().err
