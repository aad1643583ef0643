"""Run the command as a user does: ``python -m primimit ...`` in a folder of the test's."""

from __future__ import annotations

import signal
import subprocess
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path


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
