"""A self-contained HTML report of the paper's experiment (figures, tables, numbers).

:func:`write_report` takes the :class:`~primimit.experiment.ExperimentResults` of
:func:`primimit.experiment.paper_experiment` (or loaded from its JSON) and writes, into one
folder:

- ``report.html``: every figure (PNG, embedded as base64 by default, so the one file can
  be mailed or opened offline; no network is needed to view it) and every table, the
  parameters and seed, the package version, and what did not run and why;
- ``results.json``: every number (``ExperimentResults.save``);
- ``figures/*.png`` when ``embed=False`` (the HTML then links them by relative path).

Library code never prints: long steps call ``progress(message, done, total)``.
This module assembles the page (tables, checks, HTML); the figures are drawn in
``primimit.report._figures``.
:func:`summary_markdown` gives the tables as Markdown (for docs), and
:func:`expectations` checks the paper's three claims against the numbers.

Examples
--------
>>> import tempfile
>>> from primimit.experiment import paper_experiment
>>> from primimit.report import write_report
>>> results = paper_experiment(motions=("throwing",), sweep_levels=(0.0, 9.0), sweep_seeds=2)
>>> with tempfile.TemporaryDirectory() as folder:
...     path = write_report(results, folder)
...     path.name, (path.parent / "results.json").exists()
('report.html', True)
"""

from __future__ import annotations

import base64
import html
import os
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from .._common.fileio import write_atomic
from ..errors import ParameterError
from ..evaluation.experiment import ExperimentResults, MotionResult
from ._canvas import Shown, png
from ._figures import _animated_motion, _figures, _torso_animation
from ._tables import fmt, markdown, motion_rows, stream_rows, sweep_rows

__all__ = ["Check", "expectations", "summary_markdown", "write_report"]

Progress = Callable[[str, int, int], None]


@dataclass(frozen=True, slots=True)
class Check:
    """One of the paper's expectations checked against the numbers.

    Attributes
    ----------
    claim : str
        What is checked: a result of the paper's Section 6, as this project reads it.
    met : bool or None
        Whether the numbers meet it; None when it could not be measured.
    detail : str
        The numbers behind the verdict.
    paper : str
        What the paper itself says of it, quoted where it can be: whether a "not met" is
        a departure from a result the paper reports or a reading it does not state.
    stated : bool
        Whether the paper states the claim as its result (False: the comparison is the
        paper's, the expectation is this project's reading of it).
    """

    claim: str
    met: bool | None
    detail: str
    paper: str = ""
    stated: bool = True


def expectations(results: ExperimentResults) -> list[Check]:
    """Check the paper's Section 6 expectations against the results.

    1. The reconstruction's whole-motion RMS against the input is below that of the
       ``d = 15`` distortion (per motion, best mode).
    2. Segment precision and recall fall as noise rises (means over seeds are
       non-increasing from each level to the next, within one standard error).
    3. The training motion scores all true positives without noise.

    Parameters
    ----------
    results : ExperimentResults
        From ``paper_experiment``.

    Returns
    -------
    list of Check
    """
    checks = []
    largest = max(results.parameters.get("distortion_levels", [15.0]) or [15.0])
    if results.modes:
        below = []
        for m in results.motions:
            best = min(m.mean("reconstruction_rms", mode) for mode in results.modes)
            below.append((m.name, best, m.mean("distortion_rms", float(largest))))
        n_met = sum(b < d for _, b, d in below)
        detail = "; ".join(f"{n}: {b:.1f} vs {d:.1f} px" for n, b, d in below)
        checks.append(
            Check(
                f"reconstruction RMS below the d={largest:g} distortion's",
                n_met == len(below),
                f"{n_met} of {len(below)} motions (best mode vs distortion): {detail}",
                _PAPER_ON_RMS,
                stated=False,
            )
        )
    else:
        checks.append(
            Check(
                f"reconstruction RMS below the d={largest:g} distortion's",
                None,
                results.notes.get("reconstruction", "reconstruction did not run"),
                _PAPER_ON_RMS,
                stated=False,
            )
        )
    sweep = results.sweep
    for metric in ("precision", "recall"):
        means = sweep.means(metric)
        errors = sweep.stds(metric) / np.sqrt(max(1, len(sweep.levels[0].seeds)))
        rises = [
            (sweep.levels[k].level, sweep.levels[k + 1].level)
            for k in range(len(means) - 1)
            if means[k + 1] > means[k] + errors[k] + errors[k + 1]
        ]
        detail = ", ".join(
            f"d={lv.level:g}: {v:.3f}" for lv, v in zip(sweep.levels, means, strict=True)
        )
        if rises:
            detail += "; rises at " + ", ".join(f"{a:g}->{b:g}" for a, b in rises)
        checks.append(Check(f"{metric} falls as noise rises", not rises, detail, _PAPER_ON_NOISE))
    v = results.training.validity
    checks.append(
        Check(
            "training motion: all true positives without noise",
            v.false_positives == 0 and v.false_negatives == 0,
            f"TP {v.true_positives}, FP {v.false_positives}, FN {v.false_negatives}"
            f" of {v.n_truth} truth segments",
            _PAPER_ON_TRAINING,
        )
    )
    return checks


# What the paper's Section 6 says of each check (its Fig. 9 and 11 are missing here).
_PAPER_ON_RMS = (
    "the paper compares each reconstruction with the d = 5 and d = 15 distortions (Fig. 9)"
    " but states no result; it calls the throwing motion's reconstruction its worst by both"
    ' RMS measures and says reconstructions "are evaluated poorly by distance-based metrics'
    ' due to the difference in scaling". A "not met" here is no departure from a reported'
    " result"
)
_PAPER_ON_NOISE = (
    'the paper: "adding noise gradually removes the ability to return true positives and'
    ' increases the number of false positive" (Fig. 11)'
)
_PAPER_ON_TRAINING = (
    'the paper: "As expected, the training motion returns all true positives because it'
    ' was used for extracting the primitives"'
)


def summary_markdown(results: ExperimentResults) -> str:
    """The report's tables as Markdown: per motion, per stream, the noise sweep, checks.

    Parameters
    ----------
    results : ExperimentResults
        From ``paper_experiment``.

    Returns
    -------
    str
    """
    mark = {True: "met", False: "**not met**", None: "not measured"}
    checks = "\n".join(
        f"- {c.claim}: {mark[c.met]} ({c.detail}); {c.paper}" for c in expectations(results)
    )
    seeds = results.parameters.get("sweep_seeds", [])
    return "\n\n".join(
        [
            "Per motion (RMS in pixels, mean of the two arms):",
            markdown(*motion_rows(results)),
            "Per stream:",
            markdown(*stream_rows(results)),
            f"Noise sweep on the training motion (mean ± sample std over {len(seeds)} seeds;"
            " counts pooled over both arms):",
            markdown(*sweep_rows(results)),
            "The paper's expectations:",
            checks,
        ]
    )


# -- HTML -----------------------------------------------------------------------------------

_CSS = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1320px; color: #222; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; margin-top: 2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; font-size: 0.85em; margin: 0.8em 0; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: right; white-space: nowrap; }
table.params td { text-align: left; }
th { background: #f3f3f3; } td:first-child, th:first-child { text-align: left; }
figure { margin: 1.5em 0; } figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { font-size: 0.9em; color: #444; margin-top: 0.3em; }
.note { background: #fff6e0; border-left: 4px solid #e0a000; padding: 0.5em 1em; }
.met { color: #1a7f37; } .unmet { color: #b42318; font-weight: bold; } .na { color: #777; }
.open { color: #9a6700; font-weight: bold; } .paper { color: #555; font-style: italic; }
"""


def _html_table(header: Sequence[str], rows: Sequence[Sequence[str]], cls: str = "") -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>" for row in rows
    )
    attr = f' class="{cls}"' if cls else ""
    return f"<table{attr}><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def write_report(
    results: ExperimentResults,
    out_dir: str | os.PathLike[str],
    *,
    embed: bool = True,
    dpi: int = 90,
    title: str = "primimit: the paper's experiment",
    progress: Progress | None = None,
) -> Path:
    """Write ``report.html`` and ``results.json`` for an experiment into ``out_dir``.

    Parameters
    ----------
    results : ExperimentResults
        From ``primimit.experiment.paper_experiment`` or ``ExperimentResults.load``.
        Figures of per-frame signals need the traces (``keep_traces=True``); without
        them those figures are left out and the report says so.
    out_dir : path-like
        Output folder, created if missing.
    embed : bool, default True
        Embed the PNGs in the HTML (one self-contained file); otherwise write them to
        ``out_dir/figures/`` and link them.
    dpi : int, default 90
        Resolution of the figures.
    title : str
        Page title.
    progress : callable, optional
        ``progress(message, done, total)`` after each figure.

    Returns
    -------
    Path
        The HTML file.

    Raises
    ------
    ParameterError
        ``results`` is not an ExperimentResults, or a bad ``dpi``.
    PrimimitError
        matplotlib is not installed.
    """
    if not isinstance(results, ExperimentResults):
        raise ParameterError(f"results: expected ExperimentResults, got {type(results).__name__}")
    if isinstance(dpi, bool) or not isinstance(dpi, int) or not 20 <= dpi <= 600:
        raise ParameterError(f"dpi: expected an integer in [20, 600], got {dpi!r}")
    folder = Path(out_dir)
    folder.mkdir(parents=True, exist_ok=True)
    results.save(folder / "results.json")
    traced = results.training.streams and all(
        s.trace is not None for s in results.training.streams.values()
    )
    # Drawing is cheap; rendering to PNG is the slow step, so it is what progress counts.
    planned = list(_figures(results))
    animated = _animated_motion(results)
    total = len(planned) + (animated is not None)
    parts: list[str] = []
    robot_parts: list[str] = []
    for k, shown in enumerate(_unique_keys(planned)):
        data = png(shown.figure, dpi)
        if embed:
            src = "data:image/png;base64," + base64.b64encode(data).decode("ascii")
        else:
            (folder / "figures").mkdir(exist_ok=True)
            write_atomic(folder / "figures" / f"{shown.key}.png", data)
            src = f"figures/{shown.key}.png"
        # Keys are slugs (`slug`), so safe as ids and file names; escaped all the same,
        # as every attribute is.
        (robot_parts if shown.section == "robot" else parts).append(
            f'<figure id="{html.escape(shown.key)}"><h3>{html.escape(shown.title)}</h3>'
            f'<img src="{html.escape(src)}" alt="{html.escape(shown.title)}">'
            f"<figcaption>{html.escape(shown.caption)}</figcaption></figure>"
        )
        if progress is not None:
            progress(f"figure {shown.key}", k + 1, total)
    if animated is not None:
        robot_parts.append(_torso_animation(animated, folder, embed=embed))
        if progress is not None:
            progress("figure torso-animation", total, total)
    page = _page(results, title, parts, robot_parts, bool(traced))
    return write_atomic(folder / "report.html", page)


def _unique_keys(planned: Sequence[Shown]) -> Iterator[Shown]:
    """The figures, each key made unique: two motions of one name must not share a file."""
    used: set[str] = set()
    for shown in planned:
        key, n = shown.key, 1
        while key in used:
            n += 1
            key = f"{shown.key}-{n}"
        used.add(key)
        yield replace(shown, key=key)


def _robot_section(results: ExperimentResults, figures: Sequence[str]) -> str:
    note = html.escape(results.notes.get("robot", "not run"))
    driven = [m for m in results.motions if m.robot is not None]
    if not driven:
        return f'<p class="note">{note}</p>'
    arms = sorted({arm for m in driven if m.robot for arm in m.robot.tracking_rms})
    rows = [
        [m.name, m.robot.source]
        + [fmt(100 * m.robot.tracking_rms.get(arm, np.nan), 2) for arm in arms]
        + [_out_of_reach(m, arm) for arm in arms]
        for m in driven
        if m.robot is not None
    ]
    header = [
        "motion",
        "via-points from",
        *[f"{a} hand RMS (cm)" for a in arms],
        *[f"{a} frames out of reach" for a in arms],
    ]
    # The RMS is against the targets the robot was given, which are the via-points moved
    # to the edge of its reach where they lie beyond it: without the count a hand that
    # never got where the reconstruction asked reads as a good imitation.
    reach = (
        "<p>Hand RMS: the simulated hand against its targets. Via-points beyond the"
        " robot's reach are moved to the edge of its workspace first (out of reach: how"
        " many frames of the motion), so the RMS says how well the controller tracks,"
        " not how much of the reconstruction the robot could follow.</p>"
    )
    return f"<p>{note}</p>{reach}{_html_table(header, rows)}{''.join(figures)}"


def _out_of_reach(m: MotionResult, arm: str) -> str:
    count = None if m.robot is None else m.robot.unreachable_frames.get(arm)
    if count is None:
        return "n/a"
    farthest = None if m.robot is None else m.robot.max_saturation_m.get(arm)
    by = "" if not count or farthest is None else f", by at most {100 * farthest:.1f} cm"
    return f"{count} of {m.n_frames}{by}"


def _page(
    results: ExperimentResults,
    title: str,
    figures: Sequence[str],
    robot_figures: Sequence[str],
    traced: bool,
) -> str:
    checks = []
    for c in expectations(results):
        cls, word = {
            True: ("met", "met"),
            False: ("unmet", "not met"),
            None: ("na", "not measured"),
        }[c.met]
        if c.met is False and not c.stated:
            cls, word = "open", "not met (the paper states no result here)"
        checks.append(
            f'<li><span class="{cls}">{word}</span>: {html.escape(c.claim)}'
            f"<br><small>{html.escape(c.detail)}</small>"
            f'<br><small class="paper">{html.escape(c.paper[:1].upper() + c.paper[1:])}.'
            "</small></li>"
        )
    params = [[str(k), str(v)] for k, v in results.parameters.items()]
    params += [["version", results.version], ["elapsed", f"{results.elapsed_s:.2f} s"]]
    notes = "".join(
        f'<p class="note"><b>{html.escape(k)}</b>: {html.escape(v)}</p>'
        for k, v in results.notes.items()
        if not v.startswith("ran")
    )
    if not traced:
        notes += (
            '<p class="note">The results carry no per-frame traces: figures of signals'
            " and reconstructions are left out.</p>"
        )
    seeds = results.parameters.get("sweep_seeds", [])
    ran = "".join(f"<li>{html.escape(k)}: {html.escape(v)}</li>" for k, v in results.notes.items())
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>{_CSS}</style></head><body>
<h1>{html.escape(title)}</h1>
<p>Jenkins, Matarić and Weber (2000), Section 6, on the synthetic performer's training motion
and six test motions. primimit {html.escape(results.version)}, seed
{html.escape(str(results.parameters.get("seed")))}, classifier
{html.escape(str(results.parameters.get("mode", "paper")))}; every number is in
<a href="results.json">results.json</a>.</p>
{notes}
<h2>The paper's expectations</h2><p>Each line checks one result of the paper's
Section 6 against these numbers, with what the paper itself says under it: "not met" is
where the numbers differ from it; where the paper compares but states no result, the line
says so, and a "not met" there departs from this project's reading, not from the paper.</p>
<ul>{"".join(checks)}</ul>
<h2>Per motion</h2><p>RMS in pixels, mean of the two arms; validity counts over both arms.</p>
{_html_table(*motion_rows(results))}
<h2>Per stream</h2><p>filled: dropped frames filled before classifying; U: segments;
W: valid segments; RMS in pixels.</p>
{_html_table(*stream_rows(results))}
<h2>Noise sweep</h2><p>The training motion distorted at each level d, mean ± sample standard
deviation over {len(seeds)} seeds; counts pooled over both arms.</p>
{_html_table(*sweep_rows(results))}
<h2>Figures</h2>
{"".join(figures)}
<h2>Robot imitation</h2>
{_robot_section(results, robot_figures)}
<h2>Parameters</h2>{_html_table(["parameter", "value"], params, "params")}
<h2>Components</h2><ul>{ran}</ul>
</body></html>
"""
