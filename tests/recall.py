"""Recall of a synthetic motion's primitive segments in the calibrated mode (test helper)."""

from __future__ import annotations

import primimit
from primimit.evaluate import segment_validity


def calibrated_recall(motion: primimit.synth.Motion, ps: primimit.PrimitiveSet) -> float:
    """Both arms pooled: the share of true primitive segments a valid segment matches."""
    v = None
    for arm, x in primimit.pipeline.motion_streams(motion).endpoints.items():
        c = primimit.classify(x, ps, arm=arm, mode="calibrated")
        found = [s for s in c.valid if s.kind != "idle"]
        w = segment_validity(found, [t for t in motion.truth if t.arm == arm])
        v = w if v is None else v + w
    assert v is not None
    return v.recall
