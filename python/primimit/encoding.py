"""Unit gradients of a trajectory (Eq. 1 of Jenkins, Matarić and Weber 2000).

The public path of these names; the code is in ``primimit/primitives/encoding.py``.
"""

from .primitives.encoding import (
    encode,
    in_range,
)

__all__ = [
    "encode",
    "in_range",
]
