"""The synthetic performer: the built-in motions with ground truth (DESIGN.md section 5).

A 2-D stick figure (head, neck, shoulders, elbows, wrists, hips) seen by a 320 x 240
camera at 30 fps, whose arms follow scripted hand paths timed with minimum-jerk profiles,
with human variability and tracker artefacts. It provides the training motion of the
paper's Table 1 (from which the default primitive set is derived), the six test motions of
Table 2, the paper's distortion (Sec. 6), and a motion file format.

Examples
--------
>>> from primimit import synth
>>> motion = synth.training_motion(seed=0)
>>> motion.fps, motion.image_size
(30.0, (320, 240))
>>> synth.TEST_MOTIONS[0]
'throwing'
"""

from __future__ import annotations

from ._actions import (
    ACTIONS,
    REST_POSE_M,
    Action,
    Arc,
    Circle,
    FigureEight,
    Hold,
    Move,
    Reach,
    Spline,
    parse_action,
)
from ._derive import (
    DEFAULT_SET_SEED,
    default_segment_table,
    default_training_motion,
    derive_default_primitives,
)
from ._distort import DISTORTION_KINDS, distort
from ._figure import BODY, JOINT_NAMES, Body, Camera
from ._motion import Motion
from ._motions import (
    TEST_MOTIONS,
    TRAINING_DESCRIPTIONS,
    test_motion,
    test_scripts,
    training_motion,
    training_script,
)
from ._perform import perform
from ._plot import plot_hand_paths, save_hand_path_plots
from ._truth import KINDS, PRIMITIVE_KINDS, SEGMENT_TABLE_HEADER, TruthSegment
from ._variability import TrackerNoise, Variability

__all__ = [
    "ACTIONS",
    "BODY",
    "DEFAULT_SET_SEED",
    "DISTORTION_KINDS",
    "JOINT_NAMES",
    "KINDS",
    "PRIMITIVE_KINDS",
    "REST_POSE_M",
    "SEGMENT_TABLE_HEADER",
    "TEST_MOTIONS",
    "TRAINING_DESCRIPTIONS",
    "Action",
    "Arc",
    "Body",
    "Camera",
    "Circle",
    "FigureEight",
    "Hold",
    "Motion",
    "Move",
    "Reach",
    "Spline",
    "TrackerNoise",
    "TruthSegment",
    "Variability",
    "default_segment_table",
    "default_training_motion",
    "derive_default_primitives",
    "distort",
    "parse_action",
    "perform",
    "plot_hand_paths",
    "save_hand_path_plots",
    "test_motion",
    "test_scripts",
    "training_motion",
    "training_script",
]
