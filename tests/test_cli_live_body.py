"""``primimit live`` in the body frame: a walking performer, 3-D Kinect-like lines."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import tracking_fixtures as FX

from command import live_lines, run_live
from primimit import synth


def _live(*args: str, stdin: str) -> subprocess.CompletedProcess[str]:
    return run_live("--json", *args, stdin=stdin)


def _lines(figure: np.ndarray, names: tuple[str, ...], fps: float) -> str:
    return "\n".join(live_lines(figure, names, fps)) + "\n"


def _kinect_lines(
    n: int, hand: str = "left_wrist", right: str = "right_wrist"
) -> tuple[np.ndarray, tuple[str, ...]]:
    """A Kinect fixture's shoulders, hands and hip centre under role names (or ``hand``)."""
    skeleton = FX.kinect_skeleton(n)
    roles = {
        "SHOULDER_LEFT": "left_shoulder",
        "SHOULDER_RIGHT": "right_shoulder",
        "HAND_LEFT": hand,
        "HAND_RIGHT": right,
        "HIP_CENTER": "hip_centre",
    }
    figure = np.stack([skeleton[:, FX.KINECT_JOINTS.index(k)] for k in roles], axis=1)
    return figure, tuple(roles.values())


def _segments(done: subprocess.CompletedProcess[str]) -> list[tuple[str, str, int, int]]:
    assert done.returncode == 0, done.stderr
    docs = [json.loads(line) for line in done.stdout.splitlines()]
    return [(d["arm"], d["name"], d["first_frame"], d["last_frame"]) for d in docs]


def _close(a: list[tuple[str, str, int, int]], b: list[tuple[str, str, int, int]]) -> bool:
    return len(a) == len(b) and all(
        x[:2] == y[:2] and abs(x[2] - y[2]) <= 1 and abs(x[3] - y[3]) <= 1
        for x, y in zip(sorted(a), sorted(b), strict=True)
    )


def test_a_walking_performer_reads_as_one_standing_in_the_body_frame() -> None:
    motion = synth.test_motion("arm_waves", seed=0)
    names, fps = tuple(motion.joint_names), motion.fps
    still = motion.figure[:300].copy()
    walking = still.copy()
    walking[:, :, 0] += np.linspace(0.0, 120.0, len(walking))[:, None]  # across the image
    here = _segments(_live("--extent", "150", stdin=_lines(still, names, fps)))
    assert here and {s[0] for s in here} == {"left", "right"}
    walked = _segments(_live("--extent", "150", stdin=_lines(walking, names, fps)))
    assert _close(walked, here)
    # read as they are, the walk adds a drift to every hand path: other segments
    raw = _segments(
        _live("--frame", "input", "--extent", "150", stdin=_lines(walking, names, fps))
    )
    assert not _close(raw, here)


def test_kinect_like_3d_lines_are_read_in_the_body_frame() -> None:
    figure, names = _kinect_lines(240, hand="left_hand", right="right_hand")
    hands = ("--left-joint", "left_hand", "--right-joint", "right_hand")
    segments = _segments(_live(*hands, stdin=_lines(figure, names, 30.0)))
    # the hands circle at 1 Hz in the frontal plane, seen as a front camera would: most of
    # each arm's frames are in circle segments
    for arm in ("left", "right"):
        circling = sum(b - a + 1 for s, name, a, b in segments if s == arm and "circle" in name)
        assert circling >= 0.7 * len(figure), segments
    flat = _live("--frame", "input", *hands, stdin=_lines(figure, names, 30.0))
    assert flat.returncode == 1
    assert "3-D input needs the body frame" in flat.stderr


def test_a_replayed_recording_is_its_frames_as_json_lines(tmp_path: Path) -> None:
    motion = synth.test_motion("arm_waves", seed=0)
    path = motion.save(tmp_path / "waves.npz")
    replayed = _live("--replay", str(path), "--extent", "150", stdin="")
    names = tuple(motion.joint_names)
    fed = _live("--extent", "150", stdin=_lines(motion.figure, names, motion.fps))
    assert _segments(replayed) == _segments(fed) and replayed.stdout


def test_lines_before_the_first_position_are_gaps_of_the_later_dimension() -> None:
    figure, names = _kinect_lines(200)
    figure[:5] = np.nan  # nobody in view yet: 2-D or 3-D is not known
    done = _live(stdin=_lines(figure, names, 30.0))
    assert done.returncode == 0, done.stderr
    assert "warning" not in done.stderr
    assert _segments(done)


def test_a_shorter_warm_up_decides_sooner() -> None:
    motion = synth.test_motion("arm_waves", seed=0)
    lines = _lines(motion.figure, tuple(motion.joint_names), motion.fps)
    first = []
    for warmup in ("1", "5"):
        done = _live("--warmup-s", warmup, "--extent", "150", stdin=lines)
        assert done.returncode == 0, done.stderr
        first.append(min(json.loads(line)["decided_frame"] for line in done.stdout.splitlines()))
    assert first[0] < first[1] and first[1] >= 5 * motion.fps - 1
