"""Where the "wind it up" hands loop: the image plane against the plane of the 3-D motion.

For each MSRC-12 "wind it up" recording (persons p01, p03, p11, p28; read from
``../shared/data/msrc12``, research use only, never copied) and each hand, the share of
moving frames that lie in a loop (the loop mask of ``docs/modes.md``: smoothed steps above
0.05 shoulder widths, in a run that turns one way through at least 300 degrees, opposite
turns under 0.3 rad per frame allowed), for these 2-D views of the 3-D body-frame hand path
(``attend(..., projection="3d")``, shoulder widths):

- the image (frontal) plane, as ``tracking_streams`` gives it to the classifier;
- the principal plane of the hand's velocities (PCA: the two largest axes), for the whole
  recording and per window of 60 or 90 frames (each window's steps projected onto its own
  plane, axes' signs kept from window to window);
- the sagittal (forward, up) and transverse (forward, left) planes.

Shares are of the frames moving in 3-D (steps above 0.05 shoulder widths), so the views
compare on one denominator; the image plane's share of its own moving frames is printed
too. The last columns are the variance shares of the velocity's principal axes.

With ``--classified``, instead: for the streams the classifier reads (``tracking_streams``,
the image plane), the share of loop-mask steps that ``mode="calibrated"`` labels circle
(in a valid circle segment) and the share of its circle steps that lie in a loop, per half.

Run: ``python benches/python/loop_planes.py [--classified]``.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

import primimit
from primimit.calibration import smooth

DATA = Path(__file__).resolve().parents[3] / "shared" / "data" / "msrc12"
PERSONS = ("p01", "p03", "p11", "p28")
MOVING = 0.05
"""Smoothed step (shoulder widths per frame) above which a frame moves."""
LOOP = np.radians(300.0)
BACK = 0.3
WINDOWS = (90, 60)


def loop_mask(path: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per step of the smoothed 2-D path: in a loop, and moving."""
    steps = np.diff(smooth(path), axis=0)
    moving = np.linalg.norm(steps, axis=1) > MOVING
    heading = np.arctan2(steps[:, 1], steps[:, 0])
    bend = np.angle(np.exp(1j * np.diff(heading)))  # from step k to step k + 1
    mask = np.zeros(len(steps), dtype=bool)
    for sense in (1.0, -1.0):
        k = 0
        while k < len(steps):
            if not moving[k]:
                k += 1
                continue
            j, total = k, 0.0
            while j + 1 < len(steps) and moving[j + 1] and sense * bend[j] > -BACK:
                total += sense * bend[j]
                j += 1
            if total >= LOOP:
                mask[k : j + 1] = True
            k = j + 1
    return mask, moving


def _axes(velocities: np.ndarray) -> np.ndarray:
    _, _, vt = np.linalg.svd(velocities - velocities.mean(axis=0), full_matrices=False)
    return vt


def principal_plane(path: np.ndarray, window: int | None) -> np.ndarray:
    """The 3-D path's steps projected onto its velocities' principal plane, summed again."""
    velocities = np.diff(smooth(path), axis=0)
    steps = np.diff(path, axis=0)
    if window is None:
        return path @ _axes(velocities)[:2].T
    projected = np.zeros((len(steps), 2))
    previous: np.ndarray | None = None
    for a in range(0, len(steps), window):
        b = min(len(steps), a + window)
        lo, hi = max(0, a - window // 2), min(len(velocities), b + window // 2)
        vt = _axes(velocities[lo:hi])[:2]
        if previous is not None:
            vt = vt * np.sign(np.sum(vt * previous, axis=1, keepdims=True) + 1e-12)
        previous = vt
        projected[a:b] = steps[a:b] @ vt.T
    return np.vstack([np.zeros((1, 2)), np.cumsum(projected, axis=0)])


def views(path: np.ndarray) -> dict[str, np.ndarray]:
    """2-D views of a (forward, left, up) path."""
    out = {"image": np.column_stack([path[:, 1], -path[:, 2]])}
    out["principal"] = principal_plane(path, None)
    for w in WINDOWS:
        out[f"principal/{w}"] = principal_plane(path, w)
    out["sagittal"] = path[:, [0, 2]]
    out["transverse"] = path[:, [0, 1]]
    return out


def wind_it_up() -> dict[str, str]:
    """Recording name of each person's "wind it up"."""
    with (DATA / "sequences.csv").open() as handle:
        return {
            row["seq_name"].rsplit("_", 1)[1]: row["seq_name"]
            for row in csv.DictReader(handle)
            if row["gesture"] == "Wind it up"
        }


def classified() -> None:
    """Loop steps labelled circle, and circle steps in a loop, per half of the persons."""
    ps = primimit.PrimitiveSet.default()
    counts: dict[str, np.ndarray] = {}
    for person, stem in wind_it_up().items():
        tracking = primimit.read_tracking(DATA / "data" / f"{stem}.csv")
        streams = primimit.pipeline.tracking_streams(tracking).endpoints
        for arm, x in streams.items():
            loop, _ = loop_mask(np.asarray(x, dtype=float))
            c = primimit.classify(x, ps, arm=arm, nan="split", mode="calibrated")
            circle = np.zeros(loop.size, dtype=bool)
            for s in c.valid:
                if s.kind == "circle":
                    circle[s.first_frame : s.last_frame] = True
            half = "p01+p03" if person in ("p01", "p03") else "p11+p28"
            both, seen = int((loop & circle).sum()), np.array([loop.sum(), circle.sum()])
            counts[half] = counts.get(half, np.zeros(3)) + np.r_[both, seen]
    print("| half | loop steps labelled circle | circle steps in a loop |")
    print("|---|---|---|")
    for half, (both, loops, circles) in sorted(counts.items()):
        print(f"| {half} | {both / loops:.2f} | {both / circles:.2f} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--classified", action="store_true")
    if parser.parse_args().classified:
        classified()
        return
    stems = wind_it_up()
    names = ["image", "principal", *(f"principal/{w}" for w in WINDOWS), "sagittal", "transverse"]
    print(
        "| person | hand | moving 3-D | image: loop / its moving | "
        + " | ".join(f"{n}: loop / moving 3-D" for n in names)
        + " | velocity variance shares |"
    )
    print("|---|---|---|---|" + "---|" * (len(names) + 1))
    totals: dict[str, dict[str, float]] = {}
    for person in PERSONS:
        cleaned, _ = primimit.clean(primimit.read_tracking(DATA / "data" / f"{stems[person]}.csv"))
        hands = primimit.attend(cleaned, projection="3d").endpoints
        for arm in ("left", "right"):
            path = np.asarray(hands[arm], dtype=float)
            moving3d = int(np.sum(np.linalg.norm(np.diff(smooth(path), axis=0), axis=1) > MOVING))
            masks = {n: loop_mask(v) for n, v in views(path).items()}
            share = np.linalg.svd(
                np.diff(smooth(path), axis=0) - np.diff(smooth(path), axis=0).mean(axis=0),
                compute_uv=False,
            )
            share = share**2 / np.sum(share**2)
            image, image_moving = masks["image"]
            half = "p01+p03" if person in ("p01", "p03") else "p11+p28"
            total = totals.setdefault(half, {})
            total["moving3d"] = total.get("moving3d", 0) + moving3d
            total["image moving"] = total.get("image moving", 0) + int(image_moving.sum())
            for n in names:
                total[n] = total.get(n, 0) + int(masks[n][0].sum())
            cells = " | ".join(f"{masks[n][0].sum() / moving3d:.2f}" for n in names)
            print(
                f"| {person} | {arm} | {moving3d} | {image.sum() / image_moving.sum():.2f} |"
                f" {cells} | {' / '.join(f'{s:.2f}' for s in share)} |"
            )
    for half, total in totals.items():
        cells = " | ".join(f"{total[n] / total['moving3d']:.2f}" for n in names)
        print(
            f"| **{half}** | both | {total['moving3d']:.0f} |"
            f" {total['image'] / total['image moving']:.2f} | {cells} | |"
        )


if __name__ == "__main__":
    main()
