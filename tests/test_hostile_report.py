"""Issue 22, item 3: a results file cannot inject script into the report or write outside it.

A test motion named ``"><script>alert(1)</script><x y="`` went unescaped into a figure's
``id`` (a live script in ``report.html``), and with ``embed=False`` a name like
``a/../../../../ESCAPED`` became a path that wrote a PNG outside the output folder.
"""

from __future__ import annotations

from html.parser import HTMLParser
from pathlib import Path

import pytest

pytest.importorskip("matplotlib")

from primimit.experiment import ExperimentResults, paper_experiment
from primimit.report import write_report

EVIL = ['"><script>alert(1)</script><x y="', "a/../../../../ESCAPED", "recon-x", "x"]


class _Tags(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.tags: list[str] = []
        self.ids: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append(tag)
        self.ids += [v or "" for k, v in attrs if k == "id"]


@pytest.fixture(scope="module")
def hostile(tmp_path_factory: pytest.TempPathFactory) -> ExperimentResults:
    results = paper_experiment(
        motions=("arm_waves",), sweep_levels=(0.0,), sweep_seeds=1, keep_traces=False
    )
    doc = results.to_dict(traces=False)
    # Four test motions with hostile names, two of which slug alike ("x" twice).
    doc["tests"] = [{**doc["tests"][0], "name": name} for name in [*EVIL, "x"]]
    return ExperimentResults.from_dict(doc)


@pytest.mark.parametrize("embed", [True, False])
def test_names_from_a_results_file_are_escaped_and_kept_inside(
    hostile: ExperimentResults, tmp_path: Path, embed: bool
) -> None:
    out = tmp_path / "deep" / "er" / "out"
    page = write_report(hostile, out, embed=embed, dpi=20)
    parser = _Tags()
    parser.feed(page.read_text(encoding="utf-8"))
    assert "script" not in parser.tags and "x" not in parser.tags
    assert len(parser.ids) == len(set(parser.ids)), "two figures share an id"
    written = sorted(p for p in tmp_path.rglob("*") if p.is_file())
    assert all(out in p.parents for p in written), [str(p) for p in written]
    if not embed:
        pngs = [p for p in written if p.suffix == ".png" and p.name.startswith("recon-")]
        assert len(pngs) == len(hostile.motions)  # one per motion, none overwritten
