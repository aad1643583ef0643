"""Figures like the paper's 6 to 12 (matplotlib, the optional ``plot`` extra).

Every function draws on ``ax`` (a new figure when None) and returns the Axes, except the
multi-panel :func:`noise_segmentation` (a list of Axes) and :func:`torso_animation` (a
file). Image-plane data (pixels, y down) is drawn with the y axis inverted, so "up" on
the page is up for the performer; robot data (metres, robot frame x forward, y left,
z up) is drawn from the front, y against z.

========================  ==============================================================
Function                  Shows
========================  ==============================================================
primitive_paths           every description's unravelled gradients (Fig. 6 left)
responses                 ``R_i(t)`` of one stream as a heat map (Fig. 6 right)
learned_primitives        a learned set drawn as Fig. 6 left, its clusters' members overlaid
best_response             ``L(t)`` with the valid segments shaded (Fig. 7, top)
active_description        ``Q(t)``, kinds by marker (Fig. 7, bottom; valid only: right)
segmentation              valid segments as a stair step against ground truth (Fig. 11)
noise_segmentation        one stair-step panel per noise level (Fig. 11)
reconstruction            reconstructions against the input path (Fig. 8, 12)
segment_reconstructions   each valid segment's own reconstruction (Fig. 10)
evaluation_bars           whole-motion RMS, per-segment RMS, validity (Fig. 9)
noise_sweep               metrics against the distortion level, mean and spread
robot_hand_paths          the robot's hand paths against their targets (and the via-points)
torso_frame               one frame of the torso's stick figure from the front
torso_animation           the stick figure over time, as a GIF
========================  ==============================================================

Examples
--------
>>> import matplotlib
>>> matplotlib.use("Agg")
>>> import primimit
>>> from primimit import plot
>>> ax = plot.primitive_paths(primimit.PrimitiveSet.default())
>>> len(ax.lines)
24
>>> import matplotlib.pyplot as plt; plt.close("all")
"""

from __future__ import annotations

from ._classification import (
    active_description,
    best_response,
    noise_segmentation,
    primitive_paths,
    responses,
    segmentation,
)
from ._common import KIND_COLOURS, KIND_MARKERS
from ._evaluation import evaluation_bars, noise_sweep, reconstruction, segment_reconstructions
from ._learning import learned_primitives
from ._robot import robot_hand_paths, torso_animation, torso_frame

__all__ = [
    "KIND_COLOURS",
    "KIND_MARKERS",
    "active_description",
    "best_response",
    "evaluation_bars",
    "learned_primitives",
    "noise_segmentation",
    "noise_sweep",
    "primitive_paths",
    "reconstruction",
    "responses",
    "robot_hand_paths",
    "segment_reconstructions",
    "segmentation",
    "torso_animation",
    "torso_frame",
]
