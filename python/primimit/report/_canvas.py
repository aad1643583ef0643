"""What the report's figure modules share: a Figure to draw on, a figure as shown, a slug.

A leaf (it imports matplotlib only when a figure is made), so that
`primimit.report._figures` and `primimit.report._paths` draw on the same canvas without
importing each other.
"""

from __future__ import annotations

import hashlib
import io
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ..errors import PrimimitError

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["Shown", "figure", "png", "slug"]


def figure(
    width: float,
    height: float,
    rows: int = 1,
    cols: int = 1,
    widths: Sequence[float] | None = None,
) -> tuple[Figure, Any]:
    """A Figure of ``width`` x ``height`` inches and its ``rows`` x ``cols`` Axes array.

    ``widths``: the columns' relative widths (default equal).
    """
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:  # pragma: no cover - depends on the environment
        raise PrimimitError("the report needs matplotlib: pip install 'primimit[plot]'") from None
    # Figure, not pyplot: no global state, nothing to close, no "too many figures" warning.
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    ratios = None if widths is None else {"width_ratios": list(widths)}
    return fig, fig.subplots(rows, cols, squeeze=False, gridspec_kw=ratios)


def slug(name: str) -> str:
    """A name from a file made safe for an HTML id and a file name.

    Letters, digits, ``-`` and ``_`` are kept (at most 40); any other character becomes
    ``-``. A name that had to change gets 8 hex digits of its SHA-256, so that two names
    differing only in the characters replaced keep distinct slugs.

    Examples
    --------
    >>> slug("arm_waves")
    'arm_waves'
    >>> slug("a/../../ESCAPED")
    'a-------ESCAPED-d81b828f'
    """
    kept = re.sub(r"[^A-Za-z0-9_-]", "-", name)[:40]
    if kept == name and name:
        return name
    return f"{kept}-{hashlib.sha256(name.encode('utf-8', 'surrogatepass')).hexdigest()[:8]}"


@dataclass(frozen=True, slots=True)
class Shown:
    key: str
    title: str
    caption: str
    figure: Figure
    section: str = "figures"


def png(fig: Figure, dpi: int) -> bytes:
    """The figure rendered as PNG bytes at ``dpi``."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()
