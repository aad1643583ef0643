"""Short ``repr`` for result objects: a summary, as numpy and pandas print, never whole arrays.

A dataclass's generated ``repr`` prints every array in full (a classification of a minute's
motion was 17,000 characters, a demo's results 2.4 million). The result classes define
``__repr__`` with `summary`: the class, then the few facts a reader looks for first
(arm, frames, fps, counts per kind), each value shortened by `short`. A leaf module.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

__all__ = ["kind_counts", "short", "summary"]


def short(value: Any, *, width: int = 80) -> str:
    """``value`` in at most about ``width`` characters: an array by dtype and shape.

    Examples
    --------
    >>> short(np.zeros((467, 2)))
    'float64(467, 2)'
    >>> short({"left": np.zeros((3, 2)), "right": np.zeros((3, 2))})
    "{'left': float64(3, 2), 'right': float64(3, 2)}"
    >>> short(0.0123456), short(tuple(range(30)))
    ('0.01235', '<30 items>')
    """
    if isinstance(value, np.ndarray):
        return f"{value.dtype}{value.shape}"
    if isinstance(value, float | np.floating):
        return f"{float(value):.4g}"
    if isinstance(value, Mapping):
        text = "{" + ", ".join(f"{k!r}: {short(v, width=width)}" for k, v in value.items()) + "}"
        return text if len(text) <= width else f"<{len(value)} entries>"
    if isinstance(value, tuple | list):
        inner = ", ".join(short(v, width=width) for v in value)
        text = f"({inner})" if isinstance(value, tuple) else f"[{inner}]"
        return text if len(text) <= width else f"<{len(value)} items>"
    text = repr(value)
    if isinstance(value, str):  # a name, a source path: shortened in the middle only
        return text if len(text) <= 2 * width else f"{text[: width - 2]}...{text[-width:]}"
    return text if len(text) <= width else f"<{type(value).__name__}>"


def kind_counts(kinds: Iterable[str]) -> dict[str, int]:
    """How many of each kind, in order of first appearance.

    Examples
    --------
    >>> kind_counts(["line", "circle", "line"])
    {'line': 2, 'circle': 1}
    """
    return dict(Counter(kinds))


def summary(class_name: str, /, **items: Any) -> str:
    """``class_name(key=value, ...)``, each value shortened; None values are left out.

    Examples
    --------
    >>> summary("Classification", arm="left", n_frames=468, fps=None, best=np.zeros(467))
    "Classification(arm='left', n_frames=468, best=float64(467,))"
    """
    shown = ", ".join(f"{key}={short(value)}" for key, value in items.items() if value is not None)
    return f"{class_name}({shown})"
