"""The HTML report: every image resolves, offline; results.json beside it.

The demo's speed is a benchmark (``tools/demo_time.py``), never a timed test.
"""

from __future__ import annotations

import base64
import io
import re
from collections.abc import Mapping
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from browser import needs_chromium, screenshot
from primimit import ParameterError
from primimit.experiment import ExperimentResults, paper_experiment
from primimit.report import expectations, summary_markdown, write_report

PNG = b"\x89PNG\r\n\x1a\n"
GIF = b"GIF8"


class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.images: list[str] = []
        self.links: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        values = dict(attrs)
        if tag == "img":
            self.images.append(values.get("src") or "")
        for key in ("href", "src"):
            if values.get(key):
                self.links.append(str(values[key]))


def _parse(path: Path) -> _Links:
    parser = _Links()
    parser.feed(path.read_text(encoding="utf-8"))
    return parser


def _check_images(page: Path, parser: _Links) -> None:
    assert parser.images, "the report has no images"
    for src in parser.images:
        if src.startswith("data:"):
            header, _, payload = src.partition(",")
            assert header in ("data:image/png;base64", "data:image/gif;base64"), header
            data = base64.b64decode(payload, validate=True)
        else:
            target = page.parent / src
            assert target.is_file(), f"broken image link {src}"
            data = target.read_bytes()
        assert data.startswith((PNG, GIF)), src[:40]
        image = pytest.importorskip("PIL.Image")
        with image.open(io.BytesIO(data)) as picture:
            picture.verify()
            assert picture.size[0] > 100 and picture.size[1] > 100
    for link in parser.links:
        assert not link.startswith(("http:", "https:", "//")), f"needs the network: {link}"


@pytest.fixture(scope="module")
def demo(
    tmp_path_factory: pytest.TempPathFactory, paper_results: ExperimentResults
) -> tuple[ExperimentResults, Path]:
    # The demo-equivalent run: the experiment on every motion, then the report.
    return paper_results, write_report(paper_results, tmp_path_factory.mktemp("report"))


def test_every_image_resolves_and_nothing_needs_the_network(
    demo: tuple[ExperimentResults, Path],
) -> None:
    results, page = demo
    parser = _parse(page)
    _check_images(page, parser)
    # Figures: descriptions, responses, Fig. 7, Fig. 11 twice, one per motion, Fig. 9, sweep,
    # plus Fig. 10 when reconstruction ran, and the robot's hand paths and the torso
    # animation when the robot ran.
    robot = any(m.robot is not None for m in results.motions)
    assert len(parser.images) == 7 + len(results.motions) + bool(results.modes) + 2 * robot
    assert "results.json" in parser.links
    assert (page.parent / "results.json").is_file()


def test_the_torso_animation_is_wide_enough_to_read(
    demo: tuple[ExperimentResults, Path],
) -> None:
    # It was 288 px wide: the arms' joints could not be seen to move.
    image = pytest.importorskip("PIL.Image")
    gifs = [src for src in _parse(demo[1]).images if src.startswith("data:image/gif")]
    assert len(gifs) == 1
    data = base64.b64decode(gifs[0].partition(",")[2])
    with image.open(io.BytesIO(data)) as picture:
        assert picture.size[0] >= 600


def test_reconstruction_titles_carry_the_tables_rms(
    demo: tuple[ExperimentResults, Path],
) -> None:
    # Fig. 8 and 12 showed paths without the numbers the tables give for them.
    from primimit.report._figures import _figures

    results, _ = demo
    shown = {s.key: s for s in _figures(results)}
    fig = shown["recon-training"].figure
    rms = results.training.streams["left"].reconstruction_rms
    titles = [ax.get_title() for ax in fig.axes[: 1 + len(results.modes)]]
    assert titles == ["left: input"] + [
        f"left: {mode} (RMS {rms[mode]:.1f} px)" for mode in results.modes
    ]


def test_each_arms_segments_face_its_own_truth(demo: tuple[ExperimentResults, Path]) -> None:
    # Fig. 12 mixed both arms' segments and truth in one panel: the still left hand's 28
    # false positives of the throwing motion looked like the right hand's.
    from primimit.report._figures import _figures

    results, _ = demo
    (throwing,) = [m for m in results.tests if m.name == "throwing"]
    fig = {s.key: s for s in _figures(results)}["recon-throwing"].figure
    per_arm = 2 + len(results.modes)  # the input, each reconstruction, the segments
    assert len(fig.axes) == 2 * per_arm
    for ax, arm in zip(fig.axes[per_arm - 1 :: per_arm], ("left", "right"), strict=True):
        stream = throwing.streams[arm]
        truth = [t for t in throwing.truth if t.arm == arm and t.kind in ("line", "circle", "arc")]
        assert len(ax.lines) == len(stream.valid)
        assert len(ax.patches) == len(truth)
        v = stream.validity
        assert ax.get_title() == (
            f"{arm} end-point: {len(stream.valid)} valid segments, TP {v.true_positives},"
            f" FP {v.false_positives}, FN {v.false_negatives}"
        )


def test_reconstructions_beside_the_input_at_one_scale(
    demo: tuple[ExperimentResults, Path],
) -> None:
    # Autoscaled, throwing's still left hand (3 px RMS) filled its panel as the throwing
    # right hand did. And the scaled reconstruction of its right hand, drawn over the input
    # in one panel, was a tangle in which neither could be read: each path is now in a
    # panel of its own beside the input, every panel at one span, an arm's in one place.
    from primimit.report._figures import _figures

    results, _ = demo
    shown = {s.key: s for s in _figures(results)}["recon-throwing"]
    fig = shown.figure
    fig.canvas.draw()
    per_arm = 2 + len(results.modes)
    rows = [fig.axes[k * per_arm : (k + 1) * per_arm - 1] for k in range(2)]
    spans = {(np.ptp(ax.get_xlim()), np.ptp(ax.get_ylim())) for row in rows for ax in row}
    assert len({(round(x, 6), round(y, 6)) for x, y in spans}) == 1
    for row in rows:
        assert len({ax.get_xlim() for ax in row}) == 1 and len({ax.get_ylim() for ax in row}) == 1
        assert all(ax.yaxis_inverted() for ax in row)
        assert [len(ax.lines) for ax in row] == [1] + [2] * len(results.modes)
    (throwing,) = [m for m in results.tests if m.name == "throwing"]
    trace = throwing.streams["right"].trace
    assert trace is not None
    assert next(iter(spans))[0] >= np.nanmax(np.ptp(trace.trajectory, axis=0))  # it fits
    assert "What to see" in shown.caption and "tangles where they are false" in shown.caption
    v = throwing.streams["right"].validity
    assert f"right TP {v.true_positives}, FP {v.false_positives}" in shown.caption


def test_figures_run_in_the_papers_order(demo: tuple[ExperimentResults, Path]) -> None:
    # They ran 6, 6, 7, 11, 11, 8, 10, 12, 9.
    from primimit.report._figures import _figures

    numbers = [
        int(found.group(1))
        for s in _figures(demo[0])
        if (found := re.match(r"Fig\. (\d+)", s.title)) is not None
    ]
    assert numbers == sorted(numbers)
    assert sorted(set(numbers)) == list(range(6, 13))


def test_captions_say_what_to_read(demo: tuple[ExperimentResults, Path]) -> None:
    # Fig. 6 and 7 were captioned "brighter is a closer match" and "crosses are lines":
    # nothing said what a reader should see in them.
    from primimit.report._figures import _figures

    results, _ = demo
    captions = {s.key: s.caption for s in _figures(results)}
    assert "a dot where each starts" in captions["fig6-descriptions"]
    assert "one bright mark per row" in captions["fig6-responses"]  # seed 0: exact matches
    assert "index in the set" in captions["fig6-responses"]
    assert "the stairs of the training order" in captions["fig7"]
    assert "the spikes are exact matches" in captions["fig7"]
    assert "d = 5, 15" in captions["fig9"] and "FN the truth segments" in captions["fig9"]
    assert "targets" in {s.key: s.title for s in _figures(results)}["robot"]
    other = paper_experiment(seed=1, motions=(), sweep_levels=(0.0,), sweep_seeds=1)
    captions = {s.key: s.caption for s in _figures(other)}
    assert "bright mark" not in captions["fig6-responses"]  # another performance
    assert "exact" not in captions["fig7"]


def test_report_states_parameters_version_and_numbers(
    demo: tuple[ExperimentResults, Path],
) -> None:
    results, page = demo
    text = page.read_text(encoding="utf-8")
    assert f"primimit {results.version}" in text
    for name in ("mode", "threshold", "sweep_seeds", "distortion_levels", "seed"):
        assert f"<td>{name}</td>" in text
    assert f"classifier\n{results.parameters['mode']};" in text
    for m in results.motions:
        assert f"<td>{m.name}</td>" in text
    assert results.notes["robot"] in text
    loaded = ExperimentResults.load(page.parent / "results.json")
    assert loaded.training.validity == results.training.validity


def test_linked_figures_and_a_report_from_loaded_results(
    demo: tuple[ExperimentResults, Path], tmp_path: Path
) -> None:
    loaded = ExperimentResults.load(demo[1].parent / "results.json")
    calls: list[tuple[int, int]] = []
    page = write_report(
        loaded, tmp_path, embed=False, progress=lambda _m, k, n: calls.append((k, n))
    )
    parser = _parse(page)
    _check_images(page, parser)
    assert all(src.startswith("figures/") for src in parser.images)
    assert calls == [(k, len(parser.images)) for k in range(1, len(parser.images) + 1)]


def test_report_without_traces_or_reconstruction(tmp_path: Path) -> None:
    results = paper_experiment(
        motions=("arm_waves",),
        sweep_levels=(0.0, 9.0),
        sweep_seeds=2,
        reconstructor=None,
        keep_traces=False,
    )
    page = write_report(results, tmp_path)
    parser = _parse(page)
    _check_images(page, parser)
    text = page.read_text(encoding="utf-8")
    assert "no per-frame traces" in text
    assert "reconstructor=None" in text
    with pytest.raises(ParameterError, match="results"):
        write_report({"not": "results"}, tmp_path)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="dpi"):
        write_report(results, tmp_path, dpi=5)


def test_a_check_says_what_the_paper_says_of_it(demo: tuple[ExperimentResults, Path]) -> None:
    # The page opened on a red "not met" with no word on whether the paper expects it.
    results, page = demo
    checks = expectations(results)
    assert all(c.paper for c in checks)
    (rms,) = [c for c in checks if c.claim.startswith("reconstruction RMS")]
    assert rms.stated is False and "states no result" in rms.paper
    assert all(c.stated for c in checks if c is not rms)
    text = page.read_text(encoding="utf-8")
    if rms.met is False:
        assert "not met (the paper states no result here)" in text
    assert "As expected, the training motion returns all true positives" in text
    assert "with what the paper itself says under it" in text


def test_table_headers_carry_units(demo: tuple[ExperimentResults, Path]) -> None:
    text = demo[1].read_text(encoding="utf-8")
    headers = re.findall(r"<th>([^<]*)</th>", text)
    rms = [h for h in headers if "RMS" in h]
    assert rms and all(h.endswith(("(px)", "(cm)")) for h in rms), rms
    assert "<th>filled (frames)</th>" in text


def test_expectations_and_markdown(demo: tuple[ExperimentResults, Path]) -> None:
    results = demo[0]
    checks = {c.claim: c for c in expectations(results)}
    assert checks["training motion: all true positives without noise"].met is True
    assert checks["precision falls as noise rises"].met is True
    assert checks["recall falls as noise rises"].met is True
    text = summary_markdown(results)
    for m in results.motions:
        assert f"| {m.name} |" in text
    for lv in results.sweep.levels:
        assert f"| {lv.level:g} |" in text


@needs_chromium
def test_headless_browser_renders_the_report(
    demo: tuple[ExperimentResults, Path], tmp_path: Path
) -> None:
    assert screenshot(demo[1], tmp_path / "report.png").startswith(PNG)


def test_report_shows_the_robot_when_it_ran(tmp_path: Path) -> None:
    import numpy as np

    def fake_actuate(via_points: Mapping[str, np.ndarray], *, fps: float) -> Any:
        from types import SimpleNamespace

        hands = {arm: v + np.array([0.0, 0.0, -0.01]) for arm, v in via_points.items()}
        return SimpleNamespace(
            hand_positions=hands,
            targets=via_points,
            unreachable_frames={"left": 7, "right": 0},
            max_saturation_m={"left": 0.123, "right": 0.0},
        )

    results = paper_experiment(
        motions=("roof_circular",), sweep_levels=(0.0,), sweep_seeds=1, imitator=fake_actuate
    )
    page = write_report(results, tmp_path)
    parser = _parse(page)
    _check_images(page, parser)
    text = page.read_text(encoding="utf-8")
    assert 'id="robot"' in text
    assert "hand RMS (cm)" in text and "<td>1.00</td>" in text
    # The RMS is against targets moved inside the robot's reach: the count must be beside it.
    n = results.motions[0].n_frames
    assert "left frames out of reach" in text and f"<td>7 of {n}, by at most 12.3 cm</td>" in text
    assert f"<td>0 of {n}</td>" in text
    assert results.motions[0].robot is not None
    assert results.motions[0].robot.max_saturation_m == {"left": 0.123, "right": 0.0}
