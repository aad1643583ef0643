"""The README's quickstart runs as written, and its CLI line works."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

from conftest import REPO

README = (REPO / "README.md").read_text()


def _blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", README, flags=re.S)


def test_python_quickstart_runs(tmp_path: Path) -> None:
    (code,) = _blocks("python")
    result = subprocess.run(
        [sys.executable, "-c", code],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    # it prints what the README shows, each value labelled with its unit (the numbers may
    # move with the classifier; the labels and units may not), and saves its figure
    (shown,) = _blocks("text")
    number = re.compile(r"\d+(\.\d+)?")
    assert [number.sub("N", line) for line in result.stdout.splitlines()] == [
        number.sub("N", line) for line in shown.splitlines()
    ]
    for line, unit in zip(shown.splitlines(), (" s", "perfect)", " px", " cm"), strict=True):
        assert line.endswith(unit), line
    assert (tmp_path / "reconstruction.png").stat().st_size > 1000


def test_cli_lines_run(tmp_path: Path) -> None:
    demo = subprocess.run(
        [sys.executable, "-m", "primimit", "demo", "--quiet"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert demo.returncode == 0, demo.stderr
    assert (tmp_path / "primimit-demo" / "results.json").is_file()
    assert (tmp_path / "primimit-demo" / "report.html").is_file()
    commands = re.findall(
        r"^primimit (?:classify|imitate|evaluate|match|live) .*$", README, flags=re.M
    )
    assert len(commands) == 5
    for line in commands:
        run = subprocess.run(
            [sys.executable, "-m", "primimit", *line.split()[1:]],
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=300,
            check=False,
        )
        assert run.returncode == 0, run.stderr
        if line.startswith("primimit match"):  # the training motion's large circle
            assert "circle" in run.stdout.splitlines()[1], run.stdout
        if line.startswith("primimit live"):  # the throws, each as it is decided
            assert "right" in run.stdout and "decided +" in run.stdout, run.stdout
    assert (tmp_path / "segments.json").is_file()
    assert (tmp_path / "robot" / "torso.bvh").is_file()
