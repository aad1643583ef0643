"""Exception and warning classes of primimit.

This module imports nothing from the package, so every other module (and the Rust
extension, through ``import_exception!``) can import it without cycles.

The tree::

    PrimimitError(Exception)
    ├── ShapeError(PrimimitError, ValueError)         wrong ndim, shape or length
    ├── ParameterError(PrimimitError, ValueError)     a value out of its range or non-finite
    ├── TrackingFormatError(PrimimitError, ValueError) an unreadable or malformed input file
    ├── PrimitiveSetError(PrimimitError, ValueError)  a primitive-set file of wrong content
    ├── LearningError(PrimimitError, ValueError)      recordings nothing can be learned from
    ├── NotFittedError(PrimimitError, AttributeError) a learned attribute used before ``fit``
    └── SimulationError(PrimimitError, RuntimeError)  the torso simulation diverged

``PrimimitWarning(UserWarning)`` is the category of every warning primimit issues.
"""

from __future__ import annotations

__all__ = [
    "LearningError",
    "NotFittedError",
    "ParameterError",
    "PrimimitError",
    "PrimimitWarning",
    "PrimitiveSetError",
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
    """A tracking or motion file cannot be read; the message names file and line."""


class PrimitiveSetError(PrimimitError, ValueError):
    """A primitive-set file's content is malformed (a wrong type, shape or field).

    A primitive set is not tracking, so this is not a `TrackingFormatError`; a file that is
    not JSON at all still raises that, from the JSON reader. The message names the field
    (``primitives[3].gradients[2][0]``) and the file.
    """


class LearningError(PrimimitError, ValueError):
    """Recordings a primitive set cannot be learned from: no movement, too few segments."""


class NotFittedError(PrimimitError, AttributeError):
    """A learned attribute was used before ``fit``."""


class SimulationError(PrimimitError, RuntimeError):
    """The physics simulation diverged; the message gives the time and the joint."""


class PrimimitWarning(UserWarning):
    """The category of every warning primimit issues."""
