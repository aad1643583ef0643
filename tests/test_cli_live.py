"""``primimit live`` end to end: a subprocess fed JSON lines, malformed lines, Ctrl-C."""

from __future__ import annotations

import importlib.util
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from command import interruptible, live_lines, run_live
from conftest import SHARED_DATA
from primimit import PrimitiveSet, Stream, synth
from primimit.cli._live import replay


def _frames(n: int = 300) -> list[str]:
    motion = synth.test_motion("arm_waves", seed=0)
    return live_lines(motion.figure[:n], motion.joint_names, motion.fps)


_live = run_live


def test_json_lines_in_segments_out(tmp_path: Path) -> None:
    lines = _frames()
    lines.insert(100, "{not json")
    done = _live("--json", "--extent", "150", stdin="\n".join(lines) + "\n")
    assert done.returncode == 0, done.stderr
    assert "line 101" in done.stderr and "warning" in done.stderr
    docs = [json.loads(line) for line in done.stdout.splitlines()]
    assert {d["arm"] for d in docs} == {"left", "right"}
    assert all(d["decided_frame"] >= d["last_frame"] for d in docs)
    path = tmp_path / "frames.jsonl"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    again = _live("--json", "--extent", "150", "--input", str(path), stdin="")
    assert again.stdout == done.stdout


def test_a_malformed_line_stops_the_command_when_asked() -> None:
    lines = _frames(60)
    lines.insert(10, '{"time_s": 1, "joints": {"right_wrist": [1, "a"]}}')
    done = _live("--on-error", "stop", stdin="\n".join(lines) + "\n")
    assert done.returncode == 1
    assert "line 11" in done.stderr and "right_wrist" in done.stderr


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT to a child needs POSIX")
def test_ctrl_c_flushes_what_the_streams_held() -> None:
    child = subprocess.Popen(
        [sys.executable, "-m", "primimit", "live", "--json", "--extent", "150"],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=interruptible,
    )
    assert child.stdin is not None
    child.stdin.write("\n".join(_frames(200)) + "\n")
    child.stdin.flush()
    time.sleep(8.0)  # the child reads its lines and waits for more
    child.send_signal(signal.SIGINT)
    out, err = child.communicate(timeout=120)
    assert child.returncode == 0, err
    docs = [json.loads(line) for line in out.splitlines()]
    # the flush decided the segments still open when the input stopped
    assert docs and any(d["decided_frame"] == 199 for d in docs)


def test_replay_plays_a_recording_as_fast_as_possible_or_at_its_rate() -> None:
    motion = synth.test_motion("arm_waves", seed=0)
    x = motion.endpoints["right"][:120]
    fast = Stream(PrimitiveSet.default(), fps=motion.fps, extent=150.0)
    got = [d.segment for _, ds in replay(fast, x, chunk_frames=40) for d in ds]
    timed = Stream(PrimitiveSet.default(), fps=motion.fps, extent=150.0)
    start = time.perf_counter()
    again = [d.segment for _, ds in replay(timed, x, chunk_frames=40, fps=600.0) for d in ds]
    assert time.perf_counter() - start >= 80 / 600.0
    assert again == got


def test_the_robot_follows_and_writes_a_line_per_frame(tmp_path: Path) -> None:
    motion = synth.test_motion("arm_waves", seed=0)
    body = tmp_path / "body.npz"
    motion.save(body)
    lines = _frames(120)
    angles = tmp_path / "angles.jsonl"
    done = _live(
        "--extent",
        "150",
        "--robot",
        str(angles),
        "--body",
        str(body),
        "--delay-s",
        "1.5",
        stdin="\n".join(lines) + "\n",
    )
    assert done.returncode == 0, done.stderr
    docs = [json.loads(line) for line in angles.read_text(encoding="utf-8").splitlines()]
    assert [d["frame"] for d in docs] == list(range(len(lines)))
    assert len(docs[0]["joint_angles"]) == 20
    left = np.array([d["joint_angles"]["left_shoulder_flexion"] for d in docs])
    assert np.isfinite(left).all() and np.ptp(left) > 0.05  # the arm moves
    missing = _live("--robot", str(tmp_path / "a.jsonl"), stdin="")
    assert missing.returncode == 1 and "--body" in missing.stderr


def test_the_lines_times_are_the_samples_clock() -> None:
    from primimit.cli._live import SampleClock
    from primimit.errors import TrackingFormatError

    clock = SampleClock(30.0)
    assert clock.time(10.0, 1) == 10.0
    assert clock.time(10.0 + 4 / 30, 2) == 10.0 + 4 / 30  # a jump: the grid has a gap there
    assert clock.time(10.0 + 4 / 30, 3) is None  # the same time again: skipped
    assert clock.time(None, 4) == 10.0 + 5 / 30  # no time: one frame on
    with pytest.raises(TrackingFormatError, match="line 5: expected time_s after"):
        clock.time(9.0, 5)
    with pytest.raises(TrackingFormatError, match=r"line 6: .* after the previous line"):
        clock.time(10.0 + 7200.0, 6)


def test_a_dropped_frame_is_a_gap_like_a_missing_hand() -> None:
    # the same recording with every 50th line removed, its times kept: the segments are those
    # of the recording with those frames' hands missing (null)
    lines = _frames()
    dropped = [line for k, line in enumerate(lines) if k % 50 != 25]
    nulls = []
    for k, line in enumerate(lines):
        doc = json.loads(line)
        if k % 50 == 25:
            doc["joints"] = {}
        nulls.append(json.dumps(doc))
    a = _live("--json", "--extent", "150", stdin="\n".join(dropped) + "\n")
    b = _live("--json", "--extent", "150", stdin="\n".join(nulls) + "\n")
    assert a.returncode == b.returncode == 0, a.stderr + b.stderr
    assert a.stdout == b.stdout and a.stdout


VIDEO = SHARED_DATA / "video" / "tfjs_pose_1.mp4"


@pytest.mark.skipif(
    importlib.util.find_spec("mediapipe") is None,
    reason="MediaPipe (the video extra) is not installed",
)
@pytest.mark.skipif(
    not VIDEO.exists(), reason=f"the shared video is not beside the clone: {VIDEO}"
)
def test_a_video_is_tracked_and_classified_as_it_plays(tmp_path: Path) -> None:
    # the robot too, its performer measured on the same video (the stream's rate is the
    # video's, known only once it is open)
    angles = tmp_path / "angles.jsonl"
    done = _live(
        "--json", "--video", str(VIDEO), "--robot", str(angles), "--body", str(VIDEO), stdin=""
    )
    assert done.returncode == 0, done.stderr
    docs = [json.loads(line) for line in done.stdout.splitlines()]
    assert docs and {d["arm"] for d in docs} <= {"left", "right"}
    assert all(d["decided_frame"] >= d["last_frame"] for d in docs)
    played = angles.read_text(encoding="utf-8").splitlines()
    assert played and json.loads(played[-1])["frame"] == len(played) - 1


@pytest.mark.skipif(
    importlib.util.find_spec("mediapipe") is None,
    reason="MediaPipe (the video extra) is not installed",
)
def test_a_camera_that_does_not_open_is_an_error_naming_it() -> None:
    done = _live("--camera", "97", stdin="")
    assert done.returncode == 1 and "camera 97" in done.stderr


def test_a_glitch_is_repaired_like_a_dropped_sample() -> None:
    # one frame's right hand flung 200 px away, with a glitch threshold, gives the segments
    # of the same frame's right hand missing (both then bridged as clean bridges them)
    lines = _frames()
    flung, missing = list(lines), list(lines)
    doc = json.loads(lines[150])
    x, y = doc["joints"]["right_wrist"]
    doc["joints"]["right_wrist"] = [x + 200.0, y]
    flung[150] = json.dumps(doc)
    doc["joints"]["right_wrist"] = None
    missing[150] = json.dumps(doc)
    args = ("--json", "--extent", "150", "--glitch-threshold", "20")
    a = _live(*args, stdin="\n".join(flung) + "\n")
    b = _live(*args, stdin="\n".join(missing) + "\n")
    assert a.returncode == b.returncode == 0, a.stderr + b.stderr
    assert a.stdout == b.stdout and a.stdout
