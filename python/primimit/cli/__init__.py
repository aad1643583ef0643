"""The ``primimit`` command line.

TODO folder contents.
"""

from ._main import (
    main,
)

__all__ = [
    "main",
]
