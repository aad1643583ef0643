"""Issue 22, item 2: what every writer promises (docs/io.md, "What the writers promise").

The temporary file used to be ``.{name}.{pid}.tmp``, opened with a plain ``open("wb")``: a
link planted at that name made ``PrimitiveSet.save`` overwrite the link's target, and 4
threads saving one path collided on the one name. Each writer is checked for each promise:
exclusive temporary files that never follow a link, a link at the target replaced rather
than followed, the mode ``open`` would give, nothing left behind on success or failure,
and concurrent writers of one path.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest

from bounded import in_threads
from primimit import PrimitiveSet, synth
from primimit._fileio import atomic_output, write_atomic
from primimit.io import Tracking, read_tracking, write_table

_SET = PrimitiveSet.geometric(line_frames=(5,), circle_frames=(8,), arc_frames=(6,))
_MOTION = synth.training_motion(seed=0)
_TRACKING = Tracking(
    np.zeros((3, 2, 2)), np.arange(3.0), 1.0, ("LWrist", "RWrist"), "px", "t", "table"
)


def _gif(path: Path) -> object:
    pytest.importorskip("PIL")
    from primimit.plot import torso_animation

    frames = np.zeros((2, 3, 3))
    frames[:, 1, 2] = 1.0
    return torso_animation(frames, [(0, 1), (1, 2)], path, dpi=20)


WRITERS: dict[str, tuple[str, Callable[[Path], object]]] = {
    "write_atomic": ("out.txt", lambda p: write_atomic(p, "text")),
    "PrimitiveSet.save": ("set.json", _SET.save),
    "Motion.save json": ("motion.json", _MOTION.save),
    "Motion.save npz": ("motion.npz", _MOTION.save),
    "write_table csv": ("table.csv", lambda p: write_table(_TRACKING, p)),
    "write_table npz": ("table.npz", lambda p: write_table(_TRACKING, p)),
    "torso_animation": ("robot.gif", _gif),
}


@pytest.fixture(params=sorted(WRITERS))
def writer(request: pytest.FixtureRequest) -> tuple[str, Callable[[Path], object]]:
    return WRITERS[request.param]


@pytest.fixture
def umask() -> Iterator[int]:
    previous = os.umask(0o027)
    yield 0o027
    os.umask(previous)


def _others(folder: Path, *keep: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p not in keep)


@pytest.fixture
def victim(tmp_path: Path) -> Path:
    path = tmp_path / "victim"
    path.write_text("keep me")
    return path


def test_a_link_planted_at_the_old_temporary_name_is_not_followed(
    tmp_path: Path, writer: tuple[str, Callable[[Path], object]], victim: Path
) -> None:
    name, write = writer
    stem, suffix = Path(name).stem, Path(name).suffix
    # The two names the writers used: `write_atomic`'s and the GIF writer's.
    planted = [
        tmp_path / f".{name}.{os.getpid()}.tmp",
        tmp_path / f".{stem}.{os.getpid()}.tmp{suffix}",
    ]
    for link in planted:
        link.symlink_to(victim)
    write(tmp_path / name)
    assert victim.read_text() == "keep me"
    assert not (tmp_path / name).is_symlink()
    assert (tmp_path / name).stat().st_size > 0
    assert _others(tmp_path, victim, *planted, tmp_path / name) == []


def test_a_link_at_the_target_is_replaced_not_followed(
    tmp_path: Path, writer: tuple[str, Callable[[Path], object]], victim: Path
) -> None:
    name, write = writer
    (tmp_path / name).symlink_to(victim)
    write(tmp_path / name)
    assert victim.read_text() == "keep me"
    assert not (tmp_path / name).is_symlink()


def test_the_file_gets_the_mode_open_would_give(
    tmp_path: Path, writer: tuple[str, Callable[[Path], object]], umask: int
) -> None:
    name, write = writer
    write(tmp_path / name)
    assert stat.S_IMODE((tmp_path / name).stat().st_mode) == 0o666 & ~umask


def test_threads_writing_one_path_all_succeed(tmp_path: Path) -> None:
    target = tmp_path / "set.json"

    def save() -> None:
        for _ in range(30):
            _SET.save(target)

    assert in_threads(save, 4) == [None] * 4
    assert len(PrimitiveSet.load(target)) == len(_SET)
    assert _others(tmp_path, target) == []


def test_a_failed_write_leaves_the_target_and_no_temporary_file(tmp_path: Path) -> None:
    target = tmp_path / "out.txt"
    target.write_text("old")

    def fail_half_way() -> None:
        with atomic_output(target) as handle:
            handle.write(b"new, but ")
            raise RuntimeError("half way")

    with pytest.raises(RuntimeError, match="half way"):
        fail_half_way()
    assert target.read_text() == "old"
    assert _others(tmp_path, target) == []


def test_a_written_table_reads_back(tmp_path: Path) -> None:
    # The table writer moved onto the shared writer: what it writes still reads back.
    for name in ("table.csv", "table.npz"):
        write_table(_TRACKING, tmp_path / name)
        assert read_tracking(tmp_path / name).n_frames == 3
