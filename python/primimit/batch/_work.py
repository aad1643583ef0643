"""One file through the pipeline, as one Dask task: read, clean, attend, classify, reconstruct.

`process_file` is the whole task. It calls the public pipeline the single-file commands call
(`primimit.pipeline.streams_from_file`, `primimit.classify_body` with ``nan="split"``,
`primimit.reconstruct` with ``imitate``'s options), so a file's segments are bit-identical
to ``primimit classify FILE --json``'s. It never raises for a bad file: a primimit error is
the file's result, recorded with its type. It writes nothing; the caller stores the tables.
"""

from __future__ import annotations

import functools
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..classification import Classification, classify_body
from ..errors import PrimimitError
from ..io import guess_format
from ..pipeline import FrameMap, Streams, basic_step, streams_from_file, untracked_runs
from ..primitives import PrimitiveSet
from ._config import BatchConfig, file_sha256
from ._tables import table

__all__ = [
    "FileResult",
    "file_id",
    "needs_retry",
    "process_file",
    "result_key",
]


@dataclass(frozen=True, slots=True)
class FileResult:
    """What one task gives back: the file's rows of each table, ready to store.

    Attributes
    ----------
    file_id : str
        The input path's identity in the results (hex digest of its absolute path).
    path : str
        The input path.
    result_key : str
        Digest of the file's content and the settings; a rerun with the same key skips it.
    status : {"ok", "failed"}
        ``"failed"``: the file raised; ``error_type`` and ``error`` say what.
    error_type : str
        The exception's class name (``TrackingFormatError``), or "".
    n_frames : int
        Frames classified (both hands' streams have as many), 0 on failure.
    tables : dict of str to pyarrow.Table
        The file's rows of each table (``files`` always; ``segments``; ``imitations``,
        ``evaluations`` and ``events`` when asked); empty once ``stored``.
    stored : bool
        The task has stored the tables itself (`_store.process_and_store`).
    error : str
        The exception's message, or "" (also the ``files`` row's ``error``).
    """

    file_id: str
    path: str
    result_key: str
    status: str
    error_type: str
    n_frames: int
    tables: dict[str, Any] = field(default_factory=dict)
    stored: bool = False
    error: str = ""

    @property
    def retry(self) -> bool:
        """Whether a rerun should try the file again (`needs_retry`)."""
        return needs_retry(self.status, self.error_type)


def needs_retry(status: str, error_type: str) -> bool:
    """Whether a file's stored result should be tried again: a failure not of primimit's.

    A primimit error is the file's (a rerun fails the same way); anything else, such as a
    worker killed by the file (``KilledWorker``) or a full disk, may go another way.
    """
    return status == "failed" and error_type not in _PRIMIMIT_ERRORS


def _error_names() -> frozenset[str]:
    from .. import errors

    return frozenset(
        name
        for name in dir(errors)
        if isinstance(getattr(errors, name), type)
        and issubclass(getattr(errors, name), PrimimitError)
    )


_PRIMIMIT_ERRORS = _error_names()


@functools.lru_cache(maxsize=4)
def _primitives(path: str | None) -> PrimitiveSet:
    # once per worker process and set, not once per file
    return PrimitiveSet.default() if path is None else PrimitiveSet.load(path)


def file_id(path: str | os.PathLike[str]) -> str:
    """The identity of an input path in the results: a digest of its absolute path."""
    import hashlib

    # absolute, not resolved: replicas linked to one file are distinct inputs
    absolute = os.fspath(Path(path).absolute())
    return hashlib.sha256(absolute.encode("utf-8", "surrogateescape")).hexdigest()[:24]


def result_key(content_sha256: str, settings_sha256: str) -> str:
    """The key of one file's results: its content's digest and the settings' together."""
    return f"{content_sha256[:32]}{settings_sha256[:32]}"


def process_file(
    path: str | os.PathLike[str], config: BatchConfig, *, settings_sha256: str | None = None
) -> FileResult:
    """Run one file through the pipeline and return its rows of every table.

    Parameters
    ----------
    path : str or path-like
        A tracking or motion file (any format `primimit.read_tracking` reads).
    config : BatchConfig
        The settings.
    settings_sha256 : str, optional
        ``config.settings_hash()``, when the caller has it (the driver computes it once).

    Returns
    -------
    FileResult
        Status ``"ok"``, or ``"failed"`` with the error's type and message (any exception
        but ``KeyboardInterrupt`` and ``SystemExit``: the batch goes on).
    """
    where = os.fspath(path)
    settings = settings_sha256 if settings_sha256 is not None else config.settings_hash()
    ident = file_id(where)
    started, thread = time.perf_counter(), time.thread_time()
    timings: dict[str, float] = {}
    content = ""
    try:
        content = file_sha256(Path(where))
        tables, info = _pipeline(where, config, timings)
        status, error_type, error = "ok", "", ""
    except Exception as exc:  # recorded as the file's result, once, and the batch goes on
        tables, info = {}, {}
        status, error_type, error = "failed", type(exc).__name__, str(exc)
    key = result_key(content, settings)
    timings["total_s"] = time.perf_counter() - started
    # this thread's CPU time: what the file cost, whatever else the machine ran meanwhile
    timings["cpu_s"] = time.thread_time() - thread
    files = {
        "path": where,
        "status": status,
        "error_type": error_type,
        "error": error,
        "content_sha256": content,
        "settings_sha256": settings,
        "classifier": config.mode,
        "worker_pid": os.getpid(),
        **info,
        **timings,
    }
    tables["files"] = [files]
    out = {name: table(name, rows, file_id=ident, result_key=key) for name, rows in tables.items()}
    n_frames = int(info.get("n_frames", 0))
    return FileResult(ident, where, key, status, error_type, n_frames, out, error=error)


def _pipeline(
    path: str, config: BatchConfig, timings: dict[str, float]
) -> tuple[dict[str, list[dict[str, Any]]], dict[str, Any]]:
    from ..evaluation.metrics import rms
    from ..reconstruction import reconstruct

    clock = time.perf_counter()
    primitives = _primitives(config.primitives)
    kind = config.format or guess_format(path)
    projection = config.projection or ("3d" if primitives.n_dims == 3 else "frontal")
    streams = streams_from_file(path, format=kind, projection=projection)
    timings["read_s"], clock = time.perf_counter() - clock, time.perf_counter()
    found = classify_body(
        streams.endpoints,
        primitives,
        threshold=config.threshold,
        arms=config.arms,
        mode=config.mode,
        nan="split",
    )
    timings["classify_s"], clock = time.perf_counter() - clock, time.perf_counter()
    paths = {}
    for arm, c in found.items():
        rebuilt = reconstruct(
            streams.endpoints[arm],
            c,
            primitives,
            mode=config.reconstruction,
            step_length=basic_step(streams),
            blend=config.blend if config.reconstruction == "scaled" else 0,
            anchor=config.anchor,
        )
        # as `primimit imitate`: the reconstruction bridges gaps the cleaning kept
        rebuilt[~np.isfinite(streams.endpoints[arm]).all(axis=1)] = np.nan
        paths[arm] = rebuilt
    timings["reconstruct_s"], clock = time.perf_counter() - clock, time.perf_counter()
    info = _file_info(path, kind, streams, found)
    for arm, rebuilt in paths.items():
        info[f"{arm}_rms"] = rms(streams.endpoints[arm], rebuilt)
    tables = {"segments": _segment_rows(streams, found, paths)}
    if config.imitate:
        from ._imitation import imitation_rows

        tables["imitations"] = imitation_rows(streams, paths, config.engine)
        timings["imitate_s"], clock = time.perf_counter() - clock, time.perf_counter()
    if config.evaluate:
        from ._evaluation import evaluation_rows, event_rows

        tables["evaluations"] = evaluation_rows(streams, found)
        tables["events"] = event_rows(streams, found)
        timings["evaluate_s"] = time.perf_counter() - clock
    return tables, info


def _file_info(
    path: str, kind: str, streams: Streams, found: dict[str, Classification]
) -> dict[str, Any]:
    frames = FrameMap(streams)
    cleaning = streams.cleaning
    info: dict[str, Any] = {
        "format": kind,
        "source": streams.source,
        "units": streams.units,
        "fps": streams.fps,
        "n_rows": frames.n_rows,
        "n_frames": frames.n_frames,
        "n_segments": sum(len(c.valid) for c in found.values()),
        "n_labels": len(streams.truth) + len(streams.annotations),
        "labels": sorted({str(a.label) for a in streams.annotations}),
    }
    for arm, stream in streams.endpoints.items():
        info[f"{arm}_gaps"] = len(untracked_runs(stream))
        info[f"{arm}_endpoint"] = streams.endpoint_joints.get(arm, "")
    if cleaning is not None:
        for name in _CLEANING_COUNTS:
            info[f"cleaning_{name}"] = getattr(cleaning, name)
        info["cleaning_long_gaps"] = len(cleaning.long_gaps)
        info["cleaning_resampled"] = bool(cleaning.resampled)
    return info


_CLEANING_COUNTS = (
    "irregular_steps",
    "untracked_frames",
    "missing_samples",
    "glitches",
    "short_gaps",
    "interpolated_samples",
    "trimmed_leading_frames",
    "trimmed_trailing_frames",
)


def _seconds(streams: Streams, frames: np.ndarray) -> np.ndarray:
    """Stream frames as seconds from the file's first row (the recording's clock if any)."""
    after, before = streams.timestamps_s, streams.input_timestamps_s
    if after is None or before is None or after.size == 0 or before.size == 0:
        return np.asarray(frames / streams.fps, dtype=np.float64)
    return np.asarray(after[np.clip(frames, 0, after.size - 1)] - before[0], dtype=np.float64)


def _segment_rows(
    streams: Streams, found: dict[str, Classification], paths: dict[str, np.ndarray]
) -> list[dict[str, Any]]:
    from ..evaluation.metrics import rms

    frames = FrameMap(streams)
    rows = []
    for arm, c in found.items():
        if not c.valid:
            continue
        first = np.array([s.first_frame for s in c.valid], dtype=np.int64)
        last = np.array([s.last_frame for s in c.valid], dtype=np.int64)
        first_row, last_row = frames.to_rows(first), frames.to_rows(last)
        first_s, last_s = _seconds(streams, first), _seconds(streams, last)
        for i, s in enumerate(c.valid):
            lo, hi = s.first_frame, min(s.last_frame, c.n_frames - 1) + 1
            rows.append(
                {
                    **s.to_dict(),
                    "arm": arm,  # the hand; the segment's own arm is its description's
                    "primitive_arm": s.arm,
                    "first_row": int(first_row[i]),
                    "last_row": int(last_row[i]),
                    "first_s": float(first_s[i]),
                    "last_s": float(last_s[i]),
                    "duration_s": float(last_s[i] - first_s[i]),
                    "rms": rms(streams.endpoints[arm][lo:hi], paths[arm][lo:hi]),
                    "units": streams.units,
                }
            )
    return rows
