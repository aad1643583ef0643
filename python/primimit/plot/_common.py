"""Shared helpers of :mod:`primimit.plot`: axes creation, kind styles, signal adapters."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from .._common.arrays import FloatArray, IntArray
from ..errors import ParameterError, PrimimitError

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from ..primitives import PrimitiveSet

__all__ = [
    "KIND_COLOURS",
    "KIND_MARKERS",
    "Signals",
    "axes",
    "colour",
    "image_axes",
    "rank",
    "signals",
    "view_axes",
]

KIND_MARKERS = {"line": "x", "circle": "o", "arc": "^"}
"""Marker per primitive kind, as in the paper's Fig. 7 (crosses, circles, triangles)."""

KIND_COLOURS = {
    "line": "tab:blue",
    "circle": "tab:red",
    "arc": "tab:green",
    "rest": "0.8",
    "transition": "0.6",
}
"""Colour per kind; other kinds are drawn in purple."""

_KIND_ORDER = ("line", "circle", "arc")
_ARM_ORDER = ("left", "right", "any")


def axes(ax: Axes | None, figsize: tuple[float, float] = (6.4, 4.0)) -> Axes:
    if ax is not None:
        return ax
    try:
        import matplotlib.pyplot as plt
    except ImportError:  # pragma: no cover - depends on the environment
        raise PrimimitError("plotting needs matplotlib: pip install 'primimit[plot]'") from None
    _, created = plt.subplots(figsize=figsize)
    return created


def colour(kind: str) -> str:
    return KIND_COLOURS.get(kind, "tab:purple")


def rank(primitives: PrimitiveSet, i: int) -> tuple[int, int, int]:
    kind = primitives.kinds[i]
    arm = primitives.arms[i]
    kind_rank = _KIND_ORDER.index(kind) if kind in _KIND_ORDER else len(_KIND_ORDER)
    arm_rank = _ARM_ORDER.index(arm) if arm in _ARM_ORDER else len(_ARM_ORDER)
    return arm_rank, kind_rank, i


def image_axes(ax: Axes) -> None:
    ax.set_aspect("equal", adjustable="datalim")
    if not ax.yaxis_inverted():
        ax.invert_yaxis()


def view_axes(path: FloatArray, view: Any = None) -> tuple[int, int]:
    """The two coordinates of ``path`` a figure draws, horizontal then vertical.

    ``view`` if given (two different coordinate indices); else ``(0, 1)`` for a 2-D path
    (the image plane) and, for a 3-D one, the two coordinates it spans most, in order (for
    ``attend(..., projection="3d")``'s forward, left, up and a hand moving in front of the
    body: left and up). Refused, naming ``view``, when it is not two different indices of
    the path's coordinates.
    """
    dims = path.shape[1]
    if view is None:
        if dims == 2:
            return 0, 1
        finite = path[np.isfinite(path).all(axis=1)]
        spread = np.ptp(finite, axis=0) if len(finite) else np.zeros(dims)
        first, second = sorted(np.argsort(-spread, kind="stable")[:2].tolist())
        return int(first), int(second)
    try:
        first, second = (int(v) for v in view)
    except (TypeError, ValueError):
        raise ParameterError(f"view: expected two coordinate indices, got {view!r}") from None
    if first == second or not (0 <= first < dims and 0 <= second < dims):
        raise ParameterError(
            f"view: expected two different coordinates of a {dims}-D path (0 to {dims - 1}), "
            f"got {view!r}"
        )
    return first, second


class Signals:
    """One stream's signals, from a ``Classification`` or an experiment ``StreamResult``."""

    __slots__ = ("arm", "best", "best_response", "primitives", "responses", "valid")

    def __init__(
        self,
        best: IntArray,
        best_response: FloatArray,
        responses: FloatArray | None,
        valid: tuple[Any, ...],
        primitives: PrimitiveSet,
        arm: str | None,
    ) -> None:
        self.best = best
        self.best_response = best_response
        self.responses = responses
        self.valid = valid
        self.primitives = primitives
        self.arm = arm


def signals(stream: Any, primitives: PrimitiveSet | None) -> Signals:
    """Adapt a ``Classification`` or a ``StreamResult`` (with its traces) to :class:`Signals`."""
    trace = getattr(stream, "trace", None)
    source = stream if trace is None else trace
    best = getattr(source, "best", None)
    if best is None:
        raise ParameterError(
            "classification: expected a Classification or a StreamResult with traces,"
            f" got {type(stream).__name__}"
        )
    found = getattr(stream, "primitives", None) if primitives is None else primitives
    if found is None:
        raise ParameterError("primitives: expected the PrimitiveSet a StreamResult refers to")
    return Signals(
        np.asarray(best, dtype=np.int64),
        np.asarray(source.best_response, dtype=np.float64),
        source.responses,
        tuple(stream.valid),
        found,
        getattr(stream, "arm", None),
    )
