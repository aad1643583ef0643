"""The results folder: one Parquet file per input file and table, each written atomically.

Layout: ``RESULTS/<table>/<file_id>.parquet`` for each table of `_tables.TABLES`; each
table's folder reads as one dataset (``pandas.read_parquet("RESULTS/segments")``). A
file's tables are written data first and its ``files`` row last, each under a hidden
temporary name renamed into place (`primimit._common.fileio.atomic_output`), so the ``files``
row is the file's commit: a run stopped at any instant leaves every table whole, and a
file whose ``files`` row is missing or carries another ``result_key`` is done again.
Tables a new result does not have (``imitations`` after a run without ``imitate``) are
removed after the commit. Each input file is in one task, so one writer writes its parts
(the worker that ran it, or the driver); a task run again after its worker was thought
lost writes the same bytes, and the last rename wins.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import pyarrow.parquet as pq

from .._common.fileio import atomic_output
from ._config import BatchConfig
from ._tables import TABLES
from ._work import FileResult, needs_retry, process_file

__all__ = ["Committed", "ResultStore", "process_and_store"]


@dataclass(frozen=True, slots=True)
class Committed:
    """A file's committed results: their key, and whether a rerun should try it again."""

    result_key: str
    retry: bool


class ResultStore:
    """The results folder of a batch run (made, with its parents, if missing).

    Parameters
    ----------
    root : path-like
        The folder.
    """

    def __init__(self, root: str | os.PathLike[str]) -> None:
        self.root = Path(root)
        self.root.mkdir(parents=True, exist_ok=True)

    def part(self, table: str, file_id: str) -> Path:
        """The Parquet file of one input file's rows of ``table``."""
        return self.root / table / f"{file_id}.parquet"

    def sweep(self) -> int:
        """Remove temporary files a killed run left behind; return how many."""
        removed = 0
        for name in TABLES:
            folder = self.root / name
            if folder.is_dir():
                for leftover in folder.glob(".*.tmp"):
                    leftover.unlink(missing_ok=True)
                    removed += 1
        return removed

    def committed(self) -> dict[str, Committed]:
        """Per file id, the key of its committed results (empty for a new folder)."""
        folder = self.root / "files"
        if not folder.is_dir():
            return {}
        done: dict[str, Committed] = {}
        for part in sorted(folder.glob("*.parquet")):
            try:
                rows = pq.read_table(
                    part, columns=["file_id", "result_key", "status", "error_type"]
                ).to_pylist()
            except (OSError, ValueError):  # not ours, or damaged: the file is done again
                continue
            for row in rows:
                retry = needs_retry(str(row["status"]), str(row["error_type"]))
                done[str(row["file_id"])] = Committed(str(row["result_key"]), retry)
        return done

    def write(self, result: FileResult) -> None:
        """Store one file's tables: data tables, then its ``files`` row, then stale tables out."""
        (self.root / "files").mkdir(exist_ok=True)
        for name, rows in result.tables.items():
            if name != "files":
                self._write(name, result.file_id, rows)
        self._write("files", result.file_id, result.tables["files"])
        for name in TABLES:
            if name not in result.tables:
                self.part(name, result.file_id).unlink(missing_ok=True)

    def _write(self, name: str, file_id: str, rows: object) -> None:
        target = self.part(name, file_id)
        target.parent.mkdir(exist_ok=True)
        with atomic_output(target) as handle:
            pq.write_table(rows, handle)


def process_and_store(
    paths: Sequence[str | os.PathLike[str]],
    config: BatchConfig,
    *,
    settings_sha256: str,
    out: str | None,
) -> list[FileResult]:
    """The task: `process_file` for each of ``paths`` in turn, stored by the worker if ``out``.

    With ``out`` (the results folder, when ``config.store_on_workers``) each file's tables
    are stored the moment it is done, so a task stopped midway leaves its finished files
    committed, and the driver receives results without tables (``stored``); the workers'
    writes then run in parallel as their work does. Without it, the results come back
    whole for the driver to store.

    Raises
    ------
    OSError
        The results could not be written (the driver records the files as failed).
    """
    store = None if out is None else ResultStore(out)
    results = []
    for path in paths:
        result = process_file(path, config, settings_sha256=settings_sha256)
        if store is not None:
            store.write(result)
            # the driver needs the status and counts, not the tables it would unpickle
            result = replace(result, tables={}, stored=True)
        results.append(result)
    return results
