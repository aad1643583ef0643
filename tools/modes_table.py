"""The modes' table: ``mode="paper"`` against ``mode="decoder"``, side by side, one run.

1. Segment precision / recall / F1 (DESIGN.md section 7 rule) on the synthetic training
   motion and the six test motions at d = 0 and d = 5, the noise sweep on the training
   motion (d = 0 .. 25, seeds 0..2) and all seven motions performed 0.7x and 1.4x as fast;
   the default primitive set throughout. Idle detections are not primitive segments and
   are left out before scoring (the default set has none).
2. MSRC-12 (read from ``../shared/data/msrc12``, research use only, never copied): per
   gesture the share of frames of each kind (in a valid segment of that kind; "idle":
   explained by the decoder's idle state; "none": neither), both
   hands of all 48 recordings, both modes; then line / circle / arc as shares of the
   frames in valid primitive segments ("of moving"); then the goal gestures for persons
   p01 and p03 (on which the chance-calibrated mode's noise floor, before the decoder, was
   chosen) and p11 and p28 apart.
3. Pre-cut MSRC-12 repetitions (right hand, 0.8 s either side of each action point, up to
   12 per gesture, every 4th file): leave-one-out 1-NN accuracy with ``match`` in each
   mode and a plain DTW baseline.
4. Speed: T = 10^5 frames (``--frames``), 24 descriptions of lengths 15..60
   (response_table.py's case), median of 5 runs per mode, the modes taking turns.

Run: ``python tools/modes_table.py [--skip-msrc] [--frames T] [--json out.json]``.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import time
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

import numpy as np

import primimit
from primimit import synth
from primimit.evaluate import Validity, segment_validity
from primimit.pipeline import motion_streams, tracking_streams

sys.path.insert(0, str(Path(__file__).resolve().parent))
from response_table import inputs

MODES = ("paper", "decoder")
DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "msrc12"
KINDS = ("line", "circle", "arc", "idle", "none")
SWEEP = (0.0, 1.0, 3.0, 5.0, 7.0, 9.0, 15.0, 25.0)


def streams(motion: Any) -> dict[str, np.ndarray]:
    """Dropouts filled as the CLI does; linear interpolation where gaps are too long."""
    try:
        return motion_streams(motion).endpoints
    except primimit.PrimimitError:
        out = {}
        for arm, x in motion.endpoints.items():
            x = np.array(x, dtype=float)
            idx = np.arange(len(x))
            for k in range(x.shape[1]):
                bad = np.isnan(x[:, k])
                x[bad, k] = np.interp(idx[bad], idx[~bad], x[~bad, k])
            out[arm] = x
        return out


def motion(name: str, speed: float) -> Any:
    if name == "training":
        return (
            synth.default_training_motion()
            if speed == 1.0
            else synth.training_motion(0, speed=speed)
        )
    return synth.test_motion(name, 0, speed=speed)


def validity(m: Any, eps: dict[str, np.ndarray], mode: str, ps: primimit.PrimitiveSet) -> Validity:
    v = Validity(0, 0, 0, 0)
    for arm, x in eps.items():
        c = primimit.classify(x, ps, arm=arm, mode=mode)
        found = [s for s in c.valid if s.kind != "idle"]
        v = v + segment_validity(found, [t for t in m.truth if t.arm == arm])
    return v


def noisy_cells(m: Any, d: float, ps: primimit.PrimitiveSet) -> dict[str, Validity]:
    """Both modes' validity on motion ``m`` at level ``d`` (distortion seeds 0, 1, 2 pooled;
    the input itself at d = 0)."""
    eps = streams(m)
    cell = {mode: Validity(0, 0, 0, 0) for mode in MODES}
    for seed in (0, 1, 2) if d else (0,):
        noisy = synth.distort(eps, d, seed=seed) if d else eps
        for mode in MODES:
            cell[mode] = cell[mode] + validity(m, noisy, mode, ps)
    return cell


def synthetic(ps: primimit.PrimitiveSet) -> list[tuple[str, dict[str, Validity]]]:
    rows: list[tuple[str, dict[str, Validity]]] = []
    names = ("training", *synth.TEST_MOTIONS)
    for speed, levels in ((1.0, (0.0, 5.0)), (0.7, (0.0,)), (1.4, (0.0,))):
        for d in levels:
            pooled = {mode: Validity(0, 0, 0, 0) for mode in MODES}
            for name in names:
                m = motion(name, speed)
                cell = noisy_cells(m, d, ps)
                rows.append((f"{name}, d={d:g}, {speed:g}x", cell))
                if name != "training":
                    for mode in MODES:
                        pooled[mode] = pooled[mode] + cell[mode]
            rows.append((f"**six test motions pooled, d={d:g}, {speed:g}x**", pooled))
    m = motion("training", 1.0)
    eps = streams(m)
    for d in SWEEP:
        cell = {mode: Validity(0, 0, 0, 0) for mode in MODES}
        for seed in (0, 1, 2):
            noisy = synth.distort(eps, d, seed=seed) if d else eps
            for mode in MODES:
                cell[mode] = cell[mode] + validity(m, noisy, mode, ps)
        rows.append((f"sweep (training), d={d:g}", cell))
    return rows


def gestures() -> dict[str, str]:
    with (DATA / "sequences.csv").open() as handle:
        return {row["seq_name"]: row["gesture"] for row in csv.DictReader(handle)}


TUNING = ("p01", "p03")
"""Persons whose recordings the chance-calibrated mode's noise floor was chosen on."""

GOAL_GESTURES = ("Wind it up", "Push right", "Duck", "Bow", "Kick")


def msrc(
    ps: primimit.PrimitiveSet,
) -> tuple[dict[str, dict[str, Counter[str]]], list[dict[str, Any]]]:
    """Frame kinds per gesture (keys ``gesture`` and ``gesture @ half``) and the cuts."""
    names = gestures()
    shares: dict[str, dict[str, Counter[str]]] = defaultdict(lambda: {m: Counter() for m in MODES})
    cuts: list[dict[str, Any]] = []
    for k, path in enumerate(sorted((DATA / "data").glob("*.csv"))):
        tracking = primimit.read_tracking(path)
        st = tracking_streams(tracking)
        gesture = names[path.stem]
        half = "p01+p03" if path.stem.endswith(TUNING) else "p11+p28"
        n = next(iter(st.endpoints.values())).shape[0]
        for mode in MODES:
            for arm, x in st.endpoints.items():
                c = primimit.classify(x, ps, arm=arm, nan="split", mode=mode)
                labels = np.full(n, "none", dtype=object)
                if c.idle is not None:
                    labels[1:][c.idle] = "idle"
                for s in c.valid:
                    labels[s.first_frame : s.last_frame + 1] = s.kind
                shares[gesture][mode].update(labels.tolist())
                shares[f"{gesture} @ {half}"][mode].update(labels.tolist())
        if k % 4 == 0:
            cleaned, _ = primimit.clean(tracking)
            times = cleaned.timestamps_s
            pad = round(0.8 * st.fps)
            x = st.endpoints["right"]
            taken = 0
            for tag in cleaned.annotations:
                if tag.kind != "action_point" or taken >= 12:
                    continue
                f = int(np.searchsorted(times, tag.time_s))
                piece = x[max(0, f - pad) : f + pad + 1]
                if piece.shape[0] > 10 and np.isfinite(piece).all():
                    cuts.append({"gesture": gesture, "trajectory": piece})
                    taken += 1
    return shares, cuts


def precut(cuts: list[dict[str, Any]]) -> dict[str, float]:
    gradients = [primimit.encode(c["trajectory"]) for c in cuts]
    keep = [i for i, g in enumerate(gradients) if np.any(g)]
    labels = [cuts[i]["gesture"] for i in keep]
    ps = primimit.PrimitiveSet.from_arrays(
        [gradients[i] for i in keep], names=[f"c{i}" for i in keep], kinds=labels
    )
    out = {}
    for mode in ("paper", "calibrated", "dtw"):
        hits = 0
        for j, i in enumerate(keep):
            m = primimit.match(cuts[i]["trajectory"], ps, mode=mode)
            d = m.distances.copy()
            d[j] = np.inf  # leave one out
            hits += labels[int(np.argmin(d))] == labels[j]
        out[mode] = hits / len(keep)
    out["n"] = float(len(keep))
    return out


def speed(frames: int, repeat: int = 5) -> dict[str, float]:
    """Frames/s of each mode: the median of ``repeat`` runs, the modes taking turns so the
    shared host's drift falls on both alike."""
    trajectory, ps = inputs(frames)
    times: dict[str, list[float]] = {mode: [] for mode in MODES}
    for mode in MODES:
        primimit.classify(trajectory[:20_000], ps, mode=mode)
    for _ in range(repeat):
        for mode in MODES:
            start = time.perf_counter()
            primimit.classify(trajectory, ps, mode=mode)
            times[mode].append(time.perf_counter() - start)
    return {mode: frames / float(np.median(t)) for mode, t in times.items()}


def kind_cells(counts: Counter[str]) -> str:
    """Shares of all frames per kind, then of the primitive kinds among themselves."""
    total = sum(counts.values())
    moving = sum(counts.get(k, 0) for k in KINDS[:3])
    cells = [f"{100 * counts.get(k, 0) / total:.0f}%" for k in KINDS]
    cells += [f"{100 * counts.get(k, 0) / max(moving, 1):.0f}%" for k in KINDS[:3]]
    return " | ".join(cells)


def fmt(v: Validity) -> str:
    return f"{v.precision:.2f} | {v.recall:.2f} | {v.f1:.2f}"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--skip-msrc", action="store_true")
    parser.add_argument("--frames", type=int, default=100_000, help="speed row's T")
    parser.add_argument("--json")
    args = parser.parse_args()
    ps = primimit.PrimitiveSet.default()
    doc: dict[str, Any] = {}
    print("| condition | paper P | R | F1 | decoder P | R | F1 |")
    print("|---|---|---|---|---|---|---|")
    for label, cell in synthetic(ps):
        print(f"| {label} | {fmt(cell['paper'])} | {fmt(cell['decoder'])} |", flush=True)
        doc[label] = {m: v.to_dict() for m, v in cell.items()}
    if not args.skip_msrc and DATA.exists():
        shares, cuts = msrc(ps)
        print("\n| gesture | mode | " + " | ".join(KINDS) + " | of moving: line | circle | arc |")
        print("|---|---|" + "---|" * (len(KINDS) + 3))
        for g in sorted(shares, key=lambda g: ("@" in g, g not in GOAL_GESTURES, g.lower())):
            if "@" in g and g.split(" @ ")[0] not in GOAL_GESTURES:
                continue
            for mode in MODES:
                print(f"| {g} | {mode} | {kind_cells(shares[g][mode])} |")
        doc["msrc"] = {g: {m: dict(c) for m, c in v.items()} for g, v in shares.items()}
        acc = precut(cuts)
        print(
            f"\npre-cut 1-NN accuracy over {acc['n']:.0f} MSRC-12 cuts:",
            {k: round(v, 3) for k, v in acc.items() if k != "n"},
        )
        doc["precut"] = acc
    rates = speed(args.frames)
    print(
        f"\nspeed (T = {args.frames:.0e}, N = 24): paper {rates['paper']:.3g} frames/s, decoder"
        f" {rates['decoder']:.3g} frames/s, ratio {rates['decoder'] / rates['paper']:.3f}"
    )
    doc["speed"] = rates
    if args.json:
        Path(args.json).write_text(json.dumps(doc, indent=1))


if __name__ == "__main__":
    main()
