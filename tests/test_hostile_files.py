"""Issue 22, item 1: a reader refuses anything but a regular file before opening it.

A FIFO used to hang every reader forever (``guess_format`` opened it for reading, which
waits for a writer), and a link to ``/dev/zero`` read as a motion file read without end.
Each call runs in a child process under a memory and time limit (tests/bounded.py), so
the old behaviour fails the test instead of hanging it.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from bounded import assert_refused, run_bounded
from primimit.io import FORMATS

READ = "import primimit as pm; pm.read_tracking(path, **options)"


@pytest.fixture
def fifo_dir(tmp_path: Path) -> Path:
    for name in ("f.csv", "f.bvh", "f.json", "f.npz", "f.c3d", "f.tagstream"):
        os.mkfifo(tmp_path / name)
    return tmp_path


# Video is left out: `read_video` imports its extra (MediaPipe, too big for the child's
# memory limit) before it stats the file, and a stat never blocks.
@pytest.mark.parametrize("name", ["f.csv", "f.bvh", "f.json", "f.npz", "f.c3d"])
def test_fifo_is_refused_when_the_format_is_guessed(fifo_dir: Path, name: str) -> None:
    assert_refused(READ, "a FIFO", path=str(fifo_dir / name), options={})


@pytest.mark.parametrize("format", [f for f in FORMATS if f != "video"])
def test_fifo_is_refused_by_every_reader(fifo_dir: Path, format: str) -> None:
    name = {"bvh": "f.bvh", "c3d": "f.c3d", "synth": "f.json"}
    path = fifo_dir / name.get(format, "f.csv")
    assert_refused(READ, "regular file", path=str(path), options={"format": format})


@pytest.mark.parametrize("format", ["synth", "table", "mediapipe", "openpose", "kinect", "bvh"])
@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom"])
def test_link_to_a_device_is_refused(tmp_path: Path, format: str, device: str) -> None:
    for name in ("z.json", "z.npz"):
        (tmp_path / name).symlink_to(device)
        assert_refused(
            READ, "a character device", path=str(tmp_path / name), options={"format": format}
        )


def test_kinect_tags_fifo_is_refused(fifo_dir: Path) -> None:
    assert_refused(
        "import numpy as np, primimit as pm; pm.io.read_tagstream(path, np.arange(3.0))",
        "a FIFO",
        path=str(fifo_dir / "f.tagstream"),
    )


def test_primitive_set_and_results_refuse_a_fifo(fifo_dir: Path) -> None:
    path = str(fifo_dir / "f.json")
    assert_refused("import primimit as pm; pm.PrimitiveSet.load(path)", "a FIFO", path=path)
    assert_refused(
        "from primimit.experiment import ExperimentResults; ExperimentResults.load(path)",
        "a FIFO",
        path=path,
    )


def test_cli_refuses_a_fifo_with_one_line(fifo_dir: Path) -> None:
    done = run_bounded(
        "from primimit.cli import main\nresult = main(['classify', path])",
        path=str(fifo_dir / "f.csv"),
    )
    assert done.kind == "ok" and done.result == 1, done.describe()
    assert done.elapsed_s < 1.0, done.describe()


def test_a_regular_file_behind_a_link_still_reads(tmp_path: Path) -> None:
    import tracking_fixtures as fx

    from primimit.io import read_tracking

    target = fx.write_kinect(tmp_path, tags=False)
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    assert read_tracking(link).n_frames == read_tracking(target).n_frames


def test_text_reads_stop_at_the_first_nul_chunk(tmp_path: Path) -> None:
    # A sparse file under the text limit is refused after its first chunk, not read whole.
    path = tmp_path / "sparse.csv"
    with path.open("wb") as handle:
        handle.truncate(200 * 2**20)
    assert_refused(READ, "NUL byte", path=str(path), options={"format": "table"}, memory_mb=100)
