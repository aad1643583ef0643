"""The real MSRC-12 Kinect recordings: every file reads, cleans and attends quietly.

The data stays in ``../shared/data/msrc12/`` beside the repository (research use only, see
its README); these tests skip when it is absent.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from primimit.attention import attend
from primimit.io import clean, read_tracking

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "msrc12" / "data"
FILES = sorted(DATA.glob("*.csv")) if DATA.is_dir() else []


def _need_data() -> None:
    if not FILES:
        pytest.skip(f"MSRC-12 data not found at {DATA}")


def test_every_file_reads_cleans_and_attends_without_warnings() -> None:
    _need_data()
    assert len(FILES) == 48
    total_tags = 0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for path in FILES:
            rec = read_tracking(path)
            assert rec.format == "kinect"
            assert rec.n_joints == 20
            cleaned, report = clean(rec)
            assert report.n_frames_out > 500
            assert len(report.pieces) >= 1
            # Hands must be present through nearly all of the cleaned recording.
            att = attend(cleaned)
            present = np.isfinite(att.endpoints["right"]).all(axis=1).mean()
            assert present > 0.95, (path.name, present)
            assert 0.25 < att.measurements.shoulder_width < 0.45
            total_tags += len(cleaned.annotations)
    assert total_tags >= 480  # 488 tags in the subset; a few may fall outside the clean span


def test_action_points_match_the_converted_npz() -> None:
    _need_data()
    npz_path = DATA.parent / "msrc12_upperbody_subset.npz"
    if not npz_path.exists():
        pytest.skip(f"{npz_path} not found")
    with np.load(npz_path, allow_pickle=False) as npz:
        names = [str(n) for n in npz["seq_names"]]
        offsets, ap, apo = (
            npz["seq_offsets"],
            npz["action_point_frame"],
            npz["action_point_offsets"],
        )
        positions = npz["positions"]
    for i, name in enumerate(names[:12]):
        rec = read_tracking(DATA / f"{name}.csv")
        frames = [a.frame for a in rec.annotations]
        assert frames == sorted(ap[apo[i] : apo[i + 1]].tolist())
        block = positions[offsets[i] : offsets[i + 1]].astype(np.float64)
        tracked = np.isfinite(rec.positions[:, :12]).all(axis=2)
        assert np.allclose(rec.positions[:, :12][tracked], block[tracked], atol=1e-6)
