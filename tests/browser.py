"""A page rendered by headless Chromium, as a user's browser would show it."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

needs_chromium = pytest.mark.skipif(
    shutil.which("chromium") is None, reason="chromium is not installed"
)


def screenshot(page: Path, shot: Path, *, height: int = 4000) -> bytes:
    """Render ``page`` (a local HTML file) 1400 px wide into the PNG ``shot``; its bytes."""
    subprocess.run(
        [
            "chromium",
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            f"--screenshot={shot}",
            f"--window-size=1400,{height}",
            page.resolve().as_uri(),
        ],
        check=True,
        capture_output=True,
        timeout=120,
    )
    return shot.read_bytes()
