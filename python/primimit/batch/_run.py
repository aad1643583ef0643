"""A corpus on Dask: which files to do, in tasks of several, their results stored as they come.

The driver (this process) lists the inputs, skips those whose committed results have the
same content and settings (`ResultStore.committed`), groups the remaining files into
tasks of about ``task_bytes`` of input (`tasks`), submits them to a ``dask.distributed``
cluster (a `LocalCluster` by default) and stores each file's result as it arrives (or the
workers store them, ``store_on_workers``). A worker killed mid-task costs only its task,
which the scheduler gives to another worker; a task that kills ``allowed_failures``
workers is split into one task per file, and a file that still does (it crashes the
process) is recorded as failed with ``KilledWorker``. Ctrl-C (``KeyboardInterrupt``)
stops the cluster and leaves only whole per-file results.
"""

from __future__ import annotations

import contextlib
import glob
import logging
import os
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .._common.paths import output_folder
from ..errors import ParameterError, PrimimitError
from ..io import VIDEO_SUFFIXES
from ._config import BatchConfig, file_sha256
from ._store import ResultStore, process_and_store
from ._tables import table
from ._work import FileResult, file_id, result_key

__all__ = ["RECORDING_SUFFIXES", "BatchSummary", "find_inputs", "run", "tasks"]

RECORDING_SUFFIXES = (".csv", ".npz", ".bvh", ".c3d", *VIDEO_SUFFIXES)
"""The files a folder given to `find_inputs` contributes (a pattern takes what it matches)."""

Progress = Callable[[str, int, int], None]


@dataclass(frozen=True, slots=True)
class BatchSummary:
    """What a batch run did.

    Attributes
    ----------
    out : Path
        The results folder.
    n_files : int
        Input files given.
    n_done, n_failed, n_skipped : int
        Files processed in this run (failures included), failed, and skipped because
        their results were complete for these settings.
    n_frames : int
        Frames classified in this run.
    wall_s : float
        Wall time of the run, seconds (the cluster's start included).
    failures : tuple of (str, str, str)
        ``(path, error type, message)`` of each file that failed in this run.
    dashboard : str or None
        The Dask dashboard's address, when one was served.
    """

    out: Path
    n_files: int
    n_done: int
    n_failed: int
    n_skipped: int
    n_frames: int
    wall_s: float
    failures: tuple[tuple[str, str, str], ...]
    dashboard: str | None


def find_inputs(pattern_or_dir: str | os.PathLike[str]) -> list[Path]:
    """The input files of a folder (recursively, by `RECORDING_SUFFIXES`) or a glob pattern.

    Hidden files are left out; the list is sorted.

    Raises
    ------
    ParameterError
        Nothing matches.
    """
    where = os.fspath(pattern_or_dir)
    root = Path(where)
    if root.is_dir():
        found = [
            p
            for p in root.rglob("*")
            if p.suffix.lower() in RECORDING_SUFFIXES
            and not p.name.startswith(".")
            and p.is_file()
        ]
    else:
        # glob.glob, not Path.glob: the pattern may be absolute (/data/**/*.csv)
        matches = glob.glob(where, recursive=True)  # noqa: PTH207
        found = [Path(p) for p in matches if Path(p).is_file()]
    if not found:
        raise ParameterError(
            f"inputs: expected a folder of recordings or a pattern matching files, got none: "
            f"{where}"
        )
    return sorted(found)


def _todo(paths: list[Path], store: ResultStore, config: BatchConfig, settings: str) -> list[Path]:
    """The paths whose results are not yet complete for these settings."""
    committed = {} if config.force else store.committed()
    todo = []
    for path in paths:
        done = committed.get(file_id(path))
        if done is not None and not done.retry:
            try:
                if result_key(file_sha256(path), settings) == done.result_key:
                    continue
            except PrimimitError:  # unreadable now: the task records why
                pass
        todo.append(path)
    return todo


def tasks(sizes: Sequence[int], *, task_bytes: int, n_threads: int) -> list[range]:
    """Group files, in order, into tasks: the positions in ``sizes`` (bytes) of each task.

    A task takes files until it holds ``task_bytes``, or a share of what is left of the
    corpus, ``remaining / (2 * n_threads)``, if that is less: the last tasks get smaller,
    so no worker is left with a long task while the others idle (guided self-scheduling;
    the 2 because each worker holds a task queued behind the one it runs). Every task has
    at least one file.
    """
    groups = []
    remaining = sum(sizes)
    first = 0
    while first < len(sizes):
        share = min(task_bytes, remaining / (2 * max(n_threads, 1)))
        last, held = first, 0
        while last < len(sizes) and (last == first or held + sizes[last] <= share):
            held += sizes[last]
            last += 1
        groups.append(range(first, last))
        remaining -= held
        first = last
    return groups


def _size(path: Path) -> int:
    try:
        return path.stat().st_size
    except OSError:  # the task records why it cannot be read
        return 0


_UNWATCHED = {
    # Dask samples each worker's stacks every 10 ms for the dashboard's profile
    "distributed.worker.profile.enabled": False,
    # and checks its event loops every 20 ms, its memory every 100 ms and the machine's
    # every 500 ms: with these intervals an idle local cluster of one worker costs 0.3 % of
    # a core in the worker and 0.6 % in the driver, not 1.8 % and 3.3 %, measured here
    # under load, and all of it grows with the wall time a loaded machine stretches
    "distributed.admin.tick.interval": "500ms",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.admin.system-monitor.interval": "2s",
    # one task per file, handed to workers as they free up (Dask's queuing): nothing to steal
    "distributed.scheduler.work-stealing": False,
}
"""The local cluster's Dask settings when no one watches its dashboard (benches/README.md)."""

_NO_DASHBOARD = {"dashboard": False, "dashboard_address": ":0"}


@contextlib.contextmanager
def _client(config: BatchConfig) -> Iterator[Any]:
    """A ``distributed.Client`` of the configured scheduler, or of a new local cluster."""
    try:
        import dask
        from distributed import Client, LocalCluster
    except ImportError as exc:
        raise ImportError(
            f"primimit batch needs the batch extra: pip install 'primimit[batch]' ({exc})"
        ) from None
    if config.scheduler is not None:
        # distributed's constructors are not annotated (here and below)
        with Client(config.scheduler) as client:  # type: ignore[no-untyped-call]
            yield client
        return
    if config.dashboard:
        try:
            import bokeh  # type: ignore[import-not-found, unused-ignore]  # noqa: F401
        except ImportError:
            raise ImportError(
                "--dashboard needs bokeh, which the batch extra does not bring: "
                "pip install 'bokeh>=3.1'"
            ) from None
    settings: dict[str, object] = {
        "distributed.scheduler.allowed-failures": config.allowed_failures,
        # Dask sets MALLOC_TRIM_THRESHOLD_=65536 in its workers to hand freed memory back
        # at once; that also fixes glibc's mmap threshold at 128 KiB, so every array of a
        # take is mapped and zeroed anew: 3.6 times the page faults and 5 ms more CPU a
        # file than the same work in one process (benches/README.md). A worker peaks at
        # under 200 MiB without it, so the workers allocate as the single-file commands do.
        "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
    }
    if not config.dashboard:
        settings.update(_UNWATCHED)
    with (
        dask.config.set(settings),
        LocalCluster(  # type: ignore[no-untyped-call]
            n_workers=config.n_workers,
            threads_per_worker=config.threads_per_worker,
            processes=True,
            memory_limit=config.memory_limit,
            dashboard_address=":8787" if config.dashboard else None,
            # without a dashboard the scheduler still serves its health and metrics
            # routes, on 8787 if free: on any free port instead, so that two batches (or
            # a batch and another cluster) on one machine do not warn of a port in use
            scheduler_kwargs={} if config.dashboard else _NO_DASHBOARD,
            silence_logs=logging.ERROR,
            env={"RAYON_NUM_THREADS": str(config.rust_threads)},
            preload=["primimit.batch._worker_setup"],
        ) as cluster,
        Client(cluster) as client,  # type: ignore[no-untyped-call]
    ):
        yield client


def _lost(path: Path, exc: BaseException, settings: str) -> FileResult:
    """The result of a task that never returned (its workers died): a failure to retry."""
    ident = file_id(path)
    key = result_key("", settings)
    row = {
        "path": os.fspath(path),
        "status": "failed",
        "error_type": type(exc).__name__,
        "error": str(exc),
        "settings_sha256": settings,
    }
    files = table("files", [row], file_id=ident, result_key=key)
    return FileResult(
        ident,
        os.fspath(path),
        key,
        "failed",
        type(exc).__name__,
        0,
        {"files": files},
        error=str(exc),
    )


def run(
    paths: Iterable[str | os.PathLike[str]] | str | os.PathLike[str],
    out: str | os.PathLike[str],
    *,
    config: BatchConfig | None = None,
    progress: Progress | None = None,
    on_client: Callable[[Any], None] | None = None,
) -> BatchSummary:
    """Classify and reconstruct every file of a corpus on Dask; results as Parquet in ``out``.

    Parameters
    ----------
    paths : iterable of path-like, or one str / path-like
        The input files, or a folder or glob pattern (`find_inputs`).
    out : path-like
        The results folder (made if missing): one Parquet dataset per table, docs/batch.md.
    config : BatchConfig, optional
        The settings (default: ``BatchConfig()``).
    progress : callable, optional
        ``progress(message, done, total)``, called in this process as files finish.
    on_client : callable, optional
        Called with the ``distributed.Client`` once connected, before any task is
        submitted (to show its ``dashboard_link``, or to watch the cluster).

    Returns
    -------
    BatchSummary

    Raises
    ------
    ParameterError
        No input files, or ``out`` is a file or cannot be written in.
    ImportError
        ``dask.distributed`` or ``pyarrow`` is missing (the ``batch`` extra).
    KeyboardInterrupt
        Ctrl-C: the cluster was stopped; every stored file's results are whole.
    """
    config = config if config is not None else BatchConfig()
    started = time.perf_counter()
    if isinstance(paths, (str, os.PathLike)):
        inputs = find_inputs(paths)
    else:
        inputs = [Path(p) for p in paths]
        if not inputs:
            raise ParameterError("paths: expected at least one input file, got none")
    output_folder(os.fspath(out), "out")
    store = ResultStore(out)
    store.sweep()
    settings = config.settings_hash()
    todo = _todo(inputs, store, config, settings)
    counts = {"done": 0, "failed": 0, "frames": 0}
    failures: list[tuple[str, str, str]] = []
    dashboard = None
    if todo:
        with _client(config) as client:
            dashboard = client.dashboard_link if config.dashboard else None
            if on_client is not None:
                on_client(client)
            for result in _results(client, todo, config, settings, store.root):
                if not result.stored:
                    store.write(result)
                counts["done"] += 1
                counts["frames"] += result.n_frames
                if result.status != "ok":
                    counts["failed"] += 1
                    failures.append((result.path, result.error_type, result.error))
                if progress is not None:
                    rate = counts["frames"] / max(time.perf_counter() - started, 1e-9)
                    progress(
                        f"{counts['failed']} failed, {rate:,.0f} frames/s",
                        counts["done"],
                        len(todo),
                    )
    return BatchSummary(
        Path(out),
        len(inputs),
        counts["done"],
        counts["failed"],
        len(inputs) - len(todo),
        counts["frames"],
        time.perf_counter() - started,
        tuple(failures),
        dashboard,
    )


def _results(
    client: Any, todo: list[Path], config: BatchConfig, settings: str, out: Path
) -> Iterator[FileResult]:
    """Each file's result as its task finishes (a file whose workers died: a failure)."""
    from distributed import as_completed

    options: dict[str, Any] = {
        "config": config,
        "settings_sha256": settings,
        "out": os.fspath(out.absolute()) if config.store_on_workers else None,
        "pure": False,
    }
    if config.scheduler is None:
        n_threads = config.n_workers * config.threads_per_worker
    else:  # the threads connected now (the tail's tasks are sized for them)
        n_threads = sum(client.nthreads().values())
    groups = tasks([_size(p) for p in todo], task_bytes=config.task_bytes, n_threads=n_threads)
    batches = [[os.fspath(todo[i]) for i in group] for group in groups]
    futures = client.map(process_and_store, batches, **options)
    where = {f.key: batch for f, batch in zip(futures, batches, strict=True)}
    pending = as_completed(futures)  # type: ignore[no-untyped-call]
    del futures  # as_completed holds each future until it is yielded, then it is released
    for future in pending:
        batch = where.pop(future.key)
        if future.status != "error":
            yield from future.result()
        elif len(batch) > 1:
            # the task took down its workers: again one task per file, to find the file
            singles = [[path] for path in batch]
            for one, single in zip(
                client.map(process_and_store, singles, **options), singles, strict=True
            ):
                where[one.key] = single
                pending.add(one)  # type: ignore[no-untyped-call]
        else:
            yield _lost(Path(batch[0]), future.exception(), settings)
        future.release()
