"""``primimit batch`` and ``primimit report RESULTS_DIR``, run as a user runs them.

The batch starts its own local cluster here (one worker), so these tests are the slowest
of the batch's; the library's faults are tested in test_batch.py on a shared cluster.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("distributed")
pq = pytest.importorskip("pyarrow.parquet")

from browser import needs_chromium, screenshot  # noqa: E402
from command import interruptible, run_primimit  # noqa: E402
from primimit import synth  # noqa: E402
from test_report import PNG, _check_images, _parse  # noqa: E402


def _corpus(folder: Path, n: int) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    names = synth.TEST_MOTIONS
    paths = [
        synth.test_motion(names[i % len(names)], seed=i).save(folder / f"m{i:02d}.npz")
        for i in range(n)
    ]
    (folder / "corrupt.npz").write_bytes(b"PK not a zip")
    return paths


@pytest.fixture(scope="module")
def batch(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, list[Path]]:
    root = tmp_path_factory.mktemp("batch")
    paths = _corpus(root / "in", 2)
    # the default results folder, primimit-batch, which docs/batch.md's examples read
    done = run_primimit(root, "batch", "in", "--workers", "1", "--evaluate")
    assert done.returncode == 0, done.stderr
    assert "3 files: 3 done (1 failed), 0 already done" in done.stdout
    assert "failed: TrackingFormatError" in done.stdout and "corrupt.npz" in done.stdout
    return root, root / "primimit-batch", paths


def test_batch_segments_are_bit_identical_to_primimit_classify(
    batch: tuple[Path, Path, list[Path]],
) -> None:
    root, out, paths = batch
    files = {Path(r["path"]).name: r for r in pq.read_table(out / "files").to_pylist()}
    segments = pq.read_table(out / "segments").to_pylist()
    for path in paths:
        single = run_primimit(root, "classify", str(path), "--json", "one.json", "--quiet")
        assert single.returncode == 0, single.stderr
        doc = json.loads((root / "one.json").read_text())
        ident = files[path.name]["file_id"]
        mine = [s for s in segments if s["file_id"] == ident]
        expected = [(arm, s) for arm, c in doc["streams"].items() for s in c["valid"]]
        assert len(mine) == len(expected) > 0
        for row, (arm, s) in zip(mine, expected, strict=True):
            assert row["arm"] == arm and row["primitive_arm"] == s["arm"]
            for key in ("start", "end", "first_frame", "last_frame", "index", "name", "kind"):
                assert row[key] == s[key], key
            assert row["weight"] == s["weight"]  # bit for bit: JSON keeps a double exactly


def test_a_second_batch_run_resumes(batch: tuple[Path, Path, list[Path]]) -> None:
    root, _, _ = batch
    again = run_primimit(root, "batch", "in", "--quiet", "--evaluate")
    assert again.returncode == 0, again.stderr
    assert "3 files: 0 done (0 failed), 3 already done" in again.stdout


def test_the_corpus_report_is_one_self_contained_page(
    batch: tuple[Path, Path, list[Path]],
) -> None:
    root, _, _ = batch
    done = run_primimit(root, "report", "primimit-batch", "--out", "rep")
    assert done.returncode == 0, done.stderr
    page = root / "rep" / "report.html"
    assert done.stdout.strip() == f"report: {Path('rep') / 'report.html'}"
    _check_images(page, _parse(page))
    text = page.read_text(encoding="utf-8")
    for heading in ("The corpus", "Segment durations", "Failures", "Kinds per file"):
        assert f"<h2>{heading}</h2>" in text
    assert "TrackingFormatError" in text and "corrupt.npz" in text
    assert list((root / "rep").iterdir()) == [page]


def test_the_docs_read_the_results_with_pandas_polars_and_duckdb(
    batch: tuple[Path, Path, list[Path]], monkeypatch: pytest.MonkeyPatch
) -> None:
    for module in ("pandas", "polars", "duckdb"):
        pytest.importorskip(module)
    root, _, _ = batch
    text = (Path(__file__).resolve().parents[1] / "docs" / "batch.md").read_text()
    blocks = [b for b in re.findall(r"```python\n(.*?)```", text, re.S) if "primimit-batch" in b]
    assert len(blocks) == 3
    monkeypatch.chdir(root)
    for block in blocks:
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            exec(compile(block, "docs/batch.md", "exec"), {})
        assert out.getvalue().strip()
    assert "TrackingFormatError" in out.getvalue()


def test_report_of_a_folder_that_is_no_batch_says_so(tmp_path: Path) -> None:
    (tmp_path / "empty").mkdir()
    done = run_primimit(tmp_path, "report", "empty")
    assert done.returncode == 1
    assert "expected a `primimit batch` results folder" in done.stderr


@needs_chromium
def test_headless_browser_renders_the_corpus_report(
    batch: tuple[Path, Path, list[Path]], tmp_path: Path
) -> None:
    root, _, _ = batch
    assert run_primimit(root, "report", "primimit-batch", "--out", "rep2").returncode == 0
    page = root / "rep2" / "report.html"
    assert screenshot(page, tmp_path / "report.png", height=3000).startswith(PNG)


@pytest.mark.slow
def test_ctrl_c_stops_cleanly_and_the_rerun_does_the_rest(tmp_path: Path) -> None:
    _corpus(tmp_path / "in", 40)
    argv = [sys.executable, "-m", "primimit", "batch", "in", "--out", "out", "--workers", "1"]
    # a terminal's Ctrl-C: SIGINT to the whole process group, workers included
    process = subprocess.Popen(
        argv,
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        preexec_fn=interruptible,
    )
    deadline = time.monotonic() + 60
    while len(list((tmp_path / "out" / "files").glob("*.parquet"))) < 3:
        assert time.monotonic() < deadline and process.poll() is None
        time.sleep(0.05)
    os.killpg(process.pid, signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr
    assert "interrupted" in stderr and "Traceback" not in stderr
    out = tmp_path / "out"
    # every visible part is whole (a worker stopped mid-write leaves at most a hidden
    # .tmp file, which the next run sweeps away)
    assert all(p.name.startswith(".") for p in out.rglob("*.tmp"))
    stored = pq.read_table(out / "files").to_pylist()
    pq.read_table(out / "segments")
    assert 3 <= len(stored) < 41
    rest = run_primimit(tmp_path, "batch", "in", "--out", "out", "--workers", "1", "--quiet")
    assert rest.returncode == 0, rest.stderr
    assert f"{41 - len(stored)} done" in rest.stdout
    assert f"{len(stored)} already done" in rest.stdout
    assert not list(out.rglob("*.tmp"))
