"""Switches that turn one of the calibrated mode's loop rules off (test helper)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from primimit import revolutions


def without_runs_run_on(patch: pytest.MonkeyPatch) -> None:
    """No run turns a revolution run on: ``revolutions._run_on_turns`` still spans the
    runs but marks none (so no pair of runs does either, ``revolutions._bridged``)."""
    run_on = revolutions._run_on_turns

    def none_grown(*args: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        first, end, grown = run_on(*args)
        return first, end, np.zeros_like(grown)

    patch.setattr(revolutions, "_run_on_turns", none_grown)
