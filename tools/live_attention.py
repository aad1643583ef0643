"""How far a live stream's warm-up body frame is from the batch's, on the MSRC-12 recordings.

Each shared MSRC-12 recording is cleaned; `primimit.attend` puts its hands in the body
frame measured on the whole recording (the batch), `primimit.io.LiveAttention` in one
measured on the stream's first ``--warmup-s`` (the live default without ``--body``). Per
recording: the scale's ratio, the angle between the two frames' axes, and the RMS distance
between the two hand paths in shoulder widths. Prints the median and the worst.

Run: ``python tools/live_attention.py [--data DIR] [--warmup-s 3]`` (docs/live.md).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

from primimit.attention import attend
from primimit.io import LiveAttention, clean, read_tracking

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "msrc12" / "data"


def measure(path: Path, warmup_s: float) -> tuple[float, float, float]:
    """(scale ratio live / batch, axes angle in degrees, hands RMS in shoulder widths)."""
    rec, _ = clean(read_tracking(path))
    batch = attend(rec)
    roles = batch.joints
    frames = {r: rec.joint(roles[r]) for r in ("left_shoulder", "right_shoulder")}
    for arm in ("left", "right"):
        frames[f"{arm}_wrist"] = rec.joint(roles[f"{arm}_{batch.endpoint_joints[arm]}"])
    frames["hip_centre"] = rec.joint(roles["hip_centre"])
    live = LiveAttention(fps=rec.fps, warmup_s=warmup_s)
    # one frame per push, as the frames arrive (the result is the same for any chunking)
    parts = [live.push({r: v[k : k + 1] for r, v in frames.items()}) for k in range(rec.n_frames)]
    out = np.concatenate([*parts, live.flush()])
    body, whole = live.body_frame, batch.body_frame
    assert body is not None
    assert whole is not None
    assert body.matrix is not None
    assert whole.matrix is not None
    cosines = np.clip(np.sum(body.matrix * whole.matrix, axis=1), -1.0, 1.0)
    angle = math.degrees(float(np.max(np.arccos(cosines))))
    hands = np.stack([batch.endpoints["left"], batch.endpoints["right"]], axis=1)
    both = np.isfinite(out).all(axis=2) & np.isfinite(hands).all(axis=2)
    rms = float(np.sqrt(np.mean(np.sum((out - hands) ** 2, axis=2)[both])))
    return body.scale / whole.scale, angle, rms


def main() -> None:
    """Print the per-recording figures' median and worst."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=DATA)
    parser.add_argument("--warmup-s", type=float, default=3.0)
    args = parser.parse_args()
    files = sorted(args.data.glob("*.csv"))
    if not files:
        raise SystemExit(f"no MSRC-12 recordings at {args.data}")
    rows = np.array([measure(f, args.warmup_s) for f in files])
    off = np.abs(rows[:, 0] - 1.0)
    print(f"{len(files)} recordings, warm-up {args.warmup_s} s")
    print(
        f"scale live / batch: median |1 - ratio| {np.median(off):.3f}, "
        f"worst ratio {rows[np.argmax(off), 0]:.3f}"
    )
    print(f"axes angle, degrees: median {np.median(rows[:, 1]):.2f}, worst {rows[:, 1].max():.2f}")
    print(
        f"hands RMS, shoulder widths: median {np.median(rows[:, 2]):.3f}, "
        f"worst {rows[:, 2].max():.3f}"
    )


if __name__ == "__main__":
    main()
