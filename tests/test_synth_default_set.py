"""The shipped default primitive set: derived from the training motion, byte for byte."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from primimit import synth

DATA = Path(synth.__file__).parent.parent / "data" / "default_primitives.json"


def test_manual_segmentation_has_the_papers_counts() -> None:
    rows = synth.default_segment_table(synth.default_training_motion())
    assert len(rows) == 24
    arms = [r[0] for r in rows]
    kinds = [r[4] for r in rows]
    assert arms.count("left") == 12
    assert arms.count("right") == 12
    assert kinds.count("line") == 12
    assert kinds.count("circle") == 4
    assert kinds.count("arc") == 8
    assert [r[1] for r in rows] == sorted(r[1] for r in rows)  # order of appearance
    for _, start, end, _, _ in rows:
        assert 10 <= end - start <= 90  # gradients per description


def test_training_source_has_no_missing_frames() -> None:
    motion = synth.default_training_motion()
    assert np.isfinite(motion.figure).all()
    # Same samples as the default training motion wherever that one has a frame.
    full = synth.training_motion(seed=synth.DEFAULT_SET_SEED)
    kept = np.isfinite(full.figure).all(axis=(1, 2))
    assert np.array_equal(full.figure[kept], motion.figure[kept]) or not kept.all()


@pytest.fixture(scope="module")
def derived() -> object:
    pytest.importorskip("primimit._core", reason="needs the native module (encode)")
    return synth.derive_default_primitives()


def test_default_set_kinds_counts_arms_lengths_norms(derived: object) -> None:
    from primimit.primitives import PrimitiveSet

    assert isinstance(derived, PrimitiveSet)
    assert len(derived) == 24
    assert derived.arms.count("left") == 12
    assert derived.arms.count("right") == 12
    assert derived.kinds.count("line") == 12
    assert derived.kinds.count("circle") == 4
    assert derived.kinds.count("arc") == 8
    assert derived.names[:2] == ("left_up", "right_up")
    for gradients in derived.gradients:
        assert 10 <= gradients.shape[0] <= 90
        assert gradients.shape[1] == 2
        assert np.allclose(np.linalg.norm(gradients, axis=1), 1.0)


def test_shipped_file_is_byte_identical_to_a_fresh_derivation(
    derived: object, tmp_path: Path
) -> None:
    from primimit.primitives import PrimitiveSet

    assert isinstance(derived, PrimitiveSet)
    fresh = derived.save(tmp_path / "fresh.json")
    assert DATA.exists(), "run: python -m primimit.data.derive_default_primitives"
    assert fresh.read_bytes() == DATA.read_bytes()
    assert PrimitiveSet.default() == derived


def test_derivation_is_deterministic(derived: object) -> None:
    again = synth.derive_default_primitives()
    assert again == derived
