"""The one configuration of learning a primitive set: :class:`LearnConfig`.

A leaf the learning modules share; importable as ``primimit.learning.LearnConfig``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .._common.validate import check_count, check_fraction, check_nonnegative, check_positive
from ..classification.decoder import DecoderConfig
from ..errors import ParameterError

__all__ = ["LearnConfig"]

_DECODER = DecoderConfig()


@dataclass(frozen=True, slots=True)
class LearnConfig:
    """Every tunable of learning a primitive set (``docs/learn.md``: how each was chosen).

    Attributes
    ----------
    smoothing_frames : float
        Gaussian width (frames) the streams are smoothed with before their speed is read;
        the decoder's ``smoothing_frames``.
    floor_sigmas : float
        A step shorter than this many standard deviations of the stream's smoothed white
        noise is no motion (the decoder's ``floor_sigmas`` and estimator).
    rest_frames : int
        >= 1: a run of at least this many steps below the floor is a rest, a boundary.
    valley_ratio : float
        In (0, 1]: a speed minimum is a boundary when its speed is at most this fraction
        of the lower of the two peaks around it (its prominence).
    min_frames : int
        >= 2: the fewest position frames a segment has.
    min_extent : float
        In [0, 1]: the least coordinate range of a segment, as a fraction of its
        recording's extent (the largest 2nd-to-98th percentile range of a stream).
    min_noise : float
        >= 0: the least coordinate range of a segment, in noise standard deviations of
        its stream (a still hand's jitter is not a movement).
    length : int
        In 2 ..= 256: the gradients each segment is resampled to, along its path, for
        the alignments.
    band : float
        In (0, 1]: the DTW band half-width as a fraction of ``length`` (at least one
        gradient).
    match_level : float
        In (0, 2]: a segment is explained by a medoid whose cost to it (per gradient,
        over the chance level) is below this; the decoder's ``kappa`` is its frame-level
        counterpart.
    explained_share : float
        In (0, 1]: the number of primitives, when not given, is the fewest whose medoids
        explain this share of the segments.
    max_primitives : int
        >= 1: the most primitives tried.
    n_init : int
        >= 1: k-medoids runs from different seeds per number of primitives (the lowest
        total cost is kept).
    max_iter : int
        >= 1: the most Voronoi iterations of one run.
    line_turn_rad : float
        A description turning less than this (radians) is a line.
    circle_turn_rad : float
        One turning at least this (radians) is a circle; between the two, an arc.
    """

    smoothing_frames: float = _DECODER.smoothing_frames
    floor_sigmas: float = _DECODER.floor_sigmas
    rest_frames: int = 3
    valley_ratio: float = 0.5
    min_frames: int = 6
    min_extent: float = 0.05
    min_noise: float = 10.0
    length: int = 32
    band: float = 0.125
    match_level: float = 0.15
    explained_share: float = 0.9
    max_primitives: int = 48
    n_init: int = 4
    max_iter: int = 50
    line_turn_rad: float = math.pi / 3
    circle_turn_rad: float = 1.75 * math.pi

    def __post_init__(self) -> None:
        check_nonnegative(self.smoothing_frames, "smoothing_frames")
        check_nonnegative(self.floor_sigmas, "floor_sigmas")
        check_count(self.rest_frames, "rest_frames", minimum=1, maximum=10**6)
        check_fraction(self.valley_ratio, "valley_ratio")
        check_count(self.min_frames, "min_frames", minimum=2, maximum=10**6)
        if not 0.0 <= check_nonnegative(self.min_extent, "min_extent") <= 1.0:
            raise ParameterError(f"min_extent: expected a number in [0, 1], got {self.min_extent}")
        check_nonnegative(self.min_noise, "min_noise")
        check_count(self.length, "length", minimum=2, maximum=256)
        check_fraction(self.band, "band")
        check_positive(self.match_level, "match_level", maximum=2.0)
        check_fraction(self.explained_share, "explained_share")
        check_count(self.max_primitives, "max_primitives", minimum=1, maximum=10**4)
        check_count(self.n_init, "n_init", minimum=1, maximum=1000)
        check_count(self.max_iter, "max_iter", minimum=1, maximum=10**4)
        line = check_positive(self.line_turn_rad, "line_turn_rad")
        circle = check_positive(self.circle_turn_rad, "circle_turn_rad")
        if circle < line:
            raise ParameterError(
                f"circle_turn_rad: expected a number >= line_turn_rad ({line}), got {circle}"
            )
