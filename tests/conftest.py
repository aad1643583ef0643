"""Shared fixtures and hypothesis settings."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

from primimit.experiment import ExperimentResults, paper_experiment

settings.register_profile(
    "ci",
    max_examples=60,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
    derandomize=True,
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

REPO = Path(__file__).resolve().parents[1]
SHARED_DATA = REPO.parent / "shared" / "data"


@pytest.fixture(scope="session")
def paper_results() -> ExperimentResults:
    """The paper's experiment at its defaults (what `primimit demo` runs), computed once per
    test process: about 45 s here, and the report, plot and experiment tests all read it
    (none of them changes it: the results are frozen)."""
    return paper_experiment()
