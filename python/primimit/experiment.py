"""The paper's experiment (Sec. 6) as functions, with results that save to JSON.

The public path of these names; the code is in ``primimit/evaluation/experiment.py``.
"""

from .evaluation.experiment import (
    DISTORTION_LEVELS,
    FORMAT,
    RECONSTRUCTION_MODES,
    SWEEP_LEVELS,
    SWEEP_METRICS,
    ExperimentResults,
    Imitator,
    MotionResult,
    NoiseSweep,
    Progress,
    Reconstructor,
    RobotResult,
    SegmentPath,
    StreamResult,
    StreamTrace,
    SweepLevel,
    evaluate_motion,
    noise_sweep,
    paper_experiment,
    paper_motion,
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
