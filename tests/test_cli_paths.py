"""Bad paths are refused before any work, in one line, by the installed-style command."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

from command import run_primimit

# A read-only file system, faked for root (who writes through a chmod): os.access answers
# for the folder as the kernel does on a read-only mount, then the command runs as usual.
_READ_ONLY = (
    "import os, runpy, sys; real = os.access; folder = os.path.realpath(sys.argv.pop(1)); "
    "os.access = lambda p, m, **k: False if os.path.realpath(p) == folder and m & os.W_OK "
    "else real(p, m, **k); sys.argv[0] = 'primimit'; "
    "runpy.run_module('primimit', run_name='__main__', alter_sys=True)"
)


def _run(cwd: Path, *argv: str, read_only: Path | None = None) -> subprocess.CompletedProcess[str]:
    if read_only is not None and os.geteuid() == 0:
        return run_primimit(cwd, str(read_only), *argv, launcher=("-c", _READ_ONLY))
    return run_primimit(cwd, *argv)


def _refused(run: subprocess.CompletedProcess[str], command: str, message: str) -> None:
    assert run.returncode == 1, run.stderr
    assert run.stderr.count("\n") == 1, run.stderr  # one line, no traceback
    assert run.stderr.startswith(f"primimit {command}: error: {message}"), run.stderr
    assert run.stdout == ""  # refused before the work: no table printed


@pytest.fixture(scope="module")
def motion(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from primimit import synth

    folder = tmp_path_factory.mktemp("motion")
    return synth.test_motion("throwing", seed=0).save(folder / "m.npz")


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["classify", "{m}", "--json", "nodir/sub/seg.json"],
            "--json: expected a file in an "
            "existing folder, got the missing folder nodir/sub: nodir/sub/seg.json",
        ),
        (["classify", "{m}", "--csv", "folder"], "--csv: expected a file, got an existing folder"),
        (["classify", "{m}", "--json", "newdir/"], "--json: expected a file name, got a folder"),
        (["classify", "{m}", "--json", "existing/x.json"], "--json: expected a file in a folder"),
        (["match", "{m}", "--json", "folder"], "--json: expected a file, got an existing folder"),
        (["evaluate", "{m}", "--json", "folder/"], "--json: expected a file name"),
        (
            ["imitate", "{m}", "--out", "existing"],
            "--out: expected a folder, got an existing file",
        ),
        (["imitate", "{m}", "--out", "existing/robot"], "--out: expected a folder, got a path"),
        (["demo", "--out", "existing"], "--out: expected a folder, got an existing file"),
        (["report", "missing.json"], "results: expected an existing file, got none"),
        (["classify", "{m}", "--primitives", "none.json"], "--primitives: expected an existing"),
        (["evaluate", "{m}", "--truth", "none.csv"], "--truth: expected an existing file"),
    ],
)
def test_a_bad_path_is_refused_before_the_work(
    tmp_path: Path, motion: Path, argv: list[str], message: str
) -> None:
    (tmp_path / "existing").write_text("a file\n")
    (tmp_path / "folder").mkdir()
    run = _run(tmp_path, *(a.format(m=motion) for a in argv))
    _refused(run, argv[0], message)
    assert not (tmp_path / "newdir").exists() and not (tmp_path / "nodir").exists()


@pytest.mark.parametrize(
    "argv",
    [
        ["classify", "{m}", "--json", "ro/seg.json"],
        ["imitate", "{m}", "--out", "ro/robot"],
        ["demo", "--out", "ro"],
    ],
)
def test_a_read_only_folder_is_refused_before_the_work(
    tmp_path: Path, motion: Path, argv: list[str]
) -> None:
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        run = _run(tmp_path, *(a.format(m=motion) for a in argv), read_only=folder)
    finally:
        folder.chmod(0o755)
    message = f"--{argv[-2].lstrip('-')}: expected a folder primimit can write in"
    _refused(run, argv[0], message)
    assert list(folder.iterdir()) == []


def test_evaluate_asks_for_the_truth_before_reading_a_video(tmp_path: Path) -> None:
    # The pose estimation ran 22 s before the missing --truth was said; a video carries none.
    clip = tmp_path / "clip.mp4"
    clip.write_bytes(b"not decoded: the error comes first")
    run = _run(tmp_path, "evaluate", str(clip))
    _refused(
        run,
        "evaluate",
        "--truth: expected a segment table, got none (a file of format "
        "video carries no ground truth)",
    )
    # a bad truth table is read, and refused, before the video too
    truth = tmp_path / "truth.csv"
    truth.write_text("arm,start,end\n")
    run = _run(tmp_path, "evaluate", str(clip), "--truth", str(truth))
    assert run.returncode == 1 and "header" in run.stderr and "video" not in run.stderr
