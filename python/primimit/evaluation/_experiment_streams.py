"""The per-stream part of :mod:`primimit.experiment`: inputs coerced, each stream evaluated.

The public functions (``evaluate_motion``, ``noise_sweep``, ``paper_experiment``) stay in
:mod:`primimit.experiment`; this module holds what they share underneath: the checked
options (:class:`_Options`), a motion's streams with dropouts filled (:func:`_streams`),
its ground truth as rows (:func:`_truth_rows`), the sweep's seeds (:func:`_seeds`), and
the evaluation of each stream (:func:`_evaluate_streams`: classify, reconstruct, score)
with the noise sweep's per-seed row (:func:`_sweep_row`). Separate so the public module
reads as the experiment's procedure, and this one as the arithmetic of one stream.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._common import limits as _limits
from .._common.arrays import FloatArray
from .._common.validate import (
    as_trajectory,
    check_choice,
    check_count,
    check_fraction,
    check_nonnegative,
)
from ..classification import MODES, classify
from ..errors import ParameterError
from ..primitives import PrimitiveSet, SegmentRow
from ._plugins import Reconstructor, as_reconstruction, segment_paths
from ._results import RECONSTRUCTION_MODES, SegmentPath, StreamResult, StreamTrace, pool
from .metrics import rms, segment_path_rms, segment_rms, segment_validity


@dataclass(frozen=True, slots=True)
class _Options:
    threshold: float
    arms: str
    min_overlap: float
    levels: tuple[float, ...]
    kind: str
    mode: str


def _options(
    threshold: float,
    arms: str,
    min_overlap: float,
    levels: Sequence[float],
    kind: str,
    mode: str,
) -> _Options:
    check_choice(arms, "arms", ("all", "same"))
    check_choice(kind, "distortion_kind", ("uniform", "gaussian"))
    check_choice(mode, "mode", MODES)
    return _Options(
        threshold=check_fraction(threshold, "threshold"),
        arms=arms,
        min_overlap=check_fraction(min_overlap, "min_overlap"),
        levels=tuple(
            check_nonnegative(d, "distortion_levels", maximum=_limits.NOISE) for d in levels
        ),
        kind=kind,
        mode=mode,
    )


def _evaluate_streams(
    streams: Mapping[str, FloatArray],
    rows: Sequence[SegmentRow],
    primitives: PrimitiveSet,
    opts: _Options,
    recon: Reconstructor | None,
    noisy: Mapping[float, Mapping[str, FloatArray]],
    filled: Mapping[str, int],
    keep_traces: bool,
    keep_responses: bool,
) -> dict[str, StreamResult]:
    return {
        arm: _evaluate_stream(
            arm,
            x,
            [r for r in rows if r.arm == arm],
            primitives,
            opts,
            recon,
            distorted={d: noisy[d][arm] for d in noisy},
            n_filled=filled.get(arm, 0),
            keep_traces=keep_traces,
            keep_responses=keep_responses,
        )
        for arm, x in streams.items()
    }


def _evaluate_stream(
    arm: str,
    trajectory: FloatArray,
    truth: Sequence[SegmentRow],
    primitives: PrimitiveSet,
    opts: _Options,
    recon: Reconstructor | None,
    *,
    distorted: Mapping[float, FloatArray],
    n_filled: int,
    keep_traces: bool,
    keep_responses: bool,
) -> StreamResult:
    c = classify(
        trajectory,
        primitives,
        threshold=opts.threshold,
        arm=arm,
        arms=opts.arms,
        # the decoder computes no Eq. 5 responses: its traces hold Q and L only
        keep_responses=keep_responses and opts.mode == "paper",
        mode=opts.mode,
    )
    reconstructions: dict[str, FloatArray] = {}
    paths: dict[str, tuple[SegmentPath, ...]] = {}
    seg_rms: dict[str, float] = {}
    if recon is not None:
        for mode in RECONSTRUCTION_MODES:
            out = recon(trajectory, c, primitives, mode=mode)
            reconstructions[mode] = as_reconstruction(out, trajectory.shape, mode)
            own = segment_paths(out, trajectory.shape)
            if own is None:
                seg_rms[mode] = segment_rms(trajectory, reconstructions[mode], c.valid)
            else:
                paths[mode] = own
                seg_rms[mode] = segment_path_rms(trajectory, own)
    trace = None
    if keep_traces:
        trace = StreamTrace(
            trajectory, c.best, c.best_response, c.responses, reconstructions, paths
        )
    return StreamResult(
        arm=arm,
        n_frames=int(trajectory.shape[0]),
        n_filled=n_filled,
        n_segments=len(c.segments),
        valid=c.valid,
        validity=segment_validity(c.valid, truth, min_overlap=opts.min_overlap),
        reconstruction_rms={m: rms(trajectory, r) for m, r in reconstructions.items()},
        segment_rms=seg_rms,
        distortion_rms={d: rms(trajectory, x) for d, x in distorted.items()},
        trace=trace,
    )


def _sweep_row(results: Mapping[str, StreamResult]) -> dict[str, float]:
    v = pool(r.validity for r in results.values())
    row = {
        "precision": v.precision,
        "recall": v.recall,
        "f1": v.f1,
        "true_positives": float(v.true_positives),
        "false_positives": float(v.false_positives),
        "false_negatives": float(v.false_negatives),
        "n_valid": float(sum(len(r.valid) for r in results.values())),
    }
    for metric in ("reconstruction_rms", "segment_rms"):
        modes = {m for r in results.values() for m in getattr(r, metric)}
        for mode in sorted(modes):
            values = [getattr(r, metric)[mode] for r in results.values()]
            finite = [x for x in values if np.isfinite(x)]
            row[f"{metric}:{mode}"] = float(np.mean(finite)) if finite else float("nan")
    return row


def _fill_gaps(trajectory: Any, name: str) -> tuple[FloatArray, int]:
    # Linear interpolation keeps frame indices aligned with the ground truth, which trimming
    # (primimit.io.clean) would shift; the edges hold the nearest valid frame.
    x = as_trajectory(trajectory, name, allow_nan=True)
    bad = np.isnan(x).any(axis=1)
    if not bad.any():
        return x, 0
    if bad.all():
        raise ParameterError(f"{name}: expected at least one finite frame, got none")
    t = np.arange(len(x), dtype=np.float64)
    for k in range(x.shape[1]):
        x[bad, k] = np.interp(t[bad], t[~bad], x[~bad, k])
    return x, int(bad.sum())


def _streams(motion: Any) -> tuple[dict[str, FloatArray], dict[str, int]]:
    if hasattr(motion, "figure") and hasattr(motion, "endpoints"):
        from ..pipeline import motion_streams

        raw = {str(k): np.asarray(v, dtype=np.float64) for k, v in motion.endpoints.items()}
        cleaned = motion_streams(motion).endpoints
        changed = {
            k: int((~np.isclose(raw[k], cleaned[k], equal_nan=False)).any(axis=1).sum())
            for k in cleaned
        }
        return {k: np.array(v, dtype=np.float64) for k, v in cleaned.items()}, changed
    streams = getattr(motion, "endpoints", motion)
    if not isinstance(streams, Mapping) or not streams:
        raise ParameterError(
            f"motion: expected a mapping of arm to trajectory or a Motion, got {type(motion)}"
        )
    out: dict[str, FloatArray] = {}
    filled: dict[str, int] = {}
    for key, value in streams.items():
        out[str(key)], filled[str(key)] = _fill_gaps(value, f"motion[{key!r}]")
    if len({v.shape[0] for v in out.values()}) != 1:
        shapes = {k: v.shape for k, v in out.items()}
        raise ParameterError(f"motion: expected streams of equal length, got {shapes}")
    return out, filled


def _truth_rows(truth: Any, streams: Mapping[str, FloatArray]) -> list[SegmentRow]:
    if truth is None:
        raise ParameterError("truth: expected ground-truth segments, got None")
    rows = []
    n_frames = min(v.shape[0] for v in streams.values())
    for t in truth:
        row = SegmentRow(
            str(t.arm), int(t.start_frame), int(t.end_frame), str(t.name), str(t.kind)
        )
        if row.arm not in streams:
            raise ParameterError(f"truth: expected arms among {sorted(streams)}, got {row.arm!r}")
        if not 0 <= row.start_frame <= row.end_frame < n_frames:
            # a reversed or out-of-range row would only ever count as a missed segment
            raise ParameterError(
                f"truth: expected 0 <= start_frame <= end_frame < {n_frames} (the motion's "
                f"frames), got {row.start_frame}..{row.end_frame} ({row.arm} {row.name!r})"
            )
        rows.append(row)
    return rows


def _seeds(seeds: int | Sequence[int], *, start: int = 0) -> list[int]:
    # (a float failed as TypeError, "not iterable"; range(2**31) ran out of memory)
    if isinstance(seeds, bool) or not isinstance(seeds, int | np.integer | Sequence | np.ndarray):
        raise ParameterError(f"seeds: expected a count or a sequence of int, got {seeds!r}")
    if isinstance(seeds, int | np.integer):
        count = check_count(seeds, "seeds", minimum=1, maximum=_limits.SEEDS)
        return [start + k for k in range(count)]
    out = [check_count(s, "seeds") for s in seeds]
    if len(out) > _limits.SEEDS:
        raise ParameterError(_limits.too_large("seeds", len(out), _limits.SEEDS, "seeds"))
    if not out:
        raise ParameterError("seeds: expected at least one seed, got none")
    return out
