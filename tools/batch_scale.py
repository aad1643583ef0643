"""`primimit batch` against its goals (issue 25), on the shared MSRC-12 takes replicated.

The 48 takes are linked (never copied: the data is research-use only) ``--files`` times
in all, under distinct names, into a temporary folder, with each take's ``.tagstream``
beside it. Then, each from an empty results folder:

1. a plain loop in this process: `process_file` and the same `ResultStore.write` per file;
2. `primimit.batch.run` on a local cluster of 1 worker, then of 2 workers (the cluster's
   start included in the wall time; ``--repeat`` alternates them again), and of 1 worker
   of 2 threads (how workers' threads compare with processes);

and reports the speed-up of 2 workers over 1 (goal >= 1.8), the overhead of 1 worker
over the loop (goal <= 10 %; also in CPU seconds, driver and workers together, which the
machine's other load moves less than wall time), each worker's peak resident memory
(``ru_maxrss``, goal < 1 GiB), whether every replica's segments are bit-identical to
``primimit classify TAKE --json`` (run in this process through `primimit.cli.main`), and
the load average around each run.
Run: ``python tools/batch_scale.py [--files 1000] [--repeat 1] [--json out.json]``.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import resource
import tempfile
import time
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq

from primimit.batch import BatchConfig, process_file, run
from primimit.batch._store import ResultStore
from primimit.cli import main as cli_main

DEFAULT_DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "msrc12"
SEGMENT_FIELDS = ("start", "end", "first_frame", "last_frame", "index", "name", "kind", "weight")


def replicate(data: Path, folder: Path, n_files: int) -> list[Path]:
    takes = sorted((data / "data").glob("*.csv"))
    paths = []
    for i in range(n_files):
        take = takes[i % len(takes)]
        link = folder / f"r{i:04d}_{take.name}"
        link.symlink_to(take)
        (folder / f"r{i:04d}_{take.stem}.tagstream").symlink_to(take.with_suffix(".tagstream"))
        paths.append(link)
    return paths


def _cpu_s(who: int) -> float:
    usage = resource.getrusage(who)
    return usage.ru_utime + usage.ru_stime


def plain_loop(paths: list[Path], out: Path) -> dict[str, Any]:
    config = BatchConfig()
    settings = config.settings_hash()
    store = ResultStore(out)
    load = os.getloadavg()[0]
    cpu = _cpu_s(resource.RUSAGE_SELF)
    started = time.perf_counter()
    frames = 0
    for path in paths:
        result = process_file(path, config, settings_sha256=settings)
        store.write(result)
        frames += result.n_frames
    wall = time.perf_counter() - started
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return {
        "wall_s": wall,
        "cpu_s": _cpu_s(resource.RUSAGE_SELF) - cpu,
        "frames": frames,
        "load_before": load,
        "load_after": os.getloadavg()[0],
        "peak_mib": peak,
    }


def _peak_rss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def on_dask(paths: list[Path], out: Path, workers: int, threads: int = 1) -> dict[str, Any]:
    clients: list[Any] = []
    peaks: dict[str, float] = {}
    up: list[float] = []

    def connected(client: Any) -> None:
        clients.append(client)
        up.append(time.perf_counter())

    def progress(message: str, done: int, total: int) -> None:
        if done == total:  # the workers are still up: ask each for its peak
            peaks.update(clients[0].run(_peak_rss_mib))

    load = os.getloadavg()[0]
    cpu = _cpu_s(resource.RUSAGE_SELF), _cpu_s(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    summary = run(
        paths,
        out,
        config=BatchConfig(workers=workers, threads_per_worker=threads, force=True),
        progress=progress,
        on_client=connected,
    )
    wall = time.perf_counter() - started
    # the workers are this process's children, counted once the cluster has reaped them
    driver_cpu = _cpu_s(resource.RUSAGE_SELF) - cpu[0]
    workers_cpu = _cpu_s(resource.RUSAGE_CHILDREN) - cpu[1]
    assert summary.n_failed == 0, summary.failures
    return {
        "workers": workers,
        "threads_per_worker": threads,
        "wall_s": wall,
        "cluster_start_s": up[0] - started,
        "driver_cpu_s": driver_cpu,
        "workers_cpu_s": workers_cpu,
        "frames": summary.n_frames,
        "load_before": load,
        "load_after": os.getloadavg()[0],
        "worker_peak_mib": sorted(peaks.values()),
    }


def identical(paths: list[Path], out: Path, scratch: Path) -> dict[str, Any]:
    """Every replica's segments against ``primimit classify`` of its take."""
    files = {r["file_id"]: r["path"] for r in pq.read_table(out / "files").to_pylist()}
    rows: dict[str, list[tuple[Any, ...]]] = {}
    for s in pq.read_table(out / "segments").to_pylist():
        key = (s["arm"], s["primitive_arm"], *(s[f] for f in SEGMENT_FIELDS))
        rows.setdefault(files[s["file_id"]], []).append(key)
    single: dict[str, list[tuple[Any, ...]]] = {}
    mismatched = []
    for path in paths:
        take = os.path.realpath(path)
        if take not in single:
            target = scratch / "one.json"
            with contextlib.redirect_stdout(io.StringIO()):  # its table is not wanted here
                assert cli_main(["classify", take, "--json", str(target), "--quiet"]) == 0
            doc = json.loads(target.read_text())
            single[take] = [
                (arm, s["arm"], *(s[f] for f in SEGMENT_FIELDS))
                for arm, c in doc["streams"].items()
                for s in c["valid"]
            ]
        if rows.get(str(path), []) != single[take]:
            mismatched.append(str(path))
    n_segments = sum(len(v) for v in rows.values())
    return {"files": len(paths), "segments": n_segments, "mismatched": mismatched}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--data", type=Path, default=DEFAULT_DATA)
    parser.add_argument("--files", type=int, default=1000)
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    report: dict[str, Any] = {"files": args.files, "cpu": os.cpu_count()}
    with tempfile.TemporaryDirectory(prefix="batch_scale_") as tmp:
        root = Path(tmp)
        (root / "in").mkdir()
        paths = replicate(args.data, root / "in", args.files)
        report["loop"] = plain_loop(paths, root / "loop")
        print("loop", report["loop"], flush=True)
        runs: list[dict[str, Any]] = []
        for i in range(args.repeat):
            for workers in (1, 2) if i % 2 == 0 else (2, 1):
                runs.append(on_dask(paths, root / f"dask{workers}", workers))
                print("dask", runs[-1], flush=True)
        report["dask"] = runs
        # the threads a worker could use instead of a second process (the GIL decides)
        report["threads"] = on_dask(paths, root / "threads", 1, threads=2)
        print("dask", report["threads"], flush=True)
        report["identical"] = identical(paths, root / "dask2", root)
    one = min(r["wall_s"] for r in runs if r["workers"] == 1)
    two = min(r["wall_s"] for r in runs if r["workers"] == 2)
    frames = report["loop"]["frames"]
    peak = max(p for r in [*runs, report["threads"]] for p in r["worker_peak_mib"])
    report["figures"] = {
        "frames": frames,
        "loop_s": report["loop"]["wall_s"],
        "one_worker_s": one,
        "two_workers_s": two,
        "one_worker_two_threads_s": report["threads"]["wall_s"],
        "speedup": one / two,
        "overhead": one / report["loop"]["wall_s"] - 1.0,
        "cpu_overhead": min(
            (r["driver_cpu_s"] + r["workers_cpu_s"]) / report["loop"]["cpu_s"] - 1.0
            for r in runs
            if r["workers"] == 1
        ),
        "worker_peak_mib": peak,
        "bit_identical": not report["identical"]["mismatched"],
    }
    f = report["figures"]
    print(
        f"{args.files} files, {frames:,} frames: loop {f['loop_s']:.1f} s, 1 worker "
        f"{one:.1f} s, 2 workers {two:.1f} s, 1 worker of 2 threads "
        f"{report['threads']['wall_s']:.1f} s; speed-up {f['speedup']:.2f}x (goal >= 1.8), "
        f"overhead {100 * f['overhead']:+.1f} % (goal <= 10 %; in CPU time "
        f"{100 * f['cpu_overhead']:+.1f} %), worker peak {peak:.0f} MiB "
        f"(goal < 1024), segments of {report['identical']['files']} files "
        f"({report['identical']['segments']:,}) bit-identical to `primimit classify`: "
        f"{f['bit_identical']}"
    )
    if args.json:
        args.json.write_text(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
