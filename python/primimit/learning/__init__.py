"""Primitive sets learned from unlabelled recordings (after Fod, Matarić and Jenkins 2002).

``_learn`` is `learn`; ``_segments`` finds movement boundaries, ``_clusters`` groups the
segments under the decoder's alignment cost, ``_names`` names each description and
``_config`` is the one configuration, `LearnConfig` (docs/learn.md).
"""

from ._learn import (
    LearnConfig,
    Learning,
    learn,
    learn_clusters,
)

__all__ = [
    "LearnConfig",
    "Learning",
    "learn",
    "learn_clusters",
]
