"""`primimit.batch.run`: a corpus on Dask, its results in Parquet, resumed and fault-tolerant.

One local cluster (two worker processes under nannies) serves the module's tests through
``scheduler=``, so that each test pays for its files and not for a cluster's start. The
corpus is the synthetic performer's motions saved as files, plus a corrupt one.
"""

from __future__ import annotations

import os
import signal
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("distributed")
pytest.importorskip("pyarrow")

import pyarrow.parquet as pq

from primimit import PrimitiveSet, classify_body, synth
from primimit.batch import BatchConfig, process_file, run
from primimit.batch._store import ResultStore
from primimit.errors import ParameterError
from primimit.pipeline import streams_from_file

MOTIONS = ("arm_waves", "roof_circular", "throwing")


@pytest.fixture(scope="module")
def scheduler() -> Iterator[str]:
    from distributed import LocalCluster

    with LocalCluster(  # type: ignore[no-untyped-call]  # distributed's is unannotated
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        # its health routes on a free port, not on 8787 (which another test's cluster holds)
        scheduler_kwargs={"dashboard": False, "dashboard_address": ":0"},
    ) as cluster:
        yield str(cluster.scheduler_address)


def _corpus(folder: Path, *, n: int = 3) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    paths = [
        synth.test_motion(MOTIONS[i % len(MOTIONS)], seed=i).save(folder / f"m{i:02d}.npz")
        for i in range(n)
    ]
    bad = folder / "corrupt.csv"
    bad.write_text("not a tracking file\n")
    return [*paths, bad]


def _rows(out: Path, name: str) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = pq.read_table(out / name).to_pylist()
    return rows


def test_segments_are_the_single_file_pipelines_and_faults_are_typed(
    tmp_path: Path, scheduler: str
) -> None:
    paths = _corpus(tmp_path / "in")
    out = tmp_path / "out"
    summary = run(paths, out, config=BatchConfig(scheduler=scheduler))
    assert (summary.n_files, summary.n_done, summary.n_failed) == (4, 4, 1)
    ((failed, error_type, message),) = summary.failures
    assert (failed, error_type) == (str(paths[-1]), "TrackingFormatError")
    files = {Path(r["path"]).name: r for r in _rows(out, "files")}
    assert files["corrupt.csv"]["status"] == "failed"
    assert files["corrupt.csv"]["error_type"] == "TrackingFormatError"
    assert files["corrupt.csv"]["error"].endswith(str(paths[-1]))
    assert files["corrupt.csv"]["error"] == message
    segments = _rows(out, "segments")
    primitives = PrimitiveSet.default()
    for path in paths[:-1]:
        row = files[path.name]
        assert row["status"] == "ok" and row["error_type"] == ""
        # what `primimit classify` computes: the same streams, the same classify_body call
        streams = streams_from_file(path)
        found = classify_body(streams.endpoints, primitives, nan="split")
        expected = [
            {**s.to_dict(), "primitive_arm": s.arm, "arm": arm}
            for arm, c in found.items()
            for s in c.valid
        ]
        mine = [r for r in segments if r["file_id"] == row["file_id"]]
        keys = expected[0].keys()
        assert [{k: r[k] for k in keys} for r in mine] == [
            {k: e[k] for k in keys} for e in expected
        ]
        assert row["n_segments"] == len(expected)
        assert all(r["rms"] >= 0 and r["duration_s"] > 0 for r in mine)


def test_a_rerun_skips_what_is_done_and_redoes_what_changed(
    tmp_path: Path, scheduler: str
) -> None:
    paths = _corpus(tmp_path / "in")
    out = tmp_path / "out"
    config = BatchConfig(scheduler=scheduler)
    run(paths, out, config=config)
    again = run(paths, out, config=config)
    # the corrupt file fails the same way each time: a primimit error is not retried
    assert (again.n_done, again.n_skipped) == (0, 4)
    synth.test_motion("throwing", seed=9).save(paths[0])  # new content, same path
    changed = run(paths, out, config=config)
    assert (changed.n_done, changed.n_skipped) == (1, 3)
    assert run(paths, out, config=replace(config, threshold=0.05)).n_done == 4
    assert run(paths, out, config=replace(config, threshold=0.05, force=True)).n_done == 4
    files = _rows(out, "files")
    assert len(files) == 4  # one row per input path, however often it was redone


def test_a_killed_worker_loses_nothing(tmp_path: Path, scheduler: str) -> None:
    paths = _corpus(tmp_path / "in", n=8)[:-1]
    clients: list[Any] = []
    killed: list[int] = []

    def kill_a_busy_worker(message: str, done: int, total: int) -> None:
        if killed:
            return
        client = clients[0]
        busy = [w for w, keys in client.processing().items() if keys]
        if busy:
            pid = client.run(os.getpid, workers=busy[:1])[busy[0]]
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    out = tmp_path / "out"
    summary = run(
        paths,
        out,
        config=BatchConfig(scheduler=scheduler),
        progress=kill_a_busy_worker,
        on_client=clients.append,
    )
    assert killed, "no worker was busy to kill"
    assert (summary.n_done, summary.n_failed) == (len(paths), 0)
    files = _rows(out, "files")
    assert sorted(r["path"] for r in files) == sorted(str(p) for p in paths)
    assert all(r["status"] == "ok" for r in files)
    reference = run(paths, tmp_path / "reference", config=BatchConfig(scheduler=scheduler))
    assert reference.n_failed == 0
    keys = ["file_id", "arm", "start", "end", "index", "weight"]
    assert sorted(tuple(r[k] for k in keys) for r in _rows(out, "segments")) == sorted(
        tuple(r[k] for k in keys) for r in _rows(tmp_path / "reference", "segments")
    )


def test_an_unwritable_output_folder_is_refused_before_any_work(tmp_path: Path) -> None:
    paths = _corpus(tmp_path / "in", n=1)
    with pytest.raises(ParameterError, match="a file"):
        run(paths, paths[0] / "out")


def test_a_failing_write_stops_the_run_and_leaves_whole_results(
    tmp_path: Path, scheduler: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    paths = _corpus(tmp_path / "in", n=4)
    out = tmp_path / "out"
    write = ResultStore.write
    calls: list[int] = []

    def full_disk(self: ResultStore, result: Any) -> None:
        calls.append(1)
        if len(calls) == 3:
            raise OSError(28, "No space left on device")
        write(self, result)

    monkeypatch.setattr(ResultStore, "write", full_disk)
    # the driver writes (the patch is in this process, not in the workers)
    config = BatchConfig(scheduler=scheduler, store_on_workers=False)
    with pytest.raises(OSError, match="No space"):
        run(paths, out, config=config)
    stored = _rows(out, "files")
    assert len(stored) == 2 and not list(out.rglob("*.tmp"))
    monkeypatch.setattr(ResultStore, "write", write)
    rest = run(paths, out, config=config)
    assert (rest.n_skipped, rest.n_done) == (2, 3)


def test_process_file_is_the_task_and_needs_no_cluster(tmp_path: Path) -> None:
    path = _corpus(tmp_path, n=1)[0]
    result = process_file(path, BatchConfig(evaluate=True))
    assert result.status == "ok" and result.n_frames > 0
    evaluations = result.tables["evaluations"].to_pylist()
    assert {r["arm"] for r in evaluations} == {"left", "right"}
    assert all(0.0 <= r["f1"] <= 1.0 for r in evaluations)
    assert result.tables["events"].num_rows == 0  # a synthetic motion has truth, no tags


def test_the_config_refuses_bad_values() -> None:
    with pytest.raises(ParameterError, match="classifier"):
        BatchConfig(classifier="best")
    with pytest.raises(ParameterError, match="workers"):
        BatchConfig(workers=0)
    assert BatchConfig().settings_hash() != BatchConfig(threshold=0.5).settings_hash()
    assert BatchConfig().settings_hash() == BatchConfig(workers=1, force=True).settings_hash()


def test_a_file_that_killed_its_workers_is_recorded_and_retried(tmp_path: Path) -> None:
    from primimit.batch._run import _lost, _todo

    class KilledWorker(Exception):  # what Dask raises, by name (its signature varies)
        pass

    path = _corpus(tmp_path / "in", n=1)[0]
    config = BatchConfig()
    settings = config.settings_hash()
    store = ResultStore(tmp_path / "out")
    lost = _lost(path, KilledWorker("attempted to run task 'x' on 4 workers"), settings)
    store.write(lost)
    (row,) = _rows(tmp_path / "out", "files")
    assert (row["status"], row["error_type"]) == ("failed", "KilledWorker")
    assert lost.error == row["error"] == "attempted to run task 'x' on 4 workers"
    assert store.committed()[row["file_id"]].retry
    assert _todo([path], store, config, settings) == [path]
    # a primimit error is the file's: the same file and settings are not tried again
    store.write(process_file(tmp_path / "in" / "corrupt.csv", config, settings_sha256=settings))
    assert _todo([tmp_path / "in" / "corrupt.csv"], store, config, settings) == []


def test_a_folder_gives_its_recordings_and_a_pattern_what_it_matches(tmp_path: Path) -> None:
    from primimit.batch import find_inputs

    (tmp_path / "sub").mkdir()
    for name in ("a.csv", "a.tagstream", ".hidden.csv", "sub/b.bvh", "sub/c.npz", "notes.txt"):
        (tmp_path / name).write_text("")
    assert [p.name for p in find_inputs(tmp_path)] == ["a.csv", "b.bvh", "c.npz"]
    assert [p.name for p in find_inputs(str(tmp_path / "**" / "*.npz"))] == ["c.npz"]
    with pytest.raises(ParameterError, match="got none"):
        find_inputs(str(tmp_path / "*.c3d"))


@pytest.mark.filterwarnings("ignore:.*out of reach:primimit.errors.PrimimitWarning")
def test_imitation_gives_one_row_per_hand(tmp_path: Path) -> None:
    path = _corpus(tmp_path, n=1)[0]
    result = process_file(path, BatchConfig(imitate=True, engine="articulated"))
    assert result.status == "ok", result.tables["files"].column("error")[0]
    rows = result.tables["imitations"].to_pylist()
    assert [r["arm"] for r in rows] == ["left", "right"]
    assert all(r["engine"] == "articulated" and 0 <= r["tracking_rms_m"] < 0.05 for r in rows)


def test_files_are_grouped_in_order_into_tasks_that_shrink_toward_the_end() -> None:
    from primimit.batch._run import tasks

    sizes = [100] * 1000
    groups = tasks(sizes, task_bytes=1000, n_threads=2)
    assert [i for g in groups for i in g] == list(range(1000))  # each file once, in order
    lengths = [len(g) for g in groups]
    assert lengths[0] == 10 and max(lengths) == 10  # task_bytes holds 10 files
    assert lengths == sorted(lengths, reverse=True) and lengths[-4:] == [1, 1, 1, 1]
    # a file larger than task_bytes is a task of its own; the last tasks shrink to one file
    sizes = [10, 5000, 10, 10, 10, 10]
    assert [list(g) for g in tasks(sizes, task_bytes=25, n_threads=1)] == [
        [0],
        [1],
        [2, 3],
        [4],
        [5],
    ]
    # as many threads as files: one file each
    assert [len(g) for g in tasks([100] * 4, task_bytes=1000, n_threads=4)] == [1] * 4
    assert tasks([], task_bytes=1000, n_threads=2) == []


def test_a_task_that_kills_its_worker_is_split_and_loses_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # another cluster of this process (the module's) put Dask's trim setting in the
    # environment its workers would inherit; the batch's own workers do not set it
    monkeypatch.delenv("MALLOC_TRIM_THRESHOLD_", raising=False)
    paths = _corpus(tmp_path / "in", n=8)[:-1]
    crash = paths[0]
    environments: list[dict[str, str | None]] = []
    pids: list[int] = []

    def crash_on_first_file() -> None:
        # in each worker as it is now: the first file kills it; the nanny's new one is sound
        from primimit.batch import _store, _work

        process_file = _work.process_file

        def crashing(path: str, *args: Any, **kwargs: Any) -> Any:
            if path == str(crash):
                os._exit(1)
            return process_file(path, *args, **kwargs)

        _store.process_file = crashing  # type: ignore[attr-defined, assignment]  # _store calls it

    def before_any_task(client: Any) -> None:
        environments.append(client.run(os.environ.get, "MALLOC_TRIM_THRESHOLD_"))
        pids.extend(client.run(os.getpid).values())
        client.run(crash_on_first_file)

    # one worker, no retries: the first task (half the files) fails when the file kills
    # its worker, and its files are done again one task each
    config = BatchConfig(workers=1, allowed_failures=0, task_bytes=1 << 30)
    summary = run(paths, tmp_path / "out", config=config, on_client=before_any_task)
    assert (summary.n_done, summary.n_failed) == (len(paths), 0), summary.failures
    files = _rows(tmp_path / "out", "files")
    assert sorted(r["path"] for r in files) == sorted(str(p) for p in paths)
    assert all(r["status"] == "ok" for r in files)
    assert pids[0] not in {r["worker_pid"] for r in files}  # the first worker died
    assert set(environments[0].values()) == {None}
