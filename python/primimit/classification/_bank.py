"""A primitive set's descriptions as the native kernels take them, converted once per set.

The ``_core.PrimitiveBank`` is kept on the set (``PrimitiveSet._cached``).

``respond``/``classify`` (paper mode), the decoder model and ``match`` read the bank instead
of converting every description on every call.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from .. import _core

if TYPE_CHECKING:
    from ..primitives import PrimitiveSet


def bank(primitives: PrimitiveSet, competing: Sequence[int] | None = None) -> _core.PrimitiveBank:
    """The ``competing`` descriptions (default: the whole set), in that order, as one bank."""
    chosen = None if competing is None else tuple(competing)
    if chosen == tuple(range(len(primitives))):
        chosen = None  # the whole set in order: one bank, whichever way it was asked for

    def build() -> _core.PrimitiveBank:
        gradients = primitives.gradients  # a list of the whole set: built once, not per index
        picked = gradients if chosen is None else [gradients[i] for i in chosen]
        return _core.PrimitiveBank([np.asarray(g, dtype=np.float64) for g in picked])

    return primitives._cached(("bank", chosen), build)
