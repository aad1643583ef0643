"""The corpus report: one self-contained HTML page summarising a batch's results folder.

``primimit report RESULTS_DIR`` writes it. It reads the ``files`` and ``segments`` tables
(and ``events`` if the batch evaluated), keeps the segments whose ``result_key`` is their
file's committed one (a rerun stopped midway may leave newer segments beside an older
``files`` row), and shows: the corpus in numbers, kinds per file, kinds per label where
the files carry labels (an MSRC-12 take's gesture), the distributions of segment durations
and reconstruction RMS per kind, and every failure. Figures are PNG in ``data:`` URIs, so
the page needs no other file and no network.
"""

from __future__ import annotations

import base64
import html
from collections import Counter, defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._common.fileio import write_atomic
from ..errors import ParameterError
from ._canvas import figure, png
from ._html import _CSS, _html_table

__all__ = ["write_corpus_report"]

_DPI = 90


def _table(root: Path, name: str) -> list[dict[str, Any]]:
    # pyarrow comes with the batch extra, which wrote the results: imported here, not when
    # primimit is
    import pyarrow.parquet as pq

    folder = root / name
    if not folder.is_dir() or not any(folder.glob("*.parquet")):
        return []
    rows: list[dict[str, Any]] = pq.read_table(folder).to_pylist()
    return rows


def _image(fig: Any, alt: str) -> str:
    data = base64.b64encode(png(fig, _DPI)).decode("ascii")
    return f'<img src="data:image/png;base64,{data}" alt="{html.escape(alt)}">'


def _histograms(segments: Sequence[dict[str, Any]], field: str, label: str) -> str:
    """Per kind, a histogram of ``field`` (one panel per unit for RMS: px and metres differ)."""
    groups: dict[str, dict[str, list[float]]] = defaultdict(lambda: defaultdict(list))
    for s in segments:
        value = s[field]
        if value is not None and np.isfinite(value):
            unit = "s" if field == "duration_s" else str(s["units"])
            groups[unit][str(s["kind"])].append(float(value))
    if not groups:
        return "<p>No segments.</p>"
    fig, axes = figure(6.0 * len(groups), 3.2, 1, len(groups))
    for ax, (unit, kinds) in zip(axes[0], sorted(groups.items()), strict=True):
        values = np.concatenate([np.asarray(v) for v in kinds.values()])
        edges = np.histogram_bin_edges(values, bins=30)
        for kind, v in sorted(kinds.items()):
            ax.hist(v, bins=edges, histtype="step", linewidth=1.5, label=f"{kind} ({len(v)})")
        ax.set_xlabel(f"{label} ({unit})")
        ax.set_ylabel("segments")
        ax.legend(fontsize=8)
    return _image(fig, f"{label} per kind")


def _kind_rows(
    counts: dict[str, Counter[str]], kinds: Sequence[str], first: str
) -> tuple[list[str], list[list[str]]]:
    header = [first, *kinds, "all"]
    rows = [
        [name, *(str(c.get(k, 0)) for k in kinds), str(sum(c.values()))]
        for name, c in sorted(counts.items())
    ]
    return header, rows


def _label(row: dict[str, Any]) -> str | None:
    labels = row.get("labels") or []
    return str(labels[0]) if len(labels) == 1 else None


def write_corpus_report(results: Path, out_dir: Path) -> Path:
    """Write ``report.html`` for the batch results in ``results`` into ``out_dir``.

    Returns
    -------
    Path
        The page.

    Raises
    ------
    ParameterError
        ``results`` holds no ``files`` table (it is not a batch's results folder).
    """
    files = _table(results, "files")
    if not files:
        raise ParameterError(
            f"results: expected a `primimit batch` results folder (with files/*.parquet), "
            f"got none: {results}"
        )
    committed = {(f["file_id"], f["result_key"]): f for f in files if f["status"] == "ok"}
    segments = [
        s for s in _table(results, "segments") if (s["file_id"], s["result_key"]) in committed
    ]
    kinds = sorted({str(s["kind"]) for s in segments})
    per_file: dict[str, Counter[str]] = defaultdict(Counter)
    per_label: dict[str, Counter[str]] = defaultdict(Counter)
    for s in segments:
        f = committed[(s["file_id"], s["result_key"])]
        per_file[Path(f["path"]).name + f" ({s['file_id'][:6]})"][str(s["kind"])] += 1
        label = _label(f)
        if label is not None:
            per_label[label][str(s["kind"])] += 1
    events = [e for e in _table(results, "events") if (e["file_id"], e["result_key"]) in committed]
    body = [_overview(files, segments)]
    if per_label:
        body.append("<h2>Kinds per label</h2><p>Valid segments of the files carrying one label.")
        body.append(_html_table(*_kind_rows(per_label, kinds, "label")))
    if events:
        tagged: dict[str, Counter[str]] = defaultdict(Counter)
        for e in events:
            tagged[str(e["label"])][str(e["kind"])] += 1
        body.append(
            "<h2>Kinds at the time tags</h2><p>Per label, the kind covering each tag on each "
            "hand (<code>--evaluate</code>; <i>none</i>: no valid segment there).</p>"
        )
        found = sorted({k for c in tagged.values() for k in c})
        body.append(_html_table(*_kind_rows(tagged, found, "label")))
    body.append("<h2>Segment durations</h2>")
    body.append(_histograms(segments, "duration_s", "duration"))
    body.append("<h2>Reconstruction RMS per segment</h2><p>In each file's units.</p>")
    body.append(_histograms(segments, "rms", "RMS"))
    body.append(_failures(files))
    body.append("<h2>Kinds per file</h2>")
    body.append(_html_table(*_kind_rows(per_file, kinds, "file")))
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>primimit: corpus report</title>
<style>{_CSS}</style></head><body>
<h1>primimit: corpus report</h1>
{"".join(body)}
</body></html>
"""
    out_dir.mkdir(parents=True, exist_ok=True)
    return write_atomic(out_dir / "report.html", page)


def _overview(files: Sequence[dict[str, Any]], segments: Sequence[dict[str, Any]]) -> str:
    ok = [f for f in files if f["status"] == "ok"]
    frames = sum(int(f["n_frames"] or 0) for f in ok)
    seconds = sum(int(f["n_frames"] or 0) / float(f["fps"]) for f in ok if f["fps"])
    compute = sum(float(f["total_s"] or 0.0) for f in files)
    rows = [
        ["files", str(len(files))],
        ["classified", str(len(ok))],
        ["failed", str(len(files) - len(ok))],
        ["frames", f"{frames:,}"],
        ["motion", f"{seconds / 60:.1f} min"],
        ["valid segments", f"{len(segments):,}"],
        ["classifier", ", ".join(sorted({str(f["classifier"]) for f in files}))],
        ["formats", ", ".join(sorted({str(f["format"]) for f in ok}))],
        ["task time (sum)", f"{compute:.1f} s"],
    ]
    counts = Counter(str(s["kind"]) for s in segments)
    if counts:
        fig, axes = figure(5.0, 2.8)
        names = sorted(counts)
        axes[0, 0].bar(names, [counts[n] for n in names], color="#4a7ab5")
        axes[0, 0].set_ylabel("valid segments")
        chart = _image(fig, "valid segments per kind")
    else:
        chart = "<p>No valid segments.</p>"
    return f"<h2>The corpus</h2>{_html_table(['', ''], rows)}{chart}"


def _failures(files: Sequence[dict[str, Any]]) -> str:
    failed = [f for f in files if f["status"] != "ok"]
    if not failed:
        return "<h2>Failures</h2><p>None.</p>"
    kinds = Counter(str(f["error_type"]) for f in failed)
    summary = ", ".join(f"{k} {n}" for k, n in kinds.most_common())
    rows = [[str(f["path"]), str(f["error_type"]), str(f["error"])] for f in failed]
    return (
        f"<h2>Failures</h2><p>{len(failed)} files: {html.escape(summary)}.</p>"
        f"{_html_table(['file', 'error', 'message'], rows)}"
    )
