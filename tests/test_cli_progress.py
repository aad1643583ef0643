"""Progress on long steps: a tqdm bar on a terminal only, and MediaPipe's log kept away.

The video tests run the command with a fake ``mediapipe`` and ``cv2`` first on the path (the
real extra may be absent, and its pose estimation takes seconds): the fakes write their log
lines to file descriptor 2 from native-like threads, as MediaPipe's C++ code does.
"""

from __future__ import annotations

import io
import os
import pty
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from command import run_primimit
from primimit.cli._progress import Progress

NATIVE_LINES = (
    "INFO: Created TensorFlow Lite XNNPACK delegate for CPU.",
    "W0000 00:00:1797913060.937634   15673 inference_feedback_manager.cc:114] Feedback",
)

FAKE_CV2 = """
import numpy as np
CAP_PROP_FPS, CAP_PROP_FRAME_WIDTH, CAP_PROP_FRAME_HEIGHT, CAP_PROP_FRAME_COUNT = 5, 3, 4, 7
COLOR_BGR2RGB = 4
N_FRAMES = 90

class VideoCapture:
    def __init__(self, path):
        self.i = 0
    def isOpened(self):
        return True
    def get(self, what):
        return {5: 30.0, 3: 320.0, 4: 240.0, 7: float(N_FRAMES)}[what]
    def read(self):
        if self.i >= N_FRAMES:
            return False, None
        self.i += 1
        return True, np.full((240, 320, 3), self.i - 1, dtype=np.uint8)
    def release(self):
        pass

def cvtColor(frame, code):
    return frame
"""

FAKE_MEDIAPIPE = """
import math, os, threading
from types import SimpleNamespace

def _native(line):  # as C++ code logs: straight to descriptor 2, from its own thread
    thread = threading.Thread(target=os.write, args=(2, (line + "\\n").encode()))
    thread.start()
    thread.join()

class Pose:
    def __init__(self, **options):
        _native({info!r})
    def __enter__(self):
        return self
    def __exit__(self, *exc):
        return False
    def process(self, frame):
        i = int(frame[0, 0, 0])
        if i == 0:
            _native({warning!r})
        marks = [SimpleNamespace(x=0.5, y=0.5, visibility=1.0) for _ in range(33)]
        for side, sign in ((11, 1), (12, -1)):  # shoulders, elbows, wrists, hips
            a = 2 * math.pi * i / 30
            marks[side] = SimpleNamespace(x=0.5 + 0.1 * sign, y=0.4, visibility=1.0)
            marks[side + 2] = SimpleNamespace(x=0.5 + 0.2 * sign, y=0.5, visibility=1.0)
            wrist = SimpleNamespace(
                x=0.5 + sign * (0.25 + 0.08 * math.cos(a)), y=0.5 + 0.08 * math.sin(a),
                visibility=1.0,
            )
            marks[side + 4] = wrist
            marks[side + 12] = SimpleNamespace(x=0.5 + 0.08 * sign, y=0.8, visibility=1.0)
        return SimpleNamespace(pose_landmarks=SimpleNamespace(landmark=marks))

solutions = SimpleNamespace(pose=SimpleNamespace(Pose=Pose))
"""


@pytest.fixture
def fakes(tmp_path: Path) -> dict[str, str]:
    """An environment whose ``mediapipe`` and ``cv2`` are the fakes above."""
    folder = tmp_path / "fakes"
    (folder / "mediapipe").mkdir(parents=True)
    (folder / "cv2.py").write_text(textwrap.dedent(FAKE_CV2))
    source = FAKE_MEDIAPIPE.format(info=NATIVE_LINES[0], warning=NATIVE_LINES[1])
    (folder / "mediapipe" / "__init__.py").write_text(source)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(folder), env.get("PYTHONPATH", "")])
    (tmp_path / "clip.mp4").write_bytes(b"decoded by the fake cv2")
    return env


def _on_a_terminal(argv: list[str], cwd: Path, env: dict[str, str]) -> tuple[int, str]:
    """Run the command with stderr on a pseudo-terminal; its exit status and what it drew."""
    leader, follower = pty.openpty()
    run = subprocess.Popen(
        [sys.executable, "-m", "primimit", *argv],
        cwd=cwd,
        env=env,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=follower,
    )
    os.close(follower)
    drawn = b""
    while True:
        try:
            chunk = os.read(leader, 4096)
        except OSError:  # the follower side closed: the command has ended
            break
        if not chunk:
            break
        drawn += chunk
    os.close(leader)
    return run.wait(timeout=120), drawn.decode(errors="replace")


def test_video_input_draws_progress_on_a_terminal_without_mediapipes_log(
    tmp_path: Path, fakes: dict[str, str]
) -> None:
    status, drawn = _on_a_terminal(["classify", "clip.mp4"], tmp_path, fakes)
    assert status == 0, drawn
    assert "pose estimation" in drawn and "90/90" in drawn  # the frames, as tqdm draws them
    assert not any(line[:20] in drawn for line in NATIVE_LINES), drawn
    status, drawn = _on_a_terminal(["classify", "clip.mp4", "--quiet"], tmp_path, fakes)
    assert status == 0 and drawn.strip() == "", drawn


def test_off_a_terminal_nothing_is_drawn_and_mediapipe_says_nothing(
    tmp_path: Path, fakes: dict[str, str]
) -> None:
    run = run_primimit(tmp_path, "classify", "clip.mp4", env=fakes)
    assert run.returncode == 0, run.stderr
    assert run.stderr == ""  # no bar, no MediaPipe lines: a log stays clean
    assert run.stdout.startswith("input clip.mp4: video, ")


@pytest.mark.filterwarnings("ignore:.*out of reach:primimit.errors.PrimimitWarning")
def test_imitate_draws_its_steps_on_a_terminal(tmp_path: Path) -> None:
    from primimit import synth

    path = synth.test_motion("egyptian", seed=2).save(tmp_path / "m.npz")
    argv = ["imitate", str(path), "--out", "robot", "--engine", "articulated"]
    status, drawn = _on_a_terminal(argv, tmp_path, dict(os.environ))
    assert status == 0, drawn
    assert "simulating 8.6 s of motion" in drawn and "writing files and figures" in drawn
    assert "\r" in drawn  # a bar redrawn in place


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_the_bar_is_drawn_on_a_terminal_only() -> None:
    # a log file or a pipe got one line per step; now it gets nothing
    for stream, drawn in ((_Terminal(), True), (io.StringIO(), False)):
        progress = Progress(quiet=False, stream=stream)
        for done in (1, 2):
            progress.update(f"step {done}", done, 2)
        progress.finish()
        assert ("step 2" in stream.getvalue()) is drawn
    quiet = _Terminal()
    Progress(quiet=True, stream=quiet).update("step", 1, 1)
    assert quiet.getvalue() == ""


def test_wait_gives_the_work_result_or_its_error() -> None:
    for stream in (_Terminal(), io.StringIO()):
        progress = Progress(quiet=False, stream=stream)
        assert progress.wait("sum", 1, 1, lambda: sum(range(4))) == 6

        def fail() -> int:
            raise ZeroDivisionError

        with pytest.raises(ZeroDivisionError):
            progress.wait("fail", 1, 1, fail)
        progress.finish()
