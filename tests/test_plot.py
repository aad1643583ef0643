"""Every plot function renders the demo data without warnings, with the expected artists."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 - after choosing the backend
from matplotlib.axes import Axes  # noqa: E402

import primimit  # noqa: E402
from primimit import ParameterError, PrimitiveSet, ShapeError, plot, synth  # noqa: E402
from primimit.experiment import ExperimentResults, paper_experiment  # noqa: E402


@pytest.fixture(scope="module")
def results(paper_results: ExperimentResults) -> ExperimentResults:
    return paper_results


@pytest.fixture(autouse=True)
def _close() -> Iterator[None]:
    yield
    plt.close("all")


def _render(ax: Axes) -> None:
    ax.figure.canvas.draw()  # warnings during drawing fail the test (filterwarnings=error)


def test_primitive_paths_one_line_and_label_per_description() -> None:
    ps = PrimitiveSet.default()
    ax = plot.primitive_paths(ps)
    _render(ax)
    assert len(ax.lines) == len(ps) == 24
    assert sorted(t.get_text() for t in ax.texts) == sorted(ps.names)
    assert ax.yaxis_inverted()


def test_responses_heat_map_from_a_classification_and_from_results(
    results: ExperimentResults,
) -> None:
    motion = synth.default_training_motion()
    ps = PrimitiveSet.default()
    c = primimit.classify(motion.endpoints["left"], ps, arm="left", keep_responses=True)
    ax = plot.responses(c)
    _render(ax)
    assert len(ax.images) == 1
    shown = ax.images[0].get_array()
    assert shown is not None and shown.shape == (24, motion.n_frames - 1)
    ax = plot.responses(results.training.streams["left"], primitives=results.primitives)
    assert len(ax.images) == 1
    # Rows are grouped by arm and kind; each says its index, the Q(t) of the other figures.
    labels = [t.get_text() for t in ax.get_yticklabels()]
    assert sorted(labels) == sorted(f"{n} ({i})" for i, n in enumerate(ps.names))
    assert labels[1] == f"left_down ({ps.names.index('left_down')})"
    with pytest.raises(ParameterError, match="keep_responses"):
        plot.responses(primimit.classify(motion.endpoints["left"], ps))
    with pytest.raises(ParameterError, match="scale"):
        plot.responses(c, scale="linear")
    with pytest.raises(ParameterError, match="primitives"):
        plot.responses(results.training.streams["left"])


def test_responses_heat_map_shows_structure_per_row() -> None:
    # One log scale for every row was nearly one colour: the training motion's exact
    # matches (about 1e10) took the top of it, everything else sat at the bottom.
    motion = synth.default_training_motion()
    c = primimit.classify(
        motion.endpoints["left"], PrimitiveSet.default(), arm="left", keep_responses=True
    )
    spread = {}
    for scale in ("row", "log"):
        image = plot.responses(c, scale=scale).images[0]
        shown = image.get_array()
        assert shown is not None
        colours = np.ma.compressed(image.norm(shown))
        spread[scale] = float(np.percentile(colours, 90) - np.percentile(colours, 10))
    assert spread["log"] < 0.1 < 0.3 < spread["row"]


def test_best_response_line_and_one_span_per_valid_segment(results: ExperimentResults) -> None:
    stream = results.training.streams["right"]
    ax = plot.best_response(stream, primitives=results.primitives)
    _render(ax)
    assert len(ax.lines) == 1
    assert np.size(ax.lines[0].get_xdata()) == stream.n_frames - 1
    assert len(ax.patches) == len(stream.valid) == 12


def test_active_description_marks_kinds(results: ExperimentResults) -> None:
    stream = results.training.streams["left"]
    ps = results.primitives
    ax = plot.active_description(stream, primitives=ps)
    _render(ax)
    assert stream.trace is not None
    q = stream.trace.best
    kinds_present = {ps.kinds[i] for i in q[q >= 0]}
    assert len(ax.lines) == len(kinds_present)
    assert {ln.get_marker() for ln in ax.lines} == {plot.KIND_MARKERS[k] for k in kinds_present}
    assert sum(np.size(ln.get_xdata()) for ln in ax.lines) == int((q >= 0).sum())
    ax = plot.active_description(stream, primitives=ps, valid_only=True)
    inside = sum(s.end - s.start + 1 for s in stream.valid)
    assert sum(np.size(ln.get_xdata()) for ln in ax.lines) == inside


def test_active_description_legend_hides_no_marker(results: ExperimentResults) -> None:
    # The legend sat in the lower right corner, over the training motion's late arcs.
    ax = plot.active_description(results.training.streams["left"], primitives=results.primitives)
    _render(ax)
    legend = ax.get_legend()
    assert legend is not None
    assert [t.get_text() for t in legend.get_texts()] == ["line", "circle", "arc"]
    renderer = ax.figure.canvas.get_renderer()  # type: ignore[attr-defined]
    assert legend.get_window_extent(renderer).x0 >= ax.get_window_extent(renderer).x1


def test_segmentation_stairs_against_truth(results: ExperimentResults) -> None:
    training = results.training
    found = [s for stream in training.streams.values() for s in stream.valid]
    ax = plot.segmentation(found, results.primitives, truth=training.truth)
    _render(ax)
    n_truth = sum(t.kind in ("line", "circle", "arc") for t in training.truth)
    assert len(ax.lines) == len(found) + n_truth == 48
    assert len(ax.patches) == 0
    # A test motion's truth has no descriptions of its own: shaded spans instead.
    throwing = results.tests[0]
    found = [s for stream in throwing.streams.values() for s in stream.valid]
    ax = plot.segmentation(found, results.primitives, truth=throwing.truth)
    assert len(ax.lines) == len(found)
    assert len(ax.patches) == sum(t.kind in ("line", "circle", "arc") for t in throwing.truth)


def test_segmentation_ticks_each_segment_start(results: ExperimentResults) -> None:
    # Two overlapping detections of one description drew as one bar: a tick at each start
    # tells them apart (on a Kinect take, dozens of circle segments made one line).
    (motion,) = [m for m in results.tests if m.name == "roof_circular"]
    valid = motion.streams["left"].valid
    ax = plot.segmentation(valid, results.primitives)
    _render(ax)
    assert len(ax.lines) == len(valid)
    assert all(ln.get_marker() == "|" and ln.get_markevery() == [0] for ln in ax.lines)
    starts = sorted(float(np.asarray(ln.get_xdata())[0]) for ln in ax.lines)
    assert starts == sorted(float(s.first_frame) for s in valid)
    overlapping = [
        (a, b)
        for a in valid
        for b in valid
        if a is not b and a.index == b.index and a.first_frame <= b.first_frame <= a.last_frame
    ]
    assert overlapping  # the case the ticks are for


def test_noise_segmentation_one_panel_per_level(results: ExperimentResults) -> None:
    panels = plot.noise_segmentation(results.sweep, results.primitives)
    _render(panels[0])
    assert len(panels) == 1 + len(results.sweep.levels)
    assert len(panels[0].lines) == 24  # the manual segmentation alone
    level = results.sweep.levels[2]
    n_found = sum(len(v) for v in level.valid.values())
    assert len(panels[3].lines) == 24 + n_found
    # Each panel's counts, its seed's, as in the sweep's table (the title said d alone).
    tp, fp, fn = (
        int(level.metrics[m][0]) for m in ("true_positives", "false_positives", "false_negatives")
    )
    assert panels[3].get_title() == f"d = {level.level:g}: TP {tp}, FP {fp}, FN {fn}"
    with pytest.raises(ParameterError, match="axes"):
        plot.noise_segmentation(results.sweep, results.primitives, axes=panels[:2])


def test_reconstruction_draws_input_and_each_reconstruction(results: ExperimentResults) -> None:
    trace = results.training.streams["left"].trace
    assert trace is not None
    ax = plot.reconstruction(trace.trajectory, trace.reconstructions, title="left")
    _render(ax)
    assert len(ax.lines) == 1 + len(trace.reconstructions)
    assert ax.yaxis_inverted()
    ax = plot.reconstruction(trace.trajectory, {"shifted": trace.trajectory + 5})
    assert len(ax.lines) == 2
    with pytest.raises(ShapeError):
        plot.reconstruction(trace.trajectory, {"bad": np.zeros(4)})


def test_reconstruction_labels_the_paths_units() -> None:
    # A recording's streams are in shoulder widths, not pixels: the labels said "px".
    path = np.column_stack([np.linspace(0, 1, 20), np.linspace(0, 0.5, 20)])
    ax = plot.reconstruction(path, {"scaled": path}, units="shoulder_width")
    assert ax.get_xlabel() == "x (shoulder width)"
    assert ax.get_ylabel() == "y (shoulder width, down)"
    ax = plot.reconstruction(path, {"scaled": path})
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("x (px)", "y (px, down)")


def _arm_in_3d() -> np.ndarray:
    """A hand circling in front of the body, 3-D (forward, left, up): little forward."""
    t = np.linspace(0.0, 2.0 * np.pi, 40)
    return np.column_stack([0.05 * np.cos(3 * t), 0.8 * np.cos(t), 1.2 + 0.6 * np.sin(t)])


def test_a_3d_path_is_drawn_by_the_two_coordinates_it_spans_most() -> None:
    # 3-D end-points were drawn by their first two coordinates (forward and left: a top
    # view) and labelled as the image plane, y down
    path = _arm_in_3d()
    ax = plot.reconstruction(path, {"scaled": path + 0.01}, units="shoulder_width")
    x, y = ax.lines[0].get_data()
    assert np.array_equal(x, path[:, 1]) and np.array_equal(y, path[:, 2])
    assert np.array_equal(ax.lines[1].get_data()[1], path[:, 2] + 0.01)
    assert ax.get_xlabel() == "coordinate 1 (shoulder width)"
    assert ax.get_ylabel() == "coordinate 2 (shoulder width)"
    assert not ax.yaxis_inverted()  # up is drawn up
    ax = plot.reconstruction(path, {"scaled": path}, view=(0, 2))
    assert np.array_equal(ax.lines[0].get_data()[0], path[:, 0])
    for bad in ((1, 1), (0, 3), "xy", 2):
        with pytest.raises(ParameterError, match="view"):
            plot.reconstruction(path, {"scaled": path}, view=bad)  # type: ignore[arg-type]
    with pytest.raises(ShapeError, match="scaled"):
        plot.reconstruction(path, {"scaled": path[:, :2]})


def test_segment_reconstructions_of_a_3d_path_read_every_coordinate() -> None:
    # a segment's reconstruction off the input only along the axis the view leaves out:
    # its RMS label says so (the label read only the first two coordinates)
    from types import SimpleNamespace

    path = _arm_in_3d()
    off = path + np.array([0.3, 0.0, 0.0])
    item = SimpleNamespace(frames=np.arange(40), path=off, name="circle")
    ax = plot.segment_reconstructions(path, [item], units="shoulder_width")
    assert [t.get_text() for t in ax.texts] == ["circle (0.3 shoulder width)"]
    x, y = (np.asarray(d, dtype=float) for d in ax.lines[0].get_data())
    left, up = path[:, 1], path[:, 2]
    scale = max(np.ptp(left), np.ptp(up))  # the cell's scale: the wider of the two drawn
    assert np.allclose(x, (left - (left.max() + left.min()) / 2) / scale * 0.85)
    assert ax.yaxis_inverted() and y[np.argmax(up)] == y.min()  # up drawn up: at the top
    with pytest.raises(ShapeError, match="paths"):
        plot.segment_reconstructions(path, [SimpleNamespace(frames=[0], path=np.zeros((1, 2)))])


def test_reconstruction_styles_a_mode_by_its_name() -> None:
    # imitate draws the scaled path alone: it came out orange dashed, basic's style.
    from matplotlib.colors import to_rgba

    path = np.column_stack([np.linspace(0, 1, 20), np.linspace(0, 0.5, 20)])
    ax = plot.reconstruction(path, {"scaled (RMS 1.14 px)": path})
    assert to_rgba(ax.lines[1].get_color()) == to_rgba("tab:blue")
    assert ax.lines[1].get_linestyle() == ":"
    ax = plot.reconstruction(path, {"basic": path, "scaled": path, "mine": path})
    colours = [to_rgba(ln.get_color()) for ln in ax.lines[1:]]
    assert colours == [to_rgba(c) for c in ("tab:orange", "tab:blue", "tab:green")]


def test_segment_reconstructions_two_lines_per_segment(results: ExperimentResults) -> None:
    trace = results.training.streams["left"].trace
    assert trace is not None
    paths = trace.segment_paths.get("scaled")
    if not paths:
        pytest.skip("the reconstructor gives no per-segment reconstructions")
    ax = plot.segment_reconstructions(trace.trajectory, paths)
    _render(ax)
    assert len(ax.lines) == 2 * len(paths)
    assert len(ax.texts) == len(paths)
    # Each cell has its own scale, so each says its RMS; their mean is the table's value.
    texts = [t.get_text() for t in ax.texts]
    assert all(
        t.startswith(p.name) and t.endswith(" px)") for t, p in zip(texts, paths, strict=True)
    )
    values = [float(t.rsplit("(", 1)[1].split()[0]) for t in texts]
    stream = results.training.streams["left"]
    assert np.mean(values) == pytest.approx(stream.segment_rms["scaled"], abs=0.05)


@pytest.mark.parametrize("metric", ["rms", "segment_rms", "validity"])
def test_evaluation_bars(results: ExperimentResults, metric: str) -> None:
    ax = plot.evaluation_bars(results, metric=metric)
    _render(ax)
    n = len(results.motions)
    series = {"rms": len(results.modes) + 2, "segment_rms": len(results.modes), "validity": 3}
    assert len(ax.patches) == n * series[metric]
    assert [t.get_text() for t in ax.get_xticklabels()] == [m.name for m in results.motions]


def test_evaluation_bars_colour_modes_as_the_reconstruction_figure(
    results: ExperimentResults,
) -> None:
    # Fig. 9 drew basic in blue and scaled in orange, Fig. 8 the other way round, and the
    # distortions in the green and red that mean TP and FP (and arcs and circles) elsewhere.
    from matplotlib.colors import to_rgba

    trace = results.training.streams["left"].trace
    assert trace is not None
    lines = plot.reconstruction(trace.trajectory, trace.reconstructions).lines[1:]
    line_colour = {ln.get_label(): to_rgba(ln.get_color()) for ln in lines}
    ax = plot.evaluation_bars(results, metric="rms")
    handles, labels = ax.get_legend_handles_labels()
    bar_colour = {
        lab: h.patches[0].get_facecolor()  # type: ignore[attr-defined]  # a BarContainer
        for h, lab in zip(handles, labels, strict=True)
    }
    for mode in results.modes:
        assert bar_colour[f"reconstruction ({mode})"] == line_colour[mode]
    distortions = [c for lab, c in bar_colour.items() if lab.startswith("distortion")]
    assert len(distortions) == 2
    assert all(c[0] == c[1] == c[2] for c in distortions)  # grey


def test_evaluation_bars_say_when_reconstruction_did_not_run() -> None:
    r = paper_experiment(
        motions=("throwing",), sweep_levels=(0.0,), sweep_seeds=1, reconstructor=None
    )
    ax = plot.evaluation_bars(r, metric="rms")
    _render(ax)
    assert len(ax.patches) == 2 * 2  # the two distortions only
    assert any("not available" in t.get_text() for t in ax.texts)
    with pytest.raises(ParameterError, match="metric"):
        plot.evaluation_bars(r, metric="accuracy")


def test_noise_sweep_one_errorbar_per_metric(results: ExperimentResults) -> None:
    ax = plot.noise_sweep(results.sweep)
    _render(ax)
    assert len(ax.containers) == 3
    line = ax.containers[0][0]
    assert list(np.asarray(line.get_xdata())) == [lv.level for lv in results.sweep.levels]
    np.testing.assert_allclose(np.asarray(line.get_ydata()), results.sweep.means("precision"))


def test_noise_sweep_legend_in_words(results: ExperimentResults) -> None:
    # The legend showed the metrics' keys ("reconstruction_rms:basic", "true_positives").
    metrics = ("f1", "true_positives", "reconstruction_rms:scaled", "segment_rms:basic")
    ax = plot.noise_sweep(results.sweep, metrics=metrics)
    legend = ax.get_legend()
    assert legend is not None
    assert [t.get_text() for t in legend.get_texts()] == [
        "F1",
        "true positives",
        "RMS (scaled)",
        "per-segment RMS (basic)",
    ]


def test_noise_sweep_colours_modes_as_the_reconstruction_figure(
    results: ExperimentResults,
) -> None:
    from matplotlib.colors import to_rgba

    metrics = [m for m in results.sweep.metric_names if ":" in m]
    ax = plot.noise_sweep(results.sweep, metrics=metrics)
    expected = {"basic": to_rgba("tab:orange"), "scaled": to_rgba("tab:blue")}
    for metric, container in zip(metrics, ax.containers, strict=True):
        line = container[0]
        assert to_rgba(line.get_color()) == expected[metric.partition(":")[2]]
        assert line.get_linestyle() == ("--" if metric.startswith("segment_rms") else "-")


def _circle(n: int, radius: float, centre: tuple[float, float, float]) -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, n)
    return np.column_stack(
        [np.full(n, centre[0]), centre[1] + radius * np.cos(t), centre[2] + radius * np.sin(t)]
    )


def test_robot_hand_paths_two_lines_per_arm() -> None:
    targets = {
        "left": _circle(50, 0.15, (0.3, 0.2, 0.4)),
        "right": _circle(50, 0.15, (0.3, -0.2, 0.4)),
    }
    hands = {arm: x + 0.01 for arm, x in targets.items()}
    ax = plot.robot_hand_paths(hands, targets)
    _render(ax)
    assert len(ax.lines) == 4
    np.testing.assert_allclose(np.asarray(ax.lines[0].get_xdata()), targets["left"][:, 1])
    # They are targets, moved inside the reach where the via-points are not: not named so.
    assert [ln.get_label() for ln in ax.lines[:2]] == ["left targets", "left hand"]
    with pytest.raises(ShapeError):
        plot.robot_hand_paths({"left": np.zeros((5, 2))}, {})


def test_robot_hand_paths_show_the_via_points_beyond_reach() -> None:
    # Imitation.targets are moved inside the robot's reach: drawn alone as "via-points",
    # a recording whose hands were out of reach in 538 of 786 frames looked well imitated.
    targets = {"left": _circle(50, 0.15, (0.3, 0.2, 0.4))}
    asked = {"left": _circle(50, 0.15, (0.3, 0.2, -0.4))}
    ax = plot.robot_hand_paths(targets, targets, requested=asked)
    _render(ax)
    assert len(ax.lines) == 3
    np.testing.assert_allclose(np.asarray(ax.lines[0].get_ydata()), asked["left"][:, 2])
    labels = [ln.get_label() for ln in ax.lines]
    assert labels == ["left via-points requested", "left targets (within reach)", "left hand"]
    assert ax.dataLim.y0 < -0.5  # the requested path, below the targets
    with pytest.raises(ShapeError, match="requested"):
        plot.robot_hand_paths(targets, targets, requested={"left": np.zeros((5, 2))})


def test_imitate_figure_states_rms_and_frames_out_of_reach() -> None:
    from types import SimpleNamespace

    from primimit.cli._imitation_figure import hand_paths_figure

    via = {arm: _circle(40, 0.1, (0.3, y, 0.3)) for arm, y in (("left", 0.2), ("right", -0.2))}
    imitation = SimpleNamespace(
        hand_positions=via,
        targets=via,
        tracking_rms={"left": 0.007, "right": 0.0071},
        unreachable_frames={"left": 12, "right": 0},
        max_saturation_m={"left": 0.466, "right": 0.0},
    )
    fig = hand_paths_figure(imitation, via, source="/data/P3_1_5_p01.csv")
    (ax,) = fig.axes
    assert len(ax.lines) == 6
    title = ax.get_title()
    assert title.startswith("P3_1_5_p01.csv")
    assert "left hand: RMS 0.70 cm to its targets, 12 of 40 frames out of reach" in title
    assert "12 of 40 frames out of reach (by up to 46.6 cm)" in title
    assert title.endswith("right hand: RMS 0.71 cm to its targets, 0 of 40 frames out of reach")


BONES = [(0, 1), (1, 2), (1, 3), (2, 4), (3, 5)]


def _figure_frames(n: int) -> np.ndarray:
    base = np.array(
        [[0, 0, 0], [0, 0, 0.5], [0, 0.2, 0.5], [0, -0.2, 0.5], [0.1, 0.4, 0.4], [0.1, -0.4, 0.4]],
        dtype=float,
    )
    frames = np.repeat(base[None], n, axis=0)
    frames[:, 4, 2] += 0.1 * np.sin(np.linspace(0, 2 * np.pi, n))
    return frames


def test_torso_frame_one_line_per_bone() -> None:
    ax = plot.torso_frame(_figure_frames(1)[0], BONES)
    _render(ax)
    assert len(ax.lines) == len(BONES)
    with pytest.raises(ParameterError, match="bones"):
        plot.torso_frame(_figure_frames(1)[0], [(0, 9)])


def test_torso_animation_writes_a_gif(tmp_path: Path) -> None:
    image = pytest.importorskip("PIL.Image")
    path = plot.torso_animation(_figure_frames(12), BONES, tmp_path / "torso.gif", every=2)
    assert path == tmp_path / "torso.gif"
    with image.open(path) as gif:
        assert gif.format == "GIF"
        assert gif.n_frames == 6
        assert gif.size == (288, 288)  # 4 in at 72 dpi
        assert abs(gif.info["duration"] - 1000 / 15) <= 10  # ms: 15 frames/s, in 10 ms steps
        first = np.asarray(gif.convert("L"))
        gif.seek(5)
        last = np.asarray(gif.convert("L"))
    # the figure moves over a static background (blitted): the frames differ, the axes not
    assert (first != last).any()
    assert (first[-20:] == last[-20:]).all()  # the x label's strip
    assert not list(tmp_path.glob(".*tmp*"))
    with pytest.raises(ShapeError):
        plot.torso_animation(np.zeros((3, 4, 2)), BONES, tmp_path / "bad.gif")


def test_torso_animation_keeps_its_labels_inside_and_shows_the_time() -> None:
    # The GIF's z label was cut off at the left edge, and no frame said when it was.
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from primimit.plot._robot import _animation_frames

    fig = Figure(figsize=(4.0, 4.0))
    FigureCanvasAgg(fig)
    draw = _animation_frames(fig, _figure_frames(12), BONES, 0.1)
    draw(5)
    fig.canvas.draw()
    (ax,) = fig.axes
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    box = fig.bbox
    for label in (ax.xaxis.label, ax.yaxis.label):
        extent = label.get_window_extent(renderer)
        assert extent.x0 >= box.x0 and extent.y0 >= box.y0, label.get_text()
    assert ax.texts[0].get_text() == "t = 0.5 s"


def test_plot_functions_draw_on_a_given_axes(results: ExperimentResults) -> None:
    fig, axes = plt.subplots(2, 2)
    ax = plot.primitive_paths(results.primitives, ax=axes[0, 0])
    assert ax is axes[0, 0]
    ax = plot.noise_sweep(results.sweep, ax=axes[0, 1])
    assert ax is axes[0, 1]
    assert len(fig.axes) == 4
