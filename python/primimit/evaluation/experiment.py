"""The paper's experiment (Sec. 6) as functions, with results that save to JSON.

:func:`paper_experiment` runs the four evaluation procedures of Section 6 on the built-in
motions: for the training motion and the six test motions of Table 2, the whole-motion RMS
of each reconstruction against the input and of the distortions ``d = 5`` and ``d = 15``
against the input (the paper's Fig. 9), the mean per-segment RMS, and segment validity;
and :func:`noise_sweep` at ``d = 0, 1, 3, 5, 7, 9, 15, 25`` on the training motion with
several seeds. :func:`evaluate_motion` does the per-motion part for any labelled motion.

Each arm's stream is classified on its own with ``arms="all"`` (every description
competes, as in the paper's Fig. 6) at ``primimit.DEFAULT_THRESHOLD``, by the paper's
classifier unless ``mode="decoder"`` is asked for (``docs/decoder.md``). Tracker dropouts
are filled first without trimming, so frame indices stay those of the ground truth: a
synthetic ``Motion`` goes through ``primimit.pipeline.motion_streams`` (the CLI's
cleaning), plain arrays through linear interpolation with the edges held. The number of
frames changed is recorded.

Reconstruction is ``primimit.reconstruction.reconstruct_segments`` (or ``reconstruct``)
when it can be imported; otherwise the reconstruction numbers are absent (never
estimated) and :attr:`ExperimentResults.notes` says why. A function with the same
signature can be passed as ``reconstructor``. The per-segment RMS is each valid
segment's own reconstruction against the input over the frames it spans (the paper's
"reconstruction of each individual segment"), or, when the reconstructor returns only a
trajectory, that trajectory over each valid segment's frames.

The robot (``primimit.actuate``, through ``primimit.retarget``) is driven along each
motion's reconstruction the same way when it can be imported (``imitator=``); its hand
paths and tracking error are kept in :attr:`MotionResult.robot`.

Examples
--------
>>> from primimit.experiment import paper_experiment
>>> results = paper_experiment(motions=("throwing",), sweep_levels=(0.0, 5.0), sweep_seeds=2)
>>> results.training.validity.true_positives, results.training.validity.false_positives
(24, 0)
>>> [level.level for level in results.sweep.levels]
[0.0, 5.0]
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Any, Literal

import numpy as np

from .._common import limits as _limits
from .._common.validate import check_choice, check_nonnegative, check_seed
from ..classification import DEFAULT_MODE, DEFAULT_THRESHOLD, Segment
from ..errors import ParameterError
from ..primitives import PrimitiveSet
from ._experiment_streams import (
    _evaluate_streams,
    _options,
    _seeds,
    _streams,
    _sweep_row,
    _truth_rows,
)
from ._plugins import Imitator, Reconstructor, imitate, resolve_imitator, resolve_reconstructor
from ._results import (
    FORMAT,
    RECONSTRUCTION_MODES,
    SWEEP_METRICS,
    ExperimentResults,
    MotionResult,
    NoiseSweep,
    RobotResult,
    SegmentPath,
    StreamResult,
    StreamTrace,
    SweepLevel,
)

__all__ = [
    "DISTORTION_LEVELS",
    "FORMAT",
    "RECONSTRUCTION_MODES",
    "SWEEP_LEVELS",
    "SWEEP_METRICS",
    "ExperimentResults",
    "Imitator",
    "MotionResult",
    "NoiseSweep",
    "Progress",
    "Reconstructor",
    "RobotResult",
    "SegmentPath",
    "StreamResult",
    "StreamTrace",
    "SweepLevel",
    "evaluate_motion",
    "noise_sweep",
    "paper_experiment",
    "paper_motion",
]

SWEEP_LEVELS = (0.0, 1.0, 3.0, 5.0, 7.0, 9.0, 15.0, 25.0)
"""Distortion levels of the paper's noise sweep (pixels)."""

DISTORTION_LEVELS = (5.0, 15.0)
"""Distortions the reconstructions are compared with (the paper's Fig. 9)."""

Progress = Callable[[str, int, int], None]
"""``progress(message, done, total)``: called between steps; library code never prints."""


# -- the pipeline ---------------------------------------------------------------------------


def evaluate_motion(
    motion: Any,
    primitives: PrimitiveSet | None = None,
    *,
    truth: Sequence[Any] | None = None,
    name: str | None = None,
    fps: float | None = None,
    seed: int | None = 0,
    threshold: float = DEFAULT_THRESHOLD,
    arms: str = "all",
    min_overlap: float = 0.5,
    distortion_levels: Sequence[float] = DISTORTION_LEVELS,
    distortion_kind: str = "uniform",
    reconstructor: Reconstructor | Literal["auto"] | None = "auto",
    keep_traces: bool = True,
    keep_responses: bool = False,
    mode: str = DEFAULT_MODE,
) -> MotionResult:
    """Classify, reconstruct and evaluate one labelled motion, arm by arm.

    Parameters
    ----------
    motion : Motion, object with ``endpoints``, or mapping of arm to array
        The end-point streams, ``(n_frames, n_dims)`` each; dropouts (NaN rows) are
        filled as the module docstring says.
    primitives : PrimitiveSet, optional
        Default ``PrimitiveSet.default()``.
    truth : sequence of TruthSegment or SegmentRow, optional
        Ground truth (``arm``, ``kind``, ``start_frame``, ``end_frame``, ``name``);
        default ``motion.truth``.
    name : str, optional
        Default ``motion.name`` or ``"motion"``.
    fps : float, optional
        Default ``motion.fps`` or 30.
    seed : int or None, default 0
        Seed of the distortions; recorded as the motion's seed.
    threshold : float, default DEFAULT_THRESHOLD
        Validation fraction ``a`` (Eq. 6).
    arms : {"all", "same"}, default "all"
        Which descriptions compete (``primimit.classify``).
    min_overlap : float, default 0.5
        Matching rule of :func:`primimit.evaluate.segment_validity`.
    distortion_levels : sequence of float, default DISTORTION_LEVELS
        Levels ``d`` whose distortion RMS against the input is measured.
    distortion_kind : {"uniform", "gaussian"}, default "uniform"
        ``primimit.synth.distort`` kind.
    reconstructor : callable, "auto" or None, default "auto"
        ``"auto"`` uses ``primimit.reconstruction`` if importable; None skips it.
    keep_traces : bool, default True
        Keep the per-frame signals (for figures).
    keep_responses : bool, default False
        Also keep ``R_i(t)`` in the traces.
    mode : {"paper", "decoder", "calibrated"}, default DEFAULT_MODE
        The classifier (``primimit.classify``; ``docs/modes.md``).

    Returns
    -------
    MotionResult

    Raises
    ------
    ParameterError
        Bad options, no streams, or truth for an arm the motion does not have.
    ShapeError
        A stream of the wrong shape.
    """
    from ..synth import distort  # the performer is loaded only by the pipeline

    streams, filled = _streams(motion)
    primitives = PrimitiveSet.default() if primitives is None else primitives
    rows = _truth_rows(getattr(motion, "truth", None) if truth is None else truth, streams)
    opts = _options(threshold, arms, min_overlap, distortion_levels, distortion_kind, mode)
    recon, _ = resolve_reconstructor(reconstructor)
    # One random stream per level over both arms (sorted keys), as distort() does a Motion.
    noisy = {d: distort(streams, d, seed=seed, kind=opts.kind) for d in opts.levels}
    results = _evaluate_streams(
        streams, rows, primitives, opts, recon, noisy, filled, keep_traces, keep_responses
    )
    n_frames = next(iter(streams.values())).shape[0]
    return MotionResult(
        name=str(name if name is not None else getattr(motion, "name", "motion")),
        fps=float(fps if fps is not None else getattr(motion, "fps", 30.0)),
        seed=seed,
        n_frames=int(n_frames),
        truth=tuple(rows),
        streams=results,
    )


def noise_sweep(
    motion: Any,
    primitives: PrimitiveSet | None = None,
    *,
    truth: Sequence[Any] | None = None,
    levels: Sequence[float] = SWEEP_LEVELS,
    seeds: int | Sequence[int] = 5,
    kind: str = "uniform",
    threshold: float = DEFAULT_THRESHOLD,
    arms: str = "all",
    min_overlap: float = 0.5,
    reconstructor: Reconstructor | Literal["auto"] | None = "auto",
    progress: Progress | None = None,
    mode: str = DEFAULT_MODE,
) -> NoiseSweep:
    r"""Distort a labelled motion at increasing levels and evaluate each, over seeds.

    At each level ``d`` and seed, every stream becomes ``I_d(t) = d y(t) + I(t)``
    (``primimit.synth.distort``), is classified, and its valid segments are scored against
    the ground truth of the undistorted motion; reconstructions are compared with the
    distorted input the classifier saw. Validity counts are pooled over the arms.

    Parameters
    ----------
    motion : Motion, object with ``endpoints``, or mapping of arm to array
        The undistorted streams (NaN rows are filled first).
    primitives : PrimitiveSet, optional
        Default ``PrimitiveSet.default()``.
    truth : sequence of TruthSegment or SegmentRow, optional
        Default ``motion.truth``.
    levels : sequence of float, default SWEEP_LEVELS
        Distortion levels (pixels), sorted on use.
    seeds : int or sequence of int, default 5
        Distortion seeds, or how many (``0 .. seeds - 1``).
    kind : {"uniform", "gaussian"}, default "uniform"
        Distortion kind; ``"uniform"`` is the paper's.
    threshold, arms, min_overlap, reconstructor, mode
        As for :func:`evaluate_motion`.
    progress : callable, optional
        ``progress(message, done, total)`` after each level.

    Returns
    -------
    NoiseSweep

    Examples
    --------
    >>> from primimit import synth
    >>> sweep = noise_sweep(synth.default_training_motion(), levels=(0, 9), seeds=3)
    >>> float(sweep.means("recall")[0]), bool(sweep.means("recall")[1] < 1.0)
    (1.0, True)
    """
    from ..synth import distort  # the performer is loaded only by the pipeline

    streams, _ = _streams(motion)
    primitives = PrimitiveSet.default() if primitives is None else primitives
    rows = _truth_rows(getattr(motion, "truth", None) if truth is None else truth, streams)
    seed_list = _seeds(seeds)
    grid = sorted(check_nonnegative(d, "levels", maximum=_limits.NOISE) for d in levels)
    if not grid:
        raise ParameterError("levels: expected at least one level, got none")
    opts = _options(threshold, arms, min_overlap, (), kind, mode)
    recon, _ = resolve_reconstructor(reconstructor)
    out = []
    for k, level in enumerate(grid):
        per_seed: list[dict[str, float]] = []
        first_valid: dict[str, tuple[Segment, ...]] = {}
        for seed in seed_list:
            noisy = distort(streams, level, seed=seed, kind=kind)
            results = _evaluate_streams(noisy, rows, primitives, opts, recon, {}, {}, False, False)
            per_seed.append(_sweep_row(results))
            if not first_valid:
                first_valid = {arm: r.valid for arm, r in results.items()}
        names = list(per_seed[0])
        metrics = {m: tuple(row.get(m, np.nan) for row in per_seed) for m in names}
        out.append(SweepLevel(level, tuple(seed_list), metrics, first_valid))
        if progress is not None:
            progress(f"noise sweep d={level:g}", k + 1, len(grid))
    n_frames = next(iter(streams.values())).shape[0]
    return NoiseSweep(
        motion=str(getattr(motion, "name", "motion")),
        kind=kind,
        n_frames=int(n_frames),
        truth=tuple(rows),
        levels=tuple(out),
    )


def paper_motion(name: str, seed: int = 0) -> Any:
    """The performance :func:`paper_experiment` evaluates under ``name``.

    ``"training"`` is the performance the default set was derived from
    (``synth.default_training_motion``); any other name is a test motion of Table 2.
    """
    from .. import synth

    if name == "training":
        return synth.default_training_motion(seed)
    return synth.test_motion(name, seed=seed)


def paper_experiment(
    *,
    seed: int = 0,
    primitives: PrimitiveSet | None = None,
    motions: Sequence[str] | None = None,
    threshold: float = DEFAULT_THRESHOLD,
    arms: str = "all",
    min_overlap: float = 0.5,
    distortion_levels: Sequence[float] = DISTORTION_LEVELS,
    distortion_kind: str = "uniform",
    sweep_levels: Sequence[float] = SWEEP_LEVELS,
    sweep_seeds: int | Sequence[int] = 5,
    reconstructor: Reconstructor | Literal["auto"] | None = "auto",
    imitator: Imitator | Literal["auto"] | None = "auto",
    keep_traces: bool = True,
    progress: Progress | None = None,
    mode: str = DEFAULT_MODE,
) -> ExperimentResults:
    """Run the paper's Section 6 on the built-in motions.

    The training motion is ``primimit.synth.default_training_motion(seed)`` (with the
    default seed 0, exactly the performance the default set was derived from); the test
    motions are ``primimit.synth.test_motion(name, seed)``. Each is evaluated by
    :func:`evaluate_motion`; the training motion is then swept by :func:`noise_sweep`
    with ``sweep_seeds`` distortion seeds starting at ``seed``. The training motion's
    traces keep ``R_i(t)`` for the paper's Fig. 6.

    Parameters
    ----------
    seed : int, default 0
        Seed of the motions and the distortions.
    primitives : PrimitiveSet, optional
        Default ``PrimitiveSet.default()``.
    motions : sequence of str, optional
        Test motions; default all of ``primimit.synth.TEST_MOTIONS``.
    threshold, arms, min_overlap, distortion_levels, distortion_kind
        As for :func:`evaluate_motion`.
    sweep_levels : sequence of float, default SWEEP_LEVELS
        Levels of the noise sweep.
    sweep_seeds : int or sequence of int, default 5
        Seeds of the noise sweep, or how many.
    reconstructor : callable, "auto" or None, default "auto"
        As for :func:`evaluate_motion`.
    imitator : callable, "auto" or None, default "auto"
        The robot: ``imitator(via_points, fps=...)`` with ``primimit.actuate``'s
        signature, fed each motion's reconstruction (``"scaled"``, else ``"basic"``)
        retargeted by ``primimit.retarget``; ``"auto"`` uses ``primimit.actuate`` if
        importable; None skips the robot. Needs a reconstruction.
    keep_traces : bool, default True
        Keep per-frame signals for the figures of ``primimit.report``.
    progress : callable, optional
        ``progress(message, done, total)`` after each motion and sweep level.
    mode : {"paper", "decoder", "calibrated"}, default DEFAULT_MODE
        The classifier; the paper's reproduction is ``"paper"``.

    Returns
    -------
    ExperimentResults
    """
    from .. import __version__, synth

    started = time.perf_counter()
    check_seed(seed)  # before any work: the training motion, the sweep's seeds start here
    names = tuple(synth.TEST_MOTIONS if motions is None else motions)
    for motion_name in names:
        check_choice(motion_name, "motions", synth.TEST_MOTIONS)
    primitives = PrimitiveSet.default() if primitives is None else primitives
    seeds = _seeds(sweep_seeds, start=seed)
    recon, recon_note = resolve_reconstructor(reconstructor)
    total = 1 + len(names) + len(sweep_levels)
    common: dict[str, Any] = {
        "primitives": primitives,
        "seed": seed,
        "threshold": threshold,
        "arms": arms,
        "min_overlap": min_overlap,
        "distortion_levels": distortion_levels,
        "distortion_kind": distortion_kind,
        "reconstructor": recon,
        "keep_traces": keep_traces,
        "mode": mode,
    }
    robot, robot_note = resolve_imitator(imitator, recon)
    training_motion = paper_motion("training", seed)
    training = evaluate_motion(training_motion, keep_responses=keep_traces, **common)
    training = imitate(training, training_motion, robot)
    if progress is not None:
        progress("training motion", 1, total)
    tests = []
    for k, motion_name in enumerate(names):
        motion = paper_motion(motion_name, seed)
        tests.append(imitate(evaluate_motion(motion, **common), motion, robot))
        if progress is not None:
            progress(f"test motion {motion_name}", 2 + k, total)
    sweep = noise_sweep(
        training_motion,
        primitives,
        levels=sweep_levels,
        seeds=seeds,
        kind=distortion_kind,
        threshold=threshold,
        arms=arms,
        min_overlap=min_overlap,
        reconstructor=recon,
        progress=None if progress is None else _offset(progress, 1 + len(names), total),
        mode=mode,
    )
    parameters = {
        "seed": seed,
        "mode": mode,
        "threshold": float(threshold),
        "arms": arms,
        "min_overlap": float(min_overlap),
        "distortion_levels": [float(d) for d in distortion_levels],
        "distortion_kind": distortion_kind,
        "sweep_levels": [lv.level for lv in sweep.levels],
        "sweep_seeds": list(seeds),
        "motions": list(names),
        "primitives": f"{len(primitives)} descriptions",
        "gap_filling": "primimit.pipeline.motion_streams (clean, no trimming)",
        "training_motion": f"synth.default_training_motion({seed})",
    }
    return ExperimentResults(
        version=__version__,
        parameters=parameters,
        primitives=primitives,
        training=training,
        tests=tuple(tests),
        sweep=sweep,
        notes={"reconstruction": recon_note, "robot": robot_note},
        elapsed_s=time.perf_counter() - started,
    )


# -- helpers --------------------------------------------------------------------------------


def _offset(progress: Progress, done: int, total: int) -> Progress:
    def report(message: str, k: int, _n: int) -> None:
        progress(message, done + k, total)

    return report
