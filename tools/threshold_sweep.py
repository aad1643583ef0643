"""The measurement behind ``primimit.DEFAULT_THRESHOLD``: segment precision / recall (DESIGN
section 7 rule) of the paper's classifier with the default primitive set, per validation
fraction ``a`` of Eq. 6, on the training motion the set was derived from, a second
performance of it, and the six test motions (seed 0).

Run: ``python tools/threshold_sweep.py``.
"""

from __future__ import annotations

import primimit
from primimit import evaluate, synth
from primimit.pipeline import motion_streams

THRESHOLDS = (0.005, 0.01, 0.02, 0.03, 0.05, 0.1, 0.2)


def main() -> None:
    ps = primimit.PrimitiveSet.default()
    motions = {
        "training (set's source)": synth.default_training_motion(),
        "training, seed 0": synth.training_motion(seed=0),
        "training, seed 1": synth.training_motion(seed=1),
    }
    motions.update({name: synth.test_motion(name, seed=0) for name in synth.TEST_MOTIONS})
    print("| motion | " + " | ".join(f"a = {a}" for a in THRESHOLDS) + " |")
    print("|---|" + "---|" * len(THRESHOLDS))
    for name, motion in motions.items():
        streams = motion_streams(motion)
        cells = []
        for a in THRESHOLDS:
            total = evaluate.Validity(0, 0, 0, 0)
            for arm, c in primimit.classify_body(streams.endpoints, ps, threshold=a).items():
                truth = [t for t in streams.truth if t.arm == arm]
                total = total + evaluate.segment_validity(c.valid, truth)
            cells.append(f"{total.precision:.2f} / {total.recall:.2f}")
        print(f"| {name} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
