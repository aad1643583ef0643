"""The report's tables: per motion, per stream and the noise sweep, as header and rows.

:mod:`primimit.report` lays them out as HTML and Markdown. Every RMS column names its
unit, the synthetic performer's pixels.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..evaluation.experiment import ExperimentResults

__all__ = ["fmt", "markdown", "motion_rows", "stream_rows", "sweep_rows"]


def fmt(value: float, digits: int = 2) -> str:
    """``value`` to ``digits`` decimals, or "n/a" when it is not finite."""
    return "n/a" if not np.isfinite(value) else f"{value:.{digits}f}"


def _rms_header(modes: Sequence[str], levels: Sequence[float]) -> list[str]:
    """The RMS columns' headers, each with its unit: the synthetic performer's pixels."""
    return (
        [f"RMS {m} (px)" for m in modes]
        + [f"RMS d={d:g} (px)" for d in levels]
        + [f"seg. RMS {m} (px)" for m in modes]
    )


def motion_rows(results: ExperimentResults) -> tuple[list[str], list[list[str]]]:
    """Per motion: frames, validity over both arms, and the RMS columns (mean of the arms)."""
    levels = [float(d) for d in results.parameters.get("distortion_levels", [])]
    header = ["motion", "frames", "valid L/R", "TP", "FP", "FN", "precision", "recall", "F1"]
    header += _rms_header(results.modes, levels)
    rows = []
    for m in results.motions:
        v = m.validity
        valid = "/".join(str(len(m.streams[a].valid)) for a in sorted(m.streams))
        row = [m.name, str(m.n_frames), valid, str(v.true_positives), str(v.false_positives)]
        row += [str(v.false_negatives), fmt(v.precision), fmt(v.recall), fmt(v.f1)]
        row += [fmt(m.mean("reconstruction_rms", mode), 1) for mode in results.modes]
        row += [fmt(m.mean("distortion_rms", d), 1) for d in levels]
        row += [fmt(m.mean("segment_rms", mode), 1) for mode in results.modes]
        rows.append(row)
    return header, rows


def stream_rows(results: ExperimentResults) -> tuple[list[str], list[list[str]]]:
    """Per motion and arm: filled frames, segments, validity and the RMS columns."""
    levels = [float(d) for d in results.parameters.get("distortion_levels", [])]
    header = ["motion", "arm", "filled (frames)", "U", "W", "TP", "FP", "FN"]
    header += _rms_header(results.modes, levels)
    rows = []
    for m in results.motions:
        for arm in sorted(m.streams):
            s = m.streams[arm]
            v = s.validity
            row = [m.name, arm, str(s.n_filled), str(s.n_segments), str(len(s.valid))]
            row += [str(v.true_positives), str(v.false_positives), str(v.false_negatives)]
            row += [fmt(s.reconstruction_rms.get(k, np.nan), 1) for k in results.modes]
            row += [fmt(s.distortion_rms.get(d, np.nan), 1) for d in levels]
            row += [fmt(s.segment_rms.get(k, np.nan), 1) for k in results.modes]
            rows.append(row)
    return header, rows


def sweep_rows(results: ExperimentResults) -> tuple[list[str], list[list[str]]]:
    """Per noise level d: each metric's mean and sample standard deviation over seeds."""
    sweep = results.sweep
    metrics = list(sweep.metric_names)
    rows = []
    for lv in sweep.levels:
        cells = [f"{lv.level:g}"]
        for metric in metrics:
            digits = 3 if metric in ("precision", "recall", "f1") else 1
            cells.append(f"{fmt(lv.mean(metric), digits)} ± {fmt(lv.std(metric), digits)}")
        rows.append(cells)
    labels = {
        "true_positives": "TP",
        "false_positives": "FP",
        "false_negatives": "FN",
        "n_valid": "valid",
        "f1": "F1",
    }

    def label(metric: str) -> str:
        if ":" in metric:
            what, mode = metric.split(":", 1)
            return f"{'RMS' if what == 'reconstruction_rms' else 'seg. RMS'} {mode} (px)"
        return labels.get(metric, metric)

    return ["d (px)", *[label(m) for m in metrics]], rows


def markdown(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A Markdown table of ``header`` and ``rows``."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)
