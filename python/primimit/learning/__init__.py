"""Primitive sets learned from unlabelled recordings (after Fod, Matarić and Jenkins 2002).

TODO folder contents.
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
