"""Exception and warning classes of primimit.

This module imports nothing from the package, so every other module (and the Rust
extension, through ``import_exception!``) can import it without cycles.

The tree::

    PrimimitError(Exception)
    ├── ShapeError(PrimimitError, ValueError)         wrong ndim, shape or length
    ├── ParameterError(PrimimitError, ValueError)     a value out of its range or non-finite
    ├── TrackingFormatError(PrimimitError, ValueError) an unreadable or malformed input file
    ├── NotFittedError(PrimimitError, AttributeError) a learned attribute used before ``fit``
    └── SimulationError(PrimimitError, RuntimeError)  the torso simulation diverged

``PrimimitWarning(UserWarning)`` is the category of every warning primimit issues.
"""

from __future__ import annotations

__all__ = [
    "NotFittedError",
    "ParameterError",
    "PrimimitError",
    "PrimimitWarning",
    "ShapeError",
    "SimulationError",
    "TrackingFormatError",
]


class PrimimitError(Exception):
    """Root of every error primimit raises on purpose."""


class ShapeError(PrimimitError, ValueError):
    """An array has the wrong number of dimensions, shape or length."""


class ParameterError(PrimimitError, ValueError):
    """A parameter value is out of range, non-finite or of an unknown choice."""


class TrackingFormatError(PrimimitError, ValueError):
    """A tracking, motion or primitive-set file cannot be read; the message names file and line."""


class NotFittedError(PrimimitError, AttributeError):
    """A learned attribute was used before ``fit``."""


class SimulationError(PrimimitError, RuntimeError):
    """The physics simulation diverged; the message gives the time and the joint."""


class PrimimitWarning(UserWarning):
    """The category of every warning primimit issues."""
