"""Run the command as a user does: ``python -m primimit ...`` in a folder of the test's."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np


def run_primimit(
    cwd: Path,
    *argv: str,
    env: Mapping[str, str] | None = None,
    launcher: Sequence[str] = ("-m", "primimit"),
) -> subprocess.CompletedProcess[str]:
    """The finished command: exit status, stdout and stderr as text (120 s at most)."""
    return subprocess.run(
        [sys.executable, *launcher, *argv],
        cwd=cwd,
        env=None if env is None else dict(env),
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


def interruptible() -> None:
    """A child's ``preexec_fn``: SIGINT back to its default, as from a terminal.

    pytest-xdist's workers ignore SIGINT, and a child inherits an ignored signal (Python then
    installs no KeyboardInterrupt handler), so a test that sends one would see it ignored.
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def run_live(*argv: str, stdin: str) -> subprocess.CompletedProcess[str]:
    """``primimit live ARGV`` fed ``stdin``, finished (300 s at most)."""
    return subprocess.run(
        [sys.executable, "-m", "primimit", "live", *argv],
        input=stdin,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )


def live_lines(figure: np.ndarray, names: Sequence[str], fps: float) -> list[str]:
    """``primimit live``'s JSON lines of ``(n_frames, n_joints, d)`` positions, one a frame.

    Each frame at ``t / fps`` seconds; an untracked joint (NaN) is ``null``.
    """
    lines = []
    for t in range(len(figure)):
        joints = {
            name: None if np.isnan(figure[t, j, 0]) else figure[t, j].tolist()
            for j, name in enumerate(names)
        }
        lines.append(json.dumps({"time_s": t / fps, "joints": joints}))
    return lines
