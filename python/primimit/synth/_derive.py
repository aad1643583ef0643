"""Derive the shipped default primitive set from the training motion (Eq. 4).

The paper derived its 24 descriptions from a real, tracked and manually segmented training
performance, so ours come from a performance too: ``training_motion(seed=0)`` with the
performer's variability, tremor and the tracker's jitter and drift, because a real
tracker's descriptions carry them. Dropped frames and glitches are off (their random
streams are independent, so every other sample is unchanged): a description cannot hold a
missing frame, and a person segmenting by hand would not keep a glitch inside one.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ._motion import Motion
from ._motions import training_motion
from ._truth import PRIMITIVE_KINDS, SEGMENT_TABLE_HEADER, SegmentRow
from ._variability import TrackerNoise

if TYPE_CHECKING:
    from ..primitives import PrimitiveSet

__all__ = [
    "DEFAULT_SET_SEED",
    "default_segment_table",
    "default_training_motion",
    "derive_default_primitives",
]

DEFAULT_SET_SEED = 0
"""Seed of the training motion the shipped set is derived from."""


def default_training_motion(seed: int = DEFAULT_SET_SEED) -> Motion:
    """Return the performance the default set is derived from (no dropouts or glitches).

    Examples
    --------
    >>> import numpy as np
    >>> motion = default_training_motion()
    >>> bool(np.isfinite(motion.figure).all())
    True
    """
    return training_motion(seed=seed, tracker=TrackerNoise(dropout_rate=0.0, glitch_rate=0.0))


def default_segment_table(motion: Motion) -> list[SegmentRow]:
    """Return the manual segmentation: primitive segments named ``<arm>_<name>``.

    Ordered by start frame, left before right at equal starts: the descriptions are then
    indexed in the order they appear in the training sequence, as in the paper (which gives
    Fig. 11 its stair steps), and the kinds come out as 12 lines, 4 circles, 8 arcs.

    Examples
    --------
    >>> rows = default_segment_table(default_training_motion())
    >>> [r[3] for r in rows[:4]]
    ['left_up', 'right_up', 'left_down', 'right_down']
    """
    rows = [
        (s.arm, s.start_frame, s.end_frame, f"{s.arm}_{s.name}", s.kind)
        for s in motion.truth
        if s.kind in PRIMITIVE_KINDS
    ]
    rows.sort(key=lambda r: (r[1], 0 if r[0] == "left" else 1))
    return rows


def derive_default_primitives(seed: int = DEFAULT_SET_SEED) -> PrimitiveSet:
    """Derive the default primitive set: 24 descriptions by Eq. 4 from the training motion.

    Parameters
    ----------
    seed : int
        Seed of the training performance; the shipped file uses :data:`DEFAULT_SET_SEED`.

    Returns
    -------
    PrimitiveSet
        12 descriptions per arm: 12 lines, 4 circles and 8 arcs in all.
    """
    from ..primitives import PrimitiveSet

    motion = default_training_motion(seed)
    table: list[dict[str, Any]] = [
        dict(zip(SEGMENT_TABLE_HEADER, row, strict=True)) for row in default_segment_table(motion)
    ]
    provenance: dict[str, str | int | float | bool | None] = {
        "source": "primimit.synth.derive_default_primitives",
        "motion": "training (Table 1), no dropouts or glitches",
        "seed": seed,
        "fps": motion.fps,
        "image_size": f"{motion.image_size[0]}x{motion.image_size[1]}",
        "units": "px",
    }
    return PrimitiveSet.from_segments(motion.endpoints, table, provenance=provenance)
