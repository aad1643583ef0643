"""`primimit.plot.learned_primitives`: a learned set drawn with its clusters (issue 27)."""

from __future__ import annotations

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 - after choosing the backend

from primimit import plot  # noqa: E402
from primimit.learning import learn_clusters  # noqa: E402


def test_draws_every_description_over_its_members() -> None:
    t = np.linspace(0.0, 1.0, 30)
    s = 10 * t**3 - 15 * t**4 + 6 * t**5
    still = np.zeros((10, 2))
    right, up = np.column_stack([100 * s, 0 * s]), np.column_stack([0 * s, -100 * s])
    there, top = np.array([100.0, 0.0]), np.array([100.0, -100.0])
    x = np.concatenate([still, right, still + there, up + there, still + top])
    x = x + np.random.default_rng(0).normal(0.0, 0.3, x.shape)
    learning = learn_clusters([x, x[::-1], x], n_primitives=4)
    ax = plot.learned_primitives(learning, members=2)
    # per description: its path, and its members (two at most)
    sizes = np.bincount(learning.labels, minlength=4)
    assert sorted(sizes.tolist()) == [1, 1, 2, 2]
    assert len(ax.lines) == 4 + int(np.minimum(sizes, 2).sum())
    assert "Learned descriptions (4)" in ax.get_title()
    plt.close("all")
