"""Every tunable of a batch run, in one typed configuration."""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import asdict, dataclass
from pathlib import Path

from .._common.fileio import open_regular
from .._common.limits import FILE_BYTES
from ..classification import DEFAULT_MODE, DEFAULT_THRESHOLD, MODES
from ..errors import ParameterError
from ..reconstruction import ANCHORS, IMITATE_BLEND
from ..robot.actuation import ENGINES

__all__ = ["BatchConfig"]


def _cores() -> int:
    # the cores this process may run on, not the machine's: a container or `taskset` limits it
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # not on Linux
        return max(os.cpu_count() or 1, 1)


@dataclass(frozen=True, slots=True)
class BatchConfig:
    """How `primimit.batch.run` processes a corpus; every field has a default.

    The fields marked *result* decide what is computed and go into each file's settings
    hash, so changing one redoes the files on the next run; the others only decide how
    the work is spread and shown, never what it gives.

    Attributes
    ----------
    classifier : str, optional
        *Result.* The classifier (``primimit.classify``'s ``mode``); None (the default)
        means whatever ``classify`` defaults to (``classification.DEFAULT_MODE``), so a
        batch classifies as ``primimit classify FILE`` does without ``--classifier``.
    threshold : float, default DEFAULT_THRESHOLD
        *Result.* The validation fraction ``a`` (Eq. 6), as ``--threshold``.
    arms : {"all", "same"}, default "all"
        *Result.* Compare each hand with all descriptions or its own arm's, as ``--arms``.
    primitives : str, optional
        *Result.* A primitive-set JSON file; None: the shipped set. Its content, not its
        name, goes into the settings hash.
    format : str, optional
        *Result.* Every file's format (default: guessed per file, as the commands do).
    projection : {"frontal", "3d"}, optional
        *Result.* How 3D recordings become end-points; None: ``"3d"`` for a 3D primitive
        set, else ``"frontal"`` (as the commands do).
    reconstruction : {"scaled", "basic"}, default "scaled"
        *Result.* The reconstruction whose RMS the tables give (Eq. 7, or the basic one).
    blend : int, default IMITATE_BLEND
        *Result.* The scaled reconstruction's junction blending, frames (``imitate``'s).
    anchor : {"start", "best"}, default "start"
        *Result.* Where a paper-mode segment's description is laid (``--anchor``).
    imitate : bool, default False
        *Result.* Also drive the simulated torso with each reconstruction (the
        ``imitations`` table); seconds per minute of motion.
    engine : {"rapier", "articulated"}, default "rapier"
        *Result.* The torso's physics engine when imitating.
    evaluate : bool, default False
        *Result.* Also measure each classification against the file's own labels: a
        synthetic motion's truth segments (``evaluations``) and a recording's time tags
        such as MSRC-12 action points (``events``).
    workers : int, optional
        Worker processes of the local cluster; None: one per core this process may use.
        Processes rather than threads because reading and cleaning a file is Python
        holding the GIL (about 90 % of a MSRC-12 take's time, benches/README.md).
    threads_per_worker : int, default 1
        Dask threads per worker process (tasks one worker runs at once).
    rust_threads : int, default 1
        Threads of the Rust kernels inside each task (``RAYON_NUM_THREADS`` of the local
        workers); 1, since the workers already keep every core busy with one file each.
    memory_limit : str, default "auto"
        Each local worker's memory limit (Dask's ``memory_limit``: ``"auto"`` shares the
        machine's memory among the workers, or e.g. ``"1GiB"``).
    scheduler : str, optional
        The address of an existing Dask scheduler (``tcp://host:8786``); None: start a
        local cluster. Its workers must import primimit and read the input paths.
    dashboard : bool, default False
        Serve the local cluster's Dask dashboard (needs ``bokeh``) and report its address.
    store_on_workers : bool, default True
        Each worker writes its files' tables into the results folder itself, in parallel
        (the folder must be one the workers can write: the local cluster's is); False:
        the workers send the tables to this process, which writes them all.
    task_bytes : int, default 8 MiB
        How much input one Dask task takes: files are grouped, in input order, into tasks
        of about this many bytes (a larger file is a task alone), and tasks shrink toward
        the end of the corpus so that the workers finish together. Several files per task
        spread Dask's own cost per task (its scheduling, messages and bookkeeping) over
        them; a worker killed mid-task costs the task's files that were not yet stored.
    force : bool, default False
        Redo every file, even those whose results are complete for these settings.
    allowed_failures : int, default 3
        How many worker processes a task may take down (killed, out of memory) before its
        file is recorded as failed with ``KilledWorker`` (Dask's
        ``distributed.scheduler.allowed-failures``, local cluster only); until then the
        task runs again on another worker.
    """

    classifier: str | None = None
    threshold: float = DEFAULT_THRESHOLD
    arms: str = "all"
    primitives: str | None = None
    format: str | None = None
    projection: str | None = None
    reconstruction: str = "scaled"
    blend: int = IMITATE_BLEND
    anchor: str = "start"
    imitate: bool = False
    engine: str = "rapier"
    evaluate: bool = False
    workers: int | None = None
    threads_per_worker: int = 1
    rust_threads: int = 1
    memory_limit: str = "auto"
    scheduler: str | None = None
    dashboard: bool = False
    store_on_workers: bool = True
    task_bytes: int = 8 << 20
    force: bool = False
    allowed_failures: int = 3

    def __post_init__(self) -> None:
        choices = {
            "classifier": (self.classifier, (None, *MODES)),
            "arms": (self.arms, ("all", "same")),
            "projection": (self.projection, (None, "frontal", "3d")),
            "reconstruction": (self.reconstruction, ("scaled", "basic")),
            "anchor": (self.anchor, ANCHORS),
            "engine": (self.engine, ENGINES),
        }
        for name, (value, allowed) in choices.items():
            if value not in allowed:
                shown = ", ".join(repr(a) for a in allowed)
                raise ParameterError(f"{name}: expected one of {shown}, got {value!r}")
        if not 0.0 < self.threshold <= 1.0:
            raise ParameterError(f"threshold: expected 0 < threshold <= 1, got {self.threshold}")
        counts = {
            "blend": (self.blend, 0),
            "threads_per_worker": (self.threads_per_worker, 1),
            "rust_threads": (self.rust_threads, 1),
            "allowed_failures": (self.allowed_failures, 0),
            "task_bytes": (self.task_bytes, 1),
            "workers": (1 if self.workers is None else self.workers, 1),
        }
        for name, (count, least) in counts.items():
            if isinstance(count, bool) or not isinstance(count, int) or count < least:
                raise ParameterError(f"{name}: expected an integer >= {least}, got {count!r}")

    @property
    def mode(self) -> str:
        """The classifier the files are classified with (``classifier`` resolved)."""
        return DEFAULT_MODE if self.classifier is None else self.classifier

    @property
    def n_workers(self) -> int:
        """The local cluster's worker processes (``workers`` resolved)."""
        return _cores() if self.workers is None else self.workers

    def settings_hash(self) -> str:
        """SHA-256 of the result fields, the primitive set's content and primimit's version.

        Two runs whose files have the same content and the same settings hash give the
        same results, so a rerun skips them.
        """
        from .. import __version__

        result = {
            name: value
            for name, value in asdict(self).items()
            if name in _RESULT_FIELDS and name != "primitives"
        }
        result["classifier"] = self.mode
        result["primitives"] = (
            None if self.primitives is None else file_sha256(Path(self.primitives))
        )
        result["primimit"] = __version__
        text = json.dumps(result, sort_keys=True)
        return hashlib.sha256(text.encode("utf-8")).hexdigest()


_RESULT_FIELDS = (
    "classifier",
    "threshold",
    "arms",
    "primitives",
    "format",
    "projection",
    "reconstruction",
    "blend",
    "anchor",
    "imitate",
    "engine",
    "evaluate",
)


def file_sha256(path: Path) -> str:
    """SHA-256 of a regular file's bytes, read in blocks (hex).

    Raises
    ------
    TrackingFormatError
        The path is not a regular file of at most ``_limits.FILE_BYTES``, or cannot be read.
    """
    digest = hashlib.sha256()
    with open_regular(path, max_bytes=FILE_BYTES) as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()
