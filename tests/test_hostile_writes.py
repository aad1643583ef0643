"""Issue 22, item 2: what every writer promises (docs/io.md, "What the writers promise").

The temporary file used to be ``.{name}.{pid}.tmp``, opened with a plain ``open("wb")``: a
link planted at that name made ``PrimitiveSet.save`` overwrite the link's target, and 4
threads saving one path collided on the one name. Each writer is checked for each promise:
exclusive temporary files that never follow a link, a link at the target replaced rather
than followed, the mode ``open`` would give, nothing left behind on success or failure,
and concurrent writers of one path.
"""

from __future__ import annotations

import functools
import os
import stat
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest

from bounded import in_threads
from primimit import PrimitiveSet, synth
from primimit._common.fileio import atomic_output, write_atomic
from primimit.actuation import Imitation
from primimit.experiment import ExperimentResults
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


@functools.cache
def _imitation() -> Imitation:
    from primimit import Torso, actuate

    torso = Torso(engine="articulated")
    shoulders = torso.shoulder_positions()
    via = {arm: np.tile(shoulders[arm] + [0.35, 0.0, -0.1], (3, 1)) for arm in shoulders}
    return actuate(via, fps=30.0, torso=torso, record="frame")


@functools.cache
def _results() -> ExperimentResults:
    from primimit.experiment import paper_experiment

    return paper_experiment(
        motions=("arm_waves",), sweep_levels=(0.0,), sweep_seeds=1, keep_traces=False
    )


def _export(name: str) -> Callable[[Path], object]:
    def write(path: Path) -> object:
        from primimit import export

        return getattr(export, name)(_imitation(), path)

    return write


def _report(path: Path) -> object:
    pytest.importorskip("matplotlib")
    from primimit.report import write_report

    # the page, its figures (embed=False) and results.json, all through the one writer
    return write_report(_results(), path.parent, embed=False, dpi=20)


def _hand_paths(path: Path) -> object:
    pytest.importorskip("matplotlib")
    # `save_hand_path_plots` names its files: the target is the training motion's figure
    return synth.save_hand_path_plots(path.parent)


def _cli(*args: str) -> Callable[[Path], object]:
    def write(path: Path) -> object:
        from primimit.cli import main

        source = path.parent / "source.json"
        if not source.exists():
            _MOTION.save(source)
        assert main(["classify", str(source), *args, str(path)]) == 0
        return path

    return write


WRITERS: dict[str, tuple[str, Callable[[Path], object]]] = {
    "ExperimentResults.save": ("results.json", lambda p: _results().save(p)),
    "export.write_joint_csv": ("joints.csv", _export("write_joint_csv")),
    "export.write_bvh": ("robot.bvh", _export("write_bvh")),
    "synth.save_hand_path_plots": ("training.png", _hand_paths),
    "write_report": ("report.html", _report),
    "cli classify --json": ("out.json", _cli("--json")),
    "cli classify --csv": ("out.csv", _cli("--csv")),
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
    # what a writer may leave is a hidden temporary file (its outputs are not hidden)
    return sorted(p.name for p in folder.iterdir() if p not in keep and p.name.startswith("."))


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


def test_a_link_at_the_random_temporary_name_is_not_followed(
    tmp_path: Path,
    writer: tuple[str, Callable[[Path], object]],
    victim: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # The random name's first draw is fixed, and a link planted there: the exclusive
    # create fails on it and the writer draws another name, never writing through it.
    name, write = writer
    draws = iter(["planted", *(f"draw{k}" for k in range(1000))])
    monkeypatch.setattr(tempfile, "_get_candidate_names", lambda: draws)
    names = dict.fromkeys([name, "results.json", "report.html"])
    planted = [tmp_path / f".{n}.planted.tmp" for n in names]
    for link in planted:
        link.symlink_to(victim)
    write(tmp_path / name)
    assert victim.read_text() == "keep me"
    assert all(link.is_symlink() for link in planted)


def test_a_replaced_file_does_not_pass_on_its_mode(
    tmp_path: Path, writer: tuple[str, Callable[[Path], object]], umask: int
) -> None:
    name, write = writer
    (tmp_path / name).write_text("old")
    (tmp_path / name).chmod(0o600)
    write(tmp_path / name)
    assert stat.S_IMODE((tmp_path / name).stat().st_mode) == 0o666 & ~umask


def test_the_data_is_on_disk_before_the_rename(
    tmp_path: Path, writer: tuple[str, Callable[[Path], object]], monkeypatch: pytest.MonkeyPatch
) -> None:
    # Atomic: each temporary file is flushed and synced whole, then renamed over the target.
    name, write = writer
    synced: dict[int, int] = {}
    renamed: list[tuple[int, int]] = []
    fsync, replace = os.fsync, Path.replace

    def record_fsync(descriptor: int) -> None:
        fsync(descriptor)
        info = os.fstat(descriptor)
        synced[info.st_ino] = info.st_size

    def record_replace(self: Path, target: str | os.PathLike[str]) -> Path:
        info = self.stat()
        renamed.append((info.st_ino, info.st_size))
        return replace(self, target)

    monkeypatch.setattr(os, "fsync", record_fsync)
    monkeypatch.setattr(Path, "replace", record_replace)
    write(tmp_path / name)
    assert renamed, "nothing was renamed into place"
    assert all(synced.get(inode) == size for inode, size in renamed), (synced, renamed)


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
