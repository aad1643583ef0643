"""Segment validity of a synthetic motion in the calibrated mode (test helper)."""

from __future__ import annotations

import primimit
from primimit.evaluate import Validity, segment_validity


def calibrated_validity(
    motion: primimit.synth.Motion,
    ps: primimit.PrimitiveSet,
    level: float = 0.0,
    seeds: tuple[int, ...] = (0, 1, 2),
) -> Validity:
    """Both arms pooled, against the truth's primitive segments; with ``level`` > 0 the
    streams distorted at that level with each of ``seeds``, pooled (``synth.distort``)."""
    streams = primimit.pipeline.motion_streams(motion).endpoints
    takes = [primimit.synth.distort(streams, level, seed=s) for s in seeds] if level else [streams]
    v = Validity(0, 0, 0, 0)
    for take in takes:
        for arm, x in take.items():
            c = primimit.classify(x, ps, arm=arm, mode="calibrated")
            found = [s for s in c.valid if s.kind != "idle"]
            v = v + segment_validity(found, [t for t in motion.truth if t.arm == arm])
    return v


def calibrated_recall(motion: primimit.synth.Motion, ps: primimit.PrimitiveSet) -> float:
    """Both arms pooled: the share of true primitive segments a valid segment matches."""
    return calibrated_validity(motion, ps).recall
