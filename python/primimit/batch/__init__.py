"""A corpus at a time: every file of a folder through the pipeline on Dask, into Parquet.

``primimit.batch.run(paths, out)`` (the command ``primimit batch``) reads, cleans, attends
to, classifies (``classify``'s default classifier) and reconstructs each file, and
optionally imitates (``imitate=True``) and evaluates it against its own labels
(``evaluate=True``), one ``dask.distributed`` task per file on a local cluster sized to
the machine or on an existing scheduler. Results are Parquet tables, one file per input
and table, written atomically, so partial results are usable and a rerun resumes; a file
that fails is recorded with its error's type. docs/batch.md documents the tables and how
to read them with pandas, polars and DuckDB. Needs the ``batch`` extra
(``pip install 'primimit[batch]'``: ``dask[distributed]`` and ``pyarrow``).
"""

from __future__ import annotations

from ._config import BatchConfig
from ._run import RECORDING_SUFFIXES, BatchSummary, find_inputs, run
from ._tables import SCHEMAS, TABLES
from ._work import FileResult, process_file

__all__ = [
    "RECORDING_SUFFIXES",
    "SCHEMAS",
    "TABLES",
    "BatchConfig",
    "BatchSummary",
    "FileResult",
    "find_inputs",
    "process_file",
    "run",
]
