"""The command line on tracked recordings (not the synthetic performer's own files).

Recordings reach the commands through cleaning and attention, so their streams are in
shoulder widths, may keep tracker gaps longer than the cleaning limit, and the commands
write files a user reads back. The fixtures are generated here; the tests on the shared
MSRC-12 and video data skip when that data is absent.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from primimit.cli import main

OUT_OF_REACH = "ignore:.*out of reach:primimit.errors.PrimimitWarning"


def _tracked_figure(path: Path, *, gap: slice | None = None) -> Path:
    """The synthetic performer's whole figure as a pixel tracking table (a "recording"),
    optionally with its left wrist lost over ``gap`` (too long for the cleaning to fill)."""
    from primimit import synth

    motion = synth.test_motion("arm_waves", seed=0)
    figure = motion.figure.copy()
    if gap is not None:
        figure[gap, motion.joint_names.index("left_wrist")] = np.nan
    np.savez(
        path, positions=figure, joint_names=np.array(motion.joint_names), units="px", fps=30.0
    )
    return path


def _imitate(table: Path, out: Path, *options: str) -> dict[str, Any]:
    argv = ["imitate", str(table), "--out", str(out), "--engine", "articulated", *options]
    assert main(argv) == 0
    summary: dict[str, Any] = json.loads((out / "imitation.json").read_text())
    return summary


@pytest.mark.filterwarnings(OUT_OF_REACH)
def test_basic_imitation_of_a_recording_stays_within_reach(tmp_path: Path) -> None:
    # A recording's streams are in shoulder widths: one unit per frame (the paper's 1 px
    # on image pixels) ran the basic path out of the robot's reach in 319 of 320 frames.
    summary = _imitate(
        _tracked_figure(tmp_path / "rec.npz"), tmp_path / "robot", "--reconstruction", "basic"
    )
    assert summary["frames"] == 320
    assert max(summary["unreachable_frames"].values()) < 0.2 * summary["frames"]
    assert set(summary["max_saturation_m"]) == {"left", "right"}
    assert all(0.0 <= v < 0.2 for v in summary["max_saturation_m"].values())
    assert max(summary["tracking_rms_m"].values()) < 0.02


@pytest.mark.filterwarnings(OUT_OF_REACH)
def test_imitation_holds_through_a_long_tracker_gap_and_counts_it(tmp_path: Path) -> None:
    # The cleaning keeps a 2 s gap; the reconstruction used to interpolate across it, so
    # the robot followed an invented path and imitation.json said gap_frames 0.
    table = _tracked_figure(tmp_path / "rec.npz", gap=slice(200, 260))
    summary = _imitate(table, tmp_path / "robot")
    assert summary["gap_frames"] == {"left": 60, "right": 0}


@pytest.mark.filterwarnings(OUT_OF_REACH)
def test_imitate_draws_the_reconstruction_in_the_recordings_units(tmp_path: Path) -> None:
    # imitate drew only the robot: nothing showed how far the reconstruction it drives
    # (about one shoulder width on a Kinect take) is from the recording, nor the segments.
    pytest.importorskip("matplotlib")
    from primimit import PrimitiveSet, classify_body
    from primimit.cli._imitation_figure import reconstruction_figure
    from primimit.evaluate import rms
    from primimit.pipeline import streams_from_file
    from primimit.reconstruction import reconstruct

    table = _tracked_figure(tmp_path / "rec.npz", gap=slice(200, 260))
    summary = _imitate(table, tmp_path / "robot")
    assert (tmp_path / "robot" / "reconstruction.png").read_bytes().startswith(b"\x89PNG")

    streams = streams_from_file(table)
    ps = PrimitiveSet.default()
    found = classify_body(streams.endpoints, ps, nan="split")
    paths = {  # as imitate reconstructs, gaps kept
        a: reconstruct(streams.endpoints[a], c, ps, mode="scaled", blend=10)
        for a, c in found.items()
    }
    for a, path in paths.items():
        path[~np.isfinite(streams.endpoints[a]).all(axis=1)] = np.nan
    fig = reconstruction_figure(streams, found, paths, "scaled")
    left, _right, segments = fig.axes
    assert left.get_xlabel() == "x (shoulder width)"
    assert left.get_title() == f"left end-point: {len(found['left'].valid)} valid segments"
    legend = left.get_legend()
    assert legend is not None
    error = rms(streams.endpoints["left"], paths["left"])
    assert legend.get_texts()[1].get_text() == f"scaled (RMS {error:.2f} shoulder width)"
    # ... and imitation.json has the same number, in the same units
    assert summary["units"] == "shoulder_width"
    assert summary["reconstruction_rms"]["left"] == pytest.approx(error)
    assert len(segments.lines) == sum(len(c.valid) for c in found.values())
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    # below the panel, not over the path
    assert legend.get_window_extent(renderer).y1 <= left.get_window_extent(renderer).y0


def test_imitate_draws_3d_streams_from_the_front() -> None:
    # 3-D streams (forward, left, up) were drawn forward against left, upside down.
    pytest.importorskip("matplotlib")
    from types import SimpleNamespace

    from primimit import PrimitiveSet
    from primimit.cli._imitation_figure import reconstruction_figure

    t = np.linspace(0, 2 * np.pi, 50)
    path = np.column_stack([np.full(50, 0.3), np.cos(t), 1 + np.sin(t)])
    streams = SimpleNamespace(endpoints={"left": path}, units="shoulder_width", source="a.c3d")
    found = {"left": SimpleNamespace(valid=(), primitives=PrimitiveSet.default())}
    fig = reconstruction_figure(streams, found, {"left": path + 0.1}, "scaled")  # type: ignore[arg-type]
    ax = fig.axes[0]
    np.testing.assert_allclose(np.asarray(ax.lines[0].get_xdata()), path[:, 1])
    np.testing.assert_allclose(np.asarray(ax.lines[0].get_ydata()), -path[:, 2])
    assert ax.yaxis_inverted()  # up on the page is up for the performer


@pytest.mark.filterwarnings(OUT_OF_REACH)
def test_imitation_blends_segment_junctions_by_default(tmp_path: Path) -> None:
    # Eq. 7's laid paths start at the input but end wherever the description's shape took
    # them: the average stepped where segments start and end, and the controller clipped
    # its torques at those steps (docs/reconstruction.md, "Junctions").
    table = _tracked_figure(tmp_path / "rec.npz")
    blended = _imitate(table, tmp_path / "blended")
    plain = _imitate(table, tmp_path / "plain", "--blend", "0")
    assert (blended["blend_frames"], plain["blend_frames"]) == (10, 0)
    assert plain["clipped_steps"] > 100
    assert blended["clipped_steps"] < plain["clipped_steps"] / 4


@pytest.mark.filterwarnings(OUT_OF_REACH)
def test_imitation_takes_the_reconstructions_anchor(tmp_path: Path) -> None:
    # reconstruct(anchor="best") was out of the command line's reach.
    table = _tracked_figure(tmp_path / "rec.npz")
    start = _imitate(table, tmp_path / "start")
    best = _imitate(table, tmp_path / "best", "--anchor", "best")
    assert (start["anchor"], best["anchor"]) == ("start", "best")
    assert best["reconstruction_rms"] != start["reconstruction_rms"]


@pytest.mark.filterwarnings("always::primimit.errors.PrimimitWarning")
def test_warnings_are_one_line_naming_the_command(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # They were Python's two lines: ".../primimit/cli.py:414: PrimimitWarning: ..." and the
    # quoted source line "imitation = actuate(via, fps=streams.fps, torso=torso)".
    _imitate(_tracked_figure(tmp_path / "rec.npz"), tmp_path / "robot")
    err = capsys.readouterr().err
    assert err.startswith("primimit imitate: warning: ") and "out of reach" in err
    assert "cli.py" not in err and "actuate(" not in err


def _mediapipe_without_size(path: Path) -> Path:
    """Normalized MediaPipe landmarks as CSV, as MediaPipe's Python API gives them: no size."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "tracking_fixtures", Path(__file__).parent / "data" / "tracking_fixtures.py"
    )
    assert spec is not None and spec.loader is not None
    fixtures = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(fixtures)
    fixtures.write_mediapipe_csv(path)
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(line for line in lines if not line.startswith("#")))
    return path


def test_reader_options_on_the_command_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # The readers' messages ask for frame_size= / fps= / length_unit=, which the commands
    # had no way to pass: a MediaPipe CSV of normalized landmarks could not be read at all.
    landmarks = str(_mediapipe_without_size(tmp_path / "pose.csv"))
    assert main(["classify", landmarks]) == 1
    assert "--frame-size: expected WIDTHxHEIGHT" in capsys.readouterr().err
    out = tmp_path / "segments.json"
    assert main(["classify", landmarks, "--frame-size", "640x480", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["fps"] == 30.0  # from the file's timestamps

    # a table that stores no frame rate takes --fps (it warned "assuming 30")
    figure = np.load(_tracked_figure(tmp_path / "rec.npz"))
    table = tmp_path / "no_fps.npz"
    np.savez(table, positions=figure["positions"], joint_names=figure["joint_names"], units="px")
    assert main(["classify", str(table), "--fps", "25", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["fps"] == 25.0

    # an option the file's reader does not take, or a malformed one, is a one-line error
    capsys.readouterr()
    assert main(["classify", landmarks, "--length-unit", "cm"]) == 1
    assert "--length-unit: expected a recording of format bvh, got format mediapipe" in (
        capsys.readouterr().err
    )
    assert main(["classify", landmarks, "--frame-size", "640"]) == 1
    assert "--frame-size: expected WIDTHxHEIGHT" in capsys.readouterr().err


MSRC12 = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "msrc12" / "data"


@pytest.mark.filterwarnings(OUT_OF_REACH)
def test_a_kinect_take_with_a_long_gap_imitates_and_reads_back(tmp_path: Path) -> None:
    # MSRC-12 P1_1_7 (a bow): the tracker loses the left hand for 10 frames, longer than
    # the cleaning bridges. The robot holds there; its own BVH reads back as a recording.
    take = MSRC12 / "P1_1_7_p28.csv"
    if not take.is_file():
        pytest.skip(f"MSRC-12 data not found at {MSRC12}")
    robot = tmp_path / "robot"
    summary = _imitate(take, robot, "--reconstruction", "basic")
    assert summary["frames"] == 1125
    assert summary["gap_frames"] == {"left": 10, "right": 0}
    assert max(summary["unreachable_frames"].values()) < 0.5 * summary["frames"]  # 206, was 1122
    assert main(["classify", str(robot / "torso.bvh"), "--json", str(tmp_path / "s.json")]) == 0
    doc = json.loads((tmp_path / "s.json").read_text())
    assert doc["units"] == "shoulder_width" and doc["fps"] == pytest.approx(30.0, rel=0.01)


def test_evaluate_maps_the_files_truth_frames_to_the_cleaned_frames(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # A recording that starts with 30 untracked frames: the cleaning trims them, so the
    # truth (the file's frame numbers) was read 30 frames late, or refused past the end.
    from primimit import synth

    motion = synth.default_training_motion()
    figure = motion.figure
    names = np.array(motion.joint_names)
    np.savez(tmp_path / "whole.npz", positions=figure, joint_names=names, units="px", fps=30.0)
    late = np.concatenate([np.full((30, *figure.shape[1:]), np.nan), figure])
    np.savez(tmp_path / "late.npz", positions=late, joint_names=names, units="px", fps=30.0)
    scores = []
    for take, shift in (("whole", 0), ("late", 30)):
        truth = tmp_path / f"{take}.csv"
        rows = [
            f"{t.arm},{t.start_frame + shift},{t.end_frame + shift},{t.name},{t.kind}\n"
            for t in motion.truth
        ]
        truth.write_text("arm,start_frame,end_frame,name,kind\n" + "".join(rows))
        out = tmp_path / f"{take}.json"
        argv = [
            "evaluate",
            str(tmp_path / f"{take}.npz"),
            "--truth",
            str(truth),
            "--json",
            str(out),
        ]
        assert main(argv) == 0
        scores.append(json.loads(out.read_text())["left"]["validity"])
    assert scores[1] == scores[0]
    assert "note: --truth frames are the file's (629); the cleaning kept 599" in (
        capsys.readouterr().out
    )
    # a truth segment wholly in the trimmed frames is refused, naming it
    truth.write_text("arm,start_frame,end_frame,name,kind\nleft,0,20,up,line\n")
    assert main(["evaluate", str(tmp_path / "late.npz"), "--truth", str(truth)]) == 1
    assert "--truth: left 'up', file frames 0..20 lies outside" in capsys.readouterr().err


def test_classify_json_relates_the_frames_to_the_recording(tmp_path: Path) -> None:
    # The frames are the cleaned recording's; the JSON gave no way back to the file's time.
    figure = np.load(_tracked_figure(tmp_path / "rec.npz"))
    late = np.concatenate(
        [np.full((15, *figure["positions"].shape[1:]), np.nan), figure["positions"]]
    )
    table = tmp_path / "late.npz"
    np.savez(table, positions=late, joint_names=figure["joint_names"], units="px", fps=30.0)
    out = tmp_path / "segments.json"
    assert main(["classify", str(table), "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert len(doc["timestamps_s"]) == 320 and doc["timestamps_s"][0] == pytest.approx(0.5)
    assert doc["annotations"] == []
    take = MSRC12 / "P3_1_5_p01.csv"
    if not take.is_file():
        pytest.skip(f"MSRC-12 data not found at {MSRC12}")
    assert main(["classify", str(take), "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    tags = doc["annotations"]
    assert len(tags) == 10 and tags[0]["label"] == "G5  Wind it up"
    for tag in tags:  # each action point at its stream frame's time
        assert doc["timestamps_s"][tag["stream_frame"]] == pytest.approx(tag["time_s"], abs=0.02)
    # and numbered as the file's rows, as read_tracking numbers them (was 86, the stream's)
    from primimit import read_tracking

    rows = [a.frame for a in read_tracking(take).annotations]
    assert [tag["frame"] for tag in tags] == rows and rows[0] == 102
    assert doc["file_rows"][tags[0]["stream_frame"]] in (101, 102, 103)


def test_evaluate_scores_a_recordings_basic_reconstruction_at_its_own_speed(
    tmp_path: Path,
) -> None:
    # As in imitate: one unit per frame is one shoulder width per frame on a recording, so
    # the --json basic RMS was tens of shoulder widths, whatever the classification.
    from primimit import synth

    truth = tmp_path / "truth.csv"
    rows = [
        f"{t.arm},{t.start_frame},{t.end_frame},{t.name},{t.kind}\n"
        for t in synth.test_motion("arm_waves", seed=0).truth
    ]
    truth.write_text("arm,start_frame,end_frame,name,kind\n" + "".join(rows))
    out = tmp_path / "scores.json"
    table = str(_tracked_figure(tmp_path / "rec.npz"))
    assert main(["evaluate", table, "--truth", str(truth), "--json", str(out)]) == 0
    for arm, scores in json.loads(out.read_text()).items():
        rms = scores["reconstruction_rms"]
        assert rms["basic"] < 3 * rms["scaled"], (arm, rms)


def test_joints_maps_names_primimit_does_not_know(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # A lab's own marker names: refused by the reader (no hand joint), with no way round it
    # on the command line. Mapped with --joints, the take classifies as with known names.
    figure = np.load(_tracked_figure(tmp_path / "rec.npz"))
    known = [str(n) for n in figure["joint_names"]]
    custom = [f"M{i:02d}" for i in range(len(known))]
    table = tmp_path / "lab.npz"
    np.savez(
        table, positions=figure["positions"], joint_names=np.array(custom), units="px", fps=30.0
    )
    assert main(["classify", str(table)]) == 1
    err = capsys.readouterr().err
    assert "skeleton has no left hand or wrist joint" in err and "--joints" in err
    roles = (
        "left_shoulder",
        "right_shoulder",
        "left_elbow",
        "right_elbow",
        "left_wrist",
        "right_wrist",
    )
    mapping = ",".join(f"{role}={custom[known.index(role)]}" for role in roles)
    outs = {}
    for name, argv in (
        ("known", [str(tmp_path / "rec.npz")]),
        ("lab", [str(table), "--joints", mapping]),
    ):
        outs[name] = tmp_path / f"{name}.json"
        assert main(["classify", *argv, "--json", str(outs[name])]) == 0
    known_doc, lab_doc = (json.loads(p.read_text())["streams"] for p in outs.values())
    assert lab_doc == known_doc
    assert main(["classify", str(table), "--joints", "left_wrist"]) == 1
    assert "--joints: expected ROLE=NAME pairs" in capsys.readouterr().err
