"""The command's smaller edges: ``--version``, ``--debug`` on either side of the command."""

from __future__ import annotations

from pathlib import Path

import primimit
from command import run_primimit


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
